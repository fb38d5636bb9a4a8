// Euler-Lagrange model (eqs. 13-20, corrected; see docs/model.md) on the state
// x = [xi, d(xi)/dt, eta, d(eta)/dt]: position and velocity in world, the Z-Y-X
// Euler angles eta = (phi, theta, psi) of eq. (3) and their rates. The
// translational part is eq. (15) with the drag of eq. (21), shared with the
// Newton-Euler model; the rotational part is
//
//   J(eta) eta_ddot + C(eta, eta_dot) eta_dot = tau_eta                     (18)
//   J = W_eta^T I W_eta                                                    (16)
//   tau_eta = W_eta^T (tau_B + tau_ext - I_r (nu x e_z) omega_Gamma)       (18), corrected
//
// with C built from the Christoffel symbols of J. The coordinates are singular
// where cos(theta) = 0 (eq. 4); the simulator steps with Newton-Euler there.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadcopter_sim/dynamics.h"
#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/rotation.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
/// Partial derivatives of J(eta) with respect to phi and theta. J does not depend
/// on psi (eq. 16), so d(J)/d(psi) = 0.
struct InertiaMatrixPartials
{
  Eigen::Matrix3d d_phi;
  Eigen::Matrix3d d_theta;
};

namespace euler_lagrange_detail
{
/// Sines and cosines of the three Euler angles.
struct EulerTrig
{
  double s_phi = 0.0, c_phi = 1.0, s_theta = 0.0, c_theta = 1.0, s_psi = 0.0, c_psi = 1.0;
};

inline EulerTrig eulerTrig(const Eigen::Vector3d& eta)
{
  EulerTrig t;
  t.s_phi = std::sin(eta.x());
  t.c_phi = std::cos(eta.x());
  t.s_theta = std::sin(eta.y());
  t.c_theta = std::cos(eta.y());
  t.s_psi = std::sin(eta.z());
  t.c_psi = std::cos(eta.z());
  return t;
}

/// The sines and cosines of the angles at the start of a step. The RK4 stages of
/// the step are close to them, so their sines and cosines follow from these by the
/// addition formulas with short series for the small increments: a few
/// multiplications instead of sin and cos calls, which were nearly half of a step's cost.
struct TrigCache
{
  Eigen::Vector3d eta = Eigen::Vector3d::Zero();
  EulerTrig trig;
  bool valid = false;
};

/// Increments up to this use the series [rad]: their truncation error is below
/// 3e-17, under the rounding error of the result.
constexpr double kSmallAngle = 1.0 / 32.0;

/// sin(a + d), cos(a + d) from s = sin(a), c = cos(a) and |d| <= kSmallAngle, with
/// sin(d) to d^7 and cos(d) to d^6 of their Taylor series.
inline void addSmallAngle(double s, double c, double d, double* s_out, double* c_out)
{
  const double d2 = d * d;
  const double sin_d = d + d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0)));
  const double cos_d = 1.0 + d2 * (-0.5 + d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)));
  *s_out = s * cos_d + c * sin_d;
  *c_out = c * cos_d - s * sin_d;
}

/// The sines and cosines of eta: from the cache when eta is near its angles,
/// otherwise from sin and cos. The same values to round-off either way.
inline EulerTrig eulerTrigNear(const Eigen::Vector3d& eta, const TrigCache& cache)
{
  if (cache.valid)
  {
    const Eigen::Vector3d d = eta - cache.eta;
    if (std::abs(d.x()) <= kSmallAngle && std::abs(d.y()) <= kSmallAngle && std::abs(d.z()) <= kSmallAngle)
    {
      EulerTrig t;
      addSmallAngle(cache.trig.s_phi, cache.trig.c_phi, d.x(), &t.s_phi, &t.c_phi);
      addSmallAngle(cache.trig.s_theta, cache.trig.c_theta, d.y(), &t.s_theta, &t.c_theta);
      addSmallAngle(cache.trig.s_psi, cache.trig.c_psi, d.z(), &t.s_psi, &t.c_psi);
      return t;
    }
  }
  return eulerTrig(eta);
}

