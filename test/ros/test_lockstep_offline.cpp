// The offline simulator reproduces a lockstep run exactly: this test is the
// controller of a node in lockstep, records its commands to a bag, runs
// quadcopter_sim_offline on that bag with the same parameter files, and compares
// every output message field by field (bit-identical doubles).
//
// Arguments after the gtest ones: the parameter files the .test loaded, in order.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/MagneticField.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/Range.h>
#include <sensor_msgs/Imu.h>

#include "quadcopter_sim/FaultState.h"
#include "quadcopter_sim/RotorSpeeds.h"

namespace
{
std::vector<std::string> g_parameter_files;
constexpr int kPeriods = 200;

bool waitFor(const std::function<bool()>& done, double timeout)
{
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < deadline)
  {
    ros::spinOnce();
    if (done())
      return true;
    ros::WallDuration(0.0002).sleep();
  }
  return done();
}

/// A deterministic "controller": altitude PD around 2 m plus a slow asymmetric
/// pattern, so that every term of the model is exercised.
quadcopter_sim::RotorSpeeds control(const nav_msgs::Odometry& o, int k, double hover)
{
  const double base = hover + 40.0 * (2.0 - o.pose.pose.position.z) - 30.0 * o.twist.twist.linear.z;
  quadcopter_sim::RotorSpeeds c;
  c.header.stamp = o.header.stamp;  // the state this command answers
  const double a = 6.0 * std::sin(0.05 * k), b = 4.0 * std::cos(0.03 * k);
  c.angular_velocities = { { base + a, base - b, base - a, base + b } };
  return c;
}

template <class M>
void expectSame(const std::vector<M>& online, rosbag::Bag& bag, const std::string& topic,
                const std::function<void(const M&, const M&)>& compare)
{
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  std::vector<M> offline;
  for (const rosbag::MessageInstance& m : view)
    offline.push_back(*m.instantiate<M>());
  ASSERT_EQ(offline.size(), online.size()) << topic;
  for (std::size_t i = 0; i < online.size(); ++i)
  {
    SCOPED_TRACE(topic + " #" + std::to_string(i));
    ASSERT_EQ(online[i].header.stamp, offline[i].header.stamp);
    compare(online[i], offline[i]);
  }
}

