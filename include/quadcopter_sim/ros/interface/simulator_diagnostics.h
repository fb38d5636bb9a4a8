// /diagnostics of one vehicle of the engine: its counters, state and rates (read on
// the physics thread, so they are consistent), the pacing (schedule resets, clock
// jumps, achieved rates) and the publication lateness of the ROS publisher sink.
// Published every `period` seconds of wall time (~diagnostic_period): ROS time stands
// still while paused and can jump back with an external /clock.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/sinks/ros_publisher_sink.h"

namespace quadcopter_sim
{
namespace ros_layer
{
class SimulatorDiagnostics
{
 public:
  /// `publisher` (may be null) gives the publication lateness; `wall_clock`: report it.
  SimulatorDiagnostics(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh, Engine* engine,
                       std::size_t vehicle, const RosPublisherSink* publisher, bool wall_clock, double period,
                       const std::string& task = "simulator");

  /// Publishes now (the timer does it every period).
  void update() { updater_->force_update(); }

 private:
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  Engine* engine_;
  std::size_t vehicle_;
  const RosPublisherSink* publisher_;
  bool wall_clock_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::WallTimer timer_;
  // The achieved-rate window.
  std::chrono::steady_clock::time_point window_start_;
  std::uint64_t window_steps_ = 0;
  double window_time_ = 0.0;
};

}  // namespace ros_layer
}  // namespace quadcopter_sim
