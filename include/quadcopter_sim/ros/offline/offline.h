// The offline simulator: rotor commands from a bag or a CSV schedule in, the
// node's outputs (odom, imu, rotor_speeds, tf) into a bag, as fast as the machine
// goes and losing nothing. It produces the same messages as the node in lockstep
// for the same commands (see docs/time.md).
//
// The same for a swarm: the inputs of every vehicle (rotor speeds; for the in-process
// controllers every command level; wind and external wrenches) from one bag, the outputs of every vehicle into one
// bag. Both are the engine (engine.h) with the bag sink and no physics thread: the
// tool steps it as fast as it goes, and its inputs enter the engine as the nodes'
// do (Engine::submitCommand(), Engine::post()), each stamped with its step. The swarm
// adds the swarm node's step hook (SwarmStepHook: the core's SwarmCoupling,
// controllers and contacts). A vehicle of an offline swarm writes the same messages
// as the single offline tool given its configuration and commands.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <ros/time.h>
#include <Eigen/Core>

#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/ros/config/simulator_config.h"
#include "quadcopter_sim/ros/config/swarm_config.h"
#include "quadcopter_sim/ros/interface/swarm_inputs.h"
#include "quadcopter_sim/ros/interface/vehicle_description.h"
#include "quadcopter_sim/swarm.h"

namespace rosbag
{
class Bag;
}

namespace quadcopter_sim
{
namespace ros_adapter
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
  /// Topics are written as /<ns>/odom etc. (and /tf). For a swarm: the namespace of
  /// the swarm (the swarm node's), the vehicles' topics are /<ns>/<name>/odom etc.; ""
  /// for the root.
  std::string ns = "quadcopter";
  ros::Time origin;               ///< ROS time of simulated time 0
  double duration = 0.0;          ///< simulated time to run [s]
  /// Write the bag on a second thread, so that simulating and writing overlap. The
  /// bag's content is the same either way: same messages, same order, same record
  /// times.
  bool writer_thread = true;
  /// Which bag writer a run given a path (OfflineOutput) uses. Both write the same
  /// file (the same bytes); BagWriter (include/quadcopter_sim/ros/sinks/bag_writer.h)
  /// is many times faster, rosbag::Bag is there to compare with and as a fallback.
  enum class Writer
  {
    kBagWriter,
    kRosbag
  };
  Writer writer = Writer::kBagWriter;
  /// Called on the simulating thread, every few ten thousand vehicle-steps, with the
  /// steps done and the steps of the whole run (for a progress line); none when empty.
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;
};

struct OfflineSummary
{
  std::uint64_t steps = 0;
  std::uint64_t messages = 0;
  /// Rotor commands, summed over the vehicles flown from outside (a swarm's in-process
  /// controllers' commands are not counted).
  std::uint64_t commands_applied = 0;
  std::uint64_t commands_rejected = 0;
  std::uint64_t commands_clamped = 0;
  // A swarm only.
  std::uint64_t vehicles = 1;
  /// Position setpoints accepted (or clamped) and rejected by the in-process
  /// controllers (the position level of `controllers`).
  std::uint64_t setpoints_applied = 0;
  std::uint64_t setpoints_rejected = 0;
  /// The in-process controllers' counts per command level, as the swarm node's
  /// diagnostics show them.
  SwarmControllerCounters controllers;
  /// Wind and external-wrench messages applied and refused (the vehicles' rejected
  /// disturbances).
  std::uint64_t disturbances_applied = 0;
  std::uint64_t disturbances_rejected = 0;
  std::uint64_t contacts = 0;            ///< contacts begun (SwarmCoupling::contactCount)
  std::uint64_t crashes = 0;
  std::uint64_t pushes = 0;
};

/// Where an offline run writes: a bag open for writing (rosbag::Bag, or the package's
/// BagWriter, sinks/bag_writer.h) that nothing else uses until the run returns, or
/// the path of a bag file, which the run opens with the writer of
/// OfflineOptions::writer and closes; it throws rosbag::BagException when it cannot
/// open or write it (e.g. a full disk). Made from the bag or the path itself.
class OfflineOutput
{
 public:
  OfflineOutput(rosbag::Bag* bag) : rosbag_(bag) {}            // NOLINT: implicit by design
  OfflineOutput(BagWriter* bag) : writer_(bag) {}              // NOLINT
  OfflineOutput(std::string path) : path_(std::move(path)) {}  // NOLINT
  OfflineOutput(const char* path) : path_(path) {}             // NOLINT

