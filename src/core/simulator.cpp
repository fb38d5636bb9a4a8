#include "quadcopter_sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "quadcopter_sim/dynamics.h"
#include "quadcopter_sim/euler_lagrange.h"
#include "quadcopter_sim/newton_euler.h"

namespace quadcopter_sim
{
namespace
{
/// Largest step the simulator accepts [s]: beyond this RK4 on the default
/// vehicle is no longer a simulation of it.
constexpr double kMaxTimeStep = 0.1;

/// The Euler-Lagrange model takes a step only if no Euler angle moves by more than
/// this fraction of cos(theta), the distance to the singularity (see
/// stepEulerLagrange()). 0.1 keeps it within ~1e-6 of Newton-Euler through
/// theta = 90 deg, at 1 ms and 10 ms steps (test_euler_lagrange.cpp), and never
/// triggers in ordinary flight away from the singularity.
constexpr double kEulerLagrangeStepFraction = 0.1;

const Parameters& validated(const Parameters& params, const SimulatorOptions& options)
{
  std::vector<ParameterProblem> problems = params.validate();
  if (!std::isfinite(options.time_step) || options.time_step <= 0.0 || options.time_step > kMaxTimeStep)
  {
    problems.push_back({ "physics_rate", "the time step 1/physics_rate must be in (0, " + std::to_string(kMaxTimeStep) +
                                             "] s (got " + std::to_string(options.time_step) + " s)" });
  }
  if (!problems.empty())
    throw std::invalid_argument("invalid quadcopter parameters:\n" + formatProblems(problems));
  return params;
}
}  // namespace

Simulator::Simulator(const Parameters& params, const SimulatorOptions& options)
  : params_(validated(params, options))
  , options_(options)
  , motor_(params.motor_time_constant, params.max_rotor_speed, options.time_step)
  , newton_euler_coefficients_(params_)
  , stepping_(nominalStepping(options.model))
{
  state_.position.z() = params_.ground_enabled ? params_.ground_height : 0.0;
}

CommandStatus Simulator::setCommand(const Eigen::Vector4d& rotor_speeds)
{
  if (!rotor_speeds.allFinite() || (rotor_speeds.array() < 0.0).any())
    return CommandStatus::kRejected;
  command_ = motor_.saturate(rotor_speeds);
  ideal_forces_valid_ = false;
  return command_ == rotor_speeds ? CommandStatus::kAccepted : CommandStatus::kClamped;
}

bool Simulator::setDisturbance(const Disturbance& disturbance)
{
  if (!disturbance.wind_velocity.allFinite() || !disturbance.force_world.allFinite() ||
      !disturbance.torque_body.allFinite())
    return false;
  disturbance_ = disturbance;
  ideal_forces_valid_ = false;
  return true;
}

bool Simulator::setState(const State& state)
{
  if (!state.position.allFinite() || !state.velocity.allFinite() || !state.orientation.coeffs().allFinite() ||
      !state.body_rates.allFinite() || !state.rotor_speeds.allFinite() ||
      std::abs(state.orientation.norm() - 1.0) > 1e-6)
    return false;
  state_ = state;
  state_.orientation.normalize();
  state_.rotor_speeds = motor_.saturate(state.rotor_speeds);
  if (rotor_faults_active_ && faulted_.any_stuck)
  {
    // A stuck rotor keeps its stuck speed whatever the state says (see the header).
    for (int i = 0; i < 4; ++i)
      if (faulted_.stuck[i])
        state_.rotor_speeds[i] = faulted_.stuck_speed[i];
  }
  return true;
}

template <bool kRotorFaults>
bool Simulator::groundHolds() const
{
  // The ground holds the body while the thrust (plus any external force) cannot
  // lift it: the vertical acceleration of the free body would point down.
  // The rotor speeds that the next step starts with (the command, for ideal motors).
  RotorWrench wrench;
  if constexpr (kRotorFaults)
  {
    wrench = faultedWrench(0, state_.rotor_speeds);  // only its thrust is used
  }
  else
  {
    const Eigen::Vector4d w = motor_.speedAt(0, state_.rotor_speeds, command_);
    wrench = rotorWrench(params_, w, Eigen::Vector4d::Zero());
  }
  const Eigen::Vector3d free_acceleration = quadcopter_sim::linearAcceleration(
      params_, state_.orientation * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero(), wrench.thrust, disturbance_);
  return free_acceleration.z() <= 0.0;
}

template bool Simulator::groundHolds<false>() const;
template bool Simulator::groundHolds<true>() const;

template <bool kRotorFaults>
Eigen::Vector3d Simulator::linearAccelerationOf() const
{
  if (restingOf<kRotorFaults>())
    return Eigen::Vector3d::Zero();
  if constexpr (kRotorFaults)
  {
    return quadcopter_sim::linearAcceleration(params_, state_.orientation * Eigen::Vector3d::UnitZ(),
                                              state_.velocity, faultedWrench(0, state_.rotor_speeds).thrust,
                                              disturbance_);
  }
  else
  {
    const Eigen::Vector4d w = motor_.speedAt(0, state_.rotor_speeds, command_);
    const RotorWrench wrench = rotorWrench(params_, w, motor_.acceleration(w, command_));
    return quadcopter_sim::linearAcceleration(params_, state_.orientation * Eigen::Vector3d::UnitZ(), state_.velocity,
                                              wrench.thrust, disturbance_);
  }
}

template <bool kRotorFaults>
Eigen::Vector3d Simulator::angularAccelerationOf() const
{
  if (restingOf<kRotorFaults>())
    return Eigen::Vector3d::Zero();
  if constexpr (kRotorFaults)
  {
    return bodyAngularAcceleration(params_, state_.body_rates, faultedWrench(0, state_.rotor_speeds),
                                   disturbance_.torque_body);
  }
  else
  {
    const Eigen::Vector4d w = motor_.speedAt(0, state_.rotor_speeds, command_);
    const RotorWrench wrench = rotorWrench(params_, w, motor_.acceleration(w, command_));
    return bodyAngularAcceleration(params_, state_.body_rates, wrench, disturbance_.torque_body);
  }
}

template <bool kRotorFaults>
Eigen::Vector3d Simulator::specificForceOf() const
{
  return quadcopter_sim::specificForce(params_, state_.orientation, linearAccelerationOf<kRotorFaults>());
}

template Eigen::Vector3d Simulator::linearAccelerationOf<false>() const;
template Eigen::Vector3d Simulator::linearAccelerationOf<true>() const;
template Eigen::Vector3d Simulator::angularAccelerationOf<false>() const;
template Eigen::Vector3d Simulator::angularAccelerationOf<true>() const;
template Eigen::Vector3d Simulator::specificForceOf<false>() const;
template Eigen::Vector3d Simulator::specificForceOf<true>() const;

namespace
{
/// Classical RK4 on the model's vector x (the Euler-Lagrange model), with the rotors'
/// wrench f0 at the start, f_half at the midpoint and f_full at the end of the step.
/// `ideal_forces` (used by the Newton-Euler overload only) is non-null with ideal
/// motors, where the three wrenches are the same.
template <class Model>
void rk4Step(const Model& model, const State& start, double h, const RotorWrench& f0, const RotorWrench& f_half,
             const RotorWrench& f_full, const NewtonEulerModel::Forces* /*ideal_forces*/, bool rest, State* next)
{
  using Vector = typename Model::Vector;
  const Vector x0 = model.pack(start);
  const Vector k1 = model.derivative(x0, f0, rest);
  const Vector k2 = model.derivative(x0 + (0.5 * h) * k1, f_half, rest);
  const Vector k3 = model.derivative(x0 + (0.5 * h) * k2, f_half, rest);
  const Vector k4 = model.derivative(x0 + h * k3, f_full, rest);
  model.unpack(x0 + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4), next);
}

/// The same for Newton-Euler, by its written-out step, with the stage forces of
/// `ideal_forces` (kept by the simulator while the command and the disturbance stay the
/// same) or made once per distinct wrench. Always inlined: with two callers (the nominal
/// and the faulted step) GCC would otherwise keep it out of line, at a cost to the
/// nominal step.
EIGEN_ALWAYS_INLINE void rk4Step(const NewtonEulerModel& model, const State& start, double h, const RotorWrench& f0,
             const RotorWrench& f_half, const RotorWrench& f_full, const NewtonEulerModel::Forces* ideal_forces,
             bool rest, State* next)
{
  if (ideal_forces != nullptr)
  {
    model.rk4Step(start, h, *ideal_forces, *ideal_forces, *ideal_forces, rest, next);
  }
  else
  {
    const NewtonEulerModel::Forces forces0 = model.forces(f0);
    const NewtonEulerModel::Forces forces_half = model.forces(f_half);
    const NewtonEulerModel::Forces forces_full = model.forces(f_full);
    model.rk4Step(start, h, forces0, forces_half, forces_full, rest, next);
  }
  // Normalise the quaternion exactly (as NewtonEulerModel::unpack()). A squared norm
  // that is zero, subnormal, infinite or NaN leaves a non-finite or non-unit quaternion
  // for the validity check of the caller, which then discards the step.
  Eigen::Vector4d& q = next->orientation.coeffs();
  const double norm2 = q.squaredNorm();
  if (norm2 >= std::numeric_limits<double>::min() && norm2 <= std::numeric_limits<double>::max())
    q *= 1.0 / std::sqrt(norm2);
  else
    q.setConstant(std::numeric_limits<double>::quiet_NaN());
}
}  // namespace

