// Integration tests of quadcopter_sim_node through rostest. Each .test file
// starts the node with one configuration and runs the matching tests of this
// binary (selected with --gtest_filter). Every wait has a wall-clock deadline.
#include <cmath>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Imu.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include "quadcopter_sim/RotorSpeeds.h"
#include "ros_test_util.h"

namespace
{
/// Named tolerances of the requirements.
constexpr double kAltitudeHold = 1e-3;      // [m]
constexpr double kAnalyticPosition = 1e-3;  // [m]
constexpr double kAnalyticVelocity = 1e-3;  // [m/s]
constexpr double kImuTolerance = 1e-6;      // [m/s^2]
constexpr double kExact = 1e-9;
constexpr double kStartupDeadline = 20.0;  // [s] of wall time for the node to come up

double param(const std::string& key)
{
  double value = std::nan("");
  if (!ros::param::get("sim/" + key, value))
    ADD_FAILURE() << "parameter sim/" << key << " is not set";
  return value;
}

double hoverSpeed()
{
  return std::sqrt(param("mass") * param("gravity") / (4.0 * param("thrust_coefficient")));
}

class NodeTest : public ::testing::Test
{
 protected:
  void SetUp() override
  {
    odom_sub_ = nh_.subscribe("odom", 1000, &NodeTest::onOdom, this);
    imu_sub_ = nh_.subscribe("imu", 1000, &NodeTest::onImu, this);
    rotors_sub_ = nh_.subscribe("rotor_speeds", 1000, &NodeTest::onRotors, this);
    diagnostics_sub_ = nh_.subscribe("/diagnostics", 100, &NodeTest::onDiagnostics, this);
    command_pub_ = nh_.advertise<quadcopter_sim::RotorSpeeds>("command/rotor_speeds", 10);
    ASSERT_TRUE(waitFor([&] { return !odom_.empty() && !imu_.empty() && command_pub_.getNumSubscribers() > 0; },
                        kStartupDeadline))
        << "the simulator did not come up";
  }

  /// Spins until `done` or the wall-clock deadline; true when done.
  bool waitFor(const std::function<bool()>& done, double timeout)
  {
    return quadcopter_sim_test::waitFor(done, timeout);
  }

  /// Waits until odometry stamped `seconds` of simulated time after the latest one arrived.
  bool waitSimulated(double seconds)
  {
    const ros::Time until = odom_.back().header.stamp + ros::Duration(seconds);
    return waitFor([&] { return odom_.back().header.stamp >= until; }, 10.0 * seconds + 5.0);
  }

  void command(double w1, double w2, double w3, double w4)
  {
    quadcopter_sim::RotorSpeeds message;
    message.header.stamp = ros::Time::now();
    message.angular_velocities = { { w1, w2, w3, w4 } };
    command_pub_.publish(message);
  }

  void onOdom(const nav_msgs::Odometry& m) { odom_.push_back(m); }
  void onImu(const sensor_msgs::Imu& m) { imu_.push_back(m); }
  void onRotors(const quadcopter_sim::RotorSpeeds& m) { rotors_.push_back(m); }
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray& m)
  {
    for (const auto& status : m.status)
      if (status.name.find("simulator") != std::string::npos)
        diagnostics_ = status;
  }

  /// A value of the simulator's diagnostics, or NaN when absent.
  double diagnostic(const std::string& key) const
  {
    for (const auto& kv : diagnostics_.values)
      if (kv.key == key)
        return std::stod(kv.value);
    return std::nan("");
  }

  ros::NodeHandle nh_;
  ros::Subscriber odom_sub_, imu_sub_, rotors_sub_, diagnostics_sub_;
  ros::Publisher command_pub_;
  std::vector<nav_msgs::Odometry> odom_;
  std::vector<sensor_msgs::Imu> imu_;
  std::vector<quadcopter_sim::RotorSpeeds> rotors_;
  diagnostic_msgs::DiagnosticStatus diagnostics_;
};

