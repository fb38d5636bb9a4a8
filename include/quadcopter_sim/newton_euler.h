// Newton-Euler model (eqs. 9-11, 21) on the state x = [xi, d(xi)/dt, q, nu]:
// position and velocity in world, the attitude quaternion (Eigen's x, y, z, w
// order) and the body rates. No Euler angles, so no singularity.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadcopter_sim/dynamics.h"
#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
struct NewtonEulerModel
{
  static constexpr int kSize = 13;
  using Vector = Eigen::Matrix<double, kSize, 1>;

  const Parameters& params;
  const Disturbance& disturbance;

  static Vector pack(const State& s)
  {
    Vector x;
    x.segment<3>(0) = s.position;  // segment by segment: the comma initialiser costs a loop
    x.segment<3>(3) = s.velocity;
    x.segment<4>(6) = s.orientation.coeffs();
    x.segment<3>(10) = s.body_rates;
    return x;
  }

  /// Writes the kinematic part of `x` into `s`, normalising the quaternion
  /// (exactly, not to first order).
  static void unpack(const Vector& x, State* s)
  {
    s->position = x.segment<3>(0);
    s->velocity = x.segment<3>(3);
    s->orientation.coeffs() = x.segment<4>(6);
    s->orientation.normalize();
    s->body_rates = x.segment<3>(10);
  }

  /// The terms of eqs. (10), (11) and (21) that do not depend on the state, for one
  /// rotor wrench: made once per distinct wrench of a step (forces()), not at every RK4
  /// stage, and with the divisions by m and by the principal moments of inertia replaced
  /// by multiplications with the reciprocals of Coefficients.
  struct Forces
  {
    double thrust_over_mass = 0.0;                                    ///< T / m, eq. (10) [m/s^2]
    Eigen::Vector3d drag_over_mass = Eigen::Vector3d::Zero();         ///< A / m, eq. (21) [1/s]
    Eigen::Vector3d constant_acceleration = Eigen::Vector3d::Zero();  ///< (A v_wind + F_ext) / m - g e_z [m/s^2]
    /// ((I_yy - I_zz) / I_xx, (I_zz - I_xx) / I_yy, (I_xx - I_yy) / I_zz): -nu x (I nu) of
    /// eq. (11) divided by I is (c_x q r, c_y r p, c_z p q) [1].
    Eigen::Vector3d euler_coefficients = Eigen::Vector3d::Zero();
    Eigen::Vector3d torque_over_inertia = Eigen::Vector3d::Zero();  ///< (tau_B + tau_ext) / I per axis [rad/s^2]
    double gyro_over_ixx = 0.0;  ///< I_r omega_Gamma / I_xx, gyroscopic term of eq. (11) [1/s]
    double gyro_over_iyy = 0.0;  ///< I_r omega_Gamma / I_yy [1/s]
  };

  /// The factors of Forces that depend on the parameters only (the divisions).
  struct Coefficients
  {
    explicit Coefficients(const Parameters& p)
      : inverse_mass(1.0 / p.mass)
      , inverse_inertia(p.inertia.cwiseInverse())
      , drag_over_mass(inverse_mass * p.linear_drag)
      , euler_coefficients(
            Eigen::Vector3d(p.inertia.y() - p.inertia.z(), p.inertia.z() - p.inertia.x(), p.inertia.x() - p.inertia.y())
                .cwiseProduct(inverse_inertia))
    {
    }
    double inverse_mass;                 ///< 1 / m
    Eigen::Vector3d inverse_inertia;     ///< 1 / I per axis
    Eigen::Vector3d drag_over_mass;      ///< A / m
    Eigen::Vector3d euler_coefficients;  ///< as Forces::euler_coefficients
  };

  /// Coefficients(params), made once by the owner of the parameters (the simulator
  /// keeps them); null: forces() makes them itself.
  const Coefficients* coefficients = nullptr;

  EIGEN_ALWAYS_INLINE Forces forces(const RotorWrench& wrench) const
  {
    return coefficients != nullptr ? forces(wrench, *coefficients) : forces(wrench, Coefficients(params));
  }

  EIGEN_ALWAYS_INLINE Forces forces(const RotorWrench& wrench, const Coefficients& c) const
  {
    Forces f;
    f.thrust_over_mass = wrench.thrust * c.inverse_mass;
    f.drag_over_mass = c.drag_over_mass;
    // -A (v - v_wind) / m + F_ext / m - g e_z = -(A / m) v + [this], eqs. (10), (21)
    f.constant_acceleration =
        c.drag_over_mass.cwiseProduct(disturbance.wind_velocity) + c.inverse_mass * disturbance.force_world;
    f.constant_acceleration.z() -= params.gravity;
    f.euler_coefficients = c.euler_coefficients;
    f.torque_over_inertia = (wrench.torque + disturbance.torque_body).cwiseProduct(c.inverse_inertia);
    const double gyro = params.gyro_rotor_inertia * wrench.net_spin;
    f.gyro_over_ixx = gyro * c.inverse_inertia.x();
    f.gyro_over_iyy = gyro * c.inverse_inertia.y();
    return f;
  }

