// quadcopter_sim_swarm_offline: a swarm offline. The commands of every vehicle from
// one bag (/<name>/command/rotor_speeds, or /<name>/setpoint for a vehicle with an
// in-process controller, as the swarm node subscribes them), the swarm's parameters
// from YAML files (the keys of the swarm node: config/default.yaml, then
// config/swarm.yaml, then yours) or a parameter namespace, the outputs of every
// vehicle into one bag, as fast as the machine goes. A long run shows its progress
// on stderr when that is a terminal.
#include <iostream>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <boost/program_options.hpp>

#include "offline_cli.h"
#include "quadcopter_sim/ros/offline.h"
#include "quadcopter_sim/ros/swarm_config.h"

namespace po = boost::program_options;
using namespace quadcopter_sim::ros_layer;

int main(int argc, char** argv)
{
  const char* const kName = "quadcopter_sim_swarm_offline";
  po::options_description options(
      "quadcopter_sim_swarm_offline: simulate a swarm from the commands of its vehicles in one bag and write the "
      "outputs of every vehicle to one bag.\nOptions");
  OfflineCommandLine line;
  addCommonOptions(&options, &line, "",
                   "bag with the vehicles' inputs: <namespace>/<name>/command/rotor_speeds "
                   "(quadcopter_sim/RotorSpeeds), or <namespace>/<name>/setpoint (geometry_msgs/PoseStamped) for "
                   "a vehicle with an in-process controller",
                   "namespace of the swarm (the swarm node's): the vehicles' topics are <namespace>/<name>/...; "
                   "default: the root");
  po::variables_map vm;
  try
  {
    po::store(po::parse_command_line(argc, argv, options), vm);
    if (vm.count("help"))
    {
      std::cout << options << std::endl;
      return 0;
    }
    po::notify(vm);
    if (line.command_bag.empty())
      throw po::error("give --commands-bag");
    checkCommonOptions(vm, &line);
  }
  catch (const po::error& e)
  {
    std::cerr << kName << ": " << e.what() << "\n\n" << options << std::endl;
    return 2;
  }

  try
  {
    std::string resolved;
    const XmlRpc::XmlRpcValue tree = loadParameterTree(line, argc, argv, kName, &resolved);
    SwarmConfig config;
    const auto problems = loadSwarmConfig(tree, resolved, &config);
    if (!problems.empty())
    {
      std::cerr << kName << ": invalid parameters (" << problems.size() << "):\n" << formatConfigProblems(problems);
      return 2;
    }
    for (const std::string& key : unknownSwarmKeys(tree, resolved))
      std::cerr << kName << ": ignoring unknown parameter " << key << " (a typo?)" << std::endl;
    ros::Time::init();
    const SwarmInputs inputs = readSwarmInputsFromBag(line.command_bag, config, line.ns);
    if (inputs.inputs.empty())
      std::cerr << kName << ": no inputs in " << line.command_bag << " for any vehicle (topics "
                << swarmVehicleNamespace(line.ns, config.vehicles.front().name) << "/command/rotor_speeds or /setpoint, ...)"
                << std::endl;
    if (!inputs.unread_topics.empty())
    {
      std::cerr << kName << ": not reading " << inputs.unread_topics.size()
                << " input topics of the bag that no vehicle of the swarm takes (see --namespace; a vehicle with an "
                   "in-process controller reads <name>/setpoint only):";
      constexpr std::size_t kShown = 5;
      for (std::size_t i = 0; i < inputs.unread_topics.size() && i < kShown; ++i)
        std::cerr << " " << inputs.unread_topics[i];
      std::cerr << (inputs.unread_topics.size() > kShown ? " ..." : "") << std::endl;
    }
    if (inputs.rejected_setpoints > 0)
      std::cerr << kName << ": " << inputs.rejected_setpoints << " setpoints rejected, the first: "
                << inputs.first_rejection << std::endl;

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
              << s.commands_clamped << " clamped), " << s.commands_rejected << " rejected; setpoints: "
              << s.setpoints_applied << " applied, " << s.setpoints_rejected + inputs.rejected_setpoints
              << " rejected; contacts: " << s.contacts << " (" << s.crashes << " crashes, " << s.pushes << " pushes)"
              << std::endl;
  }
  catch (const std::exception& e)
  {
    std::cerr << kName << ": " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