/// W_eta of eq. (4): nu = W_eta d(eta)/dt.
inline Eigen::Matrix3d weta(const EulerTrig& t)
{
  Eigen::Matrix3d W;
  W << 1.0, 0.0, -t.s_theta,              //
      0.0, t.c_phi, t.c_theta * t.s_phi,  //
      0.0, -t.s_phi, t.c_theta * t.c_phi;
  return W;
}

/// d(eta)/dt = W_eta^-1 nu of eq. (4), written out; requires cos(theta) != 0.
inline Eigen::Vector3d eulerRates(const EulerTrig& t, const Eigen::Vector3d& nu)
{
  const double yz = t.s_phi * nu.y() + t.c_phi * nu.z();
  return Eigen::Vector3d(nu.x() + (t.s_theta / t.c_theta) * yz, t.c_phi * nu.y() - t.s_phi * nu.z(), yz / t.c_theta);
}

/// eta = (phi, theta, psi) of eq. (3) from a quaternion, and their sines and
/// cosines: the formulas of eulerFromQuaternion() inline, with the entries of R
/// written homogeneously in q so that no normalisation is needed, and the sines and
/// cosines read off R rather than recomputed. Near gimbal lock it defers to
/// eulerFromQuaternion() (which sets phi = 0 there).
inline Eigen::Vector3d eulerAngles(const Eigen::Quaterniond& q, EulerTrig* trig)
{
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double n = w * w + x * x + y * y + z * z;
  const double r00 = w * w + x * x - y * y - z * z;  // C_psi C_theta (times |q|^2)
  const double r10 = 2.0 * (x * y + w * z);          // S_psi C_theta
  const double r20 = 2.0 * (x * z - w * y);          // -S_theta
  const double r21 = 2.0 * (y * z + w * x);          // C_theta S_phi
  const double r22 = w * w - x * x - y * y + z * z;  // C_theta C_phi
  const double cos_theta = std::sqrt(r00 * r00 + r10 * r10);
  if (!(cos_theta > 1e-9 * n))
  {
    const Eigen::Vector3d eta = eulerFromQuaternion(q);
    *trig = eulerTrig(eta);
    return eta;
  }
  const double rho = std::sqrt(r21 * r21 + r22 * r22);  // = cos_theta for a unit quaternion
  trig->s_phi = r21 / rho;
  trig->c_phi = r22 / rho;
  trig->s_theta = -r20 / n;
  trig->c_theta = cos_theta / n;
  trig->s_psi = r10 / cos_theta;
  trig->c_psi = r00 / cos_theta;
  return Eigen::Vector3d(std::atan2(r21, r22), std::atan2(-r20, cos_theta), std::atan2(r10, r00));
}

/// The unit quaternion of R = Rz(psi) Ry(theta) Rx(phi), eq. (3), from the sines and
/// cosines of the angles (the rotation of quaternionFromEuler(), up to the sign).
inline Eigen::Quaterniond quaternion(const EulerTrig& t)
{
  const double sf = t.s_phi, cf = t.c_phi, st = t.s_theta, ct = t.c_theta, sp = t.s_psi, cp = t.c_psi;
  Eigen::Matrix3d R;                                             // eq. (3)
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,   //
      -st, ct * sf, ct * cf;
  Eigen::Quaterniond q(R);
  q.normalize();
  return q;
}

/// J = W_eta^T I W_eta, written out as in eq. (16) (which the paper prints correctly).
inline Eigen::Matrix3d inertiaMatrix(const Eigen::Vector3d& I, const EulerTrig& t)
{
  const double a = I.x(), b = I.y(), c = I.z();
  const double sf2 = t.s_phi * t.s_phi, cf2 = t.c_phi * t.c_phi, ct2 = t.c_theta * t.c_theta;
  const double j13 = -a * t.s_theta;
  const double j23 = (b - c) * t.c_phi * t.s_phi * t.c_theta;
  Eigen::Matrix3d J;
  J << a, 0.0, j13,                 //
      0.0, b * cf2 + c * sf2, j23,  //
      j13, j23, a * t.s_theta * t.s_theta + b * sf2 * ct2 + c * cf2 * ct2;
  return J;
}