  /// The time derivatives of the velocity, the attitude and the body rates at one
  /// state; the position enters no force. With `resting`, the ground holds the body:
  /// no linear or angular acceleration (see docs/model.md). `q` are Eigen's
  /// quaternion coefficients (x, y, z, w), not necessarily of unit norm (RK4 stages).
  /// The one implementation of the model's equations: derivative() and rk4Step() use it.
  EIGEN_ALWAYS_INLINE static void rates(const Forces& f, const Eigen::Vector3d& v, const Eigen::Vector4d& q,
                                        const Eigen::Vector3d& nu, bool resting, Eigen::Vector3d* v_dot,
                                        Eigen::Vector4d* q_dot, Eigen::Vector3d* nu_dot)
  {
    const double qx = q[0], qy = q[1], qz = q[2], qw = q[3];
    const double p = nu.x(), r_q = nu.y(), r = nu.z();  // (p, q, r) of eq. (2); r_q is "q"
    if (resting)
    {
      v_dot->setZero();
      nu_dot->setZero();
    }
    else
    {
      // Third column of R (eq. 3) from the quaternion: the thrust direction in world.
      const Eigen::Vector3d body_z(2.0 * (qx * qz + qw * qy), 2.0 * (qy * qz - qw * qx),
                                   1.0 - 2.0 * (qx * qx + qy * qy));
      // eq. (10) with the drag of eq. (21): (T / m) R e_z - (A / m)(v - v_wind) + F_ext / m - g e_z.
      *v_dot = f.thrust_over_mass * body_z - f.drag_over_mass.cwiseProduct(v) + f.constant_acceleration;
      // eq. (11), I dnu/dt = -nu x (I nu) - I_r (nu x e_z) omega_Gamma + tau, per axis
      // (Euler's equations; nu x e_z = (q, -p, 0)), divided by the diagonal I.
      *nu_dot =
          Eigen::Vector3d(f.euler_coefficients.x() * r_q * r - f.gyro_over_ixx * r_q,
                          f.euler_coefficients.y() * r * p + f.gyro_over_iyy * p, f.euler_coefficients.z() * p * r_q) +
          f.torque_over_inertia;
    }
    // Attitude kinematics dq/dt = q (x) (0, nu) / 2, the quaternion form of d(R)/dt = R [nu]x.
    *q_dot = Eigen::Vector4d(0.5 * (qw * p + qy * r - qz * r_q), 0.5 * (qw * r_q + qz * p - qx * r),
                             0.5 * (qw * r + qx * r_q - qy * p), -0.5 * (qx * p + qy * r_q + qz * r));
  }

  /// dx/dt for rotor speeds w and accelerations dw/dt. With `resting`, the
  /// ground holds the body: no linear or angular acceleration (see docs/model.md).
  Vector derivative(const Vector& x, const Eigen::Vector4d& w, const Eigen::Vector4d& w_dot, bool resting) const
  {
    return derivative(x, rotorWrench(params, w, w_dot), resting);
  }

  /// dx/dt for the rotors' wrench (rotorWrench() of the speeds and accelerations).
  Vector derivative(const Vector& x, const RotorWrench& wrench, bool resting) const
  {
    Eigen::Vector3d v_dot, nu_dot;
    Eigen::Vector4d q_dot;
    rates(forces(wrench), x.segment<3>(3), x.segment<4>(6), x.segment<3>(10), resting, &v_dot, &q_dot, &nu_dot);
    Vector dx;
    dx.segment<3>(0) = x.segment<3>(3);
    dx.segment<3>(3) = v_dot;
    dx.segment<4>(6) = q_dot;
    dx.segment<3>(10) = nu_dot;
    return dx;
  }

  /// One classical RK4 step of length h from `start`, with the forces of the stage
  /// times t, t + h/2 and t + h. Writes the position, velocity, attitude (not yet
  /// normalised) and body rates of `next`. The same arithmetic as RK4 on the 13-vector
  /// x = pack() with derivative(), written out because the position enters no force:
  /// the stages need only v, q and nu, so their position entries are never formed, and
  /// the position's slope at each stage is that stage's velocity.
  void rk4Step(const State& start, double h, const Forces& f0, const Forces& f_half, const Forces& f_full, bool resting,
               State* next) const
  {
    const Eigen::Vector3d& v1 = start.velocity;
    const Eigen::Vector4d& q1 = start.orientation.coeffs();
    const Eigen::Vector3d& nu1 = start.body_rates;
    Eigen::Vector3d a1, a2, a3, a4, b1, b2, b3, b4;  // dv/dt and dnu/dt of the stages
    Eigen::Vector4d d1, d2, d3, d4;                  // dq/dt of the stages
    rates(f0, v1, q1, nu1, resting, &a1, &d1, &b1);
    const Eigen::Vector3d v2 = v1 + (0.5 * h) * a1;
    rates(f_half, v2, q1 + (0.5 * h) * d1, nu1 + (0.5 * h) * b1, resting, &a2, &d2, &b2);
    const Eigen::Vector3d v3 = v1 + (0.5 * h) * a2;
    rates(f_half, v3, q1 + (0.5 * h) * d2, nu1 + (0.5 * h) * b2, resting, &a3, &d3, &b3);
    const Eigen::Vector3d v4 = v1 + h * a3;
    rates(f_full, v4, q1 + h * d3, nu1 + h * b3, resting, &a4, &d4, &b4);
    const double h6 = h / 6.0;
    next->position = start.position + h6 * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
    next->velocity = v1 + h6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    next->orientation.coeffs() = q1 + h6 * (d1 + 2.0 * d2 + 2.0 * d3 + d4);
    next->body_rates = nu1 + h6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
  }
};

}  // namespace quadcopter_sim
