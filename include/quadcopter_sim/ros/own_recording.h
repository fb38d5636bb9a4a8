// The node's own recording (parameters record/path, record/topics): every message of
// the chosen outputs, written with the package's bag writer (bag_writer.h) as the
// engine hands the outputs out, losslessly in every time mode and at any real-time
// factor (the bag sink blocks the physics thread rather than drop when its writer
// thread lags). A write error, e.g. a full disk, stops the recording with an error
// message, not the simulation.
#pragma once

#include <memory>
#include <string>

#include <ros/node_handle.h>

#include "quadcopter_sim/output_schedule.h"
#include "quadcopter_sim/ros/named_log.h"
#include "quadcopter_sim/ros/output_sink.h"
#include "quadcopter_sim/ros/parameter_table.h"
#include "quadcopter_sim/ros/simulator_config.h"

namespace quadcopter_sim
{
namespace ros_layer
{
class BagSink;
class BagWriter;

/// What the node records.
struct RecordOptions
{
  std::string path;  ///< empty: no recording
  /// Streams to record: odom, imu, tf, rotor_speeds, odometry_sensor, markers, clock.
  DueOutputs streams;
};

/// Reads record/path and record/topics from the private namespace; throws
/// ParameterError naming the resolved key of a bad value.
RecordOptions loadRecordOptions(const ros::NodeHandle& private_nh, const SimulatorConfig& config);

class OwnRecording
{
 public:
  /// Opens `options.path` for writing (throws ParameterError naming `path_key` when it
  /// cannot) to record the outputs of the vehicle `description` under the topics of
  /// the node handle `nh` (odom, imu, rotor_speeds, odometry_sensor/odom, markers),
  /// /tf and /clock. Errors are reported on `log`.
  OwnRecording(const RecordOptions& options, const std::string& path_key, const ros::NodeHandle& nh,
               const VehicleDescription& description, const NamedLog& log);
  /// close().
  ~OwnRecording();
  OwnRecording(const OwnRecording&) = delete;
  OwnRecording& operator=(const OwnRecording&) = delete;

  /// The engine's sink (Engine::addSink); valid until close().
  OutputSink* sink() const { return guarded_.get(); }
  const std::string& path() const { return path_; }
  /// After the engine stopped: writes the last chunk and closes the bag (errors are
  /// logged). Idempotent.
  void close();

 private:
  std::string path_;
  NamedLog log_;
  std::unique_ptr<BagWriter> bag_;
  std::unique_ptr<BagSink> bag_sink_;
  std::unique_ptr<OutputSink> guarded_;  ///< the bag sink, guarded: a write error stops the recording only
};

}  // namespace ros_layer
}  // namespace quadcopter_sim
