// The simulated state of one quadcopter.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quadcopter_sim
{
/// Full rigid-body state plus rotor speeds. Frames follow docs/model.md, "Conventions":
/// world is ENU (z up), body is FLU with its origin at the centre of mass.
struct State
{
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< xi, body origin in world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< d(xi)/dt in world [m/s]
  /// Attitude: maps body vectors into the world frame (R of eq. (3)). Unit norm.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d body_rates = Eigen::Vector3d::Zero();    ///< nu = (p, q, r), eq. (2) [rad/s]
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();  ///< w_1..w_4 [rad/s], >= 0

  /// Linear velocity in the body frame, V_B = R^T d(xi)/dt, eq. (2) [m/s].
  Eigen::Vector3d bodyVelocity() const { return orientation.conjugate() * velocity; }

  /// True when every component is finite and the quaternion has unit norm (1e-9).
  /// Inline: the simulator checks every step. x - x is 0 for a finite x and NaN for an
  /// infinite or NaN one, so one sum of such differences tests all 17 components, and
  /// |q|^2 is compared with (1 -+ 1e-9)^2 instead of taking the square root.
  bool isValid() const
  {
    const double zero = (position - position).sum() + (velocity - velocity).sum() +
                        (orientation.coeffs() - orientation.coeffs()).sum() + (body_rates - body_rates).sum() +
                        (rotor_speeds - rotor_speeds).sum();
    const double norm2 = orientation.squaredNorm();
    return zero == 0.0 && norm2 > (1.0 - 1e-9) * (1.0 - 1e-9) && norm2 < (1.0 + 1e-9) * (1.0 + 1e-9);
  }
};

/// External influences that are not part of the paper's model (wind, pushes).
struct Disturbance
{
  Eigen::Vector3d wind_velocity = Eigen::Vector3d::Zero();  ///< air velocity in world [m/s]
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();    ///< external force in world [N]
  Eigen::Vector3d torque_body = Eigen::Vector3d::Zero();    ///< external torque in body [N m]
};

}  // namespace quadcopter_sim
