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

/// The same motor model with a time constant of its own for each rotor (a rotor's
/// time_constant fault, faults.h): rotor i follows tau_i dw_i/dt = c_i - w_i, solved
/// exactly as MotorModel does, w_i(s) = c_i + (w0_i - c_i) e^(-s/tau_i); tau_i = 0 makes
/// rotor i ideal (w_i = c_i at every stage, dw_i/dt = 0) while the others may lag, and
/// the other way round. A rotor with the vehicle's tau gets the same doubles as
/// MotorModel. The exponentials are made once, at construction. Saturation stays
/// MotorModel's (the command is saturated before it gets here).
class PerRotorMotorModel
{
 public:
  /// Four ideal motors.
  PerRotorMotorModel() = default;

  /// `time_constants` tau_i >= 0 [s] (0 = ideal), `time_step` of the integrator [s].
  PerRotorMotorModel(const Eigen::Vector4d& time_constants, double time_step)
  {
    for (int i = 0; i < 4; ++i)
    {
      const double tau = time_constants[i];
      lagging_[i] = tau > 0.0;
      decay_half_[i] = tau > 0.0 ? std::exp(-0.5 * time_step / tau) : 0.0;
      decay_full_[i] = tau > 0.0 ? std::exp(-time_step / tau) : 0.0;
      inverse_time_constant_[i] = tau > 0.0 ? 1.0 / tau : 0.0;
      any_lagging_ = any_lagging_ || lagging_[i];
    }
  }

  /// Rotor speeds after 0, half or a whole step (stage = 0, 1, 2) from `speed` towards
  /// the (saturated) `command`, rotor by rotor: w_i(s) = c_i + (w0_i - c_i) e^(-s/tau_i),
  /// and w_i = c_i for an ideal rotor.
  Eigen::Vector4d speedAt(int stage, const Eigen::Vector4d& speed, const Eigen::Vector4d& command) const
  {
    Eigen::Vector4d w;
    for (int i = 0; i < 4; ++i)
    {
      if (!lagging_[i])
      {
        w[i] = command[i];
        continue;
      }
      const double decay = stage == 0 ? 1.0 : (stage == 1 ? decay_half_[i] : decay_full_[i]);
      w[i] = command[i] + decay * (speed[i] - command[i]);
    }
    return w;
  }

  /// dw_i/dt = (c_i - w_i) / tau_i [rad/s^2]; zero for an ideal rotor.
  Eigen::Vector4d acceleration(const Eigen::Vector4d& speed, const Eigen::Vector4d& command) const
  {
    Eigen::Vector4d w_dot;
    for (int i = 0; i < 4; ++i)
      w_dot[i] = lagging_[i] ? (command[i] - speed[i]) * inverse_time_constant_[i] : 0.0;
    return w_dot;
  }

  /// True when rotor i has a lag (tau_i > 0).
  bool lagging(int i) const { return lagging_[i]; }
  /// True when any rotor has a lag: otherwise the speeds are the command at every stage.
  bool anyLagging() const { return any_lagging_; }

 private:
  bool lagging_[4] = { false, false, false, false };
  bool any_lagging_ = false;
  double decay_half_[4] = { 0.0, 0.0, 0.0, 0.0 };
  double decay_full_[4] = { 0.0, 0.0, 0.0, 0.0 };
  double inverse_time_constant_[4] = { 0.0, 0.0, 0.0, 0.0 };  // 1 / tau_i
};

}  // namespace quadcopter_sim
