// The decoders of the input messages (input_decoders.h), which every front end uses:
// what each message becomes, the frame rule and its reasons, and that a controller
// node's FlightController and a swarm vehicle's in-process controller answer the same
// decoded messages alike.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/ros/interface/input_decoders.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
const InputFrames kFrames { "world", "base_link" };
const double kNaN = std::numeric_limits<double>::quiet_NaN();

geometry_msgs::PoseStamped pose(double x, double y, double z, const std::string& frame = "")
{
  geometry_msgs::PoseStamped m;
  m.header.frame_id = frame;
  m.pose.position.x = x;
  m.pose.position.y = y;
  m.pose.position.z = z;
  m.pose.orientation.w = 1.0;
  return m;
}

geometry_msgs::TwistStamped twist(double vx, const std::string& frame)
{
  geometry_msgs::TwistStamped m;
  m.header.frame_id = frame;
  m.twist.linear.x = vx;
  m.twist.angular.z = 0.25;
  return m;
}

TEST(InputDecoders, SetpointTakesThePositionAndTheWorldFrameOnly)
{
  const ControllerCommand c = checkFrame(decodeSetpoint(pose(1.0, 2.0, 3.0, "world")), kFrames);
  EXPECT_EQ(c.level, CommandLevel::kPosition);
  EXPECT_EQ(c.rejection, "");
  EXPECT_EQ(c.setpoint.position, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(checkFrame(decodeSetpoint(pose(1.0, 2.0, 3.0)), kFrames).rejection, "");  // no frame: the world's
  EXPECT_EQ(checkFrame(decodeSetpoint(pose(1.0, 2.0, 3.0, "map")), kFrames).rejection,
            "frame \"map\" is not the world frame \"world\"");
  EXPECT_EQ(checkFrame(decodeSetpoint(pose(1.0, 2.0, 3.0, "base_link")), kFrames).rejection,
            "frame \"base_link\" is not the world frame \"world\"");
  // The values are refused before the frame is looked at.
  EXPECT_EQ(checkFrame(decodeSetpoint(pose(kNaN, 0.0, 0.0, "map")), kFrames).rejection,
            "non-finite position or invalid orientation");
  geometry_msgs::PoseStamped zero = pose(0.0, 0.0, 0.0);
  zero.pose.orientation.w = 0.0;
  EXPECT_EQ(decodeSetpoint(zero).rejection, "non-finite position or invalid orientation");
  // A finite but absurd position passes the decoder: the controller refuses it.
  EXPECT_EQ(decodeSetpoint(pose(1e300, 0.0, 0.0)).rejection, "");
}

TEST(InputDecoders, CmdVelIsInTheGivenFrameAndCmdVelStampedInItsHeaders)
{
  geometry_msgs::Twist t;
  t.linear.x = 1.0;
  t.angular.z = 0.5;
  ControllerCommand c = checkFrame(decodeCmdVel(t, VelocityFrame::kWorld), kFrames);
  EXPECT_EQ(c.level, CommandLevel::kVelocity);
  EXPECT_EQ(c.velocity.velocity, Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_EQ(c.velocity.yaw_rate, 0.5);
  EXPECT_EQ(c.velocity.frame, VelocityFrame::kWorld);
  t.angular.z = kNaN;
  EXPECT_EQ(decodeCmdVel(t, VelocityFrame::kBody).rejection, "non-finite velocity or yaw rate");

  c = checkFrame(decodeCmdVelStamped(twist(1.0, "base_link"), VelocityFrame::kWorld), kFrames);
  EXPECT_EQ(c.rejection, "");
  EXPECT_EQ(c.velocity.frame, VelocityFrame::kBody);
  c = checkFrame(decodeCmdVelStamped(twist(1.0, "world"), VelocityFrame::kBody), kFrames);
  EXPECT_EQ(c.velocity.frame, VelocityFrame::kWorld);
  c = checkFrame(decodeCmdVelStamped(twist(1.0, ""), VelocityFrame::kBody), kFrames);
  EXPECT_EQ(c.rejection, "");
  EXPECT_EQ(c.velocity.frame, VelocityFrame::kBody);  // no frame: cmd_vel's
  c = checkFrame(decodeCmdVelStamped(twist(1.0, "mars"), VelocityFrame::kBody), kFrames);
  EXPECT_EQ(c.level, CommandLevel::kVelocity);
  EXPECT_EQ(c.rejection, "unknown frame \"mars\" (use \"world\" or \"base_link\")");
  EXPECT_EQ(checkFrame(decodeCmdVelStamped(twist(kNaN, "mars"), VelocityFrame::kBody), kFrames).rejection,
            "non-finite velocity or yaw rate");
}

TEST(InputDecoders, AttitudeTargetChoosesItsLevelByTheMask)
{
  quadcopter_sim::AttitudeTarget m;
  m.header.frame_id = "world";
  m.orientation.w = 1.0;
  m.thrust = 0.5;
  ControllerCommand c = checkFrame(decodeAttitudeTarget(m, 10.0), kFrames);
  EXPECT_EQ(c.level, CommandLevel::kAttitude);
  EXPECT_EQ(c.rejection, "");
  EXPECT_EQ(c.attitude.thrust, 5.0);
  m.type_mask = quadcopter_sim::AttitudeTarget::IGNORE_ATTITUDE;
  m.body_rate.z = 0.5;
  c = checkFrame(decodeAttitudeTarget(m, 10.0), kFrames);
  EXPECT_EQ(c.level, CommandLevel::kBodyRates);
  EXPECT_EQ(c.rates.body_rates, Eigen::Vector3d(0.0, 0.0, 0.5));
  m.header.frame_id = "map";
  EXPECT_EQ(checkFrame(decodeAttitudeTarget(m, 10.0), kFrames).rejection,
            "frame \"map\" is not the world frame \"world\"");
  m.thrust = 2.0f;  // normalised: out of [0, 1]; refused under the level of the mask
  c = decodeAttitudeTarget(m, 10.0);
  EXPECT_EQ(c.level, CommandLevel::kBodyRates);
  EXPECT_EQ(c.rejection, "normalised thrust 2 out of range [0, 1]");
}

TEST(InputDecoders, RotorSpeedsThroughTheControllerAreLeftToIt)
{
  RotorSpeeds m;
  m.header.frame_id = "anything";
  m.angular_velocities = { 1.0, 2.0, 3.0, 1e300 };
  const ControllerCommand c = checkFrame(decodeCmdRotorSpeeds(m), kFrames);
  EXPECT_EQ(c.level, CommandLevel::kRotorSpeeds);
  EXPECT_EQ(c.rejection, "");
  EXPECT_EQ(c.rotor_speeds, Eigen::Vector4d(1.0, 2.0, 3.0, 1e300));
}

/// The messages of one flight, good and bad, each decoded and its frame checked.
std::vector<ControllerCommand> flight()
{
  std::vector<ControllerCommand> commands;
  const auto add = [&](const ControllerCommand& c) { commands.push_back(checkFrame(c, kFrames)); };
  add(decodeSetpoint(pose(0.0, 0.0, 1.0, "world")));
  add(decodeSetpoint(pose(1e300, 0.0, 1.0, "world")));  // absurd
  add(decodeSetpoint(pose(0.0, 0.0, 1.0, "map")));      // foreign frame
  add(decodeCmdVelStamped(twist(1e300, "world"), VelocityFrame::kBody));
  add(decodeCmdVelStamped(twist(0.5, "mars"), VelocityFrame::kBody));
  add(decodeCmdVelStamped(twist(50.0, "base_link"), VelocityFrame::kBody));  // clamped
  quadcopter_sim::AttitudeTarget rates;
  rates.type_mask = quadcopter_sim::AttitudeTarget::IGNORE_ATTITUDE;
  rates.body_rate.x = 1e300;
  rates.thrust = 0.4;
  add(decodeAttitudeTarget(rates, 11.92));
  RotorSpeeds speeds;
  speeds.angular_velocities = { 500.0, 500.0, 500.0, 500.0 };
  add(decodeCmdRotorSpeeds(speeds));
  speeds.angular_velocities = { 1e300, 500.0, 500.0, 500.0 };  // clamped, as the Vehicle clamps it
  add(decodeCmdRotorSpeeds(speeds));
  return commands;
}

TEST(InputDecoders, AFlightControllerAndASwarmVehicleAnswerTheSameMessagesAlike)
{
  FlightController alone { Parameters(), ControllerGains() };
  SwarmVehicleSetup setup;
  setup.name = "uav0";
  setup.controller_enabled = true;
  SwarmCoupling coupling({ setup }, SwarmContactOptions());
  std::vector<InputResult> answers;
  for (const ControllerCommand& c : flight())
  {
    const InputResult a = applyCommand(alone, 0.0, c);
    const InputResult b = applyCommand(coupling, 0, c);
    EXPECT_EQ(a.status, b.status) << a.reason;
    EXPECT_EQ(a.reason, b.reason);
    answers.push_back(a);
  }
  ASSERT_EQ(answers.size(), 9u);
  EXPECT_EQ(answers[0].status, InputStatus::kAccepted);
  EXPECT_EQ(answers[1].reason, "rejected: |position| = 1e+300 m exceeds limits/max_position = 100000 m");
  EXPECT_EQ(answers[2].reason, "rejected: frame \"map\" is not the world frame \"world\"");
  EXPECT_EQ(answers[3].reason, "rejected: |velocity| = 1e+300 m/s exceeds limits/max_velocity = 1000 m/s");
  EXPECT_EQ(answers[4].reason, "rejected: unknown frame \"mars\" (use \"world\" or \"base_link\")");
  EXPECT_EQ(answers[5].status, InputStatus::kClamped);
  EXPECT_EQ(answers[6].reason, "rejected: |body rate| = 1e+300 rad/s exceeds limits/max_body_rate = 1000 rad/s");
  EXPECT_EQ(answers[7].status, InputStatus::kAccepted);
  EXPECT_EQ(answers[8].status, InputStatus::kClamped);
  const SwarmControllerCounters counters = coupling.controllerCounters();
  for (const CommandLevel level :
       { CommandLevel::kPosition, CommandLevel::kVelocity, CommandLevel::kBodyRates, CommandLevel::kRotorSpeeds })
  {
    const auto l = static_cast<std::size_t>(level);
    EXPECT_EQ(counters.accepted[l], alone.counters(level).accepted) << toString(level);
    EXPECT_EQ(counters.clamped[l], alone.counters(level).clamped) << toString(level);
    EXPECT_EQ(counters.rejected[l], alone.counters(level).rejected) << toString(level);
  }
  EXPECT_EQ(alone.counters(CommandLevel::kPosition).rejected, 2u);
  EXPECT_EQ(alone.counters(CommandLevel::kVelocity).rejected, 2u);
  EXPECT_EQ(alone.counters(CommandLevel::kBodyRates).rejected, 1u);
  EXPECT_EQ(alone.level(), CommandLevel::kRotorSpeeds);
}

TEST(InputDecoders, WindAndWrenchAreCheckedAndCountedByTheVehicle)
{
  VehicleConfig config;
  Vehicle vehicle(config);
  geometry_msgs::Vector3Stamped wind;
  wind.vector.x = 3.0;
  EXPECT_TRUE(decodeWind(wind)(vehicle).applied());
  EXPECT_EQ(vehicle.wind(), Eigen::Vector3d(3.0, 0.0, 0.0));
  wind.header.frame_id = "base_link";
  EXPECT_EQ(decodeWind(wind)(vehicle).reason,
            "rejected: the wind must be in the world frame \"world\" (got \"base_link\")");
  geometry_msgs::WrenchStamped wrench;
  wrench.header.frame_id = "base_link";
  wrench.wrench.force.z = 1e9;
  EXPECT_EQ(decodeWrench(wrench)(vehicle).reason,
            "rejected: |force| = 1000000000 N exceeds limits/max_external_force = 10000 N");
  wrench.wrench.force.z = 1.0;
  EXPECT_TRUE(decodeWrench(wrench)(vehicle).applied());
  EXPECT_EQ(vehicle.counters().rejected_disturbances, 2u);
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