  rosbag::Bag* rosbag() const { return rosbag_; }
  BagWriter* writer() const { return writer_; }
  /// The file to open (when neither bag is given).
  const std::string& path() const { return path_; }

 private:
  rosbag::Bag* rosbag_ = nullptr;
  BagWriter* writer_ = nullptr;
  std::string path_;
};

/// Simulates `duration` seconds from the configured initial state. A command with
/// stamp s applies from the first physics step that starts at or after s (a
/// command before the origin applies from the start). Writes every output due,
/// stamped with simulated time + origin, into `output` (record time = stamp), step by
/// step in the order odom, imu, tf, rotor_speeds, odometry_sensor/odom. An error
/// writing the bag stops the run and is rethrown here.
OfflineSummary runOffline(const SimulatorConfig& config, const std::vector<TimedCommand>& commands,
                          const OfflineOptions& options, const OfflineOutput& output);

// --- a swarm ----------------------------------------------------------------------

/// One input of an offline swarm for vehicle `vehicle` (its index in
/// SwarmConfig::vehicles), from `stamp`: a rotor command (the vehicle's own), a
/// position setpoint for the in-process controller given as such, or a message of one
/// of the swarm node's input topics decoded as the swarm node decodes it
/// (SwarmInputDecoder, swarm_inputs.h): an input of the in-process controller of any
/// command level, or a disturbance (wind, external wrench).
struct SwarmInput
{
  enum class Kind
  {
    kCommand,
    kSetpoint,
    kController,
    kDisturbance
  };
  ros::Time stamp;
  std::size_t vehicle = 0;
  Kind kind = Kind::kCommand;
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();  ///< kCommand
  Setpoint setpoint;                                       ///< kSetpoint (the coupling's setPosition())
  /// kController, kDisturbance: the topic of the message (for the log); kSetpoint:
  /// SwarmTopic::kSetpoint.
  SwarmTopic topic = SwarmTopic::kCommand;
  ControllerInput controller;    ///< kController
  DisturbanceInput disturbance;  ///< kDisturbance
};

struct SwarmInputs
{
  /// Ordered by stamp; inputs with equal stamps in the bag's order.
  std::vector<SwarmInput> inputs;
  /// Messages read per topic (SwarmTopic as index), wrong ones included: those are
  /// refused and counted at their step, as the swarm node refuses them.
  std::array<std::uint64_t, kSwarmTopicCount> messages {};
  std::uint64_t commands = 0;   ///< messages on command/rotor_speeds
  std::uint64_t setpoints = 0;  ///< messages on setpoint
  /// Topics of the bag that look like inputs (ending in one of the swarm node's input
  /// topics, SwarmTopic) but that no vehicle reads: another namespace, a vehicle the
  /// swarm does not have, a rotor-command topic of a vehicle with an in-process
  /// controller, a controller topic of one without.
  std::vector<std::string> unread_topics;
};

/// The inputs of the vehicles of `config` (a swarm in namespace `ns`) from one bag, on
/// the topics the swarm node subscribes (SwarmTopic, takesTopic()): for a vehicle with
/// an in-process controller <vehicle>/setpoint, cmd_vel, cmd_vel_stamped,
/// attitude_target and cmd_rotor_speeds, for the others <vehicle>/command/rotor_speeds;
/// for every vehicle <vehicle>/wind and external_wrench. Each message is decoded as the
/// swarm node decodes it. Stamps as readCommandsFromBag (cmd_vel has no header: its
/// record time). Throws std::runtime_error when the bag cannot be read or one of the
/// topics has another type.
SwarmInputs readSwarmInputsFromBag(const std::string& path, const SwarmConfig& config, const std::string& ns);

/// Simulates the swarm of `config` for options.duration seconds from its initial
/// states: every vehicle as runOffline() simulates one (no command watchdog; an input
/// with stamp s from the first step that starts at or after s), with the in-process
/// controllers and contacts of the swarm node between the steps (its SwarmStepHook).
/// Writes every output due of every vehicle into `output` (as runOffline) under
/// options.ns (one /tf message per tf period with every vehicle), in the bag sink's
/// order (bag_sink.h). Throws std::invalid_argument for an input of a vehicle the
/// swarm does not have or a kController / kDisturbance input without its function,
/// and what the bag throws.
OfflineSummary runSwarmOffline(const SwarmConfig& config, const std::vector<SwarmInput>& inputs,
                               const OfflineOptions& options, const OfflineOutput& output);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
