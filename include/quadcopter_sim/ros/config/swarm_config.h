// The swarm node's configuration and its loader: a pure function of the parameter
// tree of the node's private namespace (an XmlRpcValue), unit-tested without a
// master. Keys (config/swarm.yaml documents each one):
//
//   <every key of config/default.yaml>   shared by every vehicle
//   vehicles: [a, b, ...]                the vehicles by name, or instead
//   grid/count, grid/spacing, grid/columns, grid/origin, grid/name_prefix
//                                        N vehicles <prefix>0..<prefix>N-1 on a grid
//   overrides/<name>/<any vehicle key>   per-vehicle values over the shared ones
//                                        (seed: by default the shared seed + fleet index)
//   controller/enabled, controller/rate, controller/<keys of config/controller.yaml>
//   contacts/enabled, contacts/radius, contacts/response
//   select/first, select/count, select/name_prefix   the vehicles this process owns
//   record/path, record/topics           the own recording: every vehicle's outputs in one bag
//
// The swarm's own keys are those of swarmParameterTable() (parameter_table.h), read by
// the table's reader as every node's keys are. Each vehicle's tree is the shared tree
// with its overrides laid over it; the single node's loader (loadSimulatorConfig) then
// reads it, so every key of the single node works per vehicle, with the same checks. A
// problem names the vehicle and the fully resolved key the bad value came from.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <xmlrpcpp/XmlRpcValue.h>

#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/flight_controller.h"
#include "quadcopter_sim/ros/sinks/own_recording.h"
#include "quadcopter_sim/ros/config/simulator_config.h"
#include "quadcopter_sim/swarm.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
struct SwarmVehicleConfig
{
  std::string name;
  std::size_t index = 0;      ///< position in the whole fleet's list (before select/)
  SimulatorConfig simulator;  ///< the single node's configuration of this vehicle
  bool controller_enabled = false;
  ControllerGains gains;
  /// Timeouts, arming, landing (controller/timeouts/*, controller/landing/*,
  /// controller/arm_on_first_setpoint).
  FlightControllerOptions flight;
  /// The frame of /<name>/cmd_vel (controller/cmd_vel_frame).
  VelocityFrame cmd_vel_frame = VelocityFrame::kBody;
  double controller_rate = 100.0;  ///< [Hz]; a whole divisor of physics_rate
  int controller_period_steps = 10;
};

struct SwarmConfig
{
  /// The vehicles this process owns (select/), in the fleet's order.
  std::vector<SwarmVehicleConfig> vehicles;
  std::size_t fleet_size = 0;  ///< vehicles in the list before select/
  SwarmContactOptions contacts;
  /// The own recording (record/path, record/topics; as the single node's).
  RecordOptions record;
};

/// Reads and validates the whole swarm from `tree`, the parameter tree of the node's
/// private namespace `ns` (used to resolve key names). Returns every problem; the
/// config is set only when there is none.
std::vector<ConfigProblem> loadSwarmConfig(const XmlRpc::XmlRpcValue& tree, const std::string& ns, SwarmConfig* config);

/// Keys in `tree` that neither the swarm nor a vehicle knows (likely typos), resolved.
std::vector<std::string> unknownSwarmKeys(const XmlRpc::XmlRpcValue& tree, const std::string& ns);

/// `top` laid over `base`: maps are merged key by key (recursively), anything else
/// in `top` replaces what `base` has.
XmlRpc::XmlRpcValue overlayParameters(const XmlRpc::XmlRpcValue& base, const XmlRpc::XmlRpcValue& top);

/// The seed of the vehicle at `index` in the fleet's list when it does not set its own
/// (overrides/<name>/seed): the shared `seed` plus the index, within the seed's range
/// [0, 2^53] (wrapped). A single node given this seed draws the same samples.
std::uint64_t fleetSeed(std::uint64_t shared_seed, std::size_t index);

/// The vehicle's frame in the swarm's one tf tree: <name>/<base_frame>.
std::string swarmBaseFrame(const SwarmVehicleConfig& vehicle);

/// The core's description of one vehicle of the config, its frame swarmBaseFrame().
/// `offline`: the command watchdog off whatever the time mode (the commands are the
/// schedule, as in lockstep).
SwarmVehicleSetup toSwarmVehicleSetup(const SwarmVehicleConfig& vehicle, bool offline = false);
/// toSwarmVehicleSetup() of every vehicle, in order.
std::vector<SwarmVehicleSetup> toSwarmVehicleSetups(const SwarmConfig& config, bool offline = false);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
