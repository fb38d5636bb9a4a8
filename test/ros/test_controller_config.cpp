// The controller node's parameter loader and its message conversions.
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "quadcopter_sim/ros/config/controller_config.h"
#include "quadcopter_sim/ros/nodes/controller_node.h"
#include "quadcopter_sim/ros/interface/conversions.h"
#include "quadcopter_sim/rotation.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using XmlRpc::XmlRpcValue;

const std::string kPrivateNs = "/uav/controller";
const std::string kVehicleNs = "/uav/sim";

/// The tree that config/controller.yaml produces.
XmlRpcValue gains()
{
  XmlRpcValue t;
  t["vehicle_parameters"] = "sim";
  t["position"]["kp_xy"] = 4.0;
  t["position"]["kd_xy"] = 4.0;
  t["position"]["kp_z"] = 6.25;
  t["position"]["kd_z"] = 5.0;
  t["attitude"]["kp_roll_pitch"] = 100.0;
  t["attitude"]["kd_roll_pitch"] = 20.0;
  t["attitude"]["kp_yaw"] = 16;  // an integer is a number too
  t["attitude"]["kd_yaw"] = 8.0;
  t["limits"]["max_tilt"] = 0.5;
  t["limits"]["max_vertical_acceleration"] = 5.0;
  return t;
}

/// The vehicle keys of config/default.yaml (and one the controller does not use).
XmlRpcValue vehicle()
{
  XmlRpcValue t;
  t["gravity"] = 9.81;
  t["mass"] = 0.5;
  t["arm_length"] = 0.2;
  t["thrust_coefficient"] = 3e-6;
  t["torque_coefficient"] = 1e-7;
  t["inertia"]["xx"] = 5e-3;
  t["inertia"]["yy"] = 5e-3;
  t["inertia"]["zz"] = 9e-3;
  t["max_rotor_speed"] = 900.0;
  t["physics_rate"] = 1000.0;
  return t;
}

std::string keys(const std::vector<ConfigProblem>& problems)
{
  return formatConfigProblems(problems);
}

bool has(const std::vector<ConfigProblem>& problems, const std::string& key)
{
  for (const ConfigProblem& problem : problems)
    if (problem.key == key)
      return true;
  return false;
}

TEST(ControllerConfig, ReadsTheGainsAndTheVehicle)
{
  ControllerConfig config;
  const auto problems = loadControllerConfig(gains(), kPrivateNs, vehicle(), kVehicleNs, &config);
  ASSERT_TRUE(problems.empty()) << keys(problems);
  EXPECT_EQ(config.gains.position_kp_z, 6.25);
  EXPECT_EQ(config.gains.attitude_kp_yaw, 16.0);
  EXPECT_EQ(config.gains.max_vertical_acceleration, 5.0);
  EXPECT_EQ(config.vehicle.mass, 0.5);
  EXPECT_EQ(config.vehicle.arm_length, 0.2);
  EXPECT_EQ(config.vehicle.inertia.z(), 9e-3);
  EXPECT_EQ(config.vehicle.max_rotor_speed, 900.0);
  EXPECT_EQ(config.vehicle_parameters, "sim");
  EXPECT_TRUE(unknownControllerKeys(gains(), kPrivateNs).empty());
}

TEST(ControllerConfig, NamesEveryBadKeyWithItsResolvedName)
{
  XmlRpcValue g = gains();
  g["position"]["kp_xy"] = "stiff";
  g["attitude"]["kd_roll_pitch"] = -1.0;
  g["limits"]["max_tilt"] = 3.0;                        // beyond pi/2
  g["limits"]["max_vertical_acceleration"] = "gentle";  // not a number
  XmlRpcValue v = vehicle();
  v["mass"] = 0.0;
  v["inertia"]["zz"] = std::numeric_limits<double>::quiet_NaN();
  ControllerConfig config;
  config.vehicle_parameters = "untouched";
  const auto problems = loadControllerConfig(g, kPrivateNs, v, kVehicleNs, &config);
  EXPECT_TRUE(has(problems, "/uav/controller/position/kp_xy")) << keys(problems);
  EXPECT_TRUE(has(problems, "/uav/controller/attitude/kd_roll_pitch")) << keys(problems);
  EXPECT_TRUE(has(problems, "/uav/controller/limits/max_tilt")) << keys(problems);
  EXPECT_TRUE(has(problems, "/uav/controller/limits/max_vertical_acceleration")) << keys(problems);
  EXPECT_TRUE(has(problems, "/uav/sim/mass")) << keys(problems);
  EXPECT_TRUE(has(problems, "/uav/sim/inertia/zz")) << keys(problems);
  EXPECT_EQ(problems.size(), 6u) << keys(problems);
  EXPECT_EQ(config.vehicle_parameters, "untouched");  // not set on failure
}

