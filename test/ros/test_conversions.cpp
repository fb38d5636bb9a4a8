// Core state -> ROS messages, following the conventions (no master needed).
#include <cmath>

#include <gtest/gtest.h>

#include "quadcopter_sim/ros/interface/conversions.h"
#include "quadcopter_sim/rotation.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
constexpr double kExact = 1e-12;

State movingYawedState()
{
  State s;
  s.position = Eigen::Vector3d(1.0, 2.0, 3.0);
  s.orientation = quaternionFromEuler(Eigen::Vector3d(0.0, 0.0, M_PI / 2));  // nose along world +y
  s.velocity = Eigen::Vector3d(0.0, 1.5, -0.25);                             // moving along the nose
  s.body_rates = Eigen::Vector3d(0.1, -0.2, 0.3);
  s.rotor_speeds = Eigen::Vector4d(600, 610, 620, 630);
  return s;
}

TEST(Conversions, OdometryTwistIsInTheBodyFrame)
{
  const State s = movingYawedState();
  const ros::Time stamp(100, 5);
  const nav_msgs::Odometry odom = toOdometry(s, stamp, "world", "base_link");
  EXPECT_EQ(odom.header.stamp, stamp);
  EXPECT_EQ(odom.header.frame_id, "world");
  EXPECT_EQ(odom.child_frame_id, "base_link");
  EXPECT_DOUBLE_EQ(odom.pose.pose.position.x, 1.0);
  EXPECT_DOUBLE_EQ(odom.pose.pose.position.z, 3.0);
  EXPECT_NEAR(odom.pose.pose.orientation.w, std::cos(M_PI / 4), kExact);
  EXPECT_NEAR(odom.pose.pose.orientation.z, std::sin(M_PI / 4), kExact);
  // Moving along the nose: body x forward, nothing sideways.
  EXPECT_NEAR(odom.twist.twist.linear.x, 1.5, kExact);
  EXPECT_NEAR(odom.twist.twist.linear.y, 0.0, kExact);
  EXPECT_NEAR(odom.twist.twist.linear.z, -0.25, kExact);
  EXPECT_DOUBLE_EQ(odom.twist.twist.angular.x, 0.1);
  EXPECT_DOUBLE_EQ(odom.twist.twist.angular.y, -0.2);
  EXPECT_DOUBLE_EQ(odom.twist.twist.angular.z, 0.3);
  for (double c : odom.pose.covariance)
    EXPECT_EQ(c, 0.0);
}

TEST(Conversions, ImuCarriesRatesSpecificForceAndAttitude)
{
  const State s = movingYawedState();
  const sensor_msgs::Imu imu = toImu(s, Eigen::Vector3d(0.5, -0.5, 9.81), ros::Time(7, 0), "base_link");
  EXPECT_EQ(imu.header.frame_id, "base_link");
  EXPECT_DOUBLE_EQ(imu.angular_velocity.y, -0.2);
  EXPECT_DOUBLE_EQ(imu.linear_acceleration.x, 0.5);
  EXPECT_DOUBLE_EQ(imu.linear_acceleration.z, 9.81);
  EXPECT_NEAR(imu.orientation.z, std::sin(M_PI / 4), kExact);
  for (int i = 0; i < 9; ++i)
  {
    EXPECT_EQ(imu.orientation_covariance[i], 0.0);
    EXPECT_EQ(imu.angular_velocity_covariance[i], 0.0);
    EXPECT_EQ(imu.linear_acceleration_covariance[i], 0.0);
  }
}

TEST(Conversions, TransformMatchesOdometry)
{
  const State s = movingYawedState();
  const auto odom = toOdometry(s, ros::Time(3, 0), "map", "uav1");
  const auto tf = toTransform(s, ros::Time(3, 0), "map", "uav1");
  EXPECT_EQ(tf.header.stamp, odom.header.stamp);
  EXPECT_EQ(tf.header.frame_id, "map");
  EXPECT_EQ(tf.child_frame_id, "uav1");
  EXPECT_EQ(tf.transform.translation.x, odom.pose.pose.position.x);
  EXPECT_EQ(tf.transform.translation.y, odom.pose.pose.position.y);
  EXPECT_EQ(tf.transform.translation.z, odom.pose.pose.position.z);
  EXPECT_EQ(tf.transform.rotation.x, odom.pose.pose.orientation.x);
  EXPECT_EQ(tf.transform.rotation.w, odom.pose.pose.orientation.w);
}

TEST(Conversions, RotorSpeedsKeepTheirOrder)
{
  const Eigen::Vector4d w(1.0, 2.0, 3.0, 4.0);
  const RotorSpeeds message = toRotorSpeeds(w, ros::Time(1, 0), "base_link");
  EXPECT_EQ(message.angular_velocities[0], 1.0);
  EXPECT_EQ(message.angular_velocities[3], 4.0);
  EXPECT_EQ(fromRotorSpeeds(message), w);
}

TEST(Conversions, StampsAreExactToTheNanosecond)
{
  const ros::Time origin(1765000000, 123456789);
  for (long k : { 0L, 1L, 999L, 1000L, 123456789L })
  {
    const ros::Time stamp = stampAt(origin, static_cast<double>(k) * 1e-3);
    const int64_t expected = origin.toNSec() + k * 1000000LL;
    EXPECT_EQ(static_cast<int64_t>(stamp.toNSec()), expected) << k;
  }
  EXPECT_EQ(stampAt(ros::Time(10, 0), -2.5), ros::Time(7, 500000000));
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
