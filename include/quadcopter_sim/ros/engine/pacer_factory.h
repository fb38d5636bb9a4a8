// The one place where a front end's time mode becomes its pacer (docs/time.md), for
// the single node and the swarm node alike: lockstep, else the wall clock when the
// node is the /clock source or ROS time is the wall clock, else following /clock.
#pragma once

#include <memory>

#include <ros/node_handle.h>

#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/engine/pacer.h"
#include "quadcopter_sim/ros/config/simulator_config.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
enum class Pacing
{
  kWallClock,      ///< real time x real_time_factor on the monotonic clock (also the /clock source)
  kExternalClock,  ///< follow another node's /clock
  kLockstep        ///< one lockstep_period per command of every vehicle
};

/// The time mode of `config`: lockstep, else kWallClock when publish_clock is set or
/// /use_sim_time is false (reads ros::Time::isSimTime()), else kExternalClock.
Pacing pacingOf(const SimulatorConfig& config);

/// The pacer of `pacing` for `engine`: the lockstep pacer waits for a command from
/// each of the engine's vehicles; the external-clock pacer subscribes to /clock
/// through `nh`. The caller owns it, wires it (Engine::setPacer) and starts it.
std::unique_ptr<Pacer> makePacer(Pacing pacing, const SimulatorConfig& config, const ros::NodeHandle& nh,
                                 Engine* engine);
/// makePacer(pacingOf(config), ...).
std::unique_ptr<Pacer> makePacer(const SimulatorConfig& config, const ros::NodeHandle& nh, Engine* engine);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