/// d(J)/d(phi) and d(J)/d(theta), differentiated entry by entry from eq. (16).
inline InertiaMatrixPartials inertiaMatrixPartials(const Eigen::Vector3d& I, const EulerTrig& t)
{
  const double a = I.x(), bc = I.y() - I.z();
  const double sfcf = t.s_phi * t.c_phi, cos2f = t.c_phi * t.c_phi - t.s_phi * t.s_phi;
  InertiaMatrixPartials d;
  // d/d(phi): only the (2,2), (2,3) and (3,3) entries (1-based, as in the paper) depend on phi.
  const double p23 = bc * cos2f * t.c_theta;
  d.d_phi << 0.0, 0.0, 0.0,        //
      0.0, -2.0 * bc * sfcf, p23,  //
      0.0, p23, 2.0 * bc * sfcf * t.c_theta * t.c_theta;
  // d/d(theta): the (1,3), (2,3) and (3,3) entries depend on theta.
  const double t13 = -a * t.c_theta;
  const double t23 = -bc * sfcf * t.s_theta;
  const double t33 = 2.0 * t.s_theta * t.c_theta * (a - I.y() * t.s_phi * t.s_phi - I.z() * t.c_phi * t.c_phi);
  d.d_theta << 0.0, 0.0, t13,  //
      0.0, 0.0, t23,           //
      t13, t23, t33;
  return d;
}

/// Coriolis matrix from the Christoffel symbols of the first kind of J:
///   C_kj = sum_i Gamma_kij eta_dot_i,
///   Gamma_kij = (dJ_kj/d(eta_i) + dJ_ki/d(eta_j) - dJ_ij/d(eta_k)) / 2.
/// With dJ = partials, the three sums are: (1/2) J_dot, (1/2) M and -(1/2) M^T,
/// where J_dot = sum_i (dJ/d(eta_i)) eta_dot_i and column j of M is
/// (dJ/d(eta_j)) eta_dot. So C = (J_dot + M - M^T) / 2; J_dot - 2 C = M^T - M is
/// skew-symmetric, and C eta_dot = J_dot eta_dot - (1/2) d/d(eta) (eta_dot^T J eta_dot)
/// is the Coriolis vector of eq. (18).
inline Eigen::Matrix3d coriolisMatrix(const InertiaMatrixPartials& d, const Eigen::Vector3d& eta_dot)
{
  const Eigen::Matrix3d J_dot = eta_dot.x() * d.d_phi + eta_dot.y() * d.d_theta;
  Eigen::Matrix3d M;
  M.col(0) = d.d_phi * eta_dot;
  M.col(1) = d.d_theta * eta_dot;
  M.col(2).setZero();  // J does not depend on psi
  return 0.5 * (J_dot + M - M.transpose());
}

/// tau_eta = W_eta^T (tau_B + tau_ext - I_r (nu x e_z) omega_Gamma), nu = W_eta eta_dot:
/// the body torque of eq. (11) (rotor torques, external torque and the rotors'
/// gyroscopic torque) mapped to generalized forces by the virtual work
/// tau^T delta(body angle) = tau^T W_eta delta(eta).
inline Eigen::Vector3d generalizedTorque(const Parameters& p, const Eigen::Matrix3d& W, const Eigen::Vector3d& eta_dot,
                                         const RotorWrench& wrench, const Eigen::Vector3d& external_torque)
{
  const Eigen::Vector3d nu = W * eta_dot;
  // nu x e_z = (q, -p, 0), the gyroscopic term of eq. (11)
  const Eigen::Vector3d gyro(p.gyro_rotor_inertia * wrench.net_spin * nu.y(),
                             -p.gyro_rotor_inertia * wrench.net_spin * nu.x(), 0.0);
  return W.transpose() * (wrench.torque + external_torque - gyro);
}

/// The Coriolis vector C eta_dot without forming C: with a = (dJ/d(phi)) eta_dot and
/// b = (dJ/d(theta)) eta_dot, C eta_dot = J_dot eta_dot - (1/2) M^T eta_dot
/// = phi_dot a + theta_dot b - (1/2) (eta_dot . a, eta_dot . b, 0), eq. (18).
inline Eigen::Vector3d coriolisVector(const InertiaMatrixPartials& d, const Eigen::Vector3d& eta_dot)
{
  const Eigen::Vector3d a = d.d_phi * eta_dot;
  const Eigen::Vector3d b = d.d_theta * eta_dot;
  Eigen::Vector3d v = eta_dot.x() * a + eta_dot.y() * b;
  v.x() -= 0.5 * eta_dot.dot(a);
  v.y() -= 0.5 * eta_dot.dot(b);
  return v;
}