TEST_F(NodeTest, HoverHoldsAltitude)
{
  const double w = hoverSpeed();
  std::vector<double> initial;
  ASSERT_TRUE(ros::param::get("sim/initial_rotor_speeds", initial));
  for (double x : initial)
    ASSERT_NEAR(x, w, 1e-9 * w) << "the test configuration must start at the hover speed sqrt(m g / 4 k)";
  std::vector<double> position;
  ASSERT_TRUE(ros::param::get("sim/initial_position", position));
  const ros::Time start = odom_.back().header.stamp;
  ASSERT_TRUE(waitFor(
      [&]
      {
        command(w, w, w, w);
        return odom_.back().header.stamp - start >= ros::Duration(5.0);
      },
      30.0));
  for (const auto& m : odom_)
    ASSERT_NEAR(m.pose.pose.position.z, position[2], kAltitudeHold) << m.header.stamp;
  for (const auto& m : imu_)
  {
    for (int i = 0; i < 9; ++i)  // noise-free: every covariance is zero
    {
      ASSERT_EQ(m.angular_velocity_covariance[i], 0.0);
      ASSERT_EQ(m.linear_acceleration_covariance[i], 0.0);
      ASSERT_EQ(m.orientation_covariance[i], 0.0);
    }
    ASSERT_NEAR(m.linear_acceleration.x, 0.0, kImuTolerance);
    ASSERT_NEAR(m.linear_acceleration.y, 0.0, kImuTolerance);
    ASSERT_NEAR(m.linear_acceleration.z, param("gravity"), kImuTolerance);
  }
  ASSERT_FALSE(rotors_.empty());
  for (double x : rotors_.back().angular_velocities)
    EXPECT_NEAR(x, w, 1e-9 * w);
}

TEST_F(NodeTest, FallMatchesTheAnalyticSolution)
{
  // m dv/dt = -m g - A_z v from the first received state (z0, v0):
  // v(t) = -vT + (v0 + vT) e^(-t/T), z(t) = z0 - vT t + (v0 + vT) T (1 - e^(-t/T)), vT = m g / A_z, T = m / A_z.
  const double m = param("mass"), g = param("gravity"), A = param("linear_drag/z");
  ASSERT_TRUE(waitSimulated(1.2));
  const nav_msgs::Odometry first = odom_.front();
  const double z0 = first.pose.pose.position.z, v0 = first.twist.twist.linear.z;
  for (const auto& o : odom_)
  {
    const double t = (o.header.stamp - first.header.stamp).toSec();
    double z, v;
    if (A > 0)
    {
      const double vT = m * g / A, T = m / A, e = std::exp(-t / T);
      v = -vT + (v0 + vT) * e;
      z = z0 - vT * t + (v0 + vT) * T * (1 - e);
    }
    else
    {
      v = v0 - g * t;
      z = z0 + v0 * t - 0.5 * g * t * t;
    }
    ASSERT_NEAR(o.pose.pose.position.z, z, kAnalyticPosition) << t;
    ASSERT_NEAR(o.twist.twist.linear.z, v, kAnalyticVelocity) << t;
  }
  EXPECT_LT(odom_.back().pose.pose.position.z, z0 - 4.0);  // it really fell
  // The accelerometer of a falling body reads only the drag: R^T (a + g e_z) = -A v / m,
  // checked on every IMU sample that has an odom message of the same stamp.
  ASSERT_FALSE(imu_.empty());
  // Stamps, not messages: a latched message can arrive twice (on connecting and live).
  std::set<ros::Time> matched;
  for (std::size_t i = 0, j = 0; i < imu_.size(); ++i)
  {
    while (j + 1 < odom_.size() && odom_[j].header.stamp < imu_[i].header.stamp)
      ++j;
    if (odom_[j].header.stamp != imu_[i].header.stamp)
      continue;
    matched.insert(imu_[i].header.stamp);
    ASSERT_NEAR(imu_[i].linear_acceleration.z, -A * odom_[j].twist.twist.linear.z / m, kImuTolerance);
    ASSERT_NEAR(imu_[i].linear_acceleration.x, 0.0, kImuTolerance);
  }
  ASSERT_FALSE(matched.empty()) << "no IMU sample has an odom message of the same stamp: nothing was checked";
  // When every odom step is also an IMU step (whole numbers of physics steps per output,
  // the odom period a multiple of the IMU's), every odom message within the IMU
  // samples' span has its sample.
  const double steps_per_odom = param("physics_rate") / param("odom_rate");
  const double steps_per_imu = param("physics_rate") / param("imu_rate");
  if (steps_per_odom == std::round(steps_per_odom) && steps_per_imu == std::round(steps_per_imu) &&
      std::fmod(steps_per_odom, steps_per_imu) == 0.0)
  {
    std::set<ros::Time> within;
    for (const auto& o : odom_)
      if (o.header.stamp >= imu_.front().header.stamp && o.header.stamp <= imu_.back().header.stamp)
        within.insert(o.header.stamp);
    EXPECT_EQ(matched.size(), within.size()) << "odom messages without the IMU sample of the same stamp";
  }
  if (A == 0)
  {
    EXPECT_NEAR(imu_.back().linear_acceleration.z, 0.0, kImuTolerance);
  }
}