TEST(ControllerConfig, TheVerticalLimitMustBeBelowGravity)
{
  XmlRpcValue g = gains();
  g["limits"]["max_vertical_acceleration"] = 12.0;
  ControllerConfig config;
  const auto problems = loadControllerConfig(g, kPrivateNs, vehicle(), kVehicleNs, &config);
  ASSERT_EQ(problems.size(), 1u) << keys(problems);
  EXPECT_EQ(problems[0].key, "/uav/controller/limits/max_vertical_acceleration");
}

TEST(ControllerConfig, NothingSetFliesTable1WithTheDefaultGains)
{
  // No parameter in either namespace: the gains of ControllerGains (config/controller.yaml)
  // and the vehicle of Table 1, every key listed as defaulted.
  ControllerConfig config;
  const auto problems = loadControllerConfig(XmlRpcValue(), kPrivateNs, XmlRpcValue(), "/uav/nowhere", &config);
  ASSERT_TRUE(problems.empty()) << keys(problems);
  const ControllerGains gains;
  const Parameters table1;
  EXPECT_EQ(config.gains.position_kp_xy, gains.position_kp_xy);
  EXPECT_EQ(config.gains.max_tilt, gains.max_tilt);
  EXPECT_EQ(config.vehicle.mass, table1.mass);
  EXPECT_EQ(config.vehicle.thrust_coefficient, table1.thrust_coefficient);
  EXPECT_EQ(config.vehicle.inertia, table1.inertia);
  EXPECT_EQ(config.vehicle_parameters, "sim");
  EXPECT_EQ(config.defaulted.size(), controllerParameterTable().specs().size());
  EXPECT_EQ(config.vehicle_defaulted.size(), controllerVehicleParameterTable().specs().size());
  const std::string line = describeControllerConfig(config, "/uav/nowhere");
  EXPECT_NE(line.find("/uav/nowhere"), std::string::npos) << line;
  EXPECT_NE(line.find("620.6 rad/s"), std::string::npos) << line;

  // Only the mass given: that one is read, the rest defaults.
  XmlRpcValue v;
  v["mass"] = 0.6;
  ASSERT_TRUE(loadControllerConfig(XmlRpcValue(), kPrivateNs, v, kVehicleNs, &config).empty());
  EXPECT_EQ(config.vehicle.mass, 0.6);
  EXPECT_EQ(config.vehicle_defaulted.size(), controllerVehicleParameterTable().specs().size() - 1);
}

TEST(ControllerConfig, TheVehiclesLimitsAreReadFromTheVehicleNamespace)
{
  // limits/max_position, max_velocity, max_body_rate: the simulator's keys, defaults
  // and checks, read where the vehicle is, so the controller refuses what it refuses.
  ControllerConfig config;
  ASSERT_TRUE(loadControllerConfig(gains(), kPrivateNs, vehicle(), kVehicleNs, &config).empty());
  const VehicleLimits defaults;
  EXPECT_EQ(config.limits.max_position, defaults.max_position);
  EXPECT_EQ(config.limits.max_velocity, defaults.max_velocity);
  EXPECT_EQ(config.limits.max_body_rate, defaults.max_body_rate);
  for (const char* key : { "limits/max_position", "limits/max_velocity", "limits/max_body_rate" })
    EXPECT_EQ(controllerVehicleParameterTable().find(key)->default_number,
              simulatorParameterTable().find(key)->default_number)
        << key;
  XmlRpcValue v = vehicle();
  v["limits"]["max_position"] = 500.0;
  v["limits"]["max_velocity"] = 50;
  v["limits"]["max_body_rate"] = 20.0;
  ASSERT_TRUE(loadControllerConfig(gains(), kPrivateNs, v, kVehicleNs, &config).empty());
  EXPECT_EQ(config.limits.max_position, 500.0);
  EXPECT_EQ(config.limits.max_velocity, 50.0);
  EXPECT_EQ(config.limits.max_body_rate, 20.0);
  v["limits"]["max_position"] = 0.0;
  v["limits"]["max_body_rate"] = "fast";
  const auto problems = loadControllerConfig(gains(), kPrivateNs, v, kVehicleNs, &config);
  EXPECT_TRUE(has(problems, "/uav/sim/limits/max_position")) << keys(problems);
  EXPECT_TRUE(has(problems, "/uav/sim/limits/max_body_rate")) << keys(problems);
  EXPECT_EQ(problems.size(), 2u) << keys(problems);
}

