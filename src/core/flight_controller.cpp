#include "quadcopter_sim/flight_controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "quadcopter_sim/rotation.h"

namespace quadcopter_sim
{
namespace
{
std::string show(double value)
{
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

/// How far below the vehicle the landing's descending setpoint may run ahead [m]:
/// enough to press onto the ground with a thrust well below the weight, bounded so
/// the setpoint does not run away while the vehicle stands.
constexpr double kLandingLead = 0.5;
/// Quaternions of attitude targets must have unit norm within this.
constexpr double kQuaternionNormTolerance = 1e-3;

double yawOf(const State& state)
{
  return eulerFromQuaternion(state.orientation).z();
}

/// The plausibility bounds of the inputs (VehicleLimits), with the Vehicle's reasons.
std::string positionBeyond(const VehicleLimits& limits, const Eigen::Vector3d& position)
{
  return beyondLimit("position", position.stableNorm(), "max_position", limits.max_position, "m");
}

std::string velocityBeyond(const VehicleLimits& limits, const Eigen::Vector3d& velocity)
{
  return beyondLimit("velocity", velocity.stableNorm(), "max_velocity", limits.max_velocity, "m/s");
}

/// Body rates per axis (the largest |component|), as the controller limits them
/// (Controller::limitRates()).
std::string ratesBeyond(const VehicleLimits& limits, const Eigen::Vector3d& body_rates)
{
  return beyondLimit("body rate", body_rates.cwiseAbs().maxCoeff(), "max_body_rate", limits.max_body_rate, "rad/s");
}

bool isInputLevel(CommandLevel level)
{
  return level == CommandLevel::kPosition || level == CommandLevel::kVelocity || level == CommandLevel::kAttitude ||
         level == CommandLevel::kBodyRates || level == CommandLevel::kRotorSpeeds;
}
}  // namespace

const char* toString(CommandLevel level)
{
  switch (level)
  {
    case CommandLevel::kNone:
      return "none";
    case CommandLevel::kPosition:
      return "position";
    case CommandLevel::kVelocity:
      return "velocity";
    case CommandLevel::kAttitude:
      return "attitude";
    case CommandLevel::kBodyRates:
      return "body_rates";
    case CommandLevel::kRotorSpeeds:
      return "rotor_speeds";
    case CommandLevel::kHold:
      return "hold";
    case CommandLevel::kLand:
      return "land";
  }
  return "unknown";
}

double FlightControllerOptions::timeout(CommandLevel level) const
{
  switch (level)
  {
    case CommandLevel::kPosition:
      return position_timeout;
    case CommandLevel::kVelocity:
      return velocity_timeout;
    case CommandLevel::kAttitude:
      return attitude_timeout;
    case CommandLevel::kBodyRates:
      return body_rate_timeout;
    case CommandLevel::kRotorSpeeds:
      return rotor_speed_timeout;
    case CommandLevel::kHold:
      return hold_timeout;
    default:
      return 0.0;
  }
}

std::vector<ParameterProblem> FlightControllerOptions::validate() const
{
  std::vector<ParameterProblem> problems;
  const std::pair<const char*, double> timeouts[] = {
    { "timeouts/position", position_timeout },     { "timeouts/velocity", velocity_timeout },
    { "timeouts/attitude", attitude_timeout },     { "timeouts/body_rates", body_rate_timeout },
    { "timeouts/rotor_speeds", rotor_speed_timeout }, { "timeouts/hold", hold_timeout },
  };
  for (const auto& timeout : timeouts)
  {
    if (!std::isfinite(timeout.second) || timeout.second < 0.0)
      problems.push_back({ timeout.first, "must be >= 0 s, 0 = never (got " + show(timeout.second) + ")" });
  }
  const std::pair<const char*, double> positive[] = {
    { "landing/speed", landing_speed },
    { "landing/landed_speed", landed_speed },
    { "landing/landed_time", landed_time },
  };
  for (const auto& value : positive)
  {
    if (!std::isfinite(value.second) || value.second <= 0.0)
      problems.push_back({ value.first, "must be positive (got " + show(value.second) + ")" });
  }
  if (!(landed_thrust_ratio > 0.0 && landed_thrust_ratio < 1.0))
    problems.push_back({ "landing/landed_thrust_ratio", "must be in (0, 1) (got " + show(landed_thrust_ratio) + ")" });
  return problems;
}

namespace
{
Controller makeController(const Parameters& vehicle, const ControllerGains& gains,
                          const FlightControllerOptions& options, const VehicleLimits& limits)
{
  std::vector<ParameterProblem> problems = vehicle.validate();
  for (const ParameterProblem& problem : gains.validate(vehicle.gravity))
    problems.push_back(problem);
  for (const ParameterProblem& problem : options.validate())
    problems.push_back(problem);
  for (const ParameterProblem& problem : limits.validate())
    problems.push_back(problem);
  if (!problems.empty())
    throw std::invalid_argument("invalid controller parameters:\n" + formatProblems(problems));
  return Controller(vehicle, gains);
}
}  // namespace

FlightController::FlightController(const Parameters& vehicle, const ControllerGains& gains,
                                   const FlightControllerOptions& options, const VehicleLimits& limits)
  : controller_(makeController(vehicle, gains, options, limits)), options_(options), limits_(limits)
{
}

void FlightController::event(const std::string& text)
{
  events_.push_back(text);
}

std::vector<std::string> FlightController::takeEvents()
{
  std::vector<std::string> events;
  events.swap(events_);
  return events;
}

std::uint64_t FlightController::rejectedInputs() const
{
  std::uint64_t sum = 0;
  for (const InputCounters& counters : counters_)
    sum += counters.rejected;
  return sum;
}

void FlightController::switchTo(CommandLevel level, const std::string& why)
{
  if (level == level_)
    return;
  event(std::string("level ") + toString(level_) + " -> " + toString(level) + " (" + why + ")");
  level_ = level;
  // The levels that take a reference from the state take it at their next update.
  hold_valid_ = false;
  land_valid_ = false;
  velocity_yaw_valid_ = false;
}

InputResult FlightController::refuse(CommandLevel level, const std::string& reason)
{
  InputCounters& counters = counters_[static_cast<int>(level)];
  ++counters.rejected;
  InputResult result;
  result.status = InputStatus::kRejected;
  result.reason = "rejected: " + reason;  // as the Vehicle's answers (input_result.h)
  counters.last_rejection = result.reason;
  return result;
}

InputResult FlightController::reject(CommandLevel level, const std::string& reason)
{
  return refuse(level, reason);
}

bool FlightController::admit(double time, CommandLevel level, InputResult* result)
{
  if (!std::isfinite(time))
  {
    *result = refuse(level, "non-finite time");
    return false;
  }
  if (armed_)
    return true;
  if (options_.arm_on_first_setpoint && !ever_armed_)
  {
    armed_ = true;
    ever_armed_ = true;
    landed_since_ = -1.0;
    event(std::string("armed by the first input (") + toString(level) + ")");
    return true;
  }
  *result = refuse(level, ever_armed_ ? "disarmed: arm again before sending commands"
                                      : "disarmed: arm before sending commands (arm_on_first_setpoint is off)");
  return false;
}

InputResult FlightController::take(double time, CommandLevel level, InputResult result)
{
  InputCounters& counters = counters_[static_cast<int>(level)];
  if (result.status == InputStatus::kClamped)
    ++counters.clamped;
  else
    ++counters.accepted;
  have_input_ = true;
  last_input_time_ = time;
  input_level_ = level;
  switchTo(level, std::string("new ") + toString(level) + " input");
  return result;
}

InputResult FlightController::setPosition(double time, const Setpoint& setpoint)
{
  if (!setpoint.position.allFinite() || !std::isfinite(setpoint.yaw) || !setpoint.velocity.allFinite())
    return refuse(CommandLevel::kPosition, "non-finite position or yaw");
  std::string absurd = positionBeyond(limits_, setpoint.position);
  if (absurd.empty())
    absurd = velocityBeyond(limits_, setpoint.velocity);
  if (!absurd.empty())
    return refuse(CommandLevel::kPosition, absurd);
  InputResult result;
  if (!admit(time, CommandLevel::kPosition, &result))
    return result;
  position_ = setpoint;
  return take(time, CommandLevel::kPosition, result);
}

InputResult FlightController::setVelocity(double time, const VelocityCommand& command)
{
  if (!command.velocity.allFinite() || !std::isfinite(command.yaw_rate))
    return refuse(CommandLevel::kVelocity, "non-finite velocity or yaw rate");
  std::string absurd = velocityBeyond(limits_, command.velocity);
  if (absurd.empty())
    absurd = beyondLimit("yaw rate", std::abs(command.yaw_rate), "max_body_rate", limits_.max_body_rate, "rad/s");
  if (!absurd.empty())
    return refuse(CommandLevel::kVelocity, absurd);
  InputResult result;
  bool clamped = false;
  VelocityCommand limited = command;
  limited.velocity = controller_.limitVelocity(command.velocity, &clamped);
  const double max_yaw_rate = controller_.gains().max_yaw_rate;
  if (std::abs(limited.yaw_rate) > max_yaw_rate)
  {
    limited.yaw_rate = std::copysign(max_yaw_rate, limited.yaw_rate);
    clamped = true;
  }
  if (clamped)
  {
    result.status = InputStatus::kClamped;
    result.reason = "clamped: velocity limited to " + show(controller_.gains().max_horizontal_speed) +
                    " m/s horizontally, " + show(controller_.gains().max_vertical_speed) + " m/s vertically and " +
                    show(max_yaw_rate) + " rad/s of yaw rate";
  }
  if (!admit(time, CommandLevel::kVelocity, &result))
    return result;
  velocity_ = limited;
  return take(time, CommandLevel::kVelocity, result);
}

namespace
{
/// Empty when the thrust is usable, else why not.
std::string thrustProblem(double thrust, double max_thrust)
{
  if (!std::isfinite(thrust))
    return "non-finite thrust";
  if (thrust < 0.0 || thrust > max_thrust)
    return "thrust " + show(thrust) + " N out of range [0, " + show(max_thrust) + "] N";
  return "";
}
}  // namespace

InputResult FlightController::setAttitude(double time, const AttitudeSetpoint& target)
{
  if (!target.orientation.coeffs().allFinite() || !target.body_rates.allFinite())
    return refuse(CommandLevel::kAttitude, "non-finite orientation or body rates");
  const double norm = target.orientation.norm();
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance)
    return refuse(CommandLevel::kAttitude,
                  "bad quaternion: norm " + show(norm) + " is not 1 (within " + show(kQuaternionNormTolerance) + ")");
  const std::string thrust = thrustProblem(target.thrust, maxThrust(controller_.vehicle()));
  if (!thrust.empty())
    return refuse(CommandLevel::kAttitude, thrust);
  const std::string absurd = ratesBeyond(limits_, target.body_rates);
  if (!absurd.empty())
    return refuse(CommandLevel::kAttitude, absurd);
  InputResult result;
  if (!admit(time, CommandLevel::kAttitude, &result))
    return result;
  attitude_ = target;
  attitude_.orientation.normalize();
  return take(time, CommandLevel::kAttitude, result);
}

InputResult FlightController::setBodyRates(double time, const RateSetpoint& target)
{
  if (!target.body_rates.allFinite())
    return refuse(CommandLevel::kBodyRates, "non-finite body rates");
  const std::string thrust = thrustProblem(target.thrust, maxThrust(controller_.vehicle()));
  if (!thrust.empty())
    return refuse(CommandLevel::kBodyRates, thrust);
  const std::string absurd = ratesBeyond(limits_, target.body_rates);
  if (!absurd.empty())
    return refuse(CommandLevel::kBodyRates, absurd);
  InputResult result;
  bool clamped = false;
  RateSetpoint limited = target;
  limited.body_rates = controller_.limitRates(target.body_rates, &clamped);
  if (clamped)
  {
    result.status = InputStatus::kClamped;
    result.reason = "clamped: body rates limited to " + show(controller_.gains().max_roll_pitch_rate) +
                    " rad/s (roll, pitch) and " + show(controller_.gains().max_yaw_rate) + " rad/s (yaw)";
  }
  if (!admit(time, CommandLevel::kBodyRates, &result))
    return result;
  rates_ = limited;
  return take(time, CommandLevel::kBodyRates, result);
}

InputResult FlightController::setRotorSpeeds(double time, const Eigen::Vector4d& rotor_speeds)
{
  if (!rotor_speeds.allFinite() || (rotor_speeds.array() < 0.0).any())
    return refuse(CommandLevel::kRotorSpeeds, "rotor speeds must be finite and >= 0 rad/s");
  InputResult result;
  const double max_speed = controller_.vehicle().max_rotor_speed;
  if ((rotor_speeds.array() > max_speed).any())
  {
    result.status = InputStatus::kClamped;
    result.reason = "clamped: rotor speeds limited to " + show(max_speed) + " rad/s";
  }
  if (!admit(time, CommandLevel::kRotorSpeeds, &result))
    return result;
  rotor_speeds_ = rotor_speeds.cwiseMin(max_speed);
  return take(time, CommandLevel::kRotorSpeeds, result);
}

InputResult FlightController::arm(double time)
{
  InputResult result;
  if (!std::isfinite(time))
  {
    result.status = InputStatus::kRejected;
    result.reason = "rejected: non-finite time";
    return result;
  }
  if (armed_)
  {
    result.reason = "already armed";
    return result;
  }
  armed_ = true;
  ever_armed_ = true;
  landed_since_ = -1.0;
  // Nothing to follow yet: hold where it is (and land after the hold timeout).
  level_ = CommandLevel::kNone;
  switchTo(CommandLevel::kHold, "armed on request");
  event("armed on request");
  return result;
}

InputResult FlightController::disarm(double /*time*/)
{
  InputResult result;
  if (!armed_)
  {
    result.reason = "already disarmed";
    return result;
  }
  armed_ = false;
  switchTo(CommandLevel::kNone, "disarmed");
  event("disarmed on request");
  return result;
}

FlightOutput FlightController::update(double time, const State& state)
{
  if (have_update_time_ && time < last_update_time_)
  {
    // Time went back (the simulation was reset): the ages and durations measured so
    // far mean nothing on the new time line, so they start again from now.
    event("time went back from " + show(last_update_time_) + " s to " + show(time) + " s: timeouts restart");
    last_input_time_ = time;
    hold_since_ = time;
    landed_since_ = -1.0;
    last_update_time_ = time;
  }
  const double dt = have_update_time_ ? time - last_update_time_ : 0.0;
  have_update_time_ = true;
  last_update_time_ = time;

  FlightOutput out;
  out.active = ever_armed_;
  if (!armed_)
    return out;

  // Timeouts: an input level without input falls back to holding, a hold to landing.
  if (isInputLevel(level_))
  {
    const double timeout = options_.timeout(level_);
    if (timeout > 0.0 && time - last_input_time_ > timeout)
      switchTo(CommandLevel::kHold, std::string("no ") + toString(level_) + " input for " + show(timeout) + " s");
  }
  if (level_ == CommandLevel::kHold && hold_valid_ && options_.hold_timeout > 0.0 &&
      time - hold_since_ > options_.hold_timeout)
    switchTo(CommandLevel::kLand, "held for " + show(options_.hold_timeout) + " s");

  const Controller& c = controller_;
  switch (level_)
  {
    case CommandLevel::kPosition:
      out.control = c.compute(state, position_);
      break;
    case CommandLevel::kVelocity:
    {
      if (!velocity_yaw_valid_)
      {
        velocity_yaw_ = yawOf(state);
        velocity_yaw_valid_ = true;
      }
      else
        velocity_yaw_ = wrapAngle(velocity_yaw_ + velocity_.yaw_rate * dt);
      VelocitySetpoint target;
      target.velocity = velocity_.velocity;
      if (velocity_.frame == VelocityFrame::kBody)  // the heading frame: turned by the measured yaw
        target.velocity = Eigen::AngleAxisd(yawOf(state), Eigen::Vector3d::UnitZ()) * velocity_.velocity;
      target.yaw = velocity_yaw_;
      target.yaw_rate = velocity_.yaw_rate;
      out.control = c.compute(state, target);
      break;
    }
    case CommandLevel::kAttitude:
      out.control = c.compute(state, attitude_);
      break;
    case CommandLevel::kBodyRates:
      out.control = c.compute(state, rates_);
      break;
    case CommandLevel::kRotorSpeeds:
      out.control.rotor_speeds = rotor_speeds_;
      unmixSquared(c.vehicle(), rotor_speeds_.cwiseAbs2(), &out.control.thrust, &out.control.torque);
      break;
    case CommandLevel::kHold:
      if (!hold_valid_)
      {
        hold_ = Setpoint();
        hold_.position = state.position;
        hold_.yaw = yawOf(state);
        hold_since_ = time;
        hold_valid_ = true;
      }
      out.control = c.compute(state, hold_);
      break;
    case CommandLevel::kLand:
      if (!land_valid_)
      {
        land_ = Setpoint();
        land_.position = state.position;
        land_.yaw = yawOf(state);
        land_.velocity = Eigen::Vector3d(0.0, 0.0, -options_.landing_speed);
        land_valid_ = true;
      }
      else
      {
        // The setpoint descends at the landing speed; on the ground it runs ahead by
        // at most kLandingLead, which presses the vehicle down with less than its weight.
        land_.position.z() = std::max(land_.position.z() - options_.landing_speed * dt,
                                      state.position.z() - kLandingLead);
      }
      out.control = c.compute(state, land_);
      break;
    case CommandLevel::kNone:
      break;
  }

  // Landed: the thrust asked for is below the weight and the vehicle does not move,
  // for landed_time: it stands on something. Disarm.
  const Parameters& v = c.vehicle();
  const bool landed = out.control.thrust < options_.landed_thrust_ratio * v.mass * v.gravity &&
                      state.velocity.norm() < options_.landed_speed;
  if (!landed)
    landed_since_ = -1.0;
  else if (landed_since_ < 0.0)
    landed_since_ = time;
  else if (time - landed_since_ >= options_.landed_time)
  {
    armed_ = false;
    switchTo(CommandLevel::kNone, "landed");
    event("disarmed by itself: landed (thrust below " + show(options_.landed_thrust_ratio) + " m g, speed below " +
          show(options_.landed_speed) + " m/s for " + show(options_.landed_time) + " s)");
    landed_since_ = -1.0;
    out = FlightOutput();
    out.active = true;
    return out;
  }

  out.armed = true;
  out.level = level_;
  out.rotor_speeds = out.control.rotor_speeds;
  return out;
}

}  // namespace quadcopter_sim