template <class Model, bool kFaulted>
void Simulator::integrate(const Model& model)
{
  const double h = options_.time_step;
  const bool rest = restingOf<kFaulted>();
  State held;  // only used when resting (no copy of the state otherwise)
  if (rest)
  {
    // Held by the ground: no sliding, no spinning, no sinking.
    held = state_;
    held.velocity.setZero();
    held.body_rates.setZero();
  }
  const State& start = rest ? held : state_;
  const Eigen::Vector4d& c = command_;
  State next = start;
  if constexpr (kFaulted)
  {
    // A rotor has a fault (setRotorFaults()): the faulted speeds and wrench.
    integrateFaulted(model, start, rest, &next);
  }
  else if (options_.integrator == IntegratorType::kRk4)
  {
    // Classical RK4; the rotor speeds follow the exact solution of the motor lag at
    // each stage's time (0, h/2, h/2, h), so the lag is integrated exactly.
    if (motor_.timeConstant() <= 0.0)
    {
      // Ideal motors: the speeds are the command at every stage, so one wrench serves
      // all four stages, and it stays the same from step to step until the command or
      // the disturbance changes (setCommand() and setDisturbance() clear the cache).
      if (!ideal_forces_valid_)
      {
        ideal_wrench_ = rotorWrench(params_, c, Eigen::Vector4d::Zero());
        ideal_forces_ = NewtonEulerModel { params_, disturbance_, &newton_euler_coefficients_ }.forces(ideal_wrench_);
        ideal_forces_valid_ = true;
      }
      rk4Step(model, start, h, ideal_wrench_, ideal_wrench_, ideal_wrench_, &ideal_forces_, rest, &next);
    }
    else
    {
      // The rotors' wrench of each distinct stage time.
      const Eigen::Vector4d w0 = motor_.speedAt(0, start.rotor_speeds, c);
      const Eigen::Vector4d w_half = motor_.speedAt(1, start.rotor_speeds, c);
      const Eigen::Vector4d w_full = motor_.speedAt(2, start.rotor_speeds, c);
      const RotorWrench f0 = rotorWrench(params_, w0, motor_.acceleration(w0, c));
      const RotorWrench f_half = rotorWrench(params_, w_half, motor_.acceleration(w_half, c));
      const RotorWrench f_full = rotorWrench(params_, w_full, motor_.acceleration(w_full, c));
      rk4Step(model, start, h, f0, f_half, f_full, nullptr, rest, &next);
    }
  }
  else
  {
    using Vector = typename Model::Vector;
    const Vector x0 = model.pack(start);
    const Eigen::Vector4d w0 = motor_.speedAt(0, start.rotor_speeds, c);
    model.unpack(x0 + h * model.derivative(x0, w0, motor_.acceleration(w0, c), rest), &next);
  }
  if constexpr (!kFaulted)
    next.rotor_speeds = motor_.speedAt(2, start.rotor_speeds, c);

  if (params_.ground_enabled && next.position.z() < params_.ground_height)
  {
    // Contact: project back onto the plane; a downward velocity is removed entirely
    // (inelastic impact with sticking friction), so the body comes to rest and never
    // tunnels, however fast it falls.
    next.position.z() = params_.ground_height;
    if (next.velocity.z() < 0.0)
    {
      next.velocity.setZero();
      next.body_rates.setZero();
    }
  }

  if (!next.isValid())
  {
    ++numerical_failures_;  // keep the last finite state rather than publish NaN
    return;
  }
  state_ = next;
}

