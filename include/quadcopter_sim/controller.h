// The reference controller for the simulated quadcopter: cascaded loops from a
// position and yaw setpoint down to rotor speeds, each loop usable as an entry point
// (so position, velocity, attitude + thrust and body rates + thrust commands all
// share the inner loops):
//
//   position + yaw   --position loop (P)-->            velocity + yaw (world frame)
//   velocity + yaw   --velocity loop (P), inverse of eq. (10)--> attitude + thrust
//   attitude + thrust --attitude loop (P on the rotation vector)--> body rates + thrust
//   body rates + thrust --rate loop (P), eq. (11) inverted (nu x I nu and the rotor
//                         gyroscopic term compensated)--> thrust + torque tau_B
//   thrust + torque  --the mixer, inverse of eqs. (7)-(8)--> rotor speeds, clamped
//
// Each pair of adjacent P loops is the PD law of the previous version factored:
// the position loop gain is kp/kd and the velocity loop gain kd, so near the
// setpoint the position response is the same critically damped second-order one
// (and likewise attitude kp/kd, rate kd). The velocity loop also cancels the linear
// drag of eq. (21) that the controller believes in.
//
// ROS-free and stateless (each call is a function of the state and the target), so
// the caller decides the control rate. FlightController (flight_controller.h) adds
// the state: which level is in use, timeouts, arming.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
/// Gains and limits of the controller. Units in brackets. The defaults are those
/// of config/controller.yaml (critically damped loop pairs, the attitude pair about
/// four times faster than the position pair).
struct ControllerGains
{
  // Position/velocity pair: position loop gain kp/kd [1/s], velocity loop gain kd [1/s].
  double position_kp_xy = 4.0;  ///< horizontal position gain of the pair [1/s^2]
  double position_kd_xy = 4.0;  ///< horizontal velocity loop gain [1/s]
  double position_kp_z = 6.25;  ///< vertical position gain of the pair [1/s^2]
  double position_kd_z = 5.0;   ///< vertical velocity loop gain [1/s]
  // Attitude/rate pair: attitude loop gain kp/kd [1/s], rate loop gain kd [1/s].
  double attitude_kp_rp = 100.0;  ///< roll and pitch angle gain of the pair [1/s^2]
  double attitude_kd_rp = 20.0;   ///< roll and pitch rate loop gain [1/s]
  double attitude_kp_yaw = 16.0;  ///< yaw angle gain of the pair [1/s^2]
  double attitude_kd_yaw = 8.0;   ///< yaw rate loop gain [1/s]
  double max_tilt = 0.5;                   ///< limit of the commanded roll and pitch [rad], in (0, pi/2)
  double max_vertical_acceleration = 5.0;  ///< limit of |desired vertical acceleration| [m/s^2], in (0, g)
  double max_horizontal_speed = 5.0;       ///< limit of the horizontal velocity setpoint [m/s], > 0
  double max_vertical_speed = 3.0;         ///< limit of |vertical velocity setpoint| [m/s], > 0
  double max_roll_pitch_rate = 10.0;       ///< limit of |p|, |q| of the body-rate setpoint [rad/s], > 0
  double max_yaw_rate = 5.0;               ///< limit of |r| of the body-rate setpoint [rad/s], > 0

  /// Loop gains of the cascade [1/s], derived from the pairs above.
  double positionLoopGainXy() const { return position_kp_xy / position_kd_xy; }
  double positionLoopGainZ() const { return position_kp_z / position_kd_z; }
  Eigen::Vector3d attitudeLoopGain() const
  {
    return Eigen::Vector3d(attitude_kp_rp / attitude_kd_rp, attitude_kp_rp / attitude_kd_rp,
                           attitude_kp_yaw / attitude_kd_yaw);
  }
  Eigen::Vector3d rateLoopGain() const { return Eigen::Vector3d(attitude_kd_rp, attitude_kd_rp, attitude_kd_yaw); }

  /// Every problem with these values (fields named as the keys of
  /// config/controller.yaml, e.g. "position/kp_xy"); empty when usable.
  std::vector<ParameterProblem> validate(double gravity) const;
};

/// Where the vehicle should be: a position in the world frame and a heading.
struct Setpoint
{
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m], world frame
  double yaw = 0.0;                                    ///< psi [rad]
  /// Feedforward velocity added to the position loop's output [m/s], world frame
  /// (zero for a fixed setpoint; the landing descent uses it).
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

/// The velocity level: a world-frame velocity, a heading and a yaw-rate feedforward.
struct VelocitySetpoint
{
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< [m/s], world frame
  double yaw = 0.0;                                    ///< psi to hold [rad]
  double yaw_rate = 0.0;                               ///< d(psi)/dt feedforward [rad/s]
};

/// The attitude level: an orientation, a collective thrust and body-rate feedforward.
struct AttitudeSetpoint
{
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< body to world, unit norm
  double thrust = 0.0;                                              ///< collective thrust T [N]
  Eigen::Vector3d body_rates = Eigen::Vector3d::Zero();             ///< feedforward nu [rad/s], body frame
};

/// The body-rate level: body rates and a collective thrust.
struct RateSetpoint
{
  Eigen::Vector3d body_rates = Eigen::Vector3d::Zero();  ///< nu = (p, q, r) [rad/s], body frame
  double thrust = 0.0;                                   ///< collective thrust T [N]
};