/// eq. (20), corrected: eta_ddot = J^-1 (tau_eta - C eta_dot), the model's fast path.
/// The same algebra as inertiaMatrix(), inertiaMatrixPartials(), coriolisVector()
/// and generalizedTorque() above, written out on scalars so that the zeros of
/// W_eta, J and its partials cost nothing; J is inverted by its adjugate.
inline Eigen::Vector3d eulerAngularAcceleration(const Parameters& p, const EulerTrig& t, const Eigen::Vector3d& eta_dot,
                                                const RotorWrench& wrench, const Eigen::Vector3d& external_torque)
{
  const double Ixx = p.inertia.x(), Iyy = p.inertia.y(), Izz = p.inertia.z(), dI = Iyy - Izz;
  const double sf = t.s_phi, cf = t.c_phi, st = t.s_theta, ct = t.c_theta;
  const double sf2 = sf * sf, cf2 = cf * cf, sfcf = sf * cf;
  const double dphi = eta_dot.x(), dtheta = eta_dot.y(), dpsi = eta_dot.z();
  // J of eq. (16); J01 = J10 = 0.
  const double j00 = Ixx, j02 = -Ixx * st, j11 = Iyy * cf2 + Izz * sf2, j12 = dI * sfcf * ct;
  const double j22 = Ixx * st * st + (Iyy * sf2 + Izz * cf2) * ct * ct;
  // The non-zero entries of dJ/d(phi) (f) and dJ/d(theta) (g).
  const double f11 = -2.0 * dI * sfcf, f12 = dI * (cf2 - sf2) * ct, f22 = 2.0 * dI * sfcf * ct * ct;
  const double g02 = -Ixx * ct, g12 = -dI * sfcf * st, g22 = 2.0 * st * ct * (Ixx - Iyy * sf2 - Izz * cf2);
  // a = (dJ/d(phi)) eta_dot, b = (dJ/d(theta)) eta_dot; a0 = 0.
  const double a1 = f11 * dtheta + f12 * dpsi, a2 = f12 * dtheta + f22 * dpsi;
  const double b0 = g02 * dpsi, b1 = g12 * dpsi, b2 = g02 * dphi + g12 * dtheta + g22 * dpsi;
  // C eta_dot = phi_dot a + theta_dot b - (1/2) (eta_dot . a, eta_dot . b, 0), eq. (18).
  const double c0 = dtheta * b0 - 0.5 * (dtheta * a1 + dpsi * a2);
  const double c1 = dphi * a1 + dtheta * b1 - 0.5 * (dphi * b0 + dtheta * b1 + dpsi * b2);
  const double c2 = dphi * a2 + dtheta * b2;
  // nu = W_eta eta_dot (eq. 4); body torque of eq. (11) with the gyroscopic term.
  const double nu_p = dphi - st * dpsi, nu_q = cf * dtheta + ct * sf * dpsi;
  const double gyro = p.gyro_rotor_inertia * wrench.net_spin;
  const double tx = wrench.torque.x() + external_torque.x() - gyro * nu_q;
  const double ty = wrench.torque.y() + external_torque.y() + gyro * nu_p;
  const double tz = wrench.torque.z() + external_torque.z();
  // tau_eta - C eta_dot, with tau_eta = W_eta^T tau.
  const double e0 = tx - c0;
  const double e1 = cf * ty - sf * tz - c1;
  const double e2 = -st * tx + ct * (sf * ty + cf * tz) - c2;
  // J^-1 by the adjugate (J symmetric, J01 = 0).
  const double a00 = j11 * j22 - j12 * j12, a01 = j02 * j12, a02 = -j02 * j11;
  const double a11 = j00 * j22 - j02 * j02, a12 = -j00 * j12, a22 = j00 * j11;
  const double inv_det = 1.0 / (j00 * a00 + j02 * a02);  // = 1 / (I_xx I_yy I_zz cos^2(theta))
  return inv_det * Eigen::Vector3d(a00 * e0 + a01 * e1 + a02 * e2, a01 * e0 + a11 * e1 + a12 * e2,
                                   a02 * e0 + a12 * e1 + a22 * e2);
}
}  // namespace euler_lagrange_detail