TEST(LockstepOffline, OfflineReproducesLockstepBitForBit)
{
  ros::NodeHandle nh;
  std::vector<nav_msgs::Odometry> odom;
  std::vector<sensor_msgs::Imu> imu;
  std::vector<quadcopter_sim::RotorSpeeds> rotors;
  auto odom_sub = nh.subscribe<nav_msgs::Odometry>("odom", 10000,
                                                   [&](const nav_msgs::Odometry::ConstPtr& m) { odom.push_back(*m); });
  auto imu_sub =
      nh.subscribe<sensor_msgs::Imu>("imu", 10000, [&](const sensor_msgs::Imu::ConstPtr& m) { imu.push_back(*m); });
  auto rotor_sub = nh.subscribe<quadcopter_sim::RotorSpeeds>(
      "rotor_speeds", 10000, [&](const quadcopter_sim::RotorSpeeds::ConstPtr& m) { rotors.push_back(*m); });
  std::vector<nav_msgs::Odometry> noisy;
  auto noisy_sub = nh.subscribe<nav_msgs::Odometry>(
      "odometry_sensor/odom", 10000, [&](const nav_msgs::Odometry::ConstPtr& m) { noisy.push_back(*m); });
  std::vector<sensor_msgs::FluidPressure> baro;
  auto baro_sub = nh.subscribe<sensor_msgs::FluidPressure>(
      "baro/pressure", 10000, [&](const sensor_msgs::FluidPressure::ConstPtr& m) { baro.push_back(*m); });
  std::vector<sensor_msgs::NavSatFix> fixes;
  auto fix_sub = nh.subscribe<sensor_msgs::NavSatFix>(
      "gnss/fix", 10000, [&](const sensor_msgs::NavSatFix::ConstPtr& m) { fixes.push_back(*m); });
  std::vector<geometry_msgs::TwistWithCovarianceStamped> gnss_velocities;
  auto gnss_vel_sub = nh.subscribe<geometry_msgs::TwistWithCovarianceStamped>(
      "gnss/vel", 10000,
      [&](const geometry_msgs::TwistWithCovarianceStamped::ConstPtr& m) { gnss_velocities.push_back(*m); });
  std::vector<sensor_msgs::MagneticField> fields;
  auto mag_sub = nh.subscribe<sensor_msgs::MagneticField>(
      "mag", 10000, [&](const sensor_msgs::MagneticField::ConstPtr& m) { fields.push_back(*m); });
  std::vector<sensor_msgs::Range> ranges;
  auto range_sub = nh.subscribe<sensor_msgs::Range>("range", 10000,
                                                    [&](const sensor_msgs::Range::ConstPtr& m) { ranges.push_back(*m); });
  std::vector<quadcopter_sim::FaultState> faults;
  auto faults_sub = nh.subscribe<quadcopter_sim::FaultState>(
      "faults", 100, [&](const quadcopter_sim::FaultState::ConstPtr& m) { faults.push_back(*m); });
  auto command_pub = nh.advertise<quadcopter_sim::RotorSpeeds>("command/rotor_speeds", 100);
  ASSERT_TRUE(
      waitFor([&] { return odom.size() == 1 && noisy.size() == 1 && command_pub.getNumSubscribers() > 0; }, 20.0));

  double mass, gravity, k;
  ASSERT_TRUE(ros::param::get("sim/mass", mass) && ros::param::get("sim/gravity", gravity) &&
              ros::param::get("sim/thrust_coefficient", k));
  const double hover = std::sqrt(mass * gravity / (4 * k));

  const std::string dir = testing::TempDir();
  const std::string commands_path = dir + "lockstep_commands.bag", output_path = dir + "offline_output.bag";
  {
    rosbag::Bag commands(commands_path, rosbag::bagmode::Write);
    for (int i = 0; i < kPeriods; ++i)
    {
      const quadcopter_sim::RotorSpeeds c = control(odom.back(), i, hover);
      commands.write("/quadcopter/command/rotor_speeds", c.header.stamp.isZero() ? ros::TIME_MIN : c.header.stamp, c);
      command_pub.publish(c);
      ASSERT_TRUE(waitFor([&] { return odom.size() == static_cast<std::size_t>(i + 2); }, 10.0)) << i;
    }
  }
  // The last period's imu and rotor speeds arrive with the odometry, give them a moment.
  ASSERT_TRUE(waitFor(
      [&] {
        // baro: 50 Hz with a delay of 20 steps, so the samples measured at 0, 20, ...,
        // 1980 are published by the end of the run; GNSS at 5 Hz, 120 steps late: the 10 of
        // steps 0, 200, ..., 1800.
        return imu.size() == 2u * kPeriods + 1 && rotors.size() == kPeriods + 1u && noisy.size() == kPeriods / 2 + 1u &&
               baro.size() == kPeriods / 2u && fixes.size() == kPeriods / 20u && gnss_velocities.size() == kPeriods / 20u &&
               fields.size() == kPeriods / 2u + 1 && ranges.size() == kPeriods / 2u + 1 &&
               faults.size() == 5u;
      },
      10.0))
      << "imu " << imu.size() << ", rotor_speeds " << rotors.size() << ", odometry_sensor " << noisy.size() << ", baro "
      << baro.size() << ", gnss/fix " << fixes.size() << ", mag " << fields.size() << ", range " << ranges.size() << ", faults " << faults.size();

  // The launch file may set the model on top of the files: pass it on the same way.
  std::string model;
  ASSERT_TRUE(ros::param::get("sim/model", model));
  const std::string model_file = dir + "lockstep_model.yaml";
  std::ofstream(model_file) << "model: " << model << "\n";
  std::string command = QUADCOPTER_SIM_OFFLINE_BINARY;
  for (const std::string& file : g_parameter_files)
    command += " --config '" + file + "'";
  command += " --config '" + model_file + "'";
  command += " --commands-bag '" + commands_path + "' --output '" + output_path + "' --duration " +
             std::to_string(kPeriods * 0.01) + " --origin 0";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  rosbag::Bag out(output_path, rosbag::bagmode::Read);
  expectSame<nav_msgs::Odometry>(odom, out, "/quadcopter/odom",
                                 [](const auto& a, const auto& b)
                                 {
                                   EXPECT_EQ(a.pose.pose.position.x, b.pose.pose.position.x);
                                   EXPECT_EQ(a.pose.pose.position.y, b.pose.pose.position.y);
                                   EXPECT_EQ(a.pose.pose.position.z, b.pose.pose.position.z);
                                   EXPECT_EQ(a.pose.pose.orientation.x, b.pose.pose.orientation.x);
                                   EXPECT_EQ(a.pose.pose.orientation.y, b.pose.pose.orientation.y);
                                   EXPECT_EQ(a.pose.pose.orientation.z, b.pose.pose.orientation.z);
                                   EXPECT_EQ(a.pose.pose.orientation.w, b.pose.pose.orientation.w);
                                   EXPECT_EQ(a.twist.twist.linear.x, b.twist.twist.linear.x);
                                   EXPECT_EQ(a.twist.twist.linear.z, b.twist.twist.linear.z);
                                   EXPECT_EQ(a.twist.twist.angular.x, b.twist.twist.angular.x);
                                   EXPECT_EQ(a.twist.twist.angular.y, b.twist.twist.angular.y);
                                   EXPECT_EQ(a.twist.twist.angular.z, b.twist.twist.angular.z);
                                   EXPECT_EQ(a.child_frame_id, b.child_frame_id);
                                 });
  expectSame<sensor_msgs::Imu>(imu, out, "/quadcopter/imu",
                               [](const auto& a, const auto& b)
                               {
                                 EXPECT_EQ(a.linear_acceleration.x, b.linear_acceleration.x);
                                 EXPECT_EQ(a.linear_acceleration.y, b.linear_acceleration.y);
                                 EXPECT_EQ(a.linear_acceleration.z, b.linear_acceleration.z);
                                 EXPECT_EQ(a.angular_velocity.x, b.angular_velocity.x);
                                 EXPECT_EQ(a.orientation.w, b.orientation.w);
                               });
  expectSame<quadcopter_sim::RotorSpeeds>(rotors, out, "/quadcopter/rotor_speeds",
                                          [](const auto& a, const auto& b)
                                          {
                                            for (int i = 0; i < 4; ++i)
                                              EXPECT_EQ(a.angular_velocities[i], b.angular_velocities[i]);
                                          });
  expectSame<nav_msgs::Odometry>(noisy, out, "/quadcopter/odometry_sensor/odom",
                                 [](const auto& a, const auto& b)
                                 {
                                   EXPECT_EQ(a.pose.pose.position.x, b.pose.pose.position.x);
                                   EXPECT_EQ(a.pose.pose.position.z, b.pose.pose.position.z);
                                   EXPECT_EQ(a.pose.covariance, b.pose.covariance);
                                 });
  expectSame<sensor_msgs::FluidPressure>(baro, out, "/quadcopter/baro/pressure",
                                         [](const auto& a, const auto& b)
                                         {
                                           EXPECT_EQ(a.fluid_pressure, b.fluid_pressure);
                                           EXPECT_EQ(a.variance, b.variance);
                                           EXPECT_EQ(a.header.frame_id, b.header.frame_id);
                                         });
  expectSame<sensor_msgs::NavSatFix>(fixes, out, "/quadcopter/gnss/fix",
                                     [](const auto& a, const auto& b)
                                     {
                                       EXPECT_EQ(a.latitude, b.latitude);
                                       EXPECT_EQ(a.longitude, b.longitude);
                                       EXPECT_EQ(a.altitude, b.altitude);
                                       EXPECT_EQ(a.position_covariance, b.position_covariance);
                                     });
  expectSame<geometry_msgs::TwistWithCovarianceStamped>(gnss_velocities, out, "/quadcopter/gnss/vel",
                                                        [](const auto& a, const auto& b)
                                                        {
                                                          EXPECT_EQ(a.twist.twist.linear.x, b.twist.twist.linear.x);
                                                          EXPECT_EQ(a.twist.twist.linear.y, b.twist.twist.linear.y);
                                                          EXPECT_EQ(a.twist.twist.linear.z, b.twist.twist.linear.z);
                                                        });
  expectSame<sensor_msgs::MagneticField>(fields, out, "/quadcopter/mag",
                                         [](const auto& a, const auto& b)
                                         {
                                           EXPECT_EQ(a.magnetic_field.x, b.magnetic_field.x);
                                           EXPECT_EQ(a.magnetic_field.y, b.magnetic_field.y);
                                           EXPECT_EQ(a.magnetic_field.z, b.magnetic_field.z);
                                           EXPECT_EQ(a.header.frame_id, b.header.frame_id);
                                         });
  expectSame<sensor_msgs::Range>(ranges, out, "/quadcopter/range",
                                 [](const auto& a, const auto& b)
                                 {
                                   EXPECT_EQ(a.range, b.range);
                                   EXPECT_EQ(a.header.frame_id, b.header.frame_id);
                                 });
  // The schedule's changes (the start's empty set is not in the bag): rotor/2 at 0.5 s,
  // the barometer at 0.8 s, rotor/2's end at 1.1 s, the barometer's end and rotor/4 at
  // 1.2 s, each stamped with the first state it acted on.
  ASSERT_EQ(faults.size(), 5u);
  EXPECT_TRUE(faults.front().active.empty());
  const std::vector<quadcopter_sim::FaultState> changes(faults.begin() + 1, faults.end());
  expectSame<quadcopter_sim::FaultState>(changes, out, "/quadcopter/faults",
                                         [](const auto& a, const auto& b)
                                         {
                                           ASSERT_EQ(a.active.size(), b.active.size());
                                           for (std::size_t i = 0; i < a.active.size(); ++i)
                                           {
                                             EXPECT_EQ(a.active[i].target, b.active[i].target);
                                             EXPECT_EQ(a.active[i].type, b.active[i].type);
                                             EXPECT_EQ(a.active[i].value, b.active[i].value);
                                             EXPECT_EQ(a.active[i].since, b.active[i].since);
                                             EXPECT_EQ(a.active[i].duration, b.active[i].duration);
                                           }
                                         });
  EXPECT_NEAR(changes[0].header.stamp.toSec(), 0.501, 1e-9);
  ASSERT_EQ(changes[0].active.size(), 1u);
  EXPECT_EQ(changes[0].active[0].target, "rotor/2");
  EXPECT_EQ(changes[0].active[0].since, 0.5);
  EXPECT_EQ(changes[1].active.size(), 2u);
  EXPECT_EQ(changes[2].active.size(), 1u);
  ASSERT_EQ(changes[3].active.size(), 1u);
  EXPECT_EQ(changes[3].active[0].target, "rotor/4");
  EXPECT_NEAR(changes[3].header.stamp.toSec(), 1.201, 1e-9);

  // The same schedule and commands again: the same bytes.
  std::string again = command;
  const std::string second_path = dir + "offline_output_again.bag";
  again.replace(again.find(output_path), output_path.size(), second_path);
  ASSERT_EQ(std::system(again.c_str()), 0) << again;
  {
    std::ifstream first(output_path, std::ios::binary), second(second_path, std::ios::binary);
    const std::string a((std::istreambuf_iterator<char>(first)), std::istreambuf_iterator<char>());
    const std::string b((std::istreambuf_iterator<char>(second)), std::istreambuf_iterator<char>());
    EXPECT_GT(a.size(), 0u);
    EXPECT_TRUE(a == b) << "two offline runs with one schedule gave different bags";
  }
  EXPECT_GT(fixes.back().position_covariance[0], 0.0);
  // The noise is really on (the IMU does not read the truth), and it really flew.
  EXPECT_GT(baro.front().variance, 0.0);
  EXPECT_GT(imu.front().angular_velocity_covariance[0], 0.0);
  EXPECT_GT(noisy.front().pose.covariance[0], 0.0);
  EXPECT_GT(std::abs(odom.back().pose.pose.position.z - odom.front().pose.pose.position.z), 0.05);
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_lockstep_offline");
  for (int i = 1; i < argc; ++i)
    g_parameter_files.push_back(argv[i]);
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