TEST_F(NodeTest, RestsOnTheGround)
{
  ASSERT_TRUE(waitSimulated(2.0));
  const double h = param("ground/height");
  for (const auto& o : odom_)
  {
    ASSERT_EQ(o.pose.pose.position.z, h);
    ASSERT_EQ(o.pose.pose.position.x, odom_.front().pose.pose.position.x);
    ASSERT_EQ(o.twist.twist.linear.z, 0.0);
  }
  for (const auto& m : imu_)
    ASSERT_NEAR(m.linear_acceleration.z, param("gravity"), kExact);
}

TEST_F(NodeTest, RotorDifferencesTurnTheBodyWithTheSignsOfEquation8)
{
  // Run in lockstep (signs.yaml), so every case lasts exactly 0.1 s of simulated time.
  bool lockstep = false;
  ASSERT_TRUE(ros::param::get("sim/lockstep", lockstep) && lockstep);
  const double w = hoverSpeed(), d = 20.0;
  struct Case
  {
    const char* name;
    double w1, w2, w3, w4;
    int axis;     // 0 roll, 1 pitch, 2 yaw
    double sign;  // expected sign of the change of that body rate
  };
  const Case cases[] = {
    { "w4 > w2: roll +", w, w - d, w, w + d, 0, 1.0 },
    { "w2 > w4: roll -", w, w + d, w, w - d, 0, -1.0 },
    { "w3 > w1: pitch +", w - d, w, w + d, w, 1, 1.0 },
    { "w1 > w3: pitch -", w + d, w, w - d, w, 1, -1.0 },
    { "w2, w4 > w1, w3: yaw +", w - d, w + d, w - d, w + d, 2, 1.0 },
    { "w1, w3 > w2, w4: yaw -", w + d, w - d, w + d, w - d, 2, -1.0 },
  };
  for (const Case& c : cases)
  {
    SCOPED_TRACE(c.name);
    const auto before = odom_.back().twist.twist.angular;
    for (int i = 0; i < 10; ++i)  // 10 lockstep periods of 10 ms
    {
      const std::size_t n = odom_.size();
      command(c.w1, c.w2, c.w3, c.w4);
      ASSERT_TRUE(waitFor([&] { return odom_.size() > n; }, 10.0));
    }
    const auto after = odom_.back().twist.twist.angular;
    const double change[3] = { after.x - before.x, after.y - before.y, after.z - before.z };
    EXPECT_GT(c.sign * change[c.axis], 0.0) << change[0] << " " << change[1] << " " << change[2];
    for (int other = 0; other < 3; ++other)
    {
      if (other != c.axis)
      {
        EXPECT_LT(std::abs(change[other]), 0.01 * std::abs(change[c.axis]));
      }
    }
  }
}