/// J(eta) = W_eta^T I W_eta of eq. (16); `inertia` = (I_xx, I_yy, I_zz) [kg m^2].
/// Symmetric; positive definite where cos(theta) != 0 (det J = I_xx I_yy I_zz cos^2(theta)).
inline Eigen::Matrix3d eulerInertiaMatrix(const Eigen::Vector3d& inertia, const Eigen::Vector3d& eta)
{
  return euler_lagrange_detail::inertiaMatrix(inertia, euler_lagrange_detail::eulerTrig(eta));
}

/// d(J)/d(phi) and d(J)/d(theta) of eq. (16).
inline InertiaMatrixPartials eulerInertiaMatrixPartials(const Eigen::Vector3d& inertia, const Eigen::Vector3d& eta)
{
  return euler_lagrange_detail::inertiaMatrixPartials(inertia, euler_lagrange_detail::eulerTrig(eta));
}

/// d(J)/dt along eta(t) with rate eta_dot.
inline Eigen::Matrix3d eulerInertiaMatrixDerivative(const Eigen::Vector3d& inertia, const Eigen::Vector3d& eta,
                                                    const Eigen::Vector3d& eta_dot)
{
  const InertiaMatrixPartials d = eulerInertiaMatrixPartials(inertia, eta);
  return eta_dot.x() * d.d_phi + eta_dot.y() * d.d_theta;
}

/// The Coriolis matrix C(eta, eta_dot) of eq. (18), from the Christoffel symbols of
/// J (the paper's eq. (19) misprints two entries; see luukkonen::printedCoriolisMatrix).
inline Eigen::Matrix3d coriolisMatrix(const Eigen::Vector3d& inertia, const Eigen::Vector3d& eta,
                                      const Eigen::Vector3d& eta_dot)
{
  return euler_lagrange_detail::coriolisMatrix(eulerInertiaMatrixPartials(inertia, eta), eta_dot);
}

/// The Coriolis vector C(eta, eta_dot) eta_dot = J_dot eta_dot - (1/2) d/d(eta)(eta_dot^T J eta_dot)
/// of eq. (18), as the model evaluates it.
inline Eigen::Vector3d coriolisVector(const Eigen::Vector3d& inertia, const Eigen::Vector3d& eta,
                                      const Eigen::Vector3d& eta_dot)
{
  return euler_lagrange_detail::coriolisVector(eulerInertiaMatrixPartials(inertia, eta), eta_dot);
}

/// Rotational energy, eq. (17) corrected: (1/2) eta_dot^T J eta_dot (the paper
/// writes the second derivative of eta; it is the first) = (1/2) nu^T I nu.
inline double rotationalEnergy(const Eigen::Vector3d& inertia, const Eigen::Vector3d& eta,
                               const Eigen::Vector3d& eta_dot)
{
  return 0.5 * eta_dot.dot(eulerInertiaMatrix(inertia, eta) * eta_dot);
}

/// Generalized torque tau_eta = W_eta^T (tau_B + tau_ext - I_r (nu x e_z) omega_Gamma)
/// of eq. (18), corrected (the paper uses tau_B itself and omits the gyroscopic term).
inline Eigen::Vector3d generalizedTorque(const Parameters& p, const Eigen::Vector3d& eta,
                                         const Eigen::Vector3d& eta_dot, const RotorWrench& wrench,
                                         const Eigen::Vector3d& external_torque)
{
  return euler_lagrange_detail::generalizedTorque(p, euler_lagrange_detail::weta(euler_lagrange_detail::eulerTrig(eta)),
                                                  eta_dot, wrench, external_torque);
}

/// eta_ddot = J^-1 (tau_eta - C eta_dot), eq. (20) corrected [rad/s^2].
/// `external_torque` is in the body frame. Requires cos(theta) != 0.
inline Eigen::Vector3d eulerAngularAcceleration(const Parameters& p, const Eigen::Vector3d& eta,
                                                const Eigen::Vector3d& eta_dot, const RotorWrench& wrench,
                                                const Eigen::Vector3d& external_torque)
{
  return euler_lagrange_detail::eulerAngularAcceleration(p, euler_lagrange_detail::eulerTrig(eta), eta_dot, wrench,
                                                         external_torque);
}

