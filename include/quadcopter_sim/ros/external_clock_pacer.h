// Follows another node's /clock (a bag played with --clock, another simulator): the
// engine advances until its simulated time reaches the clock, woken by each /clock
// message (no polling). Before the first message nothing runs; the initial state is
// stamped with the first clock. A clock that goes backwards (rosbag play --loop)
// re-anchors (counted, warned once); a clock that runs ahead by more than
// kMaxCatchUpSteps physics steps is followed by skipping ahead (counted as a schedule
// reset, warned once).
#pragma once

#include <cstdint>

#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include "quadcopter_sim/ros/pacer.h"

namespace quadcopter_sim
{
namespace ros_layer
{
class ExternalClockPacer : public Pacer
{
 public:
  static constexpr int kMaxCatchUpSteps = 100;

  /// Subscribes to /clock on `nh` (the messages wake the engine's thread).
  ExternalClockPacer(ros::NodeHandle nh, Engine* engine);

  const char* description() const override { return "following /clock"; }
  void run(Engine& engine, const std::atomic<bool>& running) override;

  /// A /clock reading (also for tests without a subscription).
  void onClock(const ros::Time& time);

 private:
  Engine* engine_;
  ros::Subscriber clock_sub_;
  // Under the engine queue's lock.
  ros::Time latest_;
  bool have_clock_ = false;
};

}  // namespace ros_layer
}  // namespace quadcopter_sim
