#include "quadcopter_sim/vehicle.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace quadcopter_sim
{
namespace
{
/// Tolerance on |q| of a set_state request, as the Simulator's.
constexpr double kUnitNormTolerance = 1e-6;
/// Simulated times within this of each other are the same instant [s] (the watchdog
/// and the wrench's end are compared with sums of time steps).
constexpr double kTimeTolerance = 1e-12;
/// Largest time step the Simulator accepts [s].
constexpr double kMaxTimeStep = 0.1;

std::string show(double value)
{
  return formatNumber(value);
}

template <class Vector>
std::string show(const Vector& v)
{
  std::string text = "[";
  for (int i = 0; i < v.size(); ++i)
    text += (i > 0 ? ", " : "") + show(v[i]);
  return text + "]";
}

std::string quoted(const std::string& text)
{
  return "\"" + text + "\"";
}

InputResult result(InputStatus status, std::string reason = std::string())
{
  InputResult r;
  r.status = status;
  r.reason = std::move(reason);
  return r;
}

/// The checks of a state shared by set_state and the initial state, in this order:
/// finite, unit quaternion, rotor speeds, ground, bounds.
/// `velocity` in either frame (only its magnitude is bounded). Empty when usable.
std::string stateProblem(const Parameters& params, const VehicleLimits& limits, const Eigen::Vector3d& position,
                         const Eigen::Quaterniond& orientation, const Eigen::Vector3d& velocity,
                         const Eigen::Vector3d& body_rates, const Eigen::Vector4d& rotor_speeds)
{
  const struct
  {
    const char* which;
    bool finite;
  } fields[] = { { "the position is not", position.allFinite() },
                 { "the orientation is not", orientation.coeffs().allFinite() },
                 { "the velocity is not", velocity.allFinite() },
                 { "the body rates are not", body_rates.allFinite() },
                 { "the rotor speeds are not", rotor_speeds.allFinite() } };
  for (const auto& field : fields)
  {
    if (!field.finite)
      return std::string("every value must be finite (") + field.which + ")";
  }
  const double norm = orientation.norm();
  if (std::abs(norm - 1.0) > kUnitNormTolerance)
    return "the orientation quaternion must have unit norm (|q| = " + show(norm) + ")";
  if ((rotor_speeds.array() < 0.0).any() || (rotor_speeds.array() > params.max_rotor_speed).any())
    return "rotor speeds must be in [0, max_rotor_speed = " + show(params.max_rotor_speed) + "] rad/s (got " +
           show(rotor_speeds) + ")";
  if (params.ground_enabled && position.z() < params.ground_height)
    return "the position is below the ground plane (z = " + show(position.z()) +
           " m < ground/height = " + show(params.ground_height) + " m)";
  std::string problem = beyondLimit("position", position.stableNorm(), "max_position", limits.max_position, "m");
  if (problem.empty())
    problem = beyondLimit("velocity", velocity.stableNorm(), "max_velocity", limits.max_velocity, "m/s");
  if (problem.empty())
    problem = beyondLimit("body rates", body_rates.stableNorm(), "max_body_rate", limits.max_body_rate, "rad/s");
  return problem;
}

const VehicleConfig& validated(const VehicleConfig& config)
{
  const std::vector<ParameterProblem> problems = config.validate();
  if (!problems.empty())
    throw std::invalid_argument("invalid vehicle configuration:\n" + formatProblems(problems));
  return config;
}
}  // namespace

const char* toString(InputStatus status)
{
  switch (status)
  {
    case InputStatus::kAccepted:
      return "accepted";
    case InputStatus::kClamped:
      return "clamped";
    case InputStatus::kRejected:
      return "rejected";
  }
  return "unknown";
}

std::string beyondLimit(const char* what, double magnitude, const char* key, double bound, const char* unit)
{
  if (magnitude <= bound)
    return std::string();
  return std::string("|") + what + "| = " + show(magnitude) + " " + unit + " exceeds limits/" + key + " = " +
         show(bound) + " " + unit;
}

std::vector<ParameterProblem> VehicleLimits::validate() const
{
  std::vector<ParameterProblem> problems;
  const struct
  {
    const char* key;
    double value;
    const char* unit;
  } bounds[] = { { "limits/max_position", max_position, "m" },
                 { "limits/max_velocity", max_velocity, "m/s" },
                 { "limits/max_body_rate", max_body_rate, "rad/s" },
                 { "limits/max_wind", max_wind, "m/s" },
                 { "limits/max_external_force", max_external_force, "N" },
                 { "limits/max_external_torque", max_external_torque, "N m" } };
  for (const auto& b : bounds)
  {
    if (!std::isfinite(b.value) || b.value <= 0.0)
      problems.push_back(
          { b.key, std::string("must be a finite number > 0 [") + b.unit + "] (got " + show(b.value) + ")" });
  }
  return problems;
}

std::string VehicleLimits::windProblem(const Eigen::Vector3d& wind) const
{
  if (!wind.allFinite())
    return "must be finite [m/s] (got " + show(wind) + ")";
  if (!std::isfinite(max_wind))
    return std::string();
  return beyondLimit("wind", wind.stableNorm(), "max_wind", max_wind, "m/s");
}

std::vector<ParameterProblem> VehicleConfig::validate() const
{
  std::vector<ParameterProblem> problems = params.validate();
  auto append = [&problems](const std::vector<ParameterProblem>& more)
  { problems.insert(problems.end(), more.begin(), more.end()); };
  const std::vector<ParameterProblem> rate_problems = outputs.validate();
  append(rate_problems);
  const double h = options.time_step;
  if (!std::isfinite(h) || h <= 0.0 || h > kMaxTimeStep)
  {
    problems.push_back({ "physics_rate", "the time step 1/physics_rate must be in (0, " + show(kMaxTimeStep) +
                                             "] s (got " + show(h) + " s)" });
  }
  else if (std::isfinite(outputs.physics_rate) && outputs.physics_rate > 0.0 &&
           std::abs(h * outputs.physics_rate - 1.0) > 1e-9)
  {
    problems.push_back({ "physics_rate", "the time step (" + show(h) + " s) must be 1 / physics_rate (" +
                                             show(outputs.physics_rate) + " Hz)" });
  }
  append(imu_noise.validate());
  append(odometry_noise.validate());
  append(sensors.validate());
  append(limits.validate());
  if (!std::isfinite(command_timeout) || command_timeout < 0.0)
    problems.push_back({ "command_timeout", "must be a finite number >= 0 [s] (got " + show(command_timeout) + ")" });
  if (!std::isfinite(wrench_duration) || wrench_duration < 0.0)
    problems.push_back({ "wrench_duration", "must be a finite number >= 0 [s] (got " + show(wrench_duration) + ")" });
  const std::string wind_problem = limits.windProblem(wind);
  if (!wind_problem.empty())
    problems.push_back({ "wind", wind_problem });
  if (params.validate().empty() && limits.validate().empty())
  {
    const State& s = initial_state;
    const std::string problem =
        stateProblem(params, limits, s.position, s.orientation, s.velocity, s.body_rates, s.rotor_speeds);
    if (!problem.empty())
      problems.push_back({ "initial_state", problem });
  }
  if (params.validate().empty() && rate_problems.empty())
  {
    const FaultLimits fault_limits = faultLimits(*this);
    for (std::size_t i = 0; i < faults.size(); ++i)
    {
      const std::string key = "faults[" + std::to_string(i) + "]";
      if (!std::isfinite(faults[i].at) || faults[i].at < 0.0)
        problems.push_back({ key + "/at", "must be a finite number >= 0 [s] (got " + show(faults[i].at) + ")" });
      const std::string problem = faultProblem(faults[i].fault, fault_limits);
      if (!problem.empty())
        problems.push_back({ key, problem });
    }
  }
  return problems;
}

FaultLimits faultLimits(const VehicleConfig& config)
{
  FaultLimits limits;
  limits.max_rotor_speed = config.params.max_rotor_speed;
  limits.time_step = config.options.time_step;
  const OutputRates& o = config.outputs;
  limits.stream_rate = { { o.imu, o.odometry_sensor_enabled ? o.odometry_sensor : 0.0,
                           o.gnss.enabled ? o.gnss.rate : 0.0, o.baro.enabled ? o.baro.rate : 0.0,
                           o.mag.enabled ? o.mag.rate : 0.0, o.range.enabled ? o.range.rate : 0.0 } };
  return limits;
}

Vehicle::Vehicle(const VehicleConfig& config)
  : simulator_(validated(config).params, config.options)
  , command_timeout_(config.command_timeout)
  , wrench_duration_(config.wrench_duration)
  , max_position2_(config.limits.max_position * config.limits.max_position)
  , max_velocity2_(config.limits.max_velocity * config.limits.max_velocity)
  , max_body_rate2_(config.limits.max_body_rate * config.limits.max_body_rate)
  , wind_(config.wind)
  , config_(config)
  , schedule_(config.outputs)
  , imu_model_(config.imu_noise, config.outputs.imu, config.seed)
  , odometry_model_(config.odometry_noise, config.seed)
  , sensors_(config.sensors, config.outputs, config.seed, config.params.ground_height)
  , noise_enabled_(config.noise_enabled)
  , clamped_reason_("clamped: rotor speeds above max_rotor_speed = " + show(config.params.max_rotor_speed) +
                    " rad/s were limited to it")
  , fault_limits_(quadcopter_sim::faultLimits(config))
  , schedule_faults_(config.faults)
{
  // Validated above, so neither can fail.
  simulator_.setState(config_.initial_state);
  simulator_.setCommand(config_.initial_state.rotor_speeds);
  updateDisturbance();
  // The schedule in the order of its steps (entries of one step in the order given).
  const double h = config.options.time_step;
  std::stable_sort(schedule_faults_.begin(), schedule_faults_.end(),
                   [h](const ScheduledFault& a, const ScheduledFault& b)
                   { return std::llround(a.at / h) < std::llround(b.at / h); });
  for (const ScheduledFault& f : schedule_faults_)
    schedule_steps_.push_back(static_cast<std::uint64_t>(std::llround(f.at / h)));
  next_fault_event_ = schedule_steps_.empty() ? UINT64_MAX : schedule_steps_.front();
}

// --- faults -----------------------------------------------------------------------

InputResult Vehicle::checkFault(const Fault& fault) const
{
  const std::string problem = faultProblem(fault, fault_limits_);
  if (!problem.empty())
    return result(InputStatus::kRejected, "rejected: " + problem);
  return result(InputStatus::kAccepted);
}

InputResult Vehicle::injectFault(const Fault& fault)
{
  InputResult answer = checkFault(fault);
  if (!answer.applied())
  {
    ++counters_.rejected_faults;
    return answer;
  }
  startFault(fault);
  faultsChanged();
  return answer;
}

void Vehicle::clearFaults()
{
  if (active_faults_.empty())
    return;
  active_faults_.clear();
  faultsChanged();
}

void Vehicle::startFault(const Fault& fault)
{
  const auto replaced = [&fault](const ActiveFault& a)
  {
    if (a.fault.target != fault.target)
      return false;
    if (a.fault.type == fault.type)
      return true;
    const bool off_or_stuck = [](FaultType t) { return t == FaultType::kOff || t == FaultType::kStuck; }(a.fault.type);
    const bool new_off_or_stuck = fault.type == FaultType::kOff || fault.type == FaultType::kStuck;
    return isRotor(fault.target) && off_or_stuck && new_off_or_stuck;
  };
  active_faults_.erase(std::remove_if(active_faults_.begin(), active_faults_.end(), replaced), active_faults_.end());
  ActiveFault a;
  a.fault = fault;
  a.since_step = stepCount();
  a.since = time();
  if (fault.duration > 0.0)
  {
    const auto steps = std::llround(fault.duration / config_.options.time_step);
    a.until_step = a.since_step + static_cast<std::uint64_t>(std::max<long long>(1, steps));
  }
  // A stuck rotor without a value sticks at the speed it has.
  if (isRotor(fault.target) && fault.type == FaultType::kStuck && fault.value_count == 0)
  {
    a.fault.value[0] = simulator_.state().rotor_speeds[rotorIndex(fault.target)];
    a.fault.value_count = 1;
  }
  active_faults_.push_back(a);
  ++counters_.injected_faults;
}

void Vehicle::updateFaults()
{
  const std::uint64_t now = stepCount();
  bool changed = false;
  const auto over = [now](const ActiveFault& a) { return a.until_step != 0 && a.until_step <= now; };
  if (std::any_of(active_faults_.begin(), active_faults_.end(), over))
  {
    active_faults_.erase(std::remove_if(active_faults_.begin(), active_faults_.end(), over), active_faults_.end());
    changed = true;
  }
  while (next_scheduled_ < schedule_faults_.size() && schedule_steps_[next_scheduled_] <= now)
  {
    startFault(schedule_faults_[next_scheduled_].fault);
    ++next_scheduled_;
    changed = true;
  }
  if (changed)
    faultsChanged();
  else
    next_fault_event_ = nextFaultEvent();
}

std::uint64_t Vehicle::nextFaultEvent() const
{
  std::uint64_t next = next_scheduled_ < schedule_steps_.size() ? schedule_steps_[next_scheduled_] : UINT64_MAX;
  for (const ActiveFault& a : active_faults_)
    if (a.until_step != 0)
      next = std::min(next, a.until_step);
  return next;
}

void Vehicle::faultsChanged()
{
  RotorFaults rotor;
  for (const ActiveFault& a : active_faults_)
  {
    if (!isRotor(a.fault.target))
      continue;
    const int i = rotorIndex(a.fault.target);
    switch (a.fault.type)
    {
      case FaultType::kOff:
        rotor.off[i] = true;
        break;
      case FaultType::kStuck:
        rotor.stuck[i] = true;
        rotor.stuck_speed[i] = a.fault.value[0];
        break;
      case FaultType::kEfficiency:
        rotor.efficiency[i] = a.fault.value[0];
        break;
      case FaultType::kTimeConstant:
        rotor.time_constant[i] = a.fault.value[0];
        break;
      default:
        break;
    }
  }
  simulator_.setRotorFaults(rotor);
  configureSensorFaults();
  next_fault_event_ = nextFaultEvent();
  ++fault_changes_;
}

void Vehicle::configureSensorFaults()
{
  // TODO(issue 20, sensor faults): the per-stream state that sample() applies.
  sensor_faults_active_ = false;
  for (const ActiveFault& a : active_faults_)
    if (!isRotor(a.fault.target))
      sensor_faults_active_ = true;
}

InputResult Vehicle::reject(std::string reason, std::uint64_t* counter)
{
  ++*counter;
  return result(InputStatus::kRejected, "rejected: " + reason);
}

InputResult Vehicle::checkCommand(const Eigen::Vector4d& rotor_speeds) const
{
  if (!rotor_speeds.allFinite() || (rotor_speeds.array() < 0.0).any())
    return result(InputStatus::kRejected, "rejected: every rotor speed must be finite and >= 0 (got " +
                                              show(rotor_speeds) + " rad/s); the previous command is kept");
  if ((rotor_speeds.array() > config_.params.max_rotor_speed).any())
    return result(InputStatus::kClamped, clamped_reason_);
  return result(InputStatus::kAccepted);
}

InputResult Vehicle::setCommand(const Eigen::Vector4d& rotor_speeds)
{
  switch (simulator_.setCommand(rotor_speeds))
  {
    case CommandStatus::kRejected:
      ++counters_.rejected_commands;
      return checkCommand(rotor_speeds);  // the reason; nothing was applied
    case CommandStatus::kClamped:
      ++counters_.clamped_commands;
      break;
    case CommandStatus::kAccepted:
      ++counters_.accepted_commands;
      break;
  }
  last_command_time_ = simulator_.time();
  timed_out_ = false;
  return simulator_.command() == rotor_speeds ? result(InputStatus::kAccepted)
                                              : result(InputStatus::kClamped, clamped_reason_);
}

InputResult Vehicle::setWind(const Eigen::Vector3d& wind, const std::string& frame_id)
{
  if (!wind.allFinite())
    return reject("the wind must be finite (got " + show(wind) + " m/s)", &counters_.rejected_disturbances);
  if (!(frame_id.empty() || frame_id == config_.world_frame))
    return reject(
        "the wind must be in the world frame " + quoted(config_.world_frame) + " (got " + quoted(frame_id) + ")",
        &counters_.rejected_disturbances);
  const std::string too_strong = config_.limits.windProblem(wind);  // the bound: wind is finite here
  if (!too_strong.empty())
    return reject(too_strong, &counters_.rejected_disturbances);
  wind_ = wind;
  disturbance_dirty_ = true;
  updateDisturbance();
  return result(InputStatus::kAccepted);
}

InputResult Vehicle::applyWrench(const Eigen::Vector3d& force, const Eigen::Vector3d& torque, WrenchFrame frame)
{
  if (!force.allFinite() || !torque.allFinite())
    return reject(
        "the external wrench must be finite (got force " + show(force) + " N, torque " + show(torque) + " N m)",
        &counters_.rejected_disturbances);
  std::string too_large =
      beyondLimit("force", force.stableNorm(), "max_external_force", config_.limits.max_external_force, "N");
  if (too_large.empty())
    too_large =
        beyondLimit("torque", torque.stableNorm(), "max_external_torque", config_.limits.max_external_torque, "N m");
  if (!too_large.empty())
    return reject(too_large, &counters_.rejected_disturbances);
  wrench_.active = true;
  wrench_.frame = frame;
  wrench_.force = force;
  wrench_.torque = torque;
  wrench_.until = simulator_.time() + config_.wrench_duration;
  disturbance_dirty_ = true;
  updateDisturbance();
  return result(InputStatus::kAccepted);
}

InputResult Vehicle::applyWrench(const Eigen::Vector3d& force, const Eigen::Vector3d& torque,
                                 const std::string& frame_id)
{
  WrenchFrame frame = WrenchFrame::kWorld;
  if (frame_id == config_.base_frame)
    frame = WrenchFrame::kBody;
  else if (!(frame_id.empty() || frame_id == config_.world_frame))
    return reject("the external wrench must be in " + quoted(config_.world_frame) + " or " +
                      quoted(config_.base_frame) + " (got " + quoted(frame_id) + ")",
                  &counters_.rejected_disturbances);
  return applyWrench(force, torque, frame);
}

InputResult Vehicle::checkState(const StateRequest& request) const
{
  const std::string problem = stateProblem(config_.params, config_.limits, request.position, request.orientation,
                                           request.body_velocity, request.body_rates, request.rotor_speeds);
  return problem.empty() ? result(InputStatus::kAccepted) : result(InputStatus::kRejected, "rejected: " + problem);
}

InputResult Vehicle::setState(const StateRequest& request)
{
  InputResult checked = checkState(request);
  if (!checked.applied())
  {
    ++counters_.rejected_state_requests;
    return checked;
  }
  State state;
  state.position = request.position;
  state.orientation = request.orientation.normalized();
  state.velocity = state.orientation * request.body_velocity;  // the twist is in the body frame, as in odom
  state.body_rates = request.body_rates;
  state.rotor_speeds = request.rotor_speeds;
  if (!simulator_.setState(state))
  {
    // Unreachable after checkState() (a finite, unit quaternion and finite values);
    // kept so that a future rule of the simulator cannot be bypassed silently.
    ++counters_.rejected_state_requests;
    return result(InputStatus::kRejected, "rejected by the simulator");
  }
  simulator_.setCommand(state.rotor_speeds);
  last_command_time_ = simulator_.time();
  timed_out_ = false;
  out_of_bounds_ = false;  // within the limits: checked above
  return result(InputStatus::kAccepted);
}

InputResult Vehicle::setVelocity(const Eigen::Vector3d& velocity)
{
  if (!velocity.allFinite())
    return reject("the velocity must be finite (got " + show(velocity) + " m/s)", &counters_.rejected_state_requests);
  const std::string too_fast =
      beyondLimit("velocity", velocity.stableNorm(), "max_velocity", config_.limits.max_velocity, "m/s");
  if (!too_fast.empty())
    return reject(too_fast, &counters_.rejected_state_requests);
  State state = simulator_.state();
  state.velocity = velocity;
  if (!simulator_.setState(state))
  {
    // Unreachable: the state was the simulator's own, and the velocity is finite.
    ++counters_.rejected_state_requests;
    return result(InputStatus::kRejected, "rejected by the simulator");
  }
  return result(InputStatus::kAccepted);
}

InputResult Vehicle::reset()
{
  // Simulated time keeps running (see the header).
  simulator_.setState(config_.initial_state);
  simulator_.setCommand(config_.initial_state.rotor_speeds);
  last_command_time_ = simulator_.time();
  timed_out_ = false;
  out_of_bounds_ = false;
  imu_model_.reset(config_.seed);  // the same random sequence as from the start
  odometry_model_.reset(config_.seed);
  sensors_.reset(config_.seed);
  wind_ = config_.wind;
  wrench_ = ExternalWrench();
  disturbance_dirty_ = true;
  updateDisturbance();
  if (!active_faults_.empty())
  {
    active_faults_.clear();
    faultsChanged();
  }
  ++counters_.resets;
  return result(InputStatus::kAccepted);
}

void Vehicle::updateDisturbance()
{
  if (wrench_.active && wrench_duration_ > 0.0 && simulator_.time() >= wrench_.until - kTimeTolerance)
  {
    wrench_.active = false;
    disturbance_dirty_ = true;
  }
  if (!disturbance_dirty_)
    return;
  Disturbance d;
  d.wind_velocity = wind_;
  if (wrench_.active)
  {
    const Eigen::Quaterniond& q = simulator_.state().orientation;
    const bool body = wrench_.frame == WrenchFrame::kBody;
    d.force_world = body ? Eigen::Vector3d(q * wrench_.force) : wrench_.force;
    d.torque_body = body ? wrench_.torque : Eigen::Vector3d(q.conjugate() * wrench_.torque);
  }
  simulator_.setDisturbance(d);  // finite: every input was checked
  // A wrench in either frame changes with the attitude (the force or the torque is
  // turned into the other frame), so it is made again before every step.
  disturbance_dirty_ = wrench_.active;
}

StepEvents Vehicle::integrate()
{
  StepEvents events;
  if (stepCount() >= next_fault_event_)  // a scheduled fault starts or an active one ends
    updateFaults();
  if (command_timeout_ > 0.0 && !timed_out_ &&
      simulator_.time() - last_command_time_ >= command_timeout_ - kTimeTolerance)
  {
    timed_out_ = true;
    ++counters_.command_timeouts;
    simulator_.setCommand(Eigen::Vector4d::Zero());
    events.command_timeout = true;
  }
  if (disturbance_dirty_ || wrench_.active)  // else the simulator's disturbance is current
    updateDisturbance();
  simulator_.step();
  if (simulator_.numericalFailures() != reported_numerical_failures_)
  {
    reported_numerical_failures_ = simulator_.numericalFailures();
    events.numerical_failure = true;
  }
  if (simulator_.singularSteps() != reported_singular_steps_)
  {
    reported_singular_steps_ = simulator_.singularSteps();
    events.singular_step = true;
  }
  const State& s = simulator_.state();
  const bool outside = s.position.squaredNorm() > max_position2_ || s.velocity.squaredNorm() > max_velocity2_ ||
                       s.body_rates.squaredNorm() > max_body_rate2_;
  if (outside && !out_of_bounds_)
  {
    ++counters_.bound_excursions;
    events.bound_excursion = true;
    if (bound_excursion_.empty())
    {
      const VehicleLimits& l = config_.limits;
      std::string why = beyondLimit("position", s.position.stableNorm(), "max_position", l.max_position, "m");
      if (why.empty())
        why = beyondLimit("velocity", s.velocity.stableNorm(), "max_velocity", l.max_velocity, "m/s");
      if (why.empty())
        why = beyondLimit("body rates", s.body_rates.stableNorm(), "max_body_rate", l.max_body_rate, "rad/s");
      if (why.empty())  // squared and plain norms rounded to opposite sides of a bound
        why = "at a bound of limits/*";
      bound_excursion_ = "the state left the plausibility bounds at t = " + show(time()) + " s: " + why;
    }
  }
  out_of_bounds_ = outside;
  return events;
}

void Vehicle::sample(const DueOutputs& due, VehicleSample* out)
{
  const State& s = simulator_.state();
  out->step = stepCount();
  out->time = time();
  out->state = s;
  out->faulty_rotors = 0;  // the rotors with an active fault, for the markers (bit i: rotor i+1)
  for (const ActiveFault& a : active_faults_)
    if (isRotor(a.fault.target))
      out->faulty_rotors = static_cast<std::uint8_t>(out->faulty_rotors | (1u << rotorIndex(a.fault.target)));
  if (paused_)
  {
    // Held: no sample, so the noise models go on after the pause where they stopped.
    out->noisy = noise_enabled_;
    out->has_imu = false;
    out->has_odometry_sensor = false;
    out->sensors.clear();
    return;
  }
  // The sensor models advance one sample per output (their rates are the output
  // rates), the IMU first.
  out->noisy = noise_enabled_;
  out->has_imu = due.imu;
  if (due.imu)
  {
    // The truth at the IMU's mount (the centre of mass unless imu/position or
    // imu/rpy say otherwise: then the lever arm's nu_dot x r + nu x (nu x r)).
    Eigen::Vector3d rate = s.body_rates;
    Eigen::Vector3d specific_force = simulator_.specificForce();
    Eigen::Quaterniond orientation = s.orientation;
    if (sensors_.imuMounted())
      sensors_.imuAtMount(s.body_rates, simulator_.specificForce(), simulator_.angularAcceleration(), s.orientation,
                          &rate, &specific_force, &orientation);
    if (noise_enabled_)
    {
      out->imu = imu_model_.measure(rate, specific_force, orientation);
    }
    else
    {
      out->imu.angular_velocity = rate;
      out->imu.linear_acceleration = specific_force;
      out->imu.orientation = orientation;
      out->imu.gyroscope_bias.setZero();
      out->imu.accelerometer_bias.setZero();
    }
  }
  out->has_odometry_sensor = due.odometry_sensor;
  if (due.odometry_sensor)
  {
    if (!sensors_.odometryMounted())
    {
      if (noise_enabled_)
        out->odometry_sensor = odometry_model_.measure(s);
      else
      {
        out->odometry_sensor.position = s.position;
        out->odometry_sensor.orientation = s.orientation;
        out->odometry_sensor.linear_velocity = s.bodyVelocity();
        out->odometry_sensor.angular_velocity = s.body_rates;
      }
    }
    else
    {
      // The pose and twist of the sensor's frame (odometry_sensor/position, /rpy).
      OdometrySample& o = out->odometry_sensor;
      sensors_.odometryAtMount(s, &o.position, &o.orientation, &o.linear_velocity, &o.angular_velocity);
      if (noise_enabled_)
        o = odometry_model_.measure(o.position, o.orientation, o.linear_velocity, o.angular_velocity);
    }
  }
  // Then the GNSS receiver, barometer, magnetometer and rangefinder, each from its own
  // generators.
  if (due.anySensor())
    sensors_.sample(due, s, stepCount(), time(), noise_enabled_, &out->sensors);
  else
    out->sensors.clear();
}

VehicleCounters Vehicle::counters() const
{
  VehicleCounters c = counters_;
  c.steps = simulator_.stepCount();
  c.held_steps = held_steps_;
  c.numerical_failures = simulator_.numericalFailures();
  c.singular_steps = simulator_.singularSteps();
  return c;
}

}  // namespace quadcopter_sim
