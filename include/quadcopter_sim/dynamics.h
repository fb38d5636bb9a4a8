// The paper's forces, torques and accelerations (eqs. 6-11 and 21), as small inline
// functions shared by every dynamics model and integrator. Signs follow the
// conventions page: rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y; rotors 1 and 3 spin
// about +z, rotors 2 and 4 about -z.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
/// Total thrust and torque that the rotors exert on the body.
struct RotorWrench
{
  double thrust = 0.0;                               ///< T of eq. (7), along body +z [N]
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< tau_B of eq. (8) [N m]
  double net_spin = 0.0;                             ///< omega_Gamma = w1 - w2 + w3 - w4 of eq. (11) [rad/s]
};

/// eqs. (7)-(8) from the rotors' (weighted) squared speeds `w2` = eta_i w_i^2 (eta_i = 1
/// without faults), the speeds themselves for omega_Gamma of eq. (11) and their
/// accelerations for the I_M dw/dt of eq. (6): what both rotorWrench() overloads share.
inline RotorWrench rotorWrenchOfSquares(const Parameters& p, const Eigen::Vector4d& w2,
                                        const Eigen::Vector4d& rotor_speeds, const Eigen::Vector4d& rotor_accelerations)
{
  RotorWrench out;
  out.thrust = p.thrust_coefficient * w2.sum();                                           // eq. (7)
  out.torque.x() = p.arm_length * p.thrust_coefficient * (w2[3] - w2[1]);                 // eq. (8), tau_phi
  out.torque.y() = p.arm_length * p.thrust_coefficient * (w2[2] - w2[0]);                 // eq. (8), tau_theta
  out.torque.z() = p.torque_coefficient * (-w2[0] + w2[1] - w2[2] + w2[3]) +              // eq. (8) with signs,
                   p.rotor_inertia * (-rotor_accelerations[0] + rotor_accelerations[1] -  // + I_M dw/dt
                                      rotor_accelerations[2] + rotor_accelerations[3]);   // of eq. (6)
  out.net_spin = rotor_speeds[0] - rotor_speeds[1] + rotor_speeds[2] - rotor_speeds[3];   // eq. (11)
  return out;
}

/// eqs. (6)-(8): forces f_i = k w_i^2, torques with the spin signs of the conventions.
/// `rotor_speeds` w_i [rad/s]; `rotor_accelerations` dw_i/dt [rad/s^2] (zero for
/// ideal motors), which enter the yaw torque through I_M dw/dt of eq. (6).
inline RotorWrench rotorWrench(const Parameters& p, const Eigen::Vector4d& rotor_speeds,
                               const Eigen::Vector4d& rotor_accelerations)
{
  return rotorWrenchOfSquares(p, rotor_speeds.cwiseProduct(rotor_speeds), rotor_speeds, rotor_accelerations);
}

/// eqs. (6)-(8) with a thrust and a drag coefficient per rotor, k_i = eta_i k and
/// b_i = eta_i b (`efficiency` eta_i in [0, 1], a rotor's efficiency fault of faults.h):
/// f_i = eta_i k w_i^2, T = k sum eta_i w_i^2, tau_Mi = eta_i b w_i^2 + I_M dw_i/dt. The
/// reaction I_M dw/dt of eq. (6) and omega_Gamma of eq. (11) are unchanged: the motor
/// still spins at w_i. With every eta_i = 1 the same doubles as the overload above.
inline RotorWrench rotorWrench(const Parameters& p, const Eigen::Vector4d& rotor_speeds,
                               const Eigen::Vector4d& rotor_accelerations, const Eigen::Vector4d& efficiency)
{
  return rotorWrenchOfSquares(p, efficiency.cwiseProduct(rotor_speeds.cwiseProduct(rotor_speeds)),  // eta_i w_i^2
                              rotor_speeds, rotor_accelerations);
}

/// eq. (10) with the drag of eq. (21), the drag acting on the air-relative velocity
/// (wind), plus an external world-frame force: d^2(xi)/dt^2 in world [m/s^2].
/// `body_z_in_world` is R e_z, the third column of eq. (3).
inline Eigen::Vector3d linearAcceleration(const Parameters& p, const Eigen::Vector3d& body_z_in_world,
                                          const Eigen::Vector3d& velocity, double thrust,
                                          const Disturbance& disturbance)
{
  const double inv_m = 1.0 / p.mass;
  Eigen::Vector3d a = (thrust * inv_m) * body_z_in_world -
                      inv_m * p.linear_drag.cwiseProduct(velocity - disturbance.wind_velocity) +
                      inv_m * disturbance.force_world;
  a.z() -= p.gravity;
  return a;
}

/// eq. (11): body angular acceleration d(nu)/dt [rad/s^2] from
/// I dnu/dt + nu x (I nu) + I_r (nu x e_z) omega_Gamma = tau.
inline Eigen::Vector3d bodyAngularAcceleration(const Parameters& p, const Eigen::Vector3d& nu,
                                               const RotorWrench& wrench, const Eigen::Vector3d& external_torque)
{
  const Eigen::Vector3d I_nu = p.inertia.cwiseProduct(nu);
  // nu x e_z = (q, -p, 0)
  const Eigen::Vector3d gyro(p.gyro_rotor_inertia * wrench.net_spin * nu.y(),
                             -p.gyro_rotor_inertia * wrench.net_spin * nu.x(), 0.0);
  return (-nu.cross(I_nu) - gyro + wrench.torque + external_torque).cwiseQuotient(p.inertia);
}

/// Specific force measured by an accelerometer at the centre of mass, in the body
/// frame: R^T (d^2 xi/dt^2 + g e_z) [m/s^2]. (0, 0, g) at rest, 0 in free fall.
inline Eigen::Vector3d specificForce(const Parameters& p, const Eigen::Quaterniond& orientation,
                                     const Eigen::Vector3d& linear_acceleration)
{
  return orientation.conjugate() * (linear_acceleration + Eigen::Vector3d(0.0, 0.0, p.gravity));
}

}  // namespace quadcopter_sim
