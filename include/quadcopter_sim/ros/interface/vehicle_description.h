// Who the vehicles of a front end are and what it says when it starts, written once
// for the single node, the swarm node and both offline tools: the description each
// vehicle has for the sinks (its topics' namespace, frames, marker namespace,
// airframe) and the start-up line of the nodes.
#pragma once

#include <string>

#include "quadcopter_sim/ros/config/simulator_config.h"
#include "quadcopter_sim/ros/config/swarm_config.h"
#include "quadcopter_sim/ros/sinks/output_sink.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// The single vehicle of `config` with its topics under `ns` (resolved, as
/// VehicleDescription::ns): the frames of `config`, its airframe markers in the
/// namespace `ns`.
VehicleDescription describeVehicle(const SimulatorConfig& config, const std::string& ns);

/// Vehicle `vehicle` of a swarm with its topics under `ns` (resolved: "/uav0",
/// "/fleet/uav0"; see swarmVehicleNamespace()): the frames world_frame ->
/// swarmBaseFrame() in the swarm's one tf tree, its airframe markers in the namespace
/// <name>.
VehicleDescription describeSwarmVehicle(const SwarmVehicleConfig& vehicle, const std::string& ns);

/// The namespace of the topics of vehicle `name` of a swarm in namespace `ns` ("" or
/// "/" for the root): "/uav0", "/fleet/uav0".
std::string swarmVehicleNamespace(const std::string& ns, const std::string& name);

/// The single node's start-up line: "<model>/<integrator> at <rate> Hz; odom .. Hz,
/// imu .. Hz, tf .. Hz; <pacing>[, publishing /clock]; hover speed .. rad/s; frames
/// <world> -> <base>[; recording to <path>]". `pacing` is Pacer::description();
/// `recording` the own recording's path ("" for none).
std::string startupLine(const SimulatorConfig& config, const std::string& pacing, const std::string& recording);

/// The swarm node's start-up line: the same time keys (those of every vehicle) and
/// pacing, then "<n> vehicles (of a fleet of <f>; <c> with in-process controllers);
/// contacts <response or off>[; recording to <path>]".
std::string startupLine(const SwarmConfig& config, const std::string& pacing);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
