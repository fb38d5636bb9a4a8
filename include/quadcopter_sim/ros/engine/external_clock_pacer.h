// Follows another node's /clock (a bag played with --clock, another simulator): the
// engine advances until its simulated time reaches the clock, woken by each /clock
// message (no polling). Which steps are due for each reading is the core's
// ExternalClockSchedule (external_clock_schedule.h: before the first message nothing
// runs and the initial state is stamped with the first clock; a clock that goes
// backwards, e.g. rosbag play --loop, re-anchors, counted and warned once; a clock that
// runs ahead by more than ExternalClockSchedule::kMaxCatchUpSteps physics steps is
// followed by skipping ahead, counted as a schedule reset and warned once). This class
// is the subscription, the wake-up and the stamps' origin.
#pragma once

#include <cstdint>

#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include "quadcopter_sim/external_clock_schedule.h"
#include "quadcopter_sim/ros/engine/pacer.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class ExternalClockPacer : public Pacer
{
 public:
  /// Subscribes to /clock on `nh` (the messages wake the engine's thread).
  ExternalClockPacer(ros::NodeHandle nh, Engine* engine);

  const char* description() const override { return "following /clock"; }
  void run(Engine& engine, const std::atomic<bool>& running) override;

  /// A /clock reading (also for tests without a subscription). A zero time (ROS's
  /// "no time yet") is no reading.
  void onClock(const ros::Time& time);

 private:
  Engine* engine_;
  ros::Subscriber clock_sub_;
  // Under the engine queue's lock.
  ros::Time latest_;
  bool have_clock_ = false;
  // Physics thread only.
  ExternalClockSchedule schedule_;
  /// Readings go to the schedule relative to the first one, so that a clock of a bag
  /// recorded on the wall clock (1.7e9 s) keeps nanoseconds in a double.
  ros::Time reference_;
  bool have_reference_ = false;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