// Out of line: integrate<Model, true>() only, which step() reaches through
// stepFaulted().
template <class Model>
__attribute__((noinline)) void Simulator::integrateFaulted(const Model& model, const State& start, bool rest, State* next) const
{
  const double h = options_.time_step;
  const Eigen::Vector4d& s = start.rotor_speeds;
  const RotorWrench f0 = faultedWrench(0, s);
  if (options_.integrator == IntegratorType::kRk4)
  {
    if (faulted_.constant_speeds)
    {
      // Every rotor ideal or stuck: the speeds are the same at every stage, so one
      // wrench (and, for Newton-Euler, one set of forces) serves the four stages.
      if constexpr (std::is_same_v<Model, NewtonEulerModel>)
      {
        const NewtonEulerModel::Forces forces = model.forces(f0);
        rk4Step(model, start, h, f0, f0, f0, &forces, rest, next);
      }
      else
      {
        rk4Step(model, start, h, f0, f0, f0, nullptr, rest, next);
      }
    }
    else
    {
      // The rotors' wrench at each distinct stage time (0, h/2, h), the lag of each
      // lagging rotor solved exactly.
      rk4Step(model, start, h, f0, faultedWrench(1, s), faultedWrench(2, s), nullptr, rest, next);
    }
  }
  else
  {
    using Vector = typename Model::Vector;
    const Vector x0 = model.pack(start);
    model.unpack(x0 + h * model.derivative(x0, f0, rest), next);
  }
  Eigen::Vector4d unused;
  next->rotor_speeds = faultedSpeeds(2, s, &unused);
}

