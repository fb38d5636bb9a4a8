#include "quadcopter_sim/vehicle.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

/// The constants mixed into the seed of each stream's intermittent draws (sensorIndex()).
constexpr std::uint64_t kDropStreams[kSensorFaultTargetCount] = {
  0x494d552d64726f70ull,  // "IMU-drop"
  0x4f444f4d2d64726full,  // "ODOM-dro"
  0x474e53532d64726full,  // "GNSS-dro"
  0x4241524f2d64726full,  // "BARO-dro"
  0x4d41472d64726f70ull,  // "MAG-drop"
  0x524e472d64726f70ull,  // "RNG-drop"
};

void seedDropGenerators(std::uint64_t seed, std::array<Xoshiro256PlusPlus, kSensorFaultTargetCount>* generators)
{
  for (int i = 0; i < kSensorFaultTargetCount; ++i)
    (*generators)[i].seed(noiseSourceSeed(seed, kDropStreams[i]));
}

/// noise_scale: truth + s (sample - truth).
Eigen::Vector3d scaled(const Eigen::Vector3d& truth, const Eigen::Vector3d& sample, double s)
{
  return truth + s * (sample - truth);
}

/// noise_scale of an attitude: the error rotation sample truth^-1 (a rotation about
/// the world axes, as the IMU and odometry models apply theirs) with its angle times s,
/// applied to the truth.
Eigen::Quaterniond scaled(const Eigen::Quaterniond& truth, const Eigen::Quaterniond& sample, double s)
{
  const Eigen::AngleAxisd error(sample * truth.conjugate());
  return (Eigen::Quaterniond(Eigen::AngleAxisd(s * error.angle(), error.axis())) * truth).normalized();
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
  , clamped_reason_("clamped: rotor speeds above max_rotor_speed = " + show(config.params.max_rotor_speed) +
                    " rad/s were limited to it")
  , fault_limits_(quadcopter_sim::faultLimits(config))
  , schedule_faults_(config.faults)
{
  flags_.noisy = config.noise_enabled;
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
  seedDropGenerators(config.seed, &drop_generators_);
  armCommandTimeout();  // from t = 0, as if commanded then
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
  {
    faultsChanged();
  }
  else
  {
    next_fault_event_ = nextFaultEvent();
    updateNextEvent();
  }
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
  std::uint8_t faulty = 0;
  for (const ActiveFault& a : active_faults_)
    if (isRotor(a.fault.target))
      faulty = static_cast<std::uint8_t>(faulty | (1u << rotorIndex(a.fault.target)));
  flags_.faulty_rotors = faulty;
  next_fault_event_ = nextFaultEvent();
  updateNextEvent();
  ++fault_changes_;
}

template <class Sample>
bool Vehicle::configureStream(StreamFaults<Sample>* f, FaultTarget target, std::size_t truth_capacity)
{
  // At most one active fault per type (a new one of the same target and type replaces it).
  const ActiveFault* of[kFaultTypeCount] = {};
  for (const ActiveFault& a : active_faults_)
    if (a.fault.target == target)
      of[static_cast<int>(a.fault.type)] = &a;
  const auto fault = [&of](FaultType type) { return of[static_cast<int>(type)]; };
  const int index = sensorIndex(target);

  f->off = fault(FaultType::kOff) != nullptr;

  // stuck: a fault that goes on keeps its copy; a new one takes its first sample.
  const ActiveFault* stuck = fault(FaultType::kStuck);
  if (stuck == nullptr || !f->stuck || f->stuck_since != stuck->since_step)
    f->stuck_taken = false;
  f->stuck = stuck != nullptr;
  f->stuck_since = stuck != nullptr ? stuck->since_step : 0;

  const ActiveFault* bias = fault(FaultType::kBias);
  f->bias = bias != nullptr;
  f->bias_value = bias != nullptr ? bias->fault.value : std::array<double, 6>{};

  // noise_scale: a suite stream's truths are recorded from the fault's start on.
  const ActiveFault* scale = fault(FaultType::kNoiseScale);
  if (scale != nullptr && truth_capacity > 0 && !f->noise_scale)
  {
    if (f->truth_line.capacity() != truth_capacity)
      f->truth_line = DelayLine<Sample>(truth_capacity);
    f->truth_line.clear();
  }
  if (scale == nullptr)
    f->truth_line.clear();
  f->noise_scale = scale != nullptr;
  f->scale = scale != nullptr ? scale->fault.value[0] : 1.0;

  // delay d: D = d x rate publications (a whole number, faultProblem()). A fault that
  // goes on keeps its line; a new one (or a new d) starts an empty one; at the end,
  // what is still queued is dropped.
  const ActiveFault* delay = fault(FaultType::kDelay);
  if (delay != nullptr)
  {
    const auto periods = static_cast<std::size_t>(
        std::max<long long>(1, std::llround(delay->fault.value[0] * fault_limits_.stream_rate[index])));
    if (!f->delay || f->delay_since != delay->since_step || f->delay_ring.size() != periods)
    {
      f->delay_ring.assign(periods, typename StreamFaults<Sample>::Entry());
      f->delay_head = f->delay_count = 0;
      f->delay_since = delay->since_step;
    }
  }
  else if (f->delay)
  {
    std::vector<typename StreamFaults<Sample>::Entry>().swap(f->delay_ring);
    f->delay_head = f->delay_count = 0;
  }
  f->delay = delay != nullptr;

  const ActiveFault* intermittent = fault(FaultType::kIntermittent);
  f->intermittent = intermittent != nullptr;
  f->drop_probability = intermittent != nullptr ? intermittent->fault.value[0] : 0.0;

  const ActiveFault* garbage = fault(FaultType::kGarbage);
  f->garbage = garbage != nullptr;
  if (garbage != nullptr)
  {
    const double g = garbage->fault.value[0];
    f->garbage_value = g == 0.0 ? std::numeric_limits<double>::quiet_NaN() :
                                  (g == 1.0 ? std::numeric_limits<double>::infinity() : -1e30);
  }

  f->active = f->off || f->stuck || f->bias || f->noise_scale || f->delay || f->intermittent || f->garbage;
  return f->active;
}

void Vehicle::configureSensorFaults()
{
  bool any = false;
  any = configureStream(&imu_faults_, FaultTarget::kImu, 0) || any;
  any = configureStream(&odometry_faults_, FaultTarget::kOdometrySensor, 0) || any;
  any = configureStream(&gnss_faults_, FaultTarget::kGnss, sensors_.delayLineCapacity(OutputStream::kGnss)) || any;
  // The barometer's samples carry their truth (BaroSample::true_pressure): no truth line.
  any = configureStream(&baro_faults_, FaultTarget::kBaro, 0) || any;
  any = configureStream(&mag_faults_, FaultTarget::kMag, sensors_.delayLineCapacity(OutputStream::kMag)) || any;
  any = configureStream(&range_faults_, FaultTarget::kRange, sensors_.delayLineCapacity(OutputStream::kRange)) || any;
  flags_.sensor_stamps = any;  // applySensorFaults() writes the samples' own stamps
  updateSampleSpecial();
}

template <class Sample, class Garbage>
bool Vehicle::passStream(StreamFaults<Sample>* f, int index, Sample* value, std::uint64_t* step, double* time,
                         const Garbage& garbage)
{
  if (f->stuck)
  {
    if (f->stuck_taken)
      *value = f->stuck_sample;  // with the stamp of this publication
    else
    {
      f->stuck_sample = *value;
      f->stuck_taken = true;
    }
  }
  if (f->garbage)
    garbage(value, f->garbage_value);
  if (f->delay)
  {
    // The publication of D publications ago goes out now, with its stamp; this one
    // takes its place in the ring. In the fault's first D publications nothing goes out.
    const std::size_t n = f->delay_ring.size();
    if (f->delay_count < n)
    {
      typename StreamFaults<Sample>::Entry& e = f->delay_ring[(f->delay_head + f->delay_count) % n];
      e.step = *step;
      e.time = *time;
      e.sample = *value;
      ++f->delay_count;
      return false;
    }
    typename StreamFaults<Sample>::Entry& e = f->delay_ring[f->delay_head];
    std::swap(e.step, *step);
    std::swap(e.time, *time);
    std::swap(e.sample, *value);
    f->delay_head = (f->delay_head + 1) % n;
  }
  bool dropped = f->off;
  if (!dropped && f->intermittent)
  {
    // u uniform in [0, 1) from the top 53 bits of one output: dropped when u < p.
    const double u = static_cast<double>(drop_generators_[index]() >> 11) * 0x1.0p-53;
    dropped = u < f->drop_probability;
  }
  if (dropped)
  {
    ++counters_.fault_dropped_samples[index];
    return false;
  }
  return true;
}

void Vehicle::applySensorFaults(const DueOutputs& due, VehicleSample* out)
{
  const State& s = simulator_.state();
  if (out->has_imu && imu_faults_.active)
  {
    StreamFaults<ImuSample>& f = imu_faults_;
    ImuSample& y = out->imu;
    if (f.noise_scale)
    {
      // The truth at the IMU's mount, as sample() gives it to the model.
      Eigen::Vector3d rate = s.body_rates;
      Eigen::Vector3d specific_force = simulator_.specificForce();
      Eigen::Quaterniond orientation = s.orientation;
      if (sensors_.imuMounted())
        sensors_.imuAtMount(s.body_rates, simulator_.specificForce(), simulator_.angularAcceleration(),
                            s.orientation, &rate, &specific_force, &orientation);
      y.angular_velocity = scaled(rate, y.angular_velocity, f.scale);
      y.linear_acceleration = scaled(specific_force, y.linear_acceleration, f.scale);
      y.orientation = scaled(orientation, y.orientation, f.scale);
      y.gyroscope_bias *= f.scale;
      y.accelerometer_bias *= f.scale;
    }
    if (f.bias)
    {
      const Eigen::Vector3d accelerometer(f.bias_value[0], f.bias_value[1], f.bias_value[2]);
      const Eigen::Vector3d gyroscope(f.bias_value[3], f.bias_value[4], f.bias_value[5]);
      y.linear_acceleration += accelerometer;
      y.accelerometer_bias += accelerometer;
      y.angular_velocity += gyroscope;
      y.gyroscope_bias += gyroscope;
    }
    out->has_imu = passStream(&f, sensorIndex(FaultTarget::kImu), &y, &out->imu_step, &out->imu_time,
                              [](ImuSample* x, double g)
                              {
                                x->angular_velocity.setConstant(g);
                                x->linear_acceleration.setConstant(g);
                                x->orientation.coeffs().setConstant(g);
                              });
  }
  if (out->has_odometry_sensor && odometry_faults_.active)
  {
    StreamFaults<OdometrySample>& f = odometry_faults_;
    OdometrySample& y = out->odometry_sensor;
    if (f.noise_scale)
    {
      OdometrySample t;  // the truth at the sensor's mount, as the model was given it
      sensors_.odometryAtMount(s, &t.position, &t.orientation, &t.linear_velocity, &t.angular_velocity);
      y.position = scaled(t.position, y.position, f.scale);
      y.orientation = scaled(t.orientation, y.orientation, f.scale);
      y.linear_velocity = scaled(t.linear_velocity, y.linear_velocity, f.scale);
      y.angular_velocity = scaled(t.angular_velocity, y.angular_velocity, f.scale);
    }
    if (f.bias)
    {
      y.position += Eigen::Vector3d(f.bias_value[0], f.bias_value[1], f.bias_value[2]);
      y.linear_velocity += Eigen::Vector3d(f.bias_value[3], f.bias_value[4], f.bias_value[5]);
    }
    out->has_odometry_sensor =
        passStream(&f, sensorIndex(FaultTarget::kOdometrySensor), &y, &out->odometry_sensor_step,
                   &out->odometry_sensor_time,
                   [](OdometrySample* x, double g)
                   {
                     x->position.setConstant(g);
                     x->orientation.coeffs().setConstant(g);
                     x->linear_velocity.setConstant(g);
                     x->angular_velocity.setConstant(g);
                   });
  }
  SensorSamples& o = out->sensors;
  const std::uint64_t step = stepCount();
  const double now = time();
  if (gnss_faults_.active)
  {
    StreamFaults<GnssReading>& f = gnss_faults_;
    if (f.noise_scale && due.measure_gnss)
      f.truth_line.push(step, now, sensors_.gnssTruth(s));
    if (o.gnss.has)
    {
      GnssSample& y = o.gnss.value.sample;
      bool moved = false;
      if (f.noise_scale)
      {
        if (const DelayLine<GnssReading>::Entry* t = f.truth_line.take(o.gnss.step))
        {
          y.position_enu = scaled(t->sample.sample.position_enu, y.position_enu, f.scale);
          y.velocity_enu = scaled(t->sample.sample.velocity_enu, y.velocity_enu, f.scale);
          y.position_error *= f.scale;
          moved = true;
        }
      }
      if (f.bias)
      {
        const Eigen::Vector3d b(f.bias_value[0], f.bias_value[1], f.bias_value[2]);
        y.position_enu += b;
        y.position_error += b;
        moved = true;
      }
      if (moved)
        y.fix = sensors_.localFrame().toGeodetic(y.position_enu);
      o.gnss.has = passStream(&f, sensorIndex(FaultTarget::kGnss), &o.gnss.value, &o.gnss.step, &o.gnss.time,
                              [](GnssReading* x, double g)
                              {
                                x->sample.fix.latitude_deg = x->sample.fix.longitude_deg = x->sample.fix.altitude_m = g;
                                x->sample.position_enu.setConstant(g);
                                x->sample.velocity_enu.setConstant(g);
                              });
    }
  }
  if (baro_faults_.active && o.baro.has)
  {
    StreamFaults<BaroSample>& f = baro_faults_;
    BaroSample& y = o.baro.value;
    if (f.noise_scale)
    {
      y.pressure = y.true_pressure + f.scale * (y.pressure - y.true_pressure);
      y.bias *= f.scale;
    }
    if (f.bias)
    {
      y.pressure += f.bias_value[0];
      y.bias += f.bias_value[0];
    }
    o.baro.has = passStream(&f, sensorIndex(FaultTarget::kBaro), &y, &o.baro.step, &o.baro.time,
                            [](BaroSample* x, double g) { x->pressure = g; });
  }
  if (mag_faults_.active)
  {
    StreamFaults<MagReading>& f = mag_faults_;
    if (f.noise_scale && due.measure_mag)
      f.truth_line.push(step, now, sensors_.magTruth(s));
    if (o.mag.has)
    {
      MagReading& y = o.mag.value;
      if (f.noise_scale)
        if (const DelayLine<MagReading>::Entry* t = f.truth_line.take(o.mag.step))
          y.field = scaled(t->sample.field, y.field, f.scale);
      if (f.bias)
        y.field += Eigen::Vector3d(f.bias_value[0], f.bias_value[1], f.bias_value[2]);
      o.mag.has = passStream(&f, sensorIndex(FaultTarget::kMag), &y, &o.mag.step, &o.mag.time,
                             [](MagReading* x, double g) { x->field.setConstant(g); });
    }
  }
  if (range_faults_.active)
  {
    StreamFaults<RangeReading>& f = range_faults_;
    if (f.noise_scale && due.measure_range)
      f.truth_line.push(step, now, sensors_.rangeTruth(s));
    if (o.range.has)
    {
      RangeReading& y = o.range.value;
      // A reading of -Inf (too close) or +Inf (no return) stays as it is.
      if (f.noise_scale && std::isfinite(y.range))
        if (const DelayLine<RangeReading>::Entry* t = f.truth_line.take(o.range.step))
          if (std::isfinite(t->sample.range))
            y.range = t->sample.range + f.scale * (y.range - t->sample.range);
      if (f.bias && std::isfinite(y.range))
        y.range += f.bias_value[0];
      o.range.has = passStream(&f, sensorIndex(FaultTarget::kRange), &y, &o.range.step, &o.range.time,
                               [](RangeReading* x, double g) { x->range = g; });
    }
  }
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
  armCommandTimeout();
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
  armCommandTimeout();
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
  // Simulated time keeps running (see the header). The faults end first, so that a
  // stuck rotor does not keep its speed against the initial state.
  if (!active_faults_.empty())
  {
    active_faults_.clear();
    faultsChanged();
  }
  simulator_.setState(config_.initial_state);
  simulator_.setCommand(config_.initial_state.rotor_speeds);
  last_command_time_ = simulator_.time();
  timed_out_ = false;
  armCommandTimeout();
  out_of_bounds_ = false;
  imu_model_.reset(config_.seed);  // the same random sequence as from the start
  odometry_model_.reset(config_.seed);
  sensors_.reset(config_.seed);
  seedDropGenerators(config_.seed, &drop_generators_);
  wind_ = config_.wind;
  wrench_ = ExternalWrench();
  disturbance_dirty_ = true;
  updateDisturbance();
  ++counters_.resets;
  return result(InputStatus::kAccepted);
}

void Vehicle::armCommandTimeout()
{
  // The watchdog fires at the start of the first step whose simulated time t has
  // t - last_command_time_ >= command_timeout_ - kTimeTolerance, t = simulator_.timeAfter(k)
  // k steps from now (the simulator's own steps: a held step does not age the
  // command). t is non-decreasing in k (n * h and the sums are rounded monotonically),
  // so the first such k is found from an estimate and the same expression evaluated
  // at the neighbours: the step at which a test at every step would fire, exactly.
  timeout_step_ = UINT64_MAX;
  if (command_timeout_ > 0.0 && !timed_out_)
  {
    const double threshold = command_timeout_ - kTimeTolerance;
    const auto fires = [&](std::uint64_t k) { return simulator_.timeAfter(k) - last_command_time_ >= threshold; };
    const double estimate =
        std::ceil((threshold - (simulator_.time() - last_command_time_)) / simulator_.options().time_step);
    if (estimate < 9e15)  // else beyond any run (2^53 steps): never
    {
      std::uint64_t k = estimate > 0.0 ? static_cast<std::uint64_t>(estimate) : 0;
      while (k > 0 && fires(k - 1))
        --k;
      while (!fires(k))
        ++k;
      timeout_step_ = simulator_.stepCount() + k;
    }
  }
  updateNextEvent();
}

void Vehicle::updateNextEvent()
{
  // In the steps of stepCount(), which counts the held steps too: the watchdog's step
  // moves with them (it is set again when the vehicle resumes, setPaused()).
  const std::uint64_t timeout = timeout_step_ == UINT64_MAX ? UINT64_MAX : timeout_step_ + held_steps_;
  next_event_ = std::min(next_fault_event_, timeout);
}

void Vehicle::setPaused(bool paused)
{
  paused_ = paused;
  updateSampleSpecial();
  updateNextEvent();
}

void Vehicle::updateSampleSpecial()
{
  sample_special_ = paused_ || flags_.sensor_stamps || simulator_.rotorFaultsActive();
}

void Vehicle::scheduledEvents(StepEvents* events)
{
  if (stepCount() >= next_fault_event_)
  {
    const std::uint64_t changes = fault_changes_;
    updateFaults();
    events->faults_changed = fault_changes_ != changes;
  }
  if (simulator_.stepCount() >= timeout_step_)
  {
    timed_out_ = true;
    timeout_step_ = UINT64_MAX;
    ++counters_.command_timeouts;
    simulator_.setCommand(Eigen::Vector4d::Zero());
    events->command_timeout = true;
  }
  updateNextEvent();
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
  // A scheduled fault starts or an active one ends, or the command times out: one
  // comparison per step for all of them (updateNextEvent()).
  if (stepCount() >= next_event_)
    scheduledEvents(&events);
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

// Inlined into sample() (and sampleSpecial()): the nominal path is one function, as
// before the faults.
template <bool kRotorFaults>
__attribute__((always_inline)) inline void Vehicle::takeSamples(const DueOutputs& due, VehicleSample* out)
{
  const State& s = simulator_.state();
  // The sensor models advance one sample per output (their rates are the output
  // rates), the IMU first.
  out->has_imu = due.imu;
  if (due.imu)
  {
    // The truth at the IMU's mount (the centre of mass unless imu/position or
    // imu/rpy say otherwise: then the lever arm's nu_dot x r + nu x (nu x r)).
    Eigen::Vector3d rate = s.body_rates;
    Eigen::Vector3d specific_force = simulator_.specificForceOf<kRotorFaults>();
    Eigen::Quaterniond orientation = s.orientation;
    if (sensors_.imuMounted())
      sensors_.imuAtMount(s.body_rates, simulator_.specificForceOf<kRotorFaults>(),
                          simulator_.angularAccelerationOf<kRotorFaults>(), s.orientation, &rate, &specific_force,
                          &orientation);
    if (flags_.noisy)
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
      if (flags_.noisy)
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
      if (flags_.noisy)
        o = odometry_model_.measure(o.position, o.orientation, o.linear_velocity, o.angular_velocity);
    }
  }
  // Then the GNSS receiver, barometer, magnetometer and rangefinder, each from its own
  // generators.
  if (due.anySensor())
    sensors_.sample(due, s, stepCount(), time(), flags_.noisy, &out->sensors);
  else
    out->sensors.clear();
}

void Vehicle::sample(const DueOutputs& due, VehicleSample* out)
{
  out->step = stepCount();
  out->time = time();
  out->state = simulator_.state();
  // noisy, the rotors with an active fault (for the markers), sensor_stamps: 4 bytes.
  static_cast<SampleFlags&>(*out) = flags_;
  if (sample_special_)
  {
    // Paused, or some fault acts: out of line, so that the samples of a vehicle
    // without either cost what they did before the faults.
    sampleSpecial(due, out);
    return;
  }
  takeSamples<false>(due, out);
}

__attribute__((noinline)) void Vehicle::sampleSpecial(const DueOutputs& due, VehicleSample* out)
{
  if (paused_)
  {
    // Held: no sample, so the noise models go on after the pause where they stopped.
    out->has_imu = false;
    out->has_odometry_sensor = false;
    out->sensors.clear();
    return;
  }
  if (simulator_.rotorFaultsActive())
    takeSamples<true>(due, out);  // the accelerations of the faulted rotors
  else
    takeSamples<false>(due, out);
  if (!flags_.sensor_stamps)
    return;
  // The faults act on the samples as taken: the models drew as without them. The IMU
  // and odometry samples' own stamps (VehicleSample::sensor_stamps), which a delay
  // fault moves back.
  out->imu_step = out->odometry_sensor_step = out->step;
  out->imu_time = out->odometry_sensor_time = out->time;
  applySensorFaults(due, out);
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
