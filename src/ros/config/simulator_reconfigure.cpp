#include "quadcopter_sim/ros/config/simulator_reconfigure.h"

#include <cmath>

#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
SimulatorKnobs checkSimulatorKnobs(const SimulatorKnobs& current, const SimulatorKnobs& requested, double max_wind,
                                   const std::string& ns, std::vector<ConfigProblem>* problems)
{
  SimulatorKnobs next = requested;
  if (requested.real_time_factor != current.real_time_factor)
  {
    const std::string reason =
        checkNumber(*simulatorParameterTable().find("real_time_factor"), requested.real_time_factor);
    if (!reason.empty())
    {
      problems->push_back({ withSlash(ns) + "real_time_factor", reason });
      next.real_time_factor = current.real_time_factor;
    }
  }
  if (requested.wind != current.wind)
  {
    VehicleLimits limits;
    limits.max_wind = max_wind;
    const std::string reason = limits.windProblem(requested.wind);
    if (!reason.empty())
    {
      problems->push_back({ withSlash(ns) + "wind", reason });
      next.wind = current.wind;
    }
  }
  return next;
}

void toReconfigureConfig(const SimulatorKnobs& knobs, SimulatorReconfigureConfig* config)
{
  config->real_time_factor = knobs.real_time_factor;
  config->paused = knobs.paused;
  config->wind_x = knobs.wind.x();
  config->wind_y = knobs.wind.y();
  config->wind_z = knobs.wind.z();
  config->noise_enabled = knobs.noise_enabled;
  config->markers_enabled = knobs.markers_enabled;
}

SimulatorKnobs fromReconfigureConfig(const SimulatorReconfigureConfig& config)
{
  SimulatorKnobs knobs;
  knobs.real_time_factor = config.real_time_factor;
  knobs.paused = config.paused;
  knobs.wind = Eigen::Vector3d(config.wind_x, config.wind_y, config.wind_z);
  knobs.noise_enabled = config.noise_enabled;
  knobs.markers_enabled = config.markers_enabled;
  return knobs;
}

SimulatorReconfigure::SimulatorReconfigure(const ros::NodeHandle& private_nh, const SimulatorKnobs& initial,
                                           double max_wind, Setters setters)
  : server_(mutex_, private_nh)
  , knobs_(initial)
  , max_wind_(max_wind)
  , setters_(std::move(setters))
  , ns_(private_nh.getNamespace())
{
  // Start from the node's values, not the cfg's defaults, then listen.
  SimulatorReconfigureConfig config = SimulatorReconfigureConfig::__getDefault__();
  toReconfigureConfig(knobs_, &config);
  server_.updateConfig(config);
  server_.setCallback([this](SimulatorReconfigureConfig& c, std::uint32_t level) { onRequest(c, level); });
}

void SimulatorReconfigure::onRequest(SimulatorReconfigureConfig& config, std::uint32_t /*level*/)
{
  std::vector<ConfigProblem> problems;
  const SimulatorKnobs requested = fromReconfigureConfig(config);
  SimulatorKnobs next = checkSimulatorKnobs(knobs_, requested, max_wind_, ns_, &problems);
  // Hand each accepted change to the node, which may refuse it.
  auto apply =
      [&](const char* key, bool changed, const std::function<std::string()>& set, const std::function<void()>& undo)
  {
    if (!changed)
      return;
    const std::string reason = set();
    if (reason.empty())
    {
      ROS_INFO("quadcopter_sim: reconfigured %s", key);
      return;
    }
    problems.push_back({ withSlash(ns_) + key, reason });
    undo();
  };
  apply(
      "real_time_factor", next.real_time_factor != knobs_.real_time_factor,
      [&] { return setters_.real_time_factor(next.real_time_factor); },
      [&] { next.real_time_factor = knobs_.real_time_factor; });
  apply(
      "paused", next.paused != knobs_.paused, [&] { return setters_.paused(next.paused); },
      [&] { next.paused = knobs_.paused; });
  apply(
      "wind", next.wind != knobs_.wind, [&] { return setters_.wind(next.wind); }, [&] { next.wind = knobs_.wind; });
  apply(
      "noise_enabled", next.noise_enabled != knobs_.noise_enabled,
      [&] { return setters_.noise_enabled(next.noise_enabled); }, [&] { next.noise_enabled = knobs_.noise_enabled; });
  apply(
      "markers_enabled", next.markers_enabled != knobs_.markers_enabled,
      [&] { return setters_.markers_enabled(next.markers_enabled); },
      [&] { next.markers_enabled = knobs_.markers_enabled; });
  for (const ConfigProblem& problem : problems)
    ROS_WARN("quadcopter_sim: reconfigure rejected %s: %s; keeping the old value", problem.key.c_str(),
             problem.reason.c_str());
  knobs_ = next;
  toReconfigureConfig(knobs_, &config);  // report what is in effect: the old value of a rejected knob
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
