// A reference controller for the simulated quadcopter: cascaded PD control from a
// position and yaw setpoint to rotor speeds. It is an example to learn from and a
// fixture for tests, kept short on purpose:
//
//   position/velocity PD  -> desired acceleration a_d (world frame)
//   inverse of eq. (10)    -> thrust T and desired roll, pitch (yaw from the setpoint)
//   attitude PD            -> torques tau_B (the PD control of Luukkonen's paper)
//   inverse of eqs. (7)-(8) (the mixer) -> rotor speeds, clamped to [0, max]
//
// ROS-free; time is not needed (the loops are stateless PD laws), so the caller
// decides the control rate.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
/// Gains and limits of the controller. Units in brackets. The defaults are those
/// of config/controller.yaml (critically damped loops, the attitude loop about
/// four times faster than the position loop).
struct ControllerGains
{
  double position_kp_xy = 4.0;             ///< horizontal position gain [1/s^2]
  double position_kd_xy = 4.0;             ///< horizontal velocity gain [1/s]
  double position_kp_z = 6.25;             ///< vertical position gain [1/s^2]
  double position_kd_z = 5.0;              ///< vertical velocity gain [1/s]
  double attitude_kp_rp = 100.0;           ///< roll and pitch angle gain [1/s^2]
  double attitude_kd_rp = 20.0;            ///< roll and pitch rate gain [1/s]
  double attitude_kp_yaw = 16.0;           ///< yaw angle gain [1/s^2]
  double attitude_kd_yaw = 8.0;            ///< yaw rate gain [1/s]
  double max_tilt = 0.5;                   ///< limit of the commanded roll and pitch [rad], in (0, pi/2)
  double max_vertical_acceleration = 5.0;  ///< limit of |desired vertical acceleration| [m/s^2], in (0, g)

  /// Every problem with these values (fields named as the keys of
  /// config/controller.yaml, e.g. "position/kp_xy"); empty when usable.
  std::vector<ParameterProblem> validate(double gravity) const;
};

/// Where the vehicle should be: a position in the world frame and a heading.
struct Setpoint
{
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m], world frame
  double yaw = 0.0;                                    ///< psi [rad]
};

/// The intermediate results of one control step, for logging and tests.
struct ControlOutput
{
  Eigen::Vector3d desired_acceleration = Eigen::Vector3d::Zero();  ///< a_d, world frame [m/s^2]
  Eigen::Vector3d desired_rpy = Eigen::Vector3d::Zero();           ///< (phi_d, theta_d, psi_d) [rad]
  double thrust = 0.0;                                             ///< T requested [N]
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();                ///< tau_B requested [N m]
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();          ///< command [rad/s], clamped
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

class Controller
{
 public:
  /// `vehicle`: the model parameters the controller believes in (mass, gravity, k,
  /// b, l, inertia, max_rotor_speed). Throws std::invalid_argument listing every
  /// problem when the vehicle parameters or the gains are invalid.
  Controller(const Parameters& vehicle, const ControllerGains& gains);

  /// One control step from the measured state (position, velocity in the world
  /// frame, orientation, body rates) to a rotor speed command.
  ControlOutput compute(const State& state, const Setpoint& setpoint) const;

  const Parameters& vehicle() const { return vehicle_; }
  const ControllerGains& gains() const { return gains_; }

 private:
  Parameters vehicle_;
  ControllerGains gains_;
};

/// An angle wrapped into (-pi, pi] [rad].
double wrapAngle(double angle);

}  // namespace quadcopter_sim