TEST(ControllerConfig, UnknownKeysAreReported)
{
  XmlRpcValue g = gains();
  g["position"]["kp_x"] = 1.0;
  g["gain"] = 1.0;
  const auto unknown = unknownControllerKeys(g, kPrivateNs);
  ASSERT_EQ(unknown.size(), 2u);
  EXPECT_EQ(unknown[0], "/uav/controller/gain");
  EXPECT_EQ(unknown[1], "/uav/controller/position/kp_x");
  // A private vehicle namespace is not unknown.
  g = gains();
  g["vehicle_parameters"] = "~vehicle";
  g["vehicle"] = vehicle();
  EXPECT_TRUE(unknownControllerKeys(g, kPrivateNs).empty());
}

TEST(ControllerConfig, ResolvesTheVehicleNamespace)
{
  EXPECT_EQ(resolveVehicleNamespace("sim", "/uav", "/uav/controller"), "/uav/sim");
  EXPECT_EQ(resolveVehicleNamespace("sim", "/", "/controller"), "/sim");
  EXPECT_EQ(resolveVehicleNamespace("/other/sim/", "/uav", "/uav/controller"), "/other/sim");
  EXPECT_EQ(resolveVehicleNamespace("~vehicle", "/uav", "/uav/controller"), "/uav/controller/vehicle");
  EXPECT_EQ(resolveVehicleNamespace("~", "/uav", "/uav/controller"), "/uav/controller");
  XmlRpcValue g = gains();
  EXPECT_EQ(vehicleParametersName(g), "sim");
  g["vehicle_parameters"] = "~vehicle";
  EXPECT_EQ(vehicleParametersName(g), "~vehicle");
  EXPECT_EQ(vehicleParametersName(XmlRpcValue()), "sim");
}

TEST(ControllerConversions, OdometryRoundTrip)
{
  State s;
  s.position = Eigen::Vector3d(1, 2, 3);
  s.velocity = Eigen::Vector3d(0.5, -0.2, 0.1);
  s.orientation = quaternionFromEuler(Eigen::Vector3d(0.1, -0.2, 2.5));
  s.body_rates = Eigen::Vector3d(0.3, 0.2, -0.1);
  const nav_msgs::Odometry odom = toOdometry(s, ros::Time(5, 0), "world", "base_link");
  State back;
  ASSERT_TRUE(stateFromOdometry(odom, &back));
  EXPECT_LT((back.position - s.position).norm(), 1e-12);
  EXPECT_LT((back.velocity - s.velocity).norm(), 1e-12);  // world frame again
  EXPECT_LT(back.orientation.angularDistance(s.orientation), 1e-9);
  EXPECT_LT((back.body_rates - s.body_rates).norm(), 1e-12);

  nav_msgs::Odometry bad = odom;
  bad.twist.twist.linear.x = std::nan("");
  EXPECT_FALSE(stateFromOdometry(bad, &back));
  bad = odom;
  bad.pose.pose.orientation.w = 0.0;
  bad.pose.pose.orientation.x = 0.0;
  bad.pose.pose.orientation.y = 0.0;
  bad.pose.pose.orientation.z = 0.0;
  EXPECT_FALSE(stateFromOdometry(bad, &back));
}

