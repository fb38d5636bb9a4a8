// quadcopter_sim_swarm_offline: a swarm offline. The inputs of every vehicle from one
// bag, on the topics the swarm node subscribes (/<name>/command/rotor_speeds, or for a
// vehicle with an in-process controller /<name>/setpoint, cmd_vel, cmd_vel_stamped,
// attitude_target and cmd_rotor_speeds; /<name>/wind and external_wrench for every
// vehicle), decoded, applied and counted as the swarm node does; the swarm's parameters
// from YAML files (the keys of the swarm node: config/default.yaml, then
// config/swarm.yaml, then yours) or a parameter namespace, the outputs of every
// vehicle into one bag, as fast as the machine goes. A long run shows its progress
// on stderr when that is a terminal.
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <boost/program_options.hpp>

#include "offline_cli.h"
#include "quadcopter_sim/ros/offline/offline.h"
#include "quadcopter_sim/ros/config/swarm_config.h"

namespace po = boost::program_options;
using namespace quadcopter_sim::ros_adapter;
using quadcopter_sim::CommandLevel;

namespace
{
const char* const kName = "quadcopter_sim_swarm_offline";

/// The in-process controllers' inputs per command level, as the swarm node's
/// diagnostics count them: "controller inputs: position 4 (1 rejected), ...".
std::string controllerInputs(const OfflineSummary& s)
{
  std::ostringstream text;
  text << "controller inputs:";
  const char* separator = " ";
  for (const CommandLevel level : { CommandLevel::kPosition, CommandLevel::kVelocity, CommandLevel::kAttitude,
                                    CommandLevel::kBodyRates, CommandLevel::kRotorSpeeds })
  {
    const auto l = static_cast<std::size_t>(level);
    text << separator << toString(level) << " " << s.controllers.accepted[l] + s.controllers.clamped[l] << " applied ("
         << s.controllers.clamped[l] << " clamped), " << s.controllers.rejected[l] << " rejected";
    separator = "; ";
  }
  return text.str();
}

/// The run of a valid command line; its exit status.
int simulate(int argc, char** argv, const OfflineCommandLine& line)
{
  std::string resolved;
  const XmlRpc::XmlRpcValue tree = loadParameterTree(line, argc, argv, kName, &resolved);
  SwarmConfig config;
  if (reportProblems(kName, loadSwarmConfig(tree, resolved, &config)))
    return 2;
  for (const std::string& key : unknownSwarmKeys(tree, resolved))
    std::cerr << kName << ": ignoring unknown parameter " << key << " (a typo?)" << std::endl;
  ros::Time::init();
  const SwarmInputs inputs = readSwarmInputsFromBag(line.command_bag, config, line.ns);
  if (inputs.inputs.empty())
    std::cerr << kName << ": no inputs in " << line.command_bag << " for any vehicle (topics "
              << swarmVehicleNamespace(line.ns, config.vehicles.front().name)
              << "/command/rotor_speeds, /setpoint, /cmd_vel, ...)" << std::endl;
  if (!inputs.unread_topics.empty())
  {
    std::cerr << kName << ": not reading " << inputs.unread_topics.size()
              << " input topics of the bag that no vehicle of the swarm takes (see --namespace; a vehicle with an "
                 "in-process controller does not read <name>/command/rotor_speeds, one without does not read "
                 "the controller's topics):";
    constexpr std::size_t kShown = 5;
    for (std::size_t i = 0; i < inputs.unread_topics.size() && i < kShown; ++i)
      std::cerr << " " << inputs.unread_topics[i];
    std::cerr << (inputs.unread_topics.size() > kShown ? " ..." : "") << std::endl;
  }
  const SimulatorConfig& timing = config.vehicles.front().simulator;  // the time keys are the swarm's
  const OfflineOptions run = runOptions(line, inputs.inputs.empty() ? nullptr : &inputs.inputs.front().stamp,
                                        inputs.inputs.empty() ? nullptr : &inputs.inputs.back().stamp,
                                        1.0 / timing.odom_rate);
  double wall = 0.0;
  const OfflineSummary s = runWithProgress(
      line, run, timing.options.time_step,
      [&](const OfflineOptions& o) { return runSwarmOffline(config, inputs.inputs, o, line.output); }, &wall);
  const double vehicle_steps = static_cast<double>(s.steps) * static_cast<double>(s.vehicles);
  std::cout << kName << ": " << s.vehicles << " vehicles, " << s.steps << " steps (" << run.duration
            << " s simulated) in " << wall << " s wall (" << (wall > 0 ? s.steps / wall : 0.0) << " steps/s, "
            << (wall > 0 ? vehicle_steps / wall : 0.0) << " vehicle-steps/s); " << s.messages
            << " messages written to " << line.output << "; rotor commands: " << s.commands_applied << " applied ("
            << s.commands_clamped << " clamped), " << s.commands_rejected << " rejected; " << controllerInputs(s)
            << "; disturbances: " << s.disturbances_applied << " applied, " << s.disturbances_rejected
            << " rejected; contacts: " << s.contacts << " (" << s.crashes << " crashes, " << s.pushes << " pushes)"
            << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  po::options_description options(
      "quadcopter_sim_swarm_offline: simulate a swarm from the inputs of its vehicles in one bag and write the "
      "outputs of every vehicle to one bag.\nOptions");
  OfflineCommandLine line;
  addCommonOptions(&options, &line, "",
                   "bag with the vehicles' inputs, on the swarm node's topics: <namespace>/<name>/"
                   "command/rotor_speeds (quadcopter_sim/RotorSpeeds), or for a vehicle with an in-process "
                   "controller <namespace>/<name>/setpoint, cmd_vel, cmd_vel_stamped, attitude_target, "
                   "cmd_rotor_speeds; for every vehicle <namespace>/<name>/wind and external_wrench",
                   "namespace of the swarm (the swarm node's): the vehicles' topics are <namespace>/<name>/...; "
                   "default: the root");
  return runTool(
      kName, argc, argv, options, &line,
      [&](const po::variables_map&)
      {
        if (line.command_bag.empty())
          throw po::error("give --commands-bag");
      },
      [&] { return simulate(argc, argv, line); });
}