TEST_F(NodeTest, TwistIsInTheBodyFrameAndOdomTfImuAgree)
{
  // Yawed by +90 deg and pitched nose-down: the thrust pushes along the nose.
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  ASSERT_TRUE(waitSimulated(1.0));
  const nav_msgs::Odometry o = odom_.back();
  EXPECT_GT(o.twist.twist.linear.x, 0.1);  // forward along the nose
  EXPECT_NEAR(o.twist.twist.linear.y, 0.0, 1e-6);
  // World frame: the nose points along +y.
  const auto& q = o.pose.pose.orientation;
  const double yaw = std::atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
  EXPECT_NEAR(yaw, M_PI / 2, 1e-6);
  EXPECT_GT(o.pose.pose.position.y, 0.05);
  EXPECT_NEAR(o.pose.pose.position.x, 0.0, 1e-6);

  std::string world, base;
  ASSERT_TRUE(ros::param::get("sim/world_frame", world));
  ASSERT_TRUE(ros::param::get("sim/base_frame", base));
  EXPECT_EQ(o.header.frame_id, world);
  EXPECT_EQ(o.child_frame_id, base);
  geometry_msgs::TransformStamped tf;
  ASSERT_TRUE(waitFor([&] { return buffer.canTransform(world, base, o.header.stamp); }, 10.0));
  tf = buffer.lookupTransform(world, base, o.header.stamp);
  EXPECT_EQ(tf.header.stamp, o.header.stamp);
  EXPECT_NEAR(tf.transform.translation.x, o.pose.pose.position.x, kExact);
  EXPECT_NEAR(tf.transform.translation.y, o.pose.pose.position.y, kExact);
  EXPECT_NEAR(tf.transform.translation.z, o.pose.pose.position.z, kExact);
  EXPECT_NEAR(std::abs(tf.transform.rotation.x * q.x + tf.transform.rotation.y * q.y + tf.transform.rotation.z * q.z +
                       tf.transform.rotation.w * q.w),
              1.0, kExact);
  bool matched = false;
  for (const auto& imu : imu_)
  {
    if (imu.header.stamp != o.header.stamp)
      continue;
    matched = true;
    EXPECT_EQ(imu.header.frame_id, base);
    EXPECT_NEAR(imu.orientation.x, q.x, kExact);
    EXPECT_NEAR(imu.orientation.w, q.w, kExact);
    EXPECT_NEAR(imu.angular_velocity.z, o.twist.twist.angular.z, kExact);
  }
  EXPECT_TRUE(matched) << "no imu message with the stamp of the odometry";

  // heading.yaml enables the airframe markers: they come in the world frame.
  visualization_msgs::MarkerArray markers;
  auto markers_sub = nh_.subscribe<visualization_msgs::MarkerArray>(
      "markers", 10, [&](const visualization_msgs::MarkerArray::ConstPtr& m) { markers = *m; });
  ASSERT_TRUE(waitFor([&] { return !markers.markers.empty(); }, 10.0)) << "no markers";
  for (const auto& marker : markers.markers)
    EXPECT_EQ(marker.header.frame_id, world);
}

