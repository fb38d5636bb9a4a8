// Reading and writing the knobs of a dynamic_reconfigure config by name, for any
// generated config type (through its message form, so no field is named by hand).
#pragma once

#include <map>
#include <string>

#include <dynamic_reconfigure/Config.h>

namespace quadcopter_sim
{
namespace ros_adapter
{
/// The dynamic_reconfigure name of a parameter key: "position/kp_xy" -> "position_kp_xy".
inline std::string reconfigureName(std::string key)
{
  for (char& c : key)
    if (c == '/')
      c = '_';
  return key;
}

template <class Config>
std::map<std::string, double> reconfigureDoubles(const Config& config)
{
  dynamic_reconfigure::Config message;
  config.__toMessage__(message);
  std::map<std::string, double> values;
  for (const auto& parameter : message.doubles)
    values[parameter.name] = parameter.value;
  return values;
}

template <class Config>
std::map<std::string, bool> reconfigureBools(const Config& config)
{
  dynamic_reconfigure::Config message;
  config.__toMessage__(message);
  std::map<std::string, bool> values;
  for (const auto& parameter : message.bools)
    values[parameter.name] = parameter.value;
  return values;
}

/// Sets the knobs named in `doubles` and `bools`; the others keep their values.
template <class Config>
void setReconfigureValues(Config* config, const std::map<std::string, double>& doubles,
                          const std::map<std::string, bool>& bools = {})
{
  dynamic_reconfigure::Config message;
  config->__toMessage__(message);
  for (auto& parameter : message.doubles)
  {
    const auto it = doubles.find(parameter.name);
    if (it != doubles.end())
      parameter.value = it->second;
  }
  for (auto& parameter : message.bools)
  {
    const auto it = bools.find(parameter.name);
    if (it != bools.end())
      parameter.value = it->second;
  }
  config->__fromMessage__(message);
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
