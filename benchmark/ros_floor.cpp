// quadcopter_sim_ros_floor: the ROS floor of the node's CPU figure. A minimal roscpp
// node that wakes at the same steps as quadcopter_sim_node paced by the wall clock
// (physics_rate steps per second, waking only for steps with an output due) and
// publishes the same messages on the same topics at the same rates, with no physics:
// odom, imu, tf and rotor_speeds (latched, the same queue length), /clock when
// publish_clock is set, and /diagnostics twice a second with the publication lateness.
// What the node costs beyond this is the simulation; benchmark/node_benchmark.py
// --floor runs both in one run and reports the ratio (docs/benchmarks.md).
//
// It reads the node's keys from its private namespace (the defaults of
// config/default.yaml when absent): physics_rate, odom_rate, imu_rate, tf_rate,
// rotor_speeds_rate, publish_clock, clock_rate, real_time_factor,
// lossless_real_time_factor, output_queue_size, world_frame, base_frame.
// A developer tool: built on request (make quadcopter_sim_ros_floor), not installed.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#ifdef __linux__
#include <sys/prctl.h>
#endif

#include <boost/make_shared.hpp>
#include <diagnostic_updater/diagnostic_updater.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Imu.h>
#include <tf2_ros/transform_broadcaster.h>

#include "quadcopter_sim/RotorSpeeds.h"

namespace
{
using Clock = std::chrono::steady_clock;

/// The node's output schedule: output k of a stream at `rate` is due at the first step
/// n with n >= k * physics_rate / rate; step 0 has every output due.
bool isDue(std::uint64_t step, double rate, double physics_rate)
{
  if (step == 0)
    return true;
  const double ratio = rate / physics_rate;
  const auto now = static_cast<std::uint64_t>(std::floor(static_cast<double>(step) * ratio + 1e-9));
  const auto before = static_cast<std::uint64_t>(std::floor(static_cast<double>(step - 1) * ratio + 1e-9));
  return now != before;
}

/// Publication lateness in 1 us bins, as the node keeps it (no allocation while running).
class LatenessHistogram
{
 public:
  static constexpr int kBins = 10000;

  void add(double seconds)
  {
    const double us = std::max(0.0, seconds * 1e6);
    max_us_ = std::max(max_us_, us);
    ++count_;
    if (us < kBins)
      ++bins_[static_cast<std::size_t>(us)];
  }
  std::uint64_t count() const { return count_; }
  double maxMicroseconds() const { return max_us_; }
  /// Upper edge of the bin below which `fraction` of the samples lie [us].
  double percentileMicroseconds(double fraction) const
  {
    if (count_ == 0)
      return 0.0;
    const auto needed = static_cast<std::uint64_t>(std::ceil(fraction * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (int i = 0; i < kBins; ++i)
    {
      seen += bins_[static_cast<std::size_t>(i)];
      if (seen >= needed && seen > 0)
        return std::min(static_cast<double>(i + 1), max_us_);
    }
    return max_us_;
  }

 private:
  std::array<std::uint32_t, kBins> bins_ {};
  std::uint64_t count_ = 0;
  double max_us_ = 0.0;
};

class RosFloor
{
 public:
  RosFloor(ros::NodeHandle nh, ros::NodeHandle private_nh) : nh_(nh), private_nh_(private_nh)
  {
    private_nh_.param("physics_rate", physics_rate_, 1000.0);
    private_nh_.param("odom_rate", odom_rate_, 100.0);
    private_nh_.param("imu_rate", imu_rate_, 200.0);
    private_nh_.param("tf_rate", tf_rate_, odom_rate_);
    private_nh_.param("rotor_speeds_rate", rotor_speeds_rate_, odom_rate_);
    private_nh_.param("publish_clock", publish_clock_, false);
    private_nh_.param("clock_rate", clock_rate_, 1000.0);
    private_nh_.param("real_time_factor", real_time_factor_, 1.0);
    private_nh_.param("lossless_real_time_factor", lossless_real_time_factor_, 5.0);
    private_nh_.param("output_queue_size", queue_, 1000);
    private_nh_.param("world_frame", world_frame_, std::string("world"));
    private_nh_.param("base_frame", base_frame_, std::string("base_link"));
    for (double rate : { physics_rate_, odom_rate_, imu_rate_, tf_rate_, rotor_speeds_rate_, clock_rate_ })
      if (!(rate > 0.0 && rate <= physics_rate_))
        throw std::invalid_argument("every rate must be in (0, physics_rate]");

    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", queue_, true);
    imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu", queue_, true);
    rotor_speeds_pub_ = nh_.advertise<quadcopter_sim::RotorSpeeds>("rotor_speeds", queue_, true);
    if (publish_clock_)
      clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", queue_);
    // The node's command input, for the same connections (nothing is done with it).
    command_sub_ = nh_.subscribe("command/rotor_speeds", 100, &RosFloor::onCommand, this,
                                 ros::TransportHints().tcpNoDelay());
    diagnostics_.setHardwareID("quadcopter_sim_ros_floor");
    diagnostics_.add("ros floor", this, &RosFloor::diagnose);
    diagnostics_timer_ =
        nh_.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) { diagnostics_.force_update(); });
  }

