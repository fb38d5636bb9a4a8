// The output sink that writes a bag: the offline tool's output and the node's own
// recording (record/path). Every message of the selected streams is written, with
// record time = stamp; nothing is ever dropped: when the writer falls behind, write()
// waits for it. Messages are built on the calling (physics) thread into reused slots
// and serialised either there or on a writer thread, so simulating and writing
// overlap (the bag's content is the same either way: same messages, order and record
// times). Per step the order is: for each vehicle odom, imu; /tf (one message with
// every vehicle's transform); for each vehicle rotor_speeds, odometry_sensor/odom,
// the sensor suite's, faults; the markers; /clock.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "quadcopter_sim/ros/sinks/output_sink.h"

namespace rosbag
{
class Bag;
}

namespace quadcopter_sim
{
namespace ros_adapter
{
class BagWriter;

/// The topics of one vehicle in the bag (resolved names).
struct VehicleBagTopics
{
  std::string odom, imu, rotor_speeds, odometry_sensor;
  std::string gnss_fix, gnss_vel, baro, mag, range;  ///< the sensor suite's
  std::string faults;  ///< its active faults (FaultState), at each change
  /// The usual names under `ns` ("/quadcopter" -> "/quadcopter/odom", ...).
  static VehicleBagTopics under(const std::string& ns);
};

struct BagSinkOptions
{
  std::vector<VehicleBagTopics> vehicles;  ///< one per vehicle of the engine, in its order
  std::string tf_topic = "/tf";
  std::string tf_static_topic = "/tf_static";  ///< the sensors' mounts, once, with the first step
  std::string clock_topic = "/clock";
  /// The MarkerArray topic (every vehicle's airframe in one message).
  std::string markers_topic = "markers";
  /// Which streams are recorded (a stream must also be due to be written); by
  /// default odom, imu, tf, rotor_speeds, odometry_sensor and the sensor suite's (not
  /// /clock, not markers).
  DueOutputs streams = [] {
    DueOutputs s;
    s.odom = s.imu = s.tf = s.rotor_speeds = s.odometry_sensor = true;
    s.gnss = s.baro = s.mag = s.range = true;
    return s;
  }();
  /// Each vehicle's FaultState whenever its faults change (not the empty set at the
  /// start: a bag without faults has no faults topic).
  bool faults = true;
  /// Write on a second thread, overlapping with the simulation.
  bool writer_thread = true;
};

class BagSink : public OutputSink
{
 public:
  /// Writes into `bag`, which must stay open and unused by anyone else until finish().
  BagSink(BagWriter* bag, BagSinkOptions options, std::vector<VehicleDescription> vehicles);
  /// The same with rosbag::Bag (slower; to compare with, and as a fallback).
  BagSink(rosbag::Bag* bag, BagSinkOptions options, std::vector<VehicleDescription> vehicles);
  /// Stops the writer thread without rethrowing its error (call finish() to see it).
  ~BagSink() override;

  void write(const StepOutput& outputs) override;
  /// Writes everything committed; rethrows an error of the writer. write() must not
  /// be called after it.
  void finish() override;

  /// Messages handed to the writer so far.
  std::uint64_t messages() const { return messages_; }

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
  const BagSinkOptions options_;
  const std::vector<VehicleDescription> vehicles_;
  bool tf_static_written_ = false;  ///< the sensors' mounts are in the bag
  std::uint64_t messages_ = 0;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