/// The paper's equations exactly as printed, kept only so that tests can show
/// where they are wrong. Never used by the simulator.
namespace luukkonen
{
/// Which version of a printed equation to evaluate.
enum class Form
{
  kAsPrinted,  ///< every entry as the paper prints it
  kCorrected   ///< the misprinted entries corrected, the others as printed
};

/// C(eta, eta_dot) of eq. (19). As printed, C21 has S_phi where S_phi^2 belongs
/// and C32 has C_phi^2 C_theta C_theta where C_phi^2 C_theta belongs. Corrected,
/// the matrix gives the same Coriolis vector C eta_dot as coriolisMatrix() (it
/// differs from it by a skew-symmetric matrix that annihilates eta_dot).
inline Eigen::Matrix3d printedCoriolisMatrix(const Eigen::Vector3d& inertia, const Eigen::Vector3d& eta,
                                             const Eigen::Vector3d& eta_dot, Form form)
{
  const double Ixx = inertia.x(), Iyy = inertia.y(), Izz = inertia.z();
  const double Sf = std::sin(eta.x()), Cf = std::cos(eta.x()), St = std::sin(eta.y()), Ct = std::cos(eta.y());
  const double dphi = eta_dot.x(), dtheta = eta_dot.y(), dpsi = eta_dot.z();
  const bool printed = form == Form::kAsPrinted;
  const double c21_s = printed ? Sf : Sf * Sf;  // the misprint of C21
  const double c32_c = printed ? Ct * Ct : Ct;  // the misprint of C32
  Eigen::Matrix3d C;
  C(0, 0) = 0.0;
  C(0, 1) =
      (Iyy - Izz) * (dtheta * Cf * Sf + dpsi * Sf * Sf * Ct) + (Izz - Iyy) * dpsi * Cf * Cf * Ct - Ixx * dpsi * Ct;
  C(0, 2) = (Izz - Iyy) * dpsi * Cf * Sf * Ct * Ct;
  C(1, 0) = (Izz - Iyy) * (dtheta * Cf * Sf + dpsi * c21_s * Ct) + (Iyy - Izz) * dpsi * Cf * Cf * Ct + Ixx * dpsi * Ct;
  C(1, 1) = (Izz - Iyy) * dphi * Cf * Sf;
  C(1, 2) = -Ixx * dpsi * St * Ct + Iyy * dpsi * Sf * Sf * St * Ct + Izz * dpsi * Cf * Cf * St * Ct;
  C(2, 0) = (Iyy - Izz) * dpsi * Ct * Ct * Sf * Cf - Ixx * dtheta * Ct;
  C(2, 1) = (Izz - Iyy) * (dtheta * Cf * Sf * St + dphi * Sf * Sf * Ct) + (Iyy - Izz) * dphi * Cf * Cf * c32_c +
            Ixx * dpsi * St * Ct - Iyy * dpsi * Sf * Sf * St * Ct - Izz * dpsi * Cf * Cf * St * Ct;
  C(2, 2) = (Iyy - Izz) * dphi * Cf * Sf * Ct * Ct - Iyy * dtheta * Sf * Sf * Ct * St -
            Izz * dtheta * Cf * Cf * Ct * St + Ixx * dtheta * Ct * St;
  return C;
}

/// d/dt(W_eta^-1) of eq. (12) as printed: its (1,3) entry has -phi_dot S_phi C_theta
/// (should be -phi_dot S_phi T_theta) and its (3,2) entry phi_dot S_phi T_theta / C_theta
/// (should be theta_dot S_phi T_theta / C_theta). The corrected matrix is
/// bodyRateToEulerRateDerivative() of rotation.h.
inline Eigen::Matrix3d printedBodyRateToEulerRateDerivative(const Eigen::Vector3d& eta, const Eigen::Vector3d& eta_dot)
{
  const double Sf = std::sin(eta.x()), Cf = std::cos(eta.x()), Ct = std::cos(eta.y()), Tt = std::tan(eta.y());
  const double dphi = eta_dot.x(), dtheta = eta_dot.y();
  Eigen::Matrix3d D;
  D << 0.0, dphi * Cf * Tt + dtheta * Sf / (Ct * Ct), -dphi * Sf * Ct + dtheta * Cf / (Ct * Ct),  //
      0.0, -dphi * Sf, -dphi * Cf,                                                                //
      0.0, dphi * Cf / Ct + dphi * Sf * Tt / Ct, -dphi * Sf / Ct + dtheta * Cf * Tt / Ct;
  return D;
}
}  // namespace luukkonen

