// Motor model: saturation of the rotor command, then a first-order lag
// tau dw/dt = w_cmd - w, solved exactly over a step (so it can neither overshoot
// the command nor go unstable, whatever the ratio of time step to time constant).
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace quadcopter_sim
{
class MotorModel
{
 public:
  /// `time_constant` tau [s] (0 = ideal motors: w follows the command at once),
  /// `max_speed` [rad/s], `time_step` of the integrator [s].
  MotorModel(double time_constant, double max_speed, double time_step)
    : time_constant_(time_constant)
    , max_speed_(max_speed)
    , decay_half_(time_constant > 0.0 ? std::exp(-0.5 * time_step / time_constant) : 0.0)
    , decay_full_(time_constant > 0.0 ? std::exp(-time_step / time_constant) : 0.0)
    , inverse_time_constant_(time_constant > 0.0 ? 1.0 / time_constant : 0.0)
  {
  }

  /// The command limited to [0, max_speed]. Non-finite entries must be rejected
  /// before; NaN would pass through unchanged.
  Eigen::Vector4d saturate(const Eigen::Vector4d& command) const { return command.cwiseMax(0.0).cwiseMin(max_speed_); }

  /// Rotor speed after 0, half or a whole step (stage = 0, 1, 2) from `speed`
  /// towards the saturated `command`: w(s) = c + (w0 - c) e^(-s/tau).
  Eigen::Vector4d speedAt(int stage, const Eigen::Vector4d& speed, const Eigen::Vector4d& command) const
  {
    if (time_constant_ <= 0.0)
      return command;
    const double decay = stage == 0 ? 1.0 : (stage == 1 ? decay_half_ : decay_full_);
    return command + decay * (speed - command);
  }

  /// dw/dt = (c - w) / tau [rad/s^2]; zero for ideal motors.
  Eigen::Vector4d acceleration(const Eigen::Vector4d& speed, const Eigen::Vector4d& command) const
  {
    if (time_constant_ <= 0.0)
      return Eigen::Vector4d::Zero();
    return (command - speed) * inverse_time_constant_;
  }

  double timeConstant() const { return time_constant_; }
  double maxSpeed() const { return max_speed_; }

 private:
  double time_constant_;
  double max_speed_;
  double decay_half_;
  double decay_full_;
  double inverse_time_constant_;  // 1 / tau: a multiplication per call instead of a division
};

}  // namespace quadcopter_sim
