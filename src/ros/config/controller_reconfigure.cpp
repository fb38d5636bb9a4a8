#include "quadcopter_sim/ros/config/controller_reconfigure.h"

#include <set>

#include "quadcopter_sim/ros/config/controller_config.h"
#include "quadcopter_sim/ros/config/reconfigure_util.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
std::map<std::string, double> gainKnobs(const ControllerGains& gains)
{
  ControllerGains copy = gains;
  std::map<std::string, double> knobs;
  for (const ParameterSpec& spec : controllerParameterTable().specs())
    if (const double* field = gainField(&copy, spec.key))
      knobs[reconfigureName(spec.key)] = *field;
  return knobs;
}

ControllerGains reconfigureGains(const ControllerGains& current, const std::map<std::string, double>& requested,
                                 double gravity, const std::string& ns, std::vector<ConfigProblem>* problems)
{
  ControllerGains next = current;
  ControllerGains old = current;
  std::set<std::string> rejected;
  for (const ParameterSpec& spec : controllerParameterTable().specs())
  {
    double* field = gainField(&next, spec.key);
    const auto it = requested.find(reconfigureName(spec.key));
    if (field == nullptr || it == requested.end() || it->second == *field)
      continue;
    const std::string reason = checkNumber(spec, it->second);
    if (reason.empty())
    {
      *field = it->second;
    }
    else
    {
      problems->push_back({ withSlash(ns) + spec.key, reason });
      rejected.insert(spec.key);
    }
  }
  // The checks between values (e.g. the vertical limit below gravity): a failing
  // field goes back to its current value.
  for (const ParameterProblem& problem : next.validate(gravity))
  {
    double* field = gainField(&next, problem.field);
    if (field == nullptr || rejected.count(problem.field) != 0)
      continue;
    *field = *gainField(&old, problem.field);
    problems->push_back({ withSlash(ns) + problem.field, problem.reason });
  }
  return next;
}

ControllerReconfigure::ControllerReconfigure(const ros::NodeHandle& private_nh, const ControllerGains& gains,
                                             double gravity, Apply apply)
  : server_(mutex_, private_nh), gains_(gains), gravity_(gravity), apply_(std::move(apply)), ns_(private_nh.getNamespace())
{
  // Start from the loaded gains, not the cfg's defaults, then listen.
  ControllerReconfigureConfig config = ControllerReconfigureConfig::__getDefault__();
  setReconfigureValues(&config, gainKnobs(gains_));
  server_.updateConfig(config);
  server_.setCallback([this](ControllerReconfigureConfig& c, std::uint32_t level) { onRequest(c, level); });
}

void ControllerReconfigure::onRequest(ControllerReconfigureConfig& config, std::uint32_t /*level*/)
{
  std::vector<ConfigProblem> problems;
  const ControllerGains next = reconfigureGains(gains_, reconfigureDoubles(config), gravity_, ns_, &problems);
  for (const ConfigProblem& problem : problems)
    ROS_WARN("quadcopter_sim controller: reconfigure rejected %s: %s; keeping the old value", problem.key.c_str(),
             problem.reason.c_str());
  const std::map<std::string, double> before = gainKnobs(gains_);
  const std::map<std::string, double> after = gainKnobs(next);
  for (const auto& knob : after)
    if (before.at(knob.first) != knob.second)
      ROS_INFO("quadcopter_sim controller: %s = %g (was %g)", knob.first.c_str(), knob.second, before.at(knob.first));
  gains_ = next;
  apply_(gains_);
  setReconfigureValues(&config, after);  // report what is in effect: the old value of a rejected knob
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
