#include "quadcopter_sim/faults.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace quadcopter_sim
{
namespace
{
const char* const kTargetNames[kFaultTargetCount] = { "rotor/1", "rotor/2",         "rotor/3", "rotor/4", "imu",
                                                      "odometry_sensor", "gnss", "baro",    "mag",     "range" };
const char* const kTypeNames[kFaultTypeCount] = { "off",   "stuck",       "efficiency",   "time_constant", "bias",
                                                  "noise_scale", "delay", "intermittent", "garbage" };
// Bias axes per sensor stream (sensorIndex()).
const int kBiasAxes[kSensorFaultTargetCount] = { 6, 6, 3, 1, 3, 1 };

std::string number(double value)
{
  std::ostringstream s;
  s << value;
  return s.str();
}

std::string values(const Fault& fault)
{
  std::string out = "[";
  for (int i = 0; i < fault.value_count; ++i)
    out += (i ? ", " : "") + number(fault.value[i]);
  return out + "]";
}
}  // namespace

const char* toString(FaultTarget target) { return kTargetNames[static_cast<int>(target)]; }
const char* toString(FaultType type) { return kTypeNames[static_cast<int>(type)]; }

bool parseFaultTarget(const std::string& name, FaultTarget* out)
{
  for (int i = 0; i < kFaultTargetCount; ++i)
    if (name == kTargetNames[i])
    {
      *out = static_cast<FaultTarget>(i);
      return true;
    }
  return false;
}

bool parseFaultType(const std::string& name, FaultType* out)
{
  for (int i = 0; i < kFaultTypeCount; ++i)
    if (name == kTypeNames[i])
    {
      *out = static_cast<FaultType>(i);
      return true;
    }
  return false;
}

int faultValueCount(FaultTarget target, FaultType type)
{
  if (isRotor(target))
  {
    switch (type)
    {
      case FaultType::kOff:
        return 0;
      case FaultType::kStuck:
        return 1;  // or 0: the speed it has
      case FaultType::kEfficiency:
      case FaultType::kTimeConstant:
        return 1;
      default:
        return -1;
    }
  }
  switch (type)
  {
    case FaultType::kOff:
    case FaultType::kStuck:
      return 0;
    case FaultType::kBias:
      return kBiasAxes[sensorIndex(target)];
    case FaultType::kNoiseScale:
    case FaultType::kDelay:
    case FaultType::kIntermittent:
    case FaultType::kGarbage:
      return 1;
    default:
      return -1;
  }
}

std::string faultProblem(const Fault& fault, const FaultLimits& limits)
{
  const std::string target = toString(fault.target);
  const std::string type = toString(fault.type);
  const int expected = faultValueCount(fault.target, fault.type);
  if (expected < 0)
    return type + " does not apply to " + target +
           (isRotor(fault.target) ? " (a rotor: off, stuck, efficiency, time_constant)" :
                                    " (a sensor: off, stuck, bias, noise_scale, delay, intermittent, garbage)");
  const bool stuck_rotor = isRotor(fault.target) && fault.type == FaultType::kStuck;
  if (!(fault.value_count == expected || (stuck_rotor && fault.value_count == 0)))
    return type + " of " + target + " takes " + (stuck_rotor ? "0 or 1" : std::to_string(expected)) + " value" +
           (expected == 1 && !stuck_rotor ? "" : "s") + " (got " + std::to_string(fault.value_count) + ")";
  for (int i = 0; i < fault.value_count; ++i)
    if (!std::isfinite(fault.value[i]))
      return "the values of " + type + " of " + target + " must be finite (got " + values(fault) + ")";
  if (!std::isfinite(fault.duration) || fault.duration < 0.0)
    return "duration must be finite and >= 0 [s] (got " + number(fault.duration) + ")";
  if (fault.duration > limits.max_duration)
    return "duration must be <= " + number(limits.max_duration) + " s (got " + number(fault.duration) + ")";
  if (!isRotor(fault.target) && !(limits.stream_rate[sensorIndex(fault.target)] > 0.0))
    return target + " is not enabled (" + target + "/enabled false)";
  const double v = fault.value_count > 0 ? fault.value[0] : 0.0;
  const std::string of = type + " of " + target;
  switch (fault.type)
  {
    case FaultType::kStuck:
      if (isRotor(fault.target) && fault.value_count == 1 && (v < 0.0 || v > limits.max_rotor_speed))
        return of + " must be in [0, max_rotor_speed = " + number(limits.max_rotor_speed) + "] rad/s (got " +
               number(v) + ")";
      break;
    case FaultType::kEfficiency:
    case FaultType::kIntermittent:
      if (v < 0.0 || v > 1.0)
        return of + " must be in [0, 1] (got " + number(v) + ")";
      break;
    case FaultType::kTimeConstant:
    case FaultType::kNoiseScale:
      if (v < 0.0)
        return of + " must be >= 0 (got " + number(v) + ")";
      break;
    case FaultType::kDelay:
    {
      if (!(v > 0.0) || v > limits.max_delay)
        return of + " must be in (0, " + number(limits.max_delay) + "] s (got " + number(v) + ")";
      const double periods = v * limits.stream_rate[sensorIndex(fault.target)];
      const double steps = v / limits.time_step;
      if (std::fabs(periods - std::round(periods)) > 1e-9 * std::max(1.0, periods) ||
          std::fabs(steps - std::round(steps)) > 1e-9 * std::max(1.0, steps))
        return of + " must be a whole number of its " + number(1.0 / limits.stream_rate[sensorIndex(fault.target)]) +
               " s period and of the physics step (got " + number(v) + " s)";
      break;
    }
    case FaultType::kGarbage:
      if (!(v == 0.0 || v == 1.0 || v == 2.0))
        return of + " must be 0 (NaN), 1 (+Inf) or 2 (-1e30) (got " + number(v) + ")";
      break;
    default:
      break;
  }
  return std::string();
}

InputResult makeFault(const std::string& target, const std::string& type, const std::vector<double>& value,
                      double duration, const FaultLimits& limits, Fault* out)
{
  InputResult result;
  Fault fault;
  if (!parseFaultTarget(target, &fault.target))
  {
    result.status = InputStatus::kRejected;
    result.reason = "rejected: unknown fault target \"" + target +
                    "\" (one of rotor/1..rotor/4, imu, odometry_sensor, gnss, baro, mag, range)";
    return result;
  }
  if (!parseFaultType(type, &fault.type))
  {
    result.status = InputStatus::kRejected;
    result.reason = "rejected: unknown fault type \"" + type +
                    "\" (one of off, stuck, efficiency, time_constant, bias, noise_scale, delay, intermittent, garbage)";
    return result;
  }
  if (value.size() > fault.value.size())
  {
    result.status = InputStatus::kRejected;
    result.reason = "rejected: " + type + " of " + target + " takes at most " + std::to_string(fault.value.size()) +
                    " values (got " + std::to_string(value.size()) + ")";
    return result;
  }
  for (std::size_t i = 0; i < value.size(); ++i)
    fault.value[i] = value[i];
  fault.value_count = static_cast<std::uint8_t>(value.size());
  fault.duration = duration;
  const std::string problem = faultProblem(fault, limits);
  if (!problem.empty())
  {
    result.status = InputStatus::kRejected;
    result.reason = "rejected: " + problem;
    return result;
  }
  *out = fault;
  return result;
}

std::string describe(const Fault& fault)
{
  std::string out = std::string(toString(fault.target)) + " " + toString(fault.type);
  if (fault.value_count == 1)
    out += " " + number(fault.value[0]);
  else if (fault.value_count > 1)
    out += " " + values(fault);
  if (fault.duration > 0.0)
    out += " for " + number(fault.duration) + " s";
  return out;
}

bool RotorFaults::any() const
{
  for (int i = 0; i < 4; ++i)
    if (efficiency[i] != 1.0 || time_constant[i] >= 0.0 || off[i] || stuck[i])
      return true;
  return false;
}

}  // namespace quadcopter_sim
