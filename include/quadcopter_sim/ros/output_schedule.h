// Which outputs are due after a physics step, derived from the step count only
// (never from a clock), so the node, lockstep and offline runs publish the same
// messages at the same simulated times.
#pragma once

#include <cmath>
#include <cstdint>

#include "quadcopter_sim/ros/simulator_config.h"

namespace quadcopter_sim
{
namespace ros_layer
{
struct DueOutputs
{
  bool odom = false;
  bool imu = false;
  bool tf = false;
  bool rotor_speeds = false;
  bool any() const { return odom || imu || tf || rotor_speeds; }
};

/// True when output number k of a stream at `rate` falls at step `step`: output
/// k is due at the first step n with n >= k * physics_rate / rate. This gives the
/// exact average rate also when physics_rate / rate is not an integer. Step 0 (the
/// initial state) has every output due.
inline bool isDue(std::uint64_t step, double rate, double physics_rate)
{
  if (step == 0)
    return true;
  const double ratio = rate / physics_rate;
  const auto now = static_cast<std::uint64_t>(std::floor(static_cast<double>(step) * ratio + 1e-9));
  const auto before = static_cast<std::uint64_t>(std::floor(static_cast<double>(step - 1) * ratio + 1e-9));
  return now != before;
}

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