TEST(ControllerConversions, SetpointTakesPositionAndYaw)
{
  geometry_msgs::Pose pose;
  pose.position.x = 2.0;
  pose.position.y = -1.0;
  pose.position.z = 1.5;
  const Eigen::Quaterniond q = quaternionFromEuler(Eigen::Vector3d(0.3, 0.1, -1.2));  // roll, pitch ignored
  pose.orientation.w = 2.0 * q.w();                                                   // not normalised: accepted
  pose.orientation.x = 2.0 * q.x();
  pose.orientation.y = 2.0 * q.y();
  pose.orientation.z = 2.0 * q.z();
  Setpoint sp;
  ASSERT_TRUE(setpointFromPose(pose, &sp));
  EXPECT_EQ(sp.position, Eigen::Vector3d(2.0, -1.0, 1.5));
  EXPECT_NEAR(sp.yaw, -1.2, 1e-12);

  pose.orientation = geometry_msgs::Quaternion();  // all zero
  pose.orientation.w = 0.0;
  EXPECT_FALSE(setpointFromPose(pose, &sp));
  pose.orientation.w = 1.0;
  pose.position.z = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(setpointFromPose(pose, &sp));
}

TEST(ControllerConfig, TheLevelsArmingAndLandingKeysAreOptional)
{
  ControllerConfig config;
  ASSERT_TRUE(loadControllerConfig(gains(), kPrivateNs, vehicle(), kVehicleNs, &config).empty());
  EXPECT_TRUE(config.flight.arm_on_first_setpoint);
  EXPECT_EQ(config.flight.velocity_timeout, FlightControllerOptions().velocity_timeout);
  EXPECT_EQ(config.cmd_vel_frame, VelocityFrame::kBody);
  // Absent vehicle keys are Table 1, as in the simulator: the drag and I_r it has.
  EXPECT_EQ(config.vehicle.linear_drag, Parameters().linear_drag);
  EXPECT_EQ(config.vehicle.gyro_rotor_inertia, Parameters().rotor_inertia);

  XmlRpcValue g = gains();
  g["arm_on_first_setpoint"] = false;
  g["cmd_vel_frame"] = "world";
  g["timeouts"]["velocity"] = 0.25;
  g["landing"]["speed"] = 1;
  g["limits"]["max_yaw_rate"] = 2.0;
  XmlRpcValue v = vehicle();
  v["linear_drag"]["x"] = 0.25;
  v["rotor_inertia"] = 3e-5;
  ASSERT_TRUE(loadControllerConfig(g, kPrivateNs, v, kVehicleNs, &config).empty());
  EXPECT_FALSE(config.flight.arm_on_first_setpoint);
  EXPECT_EQ(config.cmd_vel_frame, VelocityFrame::kWorld);
  EXPECT_EQ(config.flight.velocity_timeout, 0.25);
  EXPECT_EQ(config.flight.landing_speed, 1.0);
  EXPECT_EQ(config.gains.max_yaw_rate, 2.0);
  EXPECT_EQ(config.vehicle.linear_drag.x(), 0.25);
  EXPECT_EQ(config.vehicle.gyro_rotor_inertia, 3e-5);  // unset: rotor_inertia, as in the simulator
  EXPECT_TRUE(unknownControllerKeys(g, kPrivateNs).empty());

  g["arm_on_first_setpoint"] = "yes";
  g["cmd_vel_frame"] = "map";
  g["timeouts"]["velocity"] = -1.0;
  g["landing"]["landed_thrust_ratio"] = "low";
  const auto problems = loadControllerConfig(g, kPrivateNs, v, kVehicleNs, &config);
  EXPECT_TRUE(has(problems, "/uav/controller/arm_on_first_setpoint")) << keys(problems);
  EXPECT_TRUE(has(problems, "/uav/controller/cmd_vel_frame")) << keys(problems);
  EXPECT_TRUE(has(problems, "/uav/controller/timeouts/velocity")) << keys(problems);
  EXPECT_TRUE(has(problems, "/uav/controller/landing/landed_thrust_ratio")) << keys(problems);
  EXPECT_EQ(problems.size(), 4u) << keys(problems);
  g = gains();
  g["timeouts"]["velocty"] = 1.0;
  const auto unknown = unknownControllerKeys(g, kPrivateNs);
  ASSERT_EQ(unknown.size(), 1u);
  EXPECT_EQ(unknown[0], "/uav/controller/timeouts/velocty");
}

