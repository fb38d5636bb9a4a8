#include "quadcopter_sim/controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

#include "quadcopter_sim/rotation.h"

namespace quadcopter_sim
{
namespace
{
/// |v| that cannot overflow: the plain norm() where the squares of the components stay
/// finite (so every ordinary value is limited bit for bit as by norm()), Eigen's
/// stableNorm() (scaled by the largest component) where they overflow, e.g. for a
/// component of 1e300, whose square is infinite.
template <class Vector>
double overflowSafeNorm(const Vector& v)
{
  const double norm = v.norm();
  return std::isfinite(norm) ? norm : v.stableNorm();
}
}  // namespace

std::vector<ParameterProblem> ControllerGains::validate(double gravity) const
{
  std::vector<ParameterProblem> problems;
  // A gain must be finite; a proportional gain positive (or the loop does not
  // converge), a derivative gain positive too (an undamped PD loop oscillates).
  const std::pair<const char*, double> gains[] = {
    { "position/kp_xy", position_kp_xy },         { "position/kd_xy", position_kd_xy },
    { "position/kp_z", position_kp_z },           { "position/kd_z", position_kd_z },
    { "attitude/kp_roll_pitch", attitude_kp_rp }, { "attitude/kd_roll_pitch", attitude_kd_rp },
    { "attitude/kp_yaw", attitude_kp_yaw },       { "attitude/kd_yaw", attitude_kd_yaw },
  };
  for (const auto& gain : gains)
  {
    if (!std::isfinite(gain.second) || gain.second <= 0.0)
      problems.push_back({ gain.first, "must be a positive gain (got " + formatNumber(gain.second) + ")" });
  }
  const std::pair<const char*, double> limits[] = {
    { "limits/max_horizontal_speed", max_horizontal_speed },
    { "limits/max_vertical_speed", max_vertical_speed },
    { "limits/max_roll_pitch_rate", max_roll_pitch_rate },
    { "limits/max_yaw_rate", max_yaw_rate },
  };
  for (const auto& limit : limits)
  {
    if (!std::isfinite(limit.second) || limit.second <= 0.0)
      problems.push_back({ limit.first, "must be a positive limit (got " + formatNumber(limit.second) + ")" });
  }
  if (!(std::isfinite(max_tilt) && max_tilt > 0.0 && max_tilt < 0.5 * M_PI))
    problems.push_back({ "limits/max_tilt", "must be in (0, pi/2) rad (got " + formatNumber(max_tilt) + ")" });
  // Below -g the thrust would have to be negative; at -g the attitude is undefined.
  if (!(std::isfinite(max_vertical_acceleration) && max_vertical_acceleration > 0.0 &&
        (!std::isfinite(gravity) || max_vertical_acceleration < gravity)))
  {
    problems.push_back({ "limits/max_vertical_acceleration", "must be in (0, g = " + formatNumber(gravity) +
                                                                 ") m/s^2 (got " +
                                                                 formatNumber(max_vertical_acceleration) + ")" });
  }
  return problems;
}

Eigen::Vector4d mixSquared(const Parameters& vehicle, double thrust, const Eigen::Vector3d& torque)
{
  // Solve eqs. (7)-(8) for w_i^2:
  //   T = k (w1^2 + w2^2 + w3^2 + w4^2)
  //   tau_phi = l k (w4^2 - w2^2),  tau_theta = l k (w3^2 - w1^2)
  //   tau_psi = b (-w1^2 + w2^2 - w3^2 + w4^2)
  const double k = vehicle.thrust_coefficient;
  const double b = vehicle.torque_coefficient;
  const double l = vehicle.arm_length;
  const double collective = thrust / (4.0 * k);
  const double roll = torque.x() / (2.0 * k * l);
  const double pitch = torque.y() / (2.0 * k * l);
  const double yaw = torque.z() / (4.0 * b);
  return Eigen::Vector4d(collective - pitch - yaw,  // rotor 1 (+x)
                         collective - roll + yaw,   // rotor 2 (-y)
                         collective + pitch - yaw,  // rotor 3 (-x)
                         collective + roll + yaw);  // rotor 4 (+y)
}

void unmixSquared(const Parameters& vehicle, const Eigen::Vector4d& w2, double* thrust, Eigen::Vector3d* torque)
{
  const double k = vehicle.thrust_coefficient;
  const double l = vehicle.arm_length;
  *thrust = k * w2.sum();                                                       // eq. (7)
  torque->x() = l * k * (w2[3] - w2[1]);                                        // eq. (8)
  torque->y() = l * k * (w2[2] - w2[0]);                                        // eq. (8)
  torque->z() = vehicle.torque_coefficient * (-w2[0] + w2[1] - w2[2] + w2[3]);  // eq. (8) with the spin signs
}

double maxThrust(const Parameters& vehicle)
{
  return 4.0 * vehicle.thrust_coefficient * vehicle.max_rotor_speed * vehicle.max_rotor_speed;  // eq. (7)
}

Eigen::Vector3d rotationVector(const Eigen::Quaterniond& q)
{
  // q = (cos(a/2), sin(a/2) n): the rotation by a about n. q and -q are the same
  // rotation; the one with w >= 0 has a in [0, pi], the short way.
  const double sign = q.w() < 0.0 ? -1.0 : 1.0;
  const Eigen::Vector3d v = sign * q.vec();
  const double sin_half = v.norm();
  if (sin_half < 1e-12)
    return 2.0 * v;  // a -> 0: a n = 2 sin(a/2) n to first order
  const double angle = 2.0 * std::atan2(sin_half, sign * q.w());
  return (angle / sin_half) * v;
}

double wrapAngle(double angle)
{
  double wrapped = std::remainder(angle, 2.0 * M_PI);  // in [-pi, pi]
  if (wrapped <= -M_PI)
    wrapped += 2.0 * M_PI;
  return wrapped;
}

Controller::Controller(const Parameters& vehicle, const ControllerGains& gains) : vehicle_(vehicle), gains_(gains)
{
  std::vector<ParameterProblem> problems = vehicle.validate();
  for (const ParameterProblem& problem : gains.validate(vehicle.gravity))
    problems.push_back(problem);
  if (!problems.empty())
    throw std::invalid_argument("invalid controller parameters:\n" + formatProblems(problems));
}

Eigen::Vector3d Controller::limitVelocity(const Eigen::Vector3d& velocity, bool* clamped) const
{
  Eigen::Vector3d v = velocity;
  bool limited = false;
  const double horizontal = overflowSafeNorm(v.head<2>());
  if (horizontal > gains_.max_horizontal_speed)
  {
    v.head<2>() *= gains_.max_horizontal_speed / horizontal;  // keep the direction
    limited = true;
  }
  if (std::abs(v.z()) > gains_.max_vertical_speed)
  {
    v.z() = std::copysign(gains_.max_vertical_speed, v.z());
    limited = true;
  }
  if (clamped != nullptr)
    *clamped = limited;
  return v;
}

Eigen::Vector3d Controller::limitRates(const Eigen::Vector3d& body_rates, bool* clamped) const
{
  const Eigen::Vector3d limit(gains_.max_roll_pitch_rate, gains_.max_roll_pitch_rate, gains_.max_yaw_rate);
  const Eigen::Vector3d limited = body_rates.cwiseMax(-limit).cwiseMin(limit);
  if (clamped != nullptr)
    *clamped = limited != body_rates;
  return limited;
}

Eigen::Vector3d Controller::velocityFromPosition(const State& state, const Setpoint& setpoint) const
{
  // The position loop of the cascade: a P law whose gain is kp / kd of the pair, so
  // that with the velocity loop (gain kd) below it a = kd (kp/kd e - v) = kp e - kd v,
  // the PD law of a critically damped second-order system at the default gains.
  const Eigen::Vector3d error = setpoint.position - state.position;
  const Eigen::Vector3d v(gains_.positionLoopGainXy() * error.x(), gains_.positionLoopGainXy() * error.y(),
                          gains_.positionLoopGainZ() * error.z());
  return limitVelocity(v + setpoint.velocity);
}

AttitudeSetpoint Controller::attitudeFromVelocity(const State& state, const VelocitySetpoint& target,
                                                  ControlOutput* out) const
{
  const ControllerGains& k = gains_;
  const double g = vehicle_.gravity;

  // 1. Velocity loop (P), plus the linear drag of eq. (21) the vehicle will feel at
  //    its present velocity, so that d(v)/dt = K_v (v_d - v) for the model (without
  //    it a steady velocity would fall short of v_d by the factor K_v / (K_v + A/m)).
  const Eigen::Vector3d velocity_error = target.velocity - state.velocity;
  Eigen::Vector3d a(k.position_kd_xy * velocity_error.x(), k.position_kd_xy * velocity_error.y(),
                    k.position_kd_z * velocity_error.z());
  a += vehicle_.linear_drag.cwiseProduct(state.velocity) / vehicle_.mass;
  a.z() = std::clamp(a.z(), -k.max_vertical_acceleration, k.max_vertical_acceleration);
  // Limit the horizontal part so the thrust vector tilts at most max_tilt.
  const double max_horizontal = (g + a.z()) * std::tan(k.max_tilt);
  const double horizontal = std::hypot(a.x(), a.y());
  if (horizontal > max_horizontal)
  {
    a.x() *= max_horizontal / horizontal;
    a.y() *= max_horizontal / horizontal;
  }
  out->desired_acceleration = a;

  // 2. Attitude that points the thrust along a + g e_z, by inverting eq. (10) for
  //    roll and pitch at the commanded yaw. In axes turned by psi_d about z:
  //      a_forward = (T/m) S_theta C_phi,  a_left = -(T/m) S_phi,  a_z + g = (T/m) C_theta C_phi.
  const double yaw = target.yaw;
  const double a_forward = std::cos(yaw) * a.x() + std::sin(yaw) * a.y();
  const double a_left = -std::sin(yaw) * a.x() + std::cos(yaw) * a.y();
  const double specific_thrust = std::sqrt(a_forward * a_forward + a_left * a_left + (a.z() + g) * (a.z() + g));
  out->desired_rpy = Eigen::Vector3d(std::asin(std::clamp(-a_left / specific_thrust, -1.0, 1.0)),
                                     std::atan2(a_forward, a.z() + g), yaw);

  // 3. Thrust as in the paper's PD control: T = m (g + a_z) / (C_phi C_theta) with the
  //    measured attitude, so the vertical acceleration is the desired one also while
  //    the attitude is still turning. C_phi C_theta is R(3,3) of eq. (3); it is floored
  //    so a large tilt cannot ask for an unbounded thrust.
  const double cos_tilt = (state.orientation * Eigen::Vector3d::UnitZ()).z();
  AttitudeSetpoint attitude;
  attitude.thrust = vehicle_.mass * (g + a.z()) / std::max(cos_tilt, std::cos(k.max_tilt));
  attitude.orientation = quaternionFromEuler(out->desired_rpy);
  // The yaw-rate feedforward as body rates: nu = W_eta (0, 0, d(psi)/dt), eq. (4).
  attitude.body_rates = eulerRateToBodyRate(out->desired_rpy) * Eigen::Vector3d(0.0, 0.0, target.yaw_rate);
  out->desired_orientation = attitude.orientation;
  out->thrust = attitude.thrust;
  return attitude;
}

Eigen::Vector3d Controller::ratesFromAttitude(const State& state, const AttitudeSetpoint& target) const
{
  // The attitude error as a rotation of the body frame: q_e = q^-1 q_d, so that its
  // rotation vector is in body axes; a P law on it, each axis at the attitude loop
  // gain kp/kd of its pair. For a single-axis error this is the paper's PD law
  // factored (the rate loop below it has gain kd).
  const Eigen::Quaterniond error = state.orientation.conjugate() * target.orientation;
  return limitRates(gains_.attitudeLoopGain().cwiseProduct(rotationVector(error)) + target.body_rates);
}

Eigen::Vector3d Controller::torqueFromRates(const State& state, const Eigen::Vector3d& body_rates) const
{
  // Eq. (11): I d(nu)/dt = -nu x (I nu) - I_r (nu x e_z) w_Gamma + tau. Asking for
  // d(nu)/dt = K_rate (nu_d - nu) gives tau. w_Gamma = w1 - w2 + w3 - w4 is taken
  // from the state's rotor speeds (zero where they are not known).
  const Eigen::Vector3d& I = vehicle_.inertia;
  const Eigen::Vector3d& nu = state.body_rates;
  const Eigen::Vector4d& w = state.rotor_speeds;
  const double w_gamma = w[0] - w[1] + w[2] - w[3];
  const Eigen::Vector3d wanted = gains_.rateLoopGain().cwiseProduct(body_rates - nu);
  return I.cwiseProduct(wanted) + nu.cross(I.cwiseProduct(nu)) +
         vehicle_.gyro_rotor_inertia * nu.cross(Eigen::Vector3d::UnitZ()) * w_gamma;
}

ControlOutput Controller::mix(double thrust, const Eigen::Vector3d& torque) const
{
  ControlOutput out;
  out.thrust = thrust;
  out.torque = torque;
  // Yaw has the least authority (b << l k) and the lowest priority: its torque may
  // move each w_i^2 by at most half the collective T / (4 k), so a large heading
  // step cannot stop two rotors and take away the thrust and the roll/pitch torque.
  const double max_yaw_torque =
      0.5 * vehicle_.torque_coefficient * std::max(out.thrust, 0.0) / vehicle_.thrust_coefficient;
  out.torque.z() = std::clamp(out.torque.z(), -max_yaw_torque, max_yaw_torque);

  // The mixer: the inverse of eqs. (7)-(8), then the rotor limits.
  const Eigen::Vector4d squared = mixSquared(vehicle_, out.thrust, out.torque);
  const double max_speed = vehicle_.max_rotor_speed;
  for (int i = 0; i < 4; ++i)
  {
    const double speed = std::sqrt(std::max(squared[i], 0.0));
    out.saturated = out.saturated || squared[i] < 0.0 || speed > max_speed;
    out.rotor_speeds[i] = std::min(speed, max_speed);
  }
  return out;
}

ControlOutput Controller::compute(const State& state, const RateSetpoint& target) const
{
  const Eigen::Vector3d rates = limitRates(target.body_rates);
  ControlOutput out = mix(target.thrust, torqueFromRates(state, rates));
  out.desired_body_rates = rates;
  return out;
}

ControlOutput Controller::compute(const State& state, const AttitudeSetpoint& target) const
{
  RateSetpoint rates;
  rates.body_rates = ratesFromAttitude(state, target);
  rates.thrust = target.thrust;
  ControlOutput out = compute(state, rates);
  out.desired_orientation = target.orientation;
  out.desired_rpy = eulerFromQuaternion(target.orientation);
  return out;
}

ControlOutput Controller::compute(const State& state, const VelocitySetpoint& target) const
{
  ControlOutput above;
  VelocitySetpoint limited = target;
  limited.velocity = limitVelocity(target.velocity);
  const AttitudeSetpoint attitude = attitudeFromVelocity(state, limited, &above);
  ControlOutput out = compute(state, attitude);
  out.desired_velocity = limited.velocity;
  out.desired_acceleration = above.desired_acceleration;
  out.desired_rpy = above.desired_rpy;  // as computed (yaw not wrapped by a round trip)
  return out;
}

ControlOutput Controller::compute(const State& state, const Setpoint& setpoint) const
{
  VelocitySetpoint velocity;
  velocity.velocity = velocityFromPosition(state, setpoint);
  velocity.yaw = setpoint.yaw;
  return compute(state, velocity);
}

}  // namespace quadcopter_sim