Eigen::Vector4d Simulator::faultedSpeeds(int stage, const Eigen::Vector4d& speed, Eigen::Vector4d* acceleration) const
{
  // An off rotor is commanded 0 (command() keeps what was commanded); 1 * c = c exactly.
  const Eigen::Vector4d c = command_.cwiseProduct(faulted_.command_gain);
  Eigen::Vector4d w = faulted_.motors.speedAt(stage, speed, c);
  *acceleration = faulted_.motors.acceleration(w, c);
  if (faulted_.any_stuck)
  {
    // A stuck rotor turns at its stuck speed whatever the command and the motor model.
    for (int i = 0; i < 4; ++i)
    {
      if (faulted_.stuck[i])
      {
        w[i] = faulted_.stuck_speed[i];
        (*acceleration)[i] = 0.0;
      }
    }
  }
  return w;
}

RotorWrench Simulator::faultedWrench(int stage, const Eigen::Vector4d& speed) const
{
  Eigen::Vector4d w_dot;
  const Eigen::Vector4d w = faultedSpeeds(stage, speed, &w_dot);
  return rotorWrench(params_, w, w_dot, faulted_.efficiency);  // eqs. (6)-(8), k_i = eta_i k, b_i = eta_i b
}

void Simulator::setRotorFaults(const RotorFaults& faults)
{
  rotor_faults_ = faults;
  rotor_faults_active_ = faults.any();
  stepping_ = rotor_faults_active_ ? Stepping::kFaulted : nominalStepping(options_.model);
  faulted_ = FaultedRotors();
  if (!rotor_faults_active_)
    return;  // the nominal path from the next step on: nothing of faulted_ is read
  Eigen::Vector4d time_constants;
  for (int i = 0; i < 4; ++i)
  {
    // < 0: the vehicle's own time constant.
    time_constants[i] = faults.time_constant[i] >= 0.0 ? faults.time_constant[i] : params_.motor_time_constant;
    faulted_.efficiency[i] = faults.efficiency[i];
    faulted_.stuck[i] = faults.stuck[i];
    faulted_.command_gain[i] = faults.off[i] && !faults.stuck[i] ? 0.0 : 1.0;
    if (faults.stuck[i])
    {
      // Set at once: state() shows it, and the next step starts from it.
      faulted_.stuck_speed[i] = std::clamp(faults.stuck_speed[i], 0.0, params_.max_rotor_speed);
      state_.rotor_speeds[i] = faulted_.stuck_speed[i];
      faulted_.any_stuck = true;
    }
  }
  faulted_.motors = PerRotorMotorModel(time_constants, options_.time_step);
  for (int i = 0; i < 4; ++i)
    faulted_.constant_speeds = faulted_.constant_speeds && (faulted_.stuck[i] || !faulted_.motors.lagging(i));
}