TEST(ControllerConversions, AttitudeTargetMessages)
{
  using Msg = quadcopter_sim::AttitudeTarget;
  const double max_thrust = 10.0;
  Msg m;
  const Eigen::Quaterniond q = quaternionFromEuler(Eigen::Vector3d(0.1, -0.2, 0.3));
  m.orientation.w = q.w();
  m.orientation.x = q.x();
  m.orientation.y = q.y();
  m.orientation.z = q.z();
  m.body_rate.x = 0.5;
  m.body_rate.z = -0.25;
  m.thrust = 0.5f;  // normalised (the default)
  m.type_mask = Msg::IGNORE_ROLL_RATE;
  bool rates_only = true;
  AttitudeSetpoint attitude;
  RateSetpoint rates;
  std::string reason;
  ASSERT_TRUE(targetFromAttitudeMessage(m, max_thrust, &rates_only, &attitude, &rates, &reason)) << reason;
  EXPECT_FALSE(rates_only);
  EXPECT_NEAR(attitude.thrust, 5.0, 1e-12);
  EXPECT_LT((attitude.orientation.coeffs() - q.coeffs()).norm(), 1e-12);
  EXPECT_EQ(attitude.body_rates, Eigen::Vector3d(0.0, 0.0, -0.25));  // roll rate ignored

  m.type_mask = Msg::IGNORE_ATTITUDE | Msg::IGNORE_YAW_RATE;
  m.thrust_mode = Msg::THRUST_ABSOLUTE;
  m.thrust = 4.5f;
  m.orientation.w = std::nan("");  // ignored: not checked
  ASSERT_TRUE(targetFromAttitudeMessage(m, max_thrust, &rates_only, &attitude, &rates, &reason)) << reason;
  EXPECT_TRUE(rates_only);
  EXPECT_NEAR(rates.thrust, 4.5, 1e-12);
  EXPECT_EQ(rates.body_rates, Eigen::Vector3d(0.5, 0.0, 0.0));

  m.type_mask = Msg::IGNORE_THRUST;
  EXPECT_FALSE(targetFromAttitudeMessage(m, max_thrust, &rates_only, &attitude, &rates, &reason));
  EXPECT_EQ(reason, "IGNORE_THRUST is not supported: the collective thrust is required");
  m.type_mask = 0;
  m.orientation.w = 1.0;
  m.thrust_mode = 7;
  EXPECT_FALSE(targetFromAttitudeMessage(m, max_thrust, &rates_only, &attitude, &rates, &reason));
  EXPECT_EQ(reason, "unknown thrust_mode 7 (THRUST_NORMALISED = 0, THRUST_ABSOLUTE = 1)");
  m.thrust_mode = Msg::THRUST_NORMALISED;
  m.thrust = 1.5f;
  EXPECT_FALSE(targetFromAttitudeMessage(m, max_thrust, &rates_only, &attitude, &rates, &reason));
  EXPECT_EQ(reason, "normalised thrust 1.5 out of range [0, 1]");
  m.thrust = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(targetFromAttitudeMessage(m, max_thrust, &rates_only, &attitude, &rates, &reason));
  EXPECT_EQ(reason, "non-finite orientation, body rate or thrust");
}

TEST(ControllerConversions, TwistToVelocityCommand)
{
  geometry_msgs::Twist t;
  t.linear.x = 1.0;
  t.linear.z = -0.5;
  t.angular.x = 3.0;  // ignored
  t.angular.z = 0.25;
  VelocityCommand c;
  ASSERT_TRUE(velocityFromTwist(t, VelocityFrame::kWorld, &c));
  EXPECT_EQ(c.velocity, Eigen::Vector3d(1.0, 0.0, -0.5));
  EXPECT_EQ(c.yaw_rate, 0.25);
  EXPECT_EQ(c.frame, VelocityFrame::kWorld);
  t.linear.y = std::nan("");
  EXPECT_FALSE(velocityFromTwist(t, VelocityFrame::kBody, &c));
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