/// The intermediate results of one control step, for logging and tests. The fields
/// of the loops above the entry point are left zero (identity orientation).
struct ControlOutput
{
  Eigen::Vector3d desired_velocity = Eigen::Vector3d::Zero();        ///< v_d, world frame [m/s]
  Eigen::Vector3d desired_acceleration = Eigen::Vector3d::Zero();    ///< a_d, world frame [m/s^2]
  Eigen::Vector3d desired_rpy = Eigen::Vector3d::Zero();             ///< (phi_d, theta_d, psi_d) [rad]
  Eigen::Quaterniond desired_orientation = Eigen::Quaterniond::Identity();  ///< q_d, body to world
  Eigen::Vector3d desired_body_rates = Eigen::Vector3d::Zero();      ///< nu_d [rad/s], after the rate limits
  double thrust = 0.0;                                               ///< T requested [N]
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();                  ///< tau_B requested [N m]
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();            ///< command [rad/s], clamped
  bool saturated = false;  ///< the mixer had to clamp some rotor (T and tau_B not met exactly)
};

/// Squared rotor speeds w_i^2 [rad^2/s^2] that produce thrust T [N] and torque tau_B
/// [N m] exactly: the inverse of eqs. (7)-(8) with the spin signs of the conventions
/// (rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y; 1, 3 spin about +z). Entries may be
/// negative when the request cannot be met.
Eigen::Vector4d mixSquared(const Parameters& vehicle, double thrust, const Eigen::Vector3d& torque);

/// Thrust [N] and torque [N m] of squared rotor speeds, eqs. (7)-(8) (for ideal motors).
void unmixSquared(const Parameters& vehicle, const Eigen::Vector4d& speeds_squared, double* thrust,
                  Eigen::Vector3d* torque);

/// The largest collective thrust the rotors can give, 4 k w_max^2 (eq. (7)) [N].
double maxThrust(const Parameters& vehicle);

/// The rotation vector (axis times angle in [0, pi]) of the rotation q, the short way.
Eigen::Vector3d rotationVector(const Eigen::Quaterniond& q);

class Controller
{
 public:
  /// `vehicle`: the model parameters the controller believes in (mass, gravity, k,
  /// b, l, inertia, I_r, linear drag, max_rotor_speed). Throws std::invalid_argument
  /// listing every problem when the vehicle parameters or the gains are invalid.
  Controller(const Parameters& vehicle, const ControllerGains& gains);

  /// Position level: one control step from the measured state (position, velocity
  /// in the world frame, orientation, body rates, rotor speeds where known) to a
  /// rotor speed command.
  ControlOutput compute(const State& state, const Setpoint& setpoint) const;
  /// Velocity level (world frame).
  ControlOutput compute(const State& state, const VelocitySetpoint& target) const;
  /// Attitude + thrust level.
  ControlOutput compute(const State& state, const AttitudeSetpoint& target) const;
  /// Body rates + thrust level.
  ControlOutput compute(const State& state, const RateSetpoint& target) const;
  /// Thrust + torque: the yaw-torque limit and the mixer only.
  ControlOutput mix(double thrust, const Eigen::Vector3d& torque) const;

  // The loops one by one (each is what the entry point above it calls).
  /// Position loop: v_d = K_p (p_d - p) + v_ff, limited to the speed limits.
  Eigen::Vector3d velocityFromPosition(const State& state, const Setpoint& setpoint) const;
  /// Velocity loop: a_d = K_v (v_d - v) + (A / m) v (the drag of eq. (21) cancelled),
  /// limited vertically and in tilt; then eq. (10) inverted for the attitude at the
  /// target yaw and for the thrust T = m (g + a_z) / (C_phi C_theta) (measured tilt).
  /// Fills desired_acceleration, desired_rpy, desired_orientation and thrust of `out`.
  AttitudeSetpoint attitudeFromVelocity(const State& state, const VelocitySetpoint& target, ControlOutput* out) const;
  /// Attitude loop: nu_d = K_att * rotation vector of (q^-1 q_d) + feedforward,
  /// limited to the rate limits.
  Eigen::Vector3d ratesFromAttitude(const State& state, const AttitudeSetpoint& target) const;
  /// Rate loop, eq. (11) solved for tau: tau = I K_rate (nu_d - nu) + nu x I nu +
  /// I_r (nu x e_z) w_Gamma, so that d(nu)/dt = K_rate (nu_d - nu) for the model.
  Eigen::Vector3d torqueFromRates(const State& state, const Eigen::Vector3d& body_rates) const;

  /// A rate setpoint limited to max_roll_pitch_rate and max_yaw_rate; `clamped`
  /// (optional) tells whether any component was limited.
  Eigen::Vector3d limitRates(const Eigen::Vector3d& body_rates, bool* clamped = nullptr) const;
  /// A velocity setpoint limited to max_horizontal_speed (keeping the horizontal
  /// direction) and max_vertical_speed. The horizontal norm cannot overflow: a
  /// component of 1e300 m/s is limited along its direction, not scaled to zero.
  Eigen::Vector3d limitVelocity(const Eigen::Vector3d& velocity, bool* clamped = nullptr) const;

  const Parameters& vehicle() const { return vehicle_; }
  const ControllerGains& gains() const { return gains_; }

 private:
  Parameters vehicle_;
  ControllerGains gains_;
};

/// An angle wrapped into (-pi, pi] [rad].
double wrapAngle(double angle);

}  // namespace quadcopter_sim