TEST_F(NodeTest, BadCommandsAreRejectedCountedAndTheTimeoutSpinsDown)
{
  const double timeout = param("command_timeout");
  ASSERT_GT(timeout, 0.0);
  ASSERT_TRUE(waitFor(
      [&]
      {
        command(700, 700, 700, 700);
        return !rotors_.empty() && rotors_.back().angular_velocities[0] == 700.0;
      },
      10.0));
  command(std::nan(""), 700, 700, 700);
  command(700, -1, 700, 700);
  command(700, 700, INFINITY, 700);
  ASSERT_TRUE(waitFor([&] { return diagnostic("rejected commands") == 3.0; }, 10.0))
      << "rejected commands: " << diagnostic("rejected commands");
  EXPECT_EQ(rotors_.back().angular_velocities[1], 700.0);  // the previous command stays
  command(1e300, 700, 700, 700);
  ASSERT_TRUE(waitFor([&] { return rotors_.back().angular_velocities[0] == param("max_rotor_speed"); }, 10.0));
  // Now silence: after command_timeout of simulated time the command is zero.
  const ros::Time last_command = rotors_.back().header.stamp;
  ASSERT_TRUE(waitFor([&] { return diagnostic("clamped commands") == 1.0; }, 10.0));
  ASSERT_TRUE(waitFor([&] { return rotors_.back().angular_velocities[2] == 0.0; }, 10.0 * timeout + 5.0));
  const double silent = (rotors_.back().header.stamp - last_command).toSec();
  EXPECT_GE(silent, timeout - 0.05);
  EXPECT_LE(silent, timeout + 0.5);
  ASSERT_TRUE(waitFor([&] { return diagnostic("command timeouts") == 1.0; }, 10.0));
  // And a valid command resumes.
  ASSERT_TRUE(waitFor(
      [&]
      {
        command(650, 650, 650, 650);
        return rotors_.back().angular_velocities[0] == 650.0;
      },
      10.0));
}

TEST(SimClock, FollowsAnExternalClock)
{
  // With /use_sim_time, the node advances exactly as far as /clock and stamps with it.
  ros::NodeHandle nh;
  std::vector<nav_msgs::Odometry> odom;
  ros::Subscriber sub = nh.subscribe<nav_msgs::Odometry>(
      "odom", 10000, [&](const nav_msgs::Odometry::ConstPtr& m) { odom.push_back(*m); });
  ros::Publisher clock = nh.advertise<rosgraph_msgs::Clock>("/clock", 100);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(kStartupDeadline);
  while (ros::WallTime::now() < deadline && (clock.getNumSubscribers() < 2 || sub.getNumPublishers() == 0))
    ros::WallDuration(0.01).sleep();
  ASSERT_GE(clock.getNumSubscribers(), 2u) << "the simulator is not listening to /clock";
  rosgraph_msgs::Clock now;
  now.clock = ros::Time(100, 0);
  clock.publish(now);
  ros::WallDuration(0.2).sleep();
  ros::spinOnce();
  for (const auto& o : odom)  // at most the initial state, stamped with the first clock
    EXPECT_EQ(o.header.stamp, ros::Time(100, 0)) << "the simulation ran while the clock stood still";
  for (int i = 0; i < 1000; ++i)  // one simulated second in 1 ms ticks
  {
    now.clock += ros::Duration(0.001);
    clock.publish(now);
    ros::WallDuration(0.0005).sleep();
    ros::spinOnce();
  }
  const ros::WallTime settle = ros::WallTime::now() + ros::WallDuration(5.0);
  while (ros::WallTime::now() < settle && (odom.empty() || odom.back().header.stamp < now.clock))
  {
    ros::spinOnce();
    ros::WallDuration(0.001).sleep();
  }
  ASSERT_FALSE(odom.empty());
  EXPECT_EQ(odom.back().header.stamp, now.clock);  // exactly as far as the clock, no further
  EXPECT_EQ(odom.size(), 101u);                    // the initial state and 100 Hz over one second
  for (std::size_t i = 1; i < odom.size(); ++i)
    ASSERT_EQ((odom[i].header.stamp - odom[i - 1].header.stamp).toNSec(), 10000000) << i;  // 100 Hz exactly
  // The clock stops: so does the simulation.
  const std::size_t count = odom.size();
  ros::WallDuration(0.5).sleep();
  ros::spinOnce();
  EXPECT_EQ(odom.size(), count);
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_node_behaviour");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