/// The Euler-Lagrange model for the simulator's integrator; the interface of
/// NewtonEulerModel (pack, unpack and derivative are called on the instance). Valid
/// only where cos(theta) is away from 0. One instance serves one step: pack() keeps
/// the sines and cosines of the start of the step, which speeds up the stages
/// (results are the same to round-off as without the cache).
struct EulerLagrangeModel
{
  static constexpr int kSize = 12;
  using Vector = Eigen::Matrix<double, kSize, 1>;

  const Parameters& params;
  const Disturbance& disturbance;
  mutable euler_lagrange_detail::TrigCache cache = euler_lagrange_detail::TrigCache();

  /// x = [xi, xi_dot, eta, eta_dot] with eta from the quaternion (eq. 3, as
  /// eulerFromQuaternion()) and eta_dot = W_eta^-1 nu (eq. 4). Requires cos(theta) != 0.
  Vector pack(const State& s) const
  {
    cache.eta = euler_lagrange_detail::eulerAngles(s.orientation, &cache.trig);
    cache.valid = true;
    Vector x;
    x << s.position, s.velocity, cache.eta, euler_lagrange_detail::eulerRates(cache.trig, s.body_rates);
    return x;
  }

  /// Writes the kinematic part of `x` into `s`: the unit quaternion of eta (eq. 3),
  /// with the sign that keeps it in the hemisphere of the quaternion already in `s`
  /// (so that it is continuous from step to step, as with Newton-Euler), and
  /// nu = W_eta eta_dot (eq. 4).
  void unpack(const Vector& x, State* s) const
  {
    const euler_lagrange_detail::EulerTrig t = euler_lagrange_detail::eulerTrigNear(x.segment<3>(6), cache);
    Eigen::Quaterniond q = euler_lagrange_detail::quaternion(t);
    if (q.coeffs().dot(s->orientation.coeffs()) < 0.0)
      q.coeffs() = -q.coeffs();
    s->position = x.segment<3>(0);
    s->velocity = x.segment<3>(3);
    s->orientation = q;
    s->body_rates = euler_lagrange_detail::weta(t) * x.segment<3>(9);
  }

  /// dx/dt for rotor speeds w and accelerations dw/dt. With `resting`, the
  /// ground holds the body: no linear or angular acceleration (as Newton-Euler).
  Vector derivative(const Vector& x, const Eigen::Vector4d& w, const Eigen::Vector4d& w_dot, bool resting) const
  {
    return derivative(x, rotorWrench(params, w, w_dot), resting);
  }

  /// dx/dt for the rotors' wrench (rotorWrench() of the speeds and accelerations).
  Vector derivative(const Vector& x, const RotorWrench& wrench, bool resting) const
  {
    const Eigen::Vector3d eta_dot = x.segment<3>(9);
    Vector dx;
    dx.segment<3>(0) = x.segment<3>(3);
    dx.segment<3>(6) = eta_dot;
    if (resting)
    {
      dx.segment<3>(3).setZero();
      dx.segment<3>(9).setZero();
      return dx;
    }
    const euler_lagrange_detail::EulerTrig t = euler_lagrange_detail::eulerTrigNear(x.segment<3>(6), cache);
    // Third column of R (eq. 3), as in eq. (10): the thrust direction in world.
    const Eigen::Vector3d body_z(t.c_psi * t.s_theta * t.c_phi + t.s_psi * t.s_phi,
                                 t.s_psi * t.s_theta * t.c_phi - t.c_psi * t.s_phi, t.c_theta * t.c_phi);
    dx.segment<3>(3) = linearAcceleration(params, body_z, x.segment<3>(3), wrench.thrust, disturbance);  // (15), (21)
    dx.segment<3>(9) =
        euler_lagrange_detail::eulerAngularAcceleration(params, t, eta_dot, wrench, disturbance.torque_body);  // (20)
    return dx;
  }
};

}  // namespace quadcopter_sim