void Simulator::step()
{
  // stepping_ is the model with or without faulted rotors (setRotorFaults()): one
  // byte compared, as the model alone was before the faults, so a vehicle without
  // faults steps through the same code as one never given any.
  if (stepping_ == Stepping::kNewtonEuler)
    integrate<NewtonEulerModel, false>(NewtonEulerModel { params_, disturbance_, &newton_euler_coefficients_ });
  else if (__builtin_expect(stepping_ == Stepping::kFaulted, 0))
    stepFaulted();
  else
    stepEulerLagrange<false>();
  ++steps_since_time_base_;
  ++step_count_;
}

__attribute__((noinline)) void Simulator::stepFaulted()
{
  switch (options_.model)
  {
    case DynamicsModel::kNewtonEuler:
      integrate<NewtonEulerModel, true>(NewtonEulerModel { params_, disturbance_, &newton_euler_coefficients_ });
      break;
    case DynamicsModel::kEulerLagrange:
      stepEulerLagrange<true>();
      break;
  }
}

template <bool kFaulted>
void Simulator::stepEulerLagrange()
{
  // The Euler angles are singular where cos(theta) = 0 (eq. 4): W_eta^-1 and J^-1
  // (eqs. 16, 20) grow like 1 / cos(theta), and so do the Euler rates and the
  // curvature of the motion in eta. A step is taken with Newton-Euler instead when
  //  - cos(theta) < kEulerLagrangeMinCosPitch at its start, or
  //  - it would move an Euler angle by more than kEulerLagrangeStepFraction of the
  //    distance to the singularity: h max|d(eta)/dt| > kEulerLagrangeStepFraction cos(theta)
  //    (fast motion close to the singularity, where RK4 on eta loses accuracy, and a
  //    step that would run into or across theta = +-90 deg).
  // The state is the quaternion either way, so the switch is seamless. The test is
  // made on the quaternion, without trigonometric functions; eulerFromQuaternion()
  // gives theta in [-pi/2, pi/2], so cos(theta) >= 0.
  const Eigen::Quaterniond& q = state_.orientation;
  const Eigen::Vector3d& nu = state_.body_rates;
  // From eq. (3): R(2,0) = -S_theta, R(2,1) = C_theta S_phi, R(2,2) = C_theta C_phi.
  const double sin_theta = std::clamp(2.0 * (q.w() * q.y() - q.x() * q.z()), -1.0, 1.0);
  const double cos_theta = std::sqrt(1.0 - sin_theta * sin_theta);
  bool singular = cos_theta < kEulerLagrangeMinCosPitch;
  if (!singular)
  {
    // d(eta)/dt = W_eta^-1 nu (eq. 4), rows multiplied out with C_theta S_phi and C_theta C_phi.
    const double ct_sphi = 2.0 * (q.y() * q.z() + q.w() * q.x());
    const double ct_cphi = 1.0 - 2.0 * (q.x() * q.x() + q.y() * q.y());
    const double theta_rate = (ct_cphi * nu.y() - ct_sphi * nu.z()) / cos_theta;
    const double psi_rate = (ct_sphi * nu.y() + ct_cphi * nu.z()) / (cos_theta * cos_theta);
    const double phi_rate = nu.x() + sin_theta * psi_rate;
    const double fastest = std::max({ std::abs(phi_rate), std::abs(theta_rate), std::abs(psi_rate) });
    singular = !(options_.time_step * fastest <= kEulerLagrangeStepFraction * cos_theta);
  }
  if (singular)
  {
    ++singular_steps_;
    integrate<NewtonEulerModel, kFaulted>(NewtonEulerModel { params_, disturbance_, &newton_euler_coefficients_ });
    return;
  }
  const std::uint64_t failures = numerical_failures_;
  integrate<EulerLagrangeModel, kFaulted>(EulerLagrangeModel { params_, disturbance_ });
  if (numerical_failures_ == failures)
    return;
  // Not finite in Euler angles (integrate() kept the state): retry on the
  // quaternion, so that a state the Euler angles cannot handle never stalls the
  // simulation. Counted as a singular step when Newton-Euler succeeds.
  numerical_failures_ = failures;
  integrate<NewtonEulerModel, kFaulted>(NewtonEulerModel { params_, disturbance_, &newton_euler_coefficients_ });
  if (numerical_failures_ == failures)
    ++singular_steps_;
}

}  // namespace quadcopter_sim