  /// The node's wall-clock pacing, without the physics: absolute deadlines
  /// anchor + k dt / factor, waking only for steps with an output due.
  void run()
  {
    const double factor = real_time_factor_ > 0.0 ? real_time_factor_ : lossless_real_time_factor_;
    const double dt = 1.0 / physics_rate_;
    const double period = dt / factor;
#ifdef __linux__
    prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
#endif
    origin_ = publish_clock_ ? ros::Time(0, 0) : ros::Time::now();
    publish(0, false, Clock::time_point());
    const double catch_up_limit = factor > 1.0 ? 100.0 : std::max(100.0, 0.02 / period);
    const auto max_steps_per_wake = static_cast<std::uint64_t>(std::clamp(std::floor(0.01 / period), 1.0, 100.0));
    Clock::time_point anchor = Clock::now();
    std::uint64_t anchor_step = 0, step = 0;
    while (ros::ok())
    {
      std::uint64_t target = step + 1;
      while (target - step < max_steps_per_wake && !isOutputStep(target))
        ++target;
      Clock::time_point deadline =
          anchor + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                       (static_cast<double>(target) - static_cast<double>(anchor_step)) * period));
      std::this_thread::sleep_until(deadline);
      const Clock::time_point woke = Clock::now();
      if (std::chrono::duration<double>(woke - deadline).count() / period > catch_up_limit)
      {
        anchor = deadline = woke;
        anchor_step = target;
        if (!publish_clock_)
          origin_ = ros::Time::now() - ros::Duration(static_cast<double>(target) * dt);
        std::lock_guard<std::mutex> lock(mutex_);
        ++schedule_resets_;
      }
      step = target;
      publish(step, true, deadline);
    }
  }

 private:
  bool isOutputStep(std::uint64_t step) const
  {
    return isDue(step, odom_rate_, physics_rate_) || isDue(step, imu_rate_, physics_rate_) ||
           isDue(step, tf_rate_, physics_rate_) || isDue(step, rotor_speeds_rate_, physics_rate_) ||
           (publish_clock_ && isDue(step, clock_rate_, physics_rate_));
  }

  void publish(std::uint64_t step, bool timed, Clock::time_point deadline)
  {
    std::array<double, 5> lateness {};
    std::size_t late = 0;
    const auto mark = [&]
    {
      if (timed)
        lateness[late++] = std::chrono::duration<double>(Clock::now() - deadline).count();
    };
    const ros::Time stamp = origin_ + ros::Duration(static_cast<double>(step) / physics_rate_);
    if (isDue(step, odom_rate_, physics_rate_))
    {
      mark();
      auto odom = boost::make_shared<nav_msgs::Odometry>();
      odom->header.stamp = stamp;
      odom->header.frame_id = world_frame_;
      odom->child_frame_id = base_frame_;
      odom->pose.pose.orientation.w = 1.0;
      odom_pub_.publish(odom);
    }
    if (isDue(step, imu_rate_, physics_rate_))
    {
      mark();
      auto imu = boost::make_shared<sensor_msgs::Imu>();
      imu->header.stamp = stamp;
      imu->header.frame_id = base_frame_;
      imu->orientation.w = 1.0;
      imu->linear_acceleration.z = 9.81;
      imu_pub_.publish(imu);
    }
    if (isDue(step, tf_rate_, physics_rate_))
    {
      mark();
      geometry_msgs::TransformStamped transform;
      transform.header.stamp = stamp;
      transform.header.frame_id = world_frame_;
      transform.child_frame_id = base_frame_;
      transform.transform.rotation.w = 1.0;
      tf_broadcaster_.sendTransform(transform);
    }
    if (isDue(step, rotor_speeds_rate_, physics_rate_))
    {
      mark();
      auto speeds = boost::make_shared<quadcopter_sim::RotorSpeeds>();
      speeds->header.stamp = stamp;
      speeds->header.frame_id = base_frame_;
      rotor_speeds_pub_.publish(speeds);
    }
    if (publish_clock_ && isDue(step, clock_rate_, physics_rate_))
    {
      mark();
      rosgraph_msgs::Clock clock;
      clock.clock = stamp;
      clock_pub_.publish(clock);
    }
    if (late > 0)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (std::size_t i = 0; i < late; ++i)
        lateness_.add(lateness[i]);
    }
  }

  void onCommand(const quadcopter_sim::RotorSpeeds::ConstPtr&) {}

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "publishing");
    status.add("schedule resets", schedule_resets_);
    status.add("publications timed", lateness_.count());
    status.add("publication lateness p50 [us]", lateness_.percentileMicroseconds(0.50));
    status.add("publication lateness p99 [us]", lateness_.percentileMicroseconds(0.99));
    status.add("publication lateness max [us]", lateness_.maxMicroseconds());
  }

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  double physics_rate_ = 1000.0, odom_rate_ = 100.0, imu_rate_ = 200.0, tf_rate_ = 100.0,
         rotor_speeds_rate_ = 100.0, clock_rate_ = 1000.0, real_time_factor_ = 1.0,
         lossless_real_time_factor_ = 5.0;
  bool publish_clock_ = false;
  int queue_ = 1000;
  std::string world_frame_, base_frame_;
  ros::Publisher odom_pub_, imu_pub_, rotor_speeds_pub_, clock_pub_;
  ros::Subscriber command_sub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  diagnostic_updater::Updater diagnostics_;
  ros::WallTimer diagnostics_timer_;
  ros::Time origin_;
  std::mutex mutex_;
  LatenessHistogram lateness_;
  std::uint64_t schedule_resets_ = 0;
};

}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "ros_floor");
  try
  {
    RosFloor floor(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::AsyncSpinner spinner(1);  // callbacks on their own thread, as the node does
    spinner.start();
    std::thread publisher([&floor] { floor.run(); });
    ros::waitForShutdown();
    publisher.join();
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("ros_floor: %s", e.what());
    return 2;
  }
  return 0;
}
