// Attitude utilities of the paper: the Z-Y-X Euler angles of eq. (3) and the
// angular-velocity transformation W_eta of eq. (4).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quadcopter_sim
{
/// Rotation R = Rz(psi) Ry(theta) Rx(phi) of eq. (3) as a quaternion;
/// rpy = (phi, theta, psi) = (roll, pitch, yaw) [rad].
Eigen::Quaterniond quaternionFromEuler(const Eigen::Vector3d& rpy);

/// Inverse of quaternionFromEuler: (phi, theta, psi) with theta in [-pi/2, pi/2]
/// and phi, psi in (-pi, pi]. At theta = +-pi/2 (gimbal lock) phi is set to 0 and
/// the whole rotation about z is given to psi.
Eigen::Vector3d eulerFromQuaternion(const Eigen::Quaterniond& q);

/// W_eta of eq. (4): nu = W_eta * d(eta)/dt. Defined for every eta.
Eigen::Matrix3d eulerRateToBodyRate(const Eigen::Vector3d& rpy);

/// W_eta^-1 of eq. (4): d(eta)/dt = W_eta^-1 * nu. Singular where cos(theta) = 0,
/// i.e. theta = (2k - 1) pi / 2 (the paper prints phi instead of pi there: erratum).
/// The caller must keep |cos(theta)| away from 0.
Eigen::Matrix3d bodyRateToEulerRate(const Eigen::Vector3d& rpy);

/// d/dt (W_eta^-1), the corrected matrix of eq. (12) (the paper misprints its (1,3)
/// and (3,2) entries; see docs/model.md).
Eigen::Matrix3d bodyRateToEulerRateDerivative(const Eigen::Vector3d& rpy, const Eigen::Vector3d& rpy_rate);

/// d(eta)/dt = W_eta^-1 nu, eq. (4).
inline Eigen::Vector3d eulerRates(const Eigen::Vector3d& rpy, const Eigen::Vector3d& body_rates)
{
  return bodyRateToEulerRate(rpy) * body_rates;
}

/// Second derivative of eta, eq. (12): d/dt(W_eta^-1) nu + W_eta^-1 d(nu)/dt.
Eigen::Vector3d eulerAccelerations(const Eigen::Vector3d& rpy, const Eigen::Vector3d& body_rates,
                                   const Eigen::Vector3d& body_acceleration);

}  // namespace quadcopter_sim
