// The node's view of the output schedule: the core's (quadcopter_sim/output_schedule.h)
// for the four streams every node publishes, read from its configuration.
#pragma once

#include <cstdint>

#include "quadcopter_sim/output_schedule.h"
#include "quadcopter_sim/ros/simulator_config.h"

namespace quadcopter_sim
{
namespace ros_layer
{
using quadcopter_sim::DueOutputs;
using quadcopter_sim::isDue;

/// odom, imu, tf and rotor_speeds due at `step` (the other flags false).
inline DueOutputs dueOutputs(const SimulatorConfig& config, std::uint64_t step)
{
  DueOutputs due;
  due.odom = isDue(step, config.odom_rate, config.physics_rate);
  due.imu = isDue(step, config.imu_rate, config.physics_rate);
  due.tf = isDue(step, config.tf_rate, config.physics_rate);
  due.rotor_speeds = isDue(step, config.rotor_speeds_rate, config.physics_rate);
  return due;
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
