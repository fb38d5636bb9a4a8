#include "quadcopter_sim/ros/config/fault_config.h"

#include <cmath>

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using XmlRpc::XmlRpcValue;

bool contains(const std::string& text, const char* part)
{
  return text.find(part) != std::string::npos;
}

/// The string at `key` of `entry` into *out: false with a problem when it is absent or
/// not a string.
bool readText(ParameterReader& read, const std::string& entry_key, XmlRpcValue& entry, const char* key,
              std::string* out)
{
  if (!entry.hasMember(key))
  {
    read.problem(entry_key + "/" + key, "is missing (a string)");
    return false;
  }
  if (entry[key].getType() != XmlRpcValue::TypeString)
  {
    // YAML 1.1 reads an unquoted off (and on, yes, no) as a boolean.
    read.problem(entry_key + "/" + key, entry[key].getType() == XmlRpcValue::TypeBoolean ?
                                            "must be a string (quote it: YAML reads off as false)" :
                                            "must be a string");
    return false;
  }
  *out = static_cast<std::string>(entry[key]);
  return true;
}

/// The number at `key` of `entry` into *out (absent: *out kept when `optional`).
bool readNumber(ParameterReader& read, const std::string& entry_key, XmlRpcValue& entry, const char* key,
                bool optional, double* out)
{
  if (!entry.hasMember(key))
  {
    if (optional)
      return true;
    read.problem(entry_key + "/" + key, "is missing (a number [s])");
    return false;
  }
  if (!parameterToNumber(entry[key], out))
  {
    read.problem(entry_key + "/" + key, "must be a number [s]");
    return false;
  }
  return true;
}

/// `value`: absent (none), a number, or a list of numbers.
bool readValues(ParameterReader& read, const std::string& entry_key, XmlRpcValue& entry, std::vector<double>* out)
{
  out->clear();
  if (!entry.hasMember("value"))
    return true;
  XmlRpcValue& value = entry["value"];
  double number = 0.0;
  if (parameterToNumber(value, &number))
  {
    out->push_back(number);
    return true;
  }
  if (value.getType() == XmlRpcValue::TypeArray)
  {
    for (int i = 0; i < value.size(); ++i)
    {
      if (!parameterToNumber(value[i], &number))
      {
        read.problem(entry_key + "/value", "must be a number or a list of numbers");
        return false;
      }
      out->push_back(number);
    }
    return true;
  }
  read.problem(entry_key + "/value", "must be a number or a list of numbers");
  return false;
}
}  // namespace

std::string faultReasonField(const std::string& reason)
{
  if (contains(reason, "unknown fault target") || contains(reason, "is not enabled"))
    return "target";
  if (contains(reason, "unknown fault type") || contains(reason, "does not apply to"))
    return "type";
  if (contains(reason, "duration must"))
    return "duration";
  return "value";
}

void readFaultSchedule(ParameterReader& read, const FaultLimits& limits, std::vector<ScheduledFault>* faults)
{
  faults->clear();
  const XmlRpcValue* list = read.readList("faults");
  if (list == nullptr)
    return;
  XmlRpcValue entries(*list);  // XmlRpcValue's accessors are not const
  for (int i = 0; i < entries.size(); ++i)
  {
    const std::string key = "faults[" + std::to_string(i) + "]";
    XmlRpcValue& entry = entries[i];
    if (entry.getType() != XmlRpcValue::TypeStruct)
    {
      read.problem(key, std::string("must be a map of ") + kFaultEntryKeys);
      continue;
    }
    bool valid = true;
    for (auto it = entry.begin(); it != entry.end(); ++it)
      if (it->first != "at" && it->first != "target" && it->first != "type" && it->first != "value" &&
          it->first != "duration")
      {
        read.problem(key + "/" + it->first, std::string("is not a key of a fault (") + kFaultEntryKeys + ")");
        valid = false;
      }
    ScheduledFault scheduled;
    std::string target, type;
    std::vector<double> values;
    double duration = 0.0;
    valid = readNumber(read, key, entry, "at", false, &scheduled.at) && valid;
    if (valid && (!std::isfinite(scheduled.at) || scheduled.at < 0.0))
    {
      read.problem(key + "/at", "must be a finite number >= 0 [s] (got " + formatNumber(scheduled.at) + ")");
      valid = false;
    }
    valid = readText(read, key, entry, "target", &target) && valid;
    valid = readText(read, key, entry, "type", &type) && valid;
    valid = readValues(read, key, entry, &values) && valid;
    valid = readNumber(read, key, entry, "duration", true, &duration) && valid;
    if (!valid)
      continue;
    const InputResult made = makeFault(target, type, values, duration, limits, &scheduled.fault);
    if (!made.applied())
    {
      const std::string reason = made.reason.compare(0, 10, "rejected: ") == 0 ? made.reason.substr(10) : made.reason;
      read.problem(key + "/" + faultReasonField(reason), reason);
      continue;
    }
    faults->push_back(scheduled);
  }
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
