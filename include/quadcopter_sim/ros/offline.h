// The offline simulator: rotor commands from a bag or a CSV schedule in, the
// node's outputs (odom, imu, rotor_speeds, tf) into a bag, as fast as the machine
// goes and losing nothing. It produces the same messages as the node in lockstep
// for the same commands (see docs/time.md).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <ros/time.h>
#include <Eigen/Core>

#include "quadcopter_sim/ros/simulator_config.h"

namespace rosbag
{
class Bag;
}

namespace quadcopter_sim
{
namespace ros_layer
{
class BagWriter;

/// A rotor command that takes effect at `stamp`.
struct TimedCommand
{
  ros::Time stamp;
  Eigen::Vector4d rotor_speeds;
};

/// Commands on `topic` of a bag, ordered by header stamp (the bag's receive time
/// where the stamp is zero). Throws std::runtime_error when the bag cannot be read.
std::vector<TimedCommand> readCommandsFromBag(const std::string& path, const std::string& topic);

/// A CSV schedule: one command per line, "time, w1, w2, w3, w4" with time in
/// seconds (relative to the start of the simulation) and speeds in rad/s; blank
/// lines and lines starting with '#' are skipped, as is a header line. Throws
/// std::runtime_error naming the line of any malformed entry.
std::vector<TimedCommand> readCommandsFromCsv(const std::string& path);

struct OfflineOptions
{
  std::string ns = "quadcopter";  ///< topics are written as /<ns>/odom etc. (and /tf)
  ros::Time origin;               ///< ROS time of simulated time 0
  double duration = 0.0;          ///< simulated time to run [s]
  /// Write the bag on a second thread, so that simulating and writing overlap. The
  /// bag's content is the same either way: same messages, same order, same record
  /// times.
  bool writer_thread = true;
  /// Which bag writer runOffline(..., path) uses. Both write the same file (the same
  /// bytes); BagWriter (include/quadcopter_sim/ros/bag_writer.h) is many times
  /// faster, rosbag::Bag is there to compare with and as a fallback.
  enum class Writer
  {
    kBagWriter,
    kRosbag
  };
  Writer writer = Writer::kBagWriter;
};

struct OfflineSummary
{
  std::uint64_t steps = 0;
  std::uint64_t messages = 0;
  std::uint64_t commands_applied = 0;
  std::uint64_t commands_rejected = 0;
  std::uint64_t commands_clamped = 0;
};

/// Simulates `duration` seconds from the configured initial state. A command with
/// stamp s applies from the first physics step that starts at or after s (a
/// command before the origin applies from the start). Writes every output due,
/// stamped with simulated time + origin, into `bag` (record time = stamp), step by
/// step in the order odom, imu, tf, rotor_speeds, odometry_sensor/odom. The bag must
/// not be used by anyone else until this returns. An error writing the bag stops the
/// run and is rethrown here.
OfflineSummary runOffline(const SimulatorConfig& config, const std::vector<TimedCommand>& commands,
                          const OfflineOptions& options, rosbag::Bag* bag);
OfflineSummary runOffline(const SimulatorConfig& config, const std::vector<TimedCommand>& commands,
                          const OfflineOptions& options, BagWriter* bag);

/// Opens the bag `path` for writing with the writer of options.writer, runs
/// runOffline() into it and closes it. Throws rosbag::BagException (cannot open,
/// cannot write, e.g. a full disk) and what runOffline() throws.
OfflineSummary runOffline(const SimulatorConfig& config, const std::vector<TimedCommand>& commands,
                          const OfflineOptions& options, const std::string& path);

}  // namespace ros_layer
}  // namespace quadcopter_sim
