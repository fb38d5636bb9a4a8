// quadcopter_sim_offline: rotor commands from a bag or a CSV schedule in, the
// simulator's outputs into a bag, as fast as the machine goes. No master needed
// when the parameters come from YAML files. A long run shows its progress on stderr
// when that is a terminal.
#include <iostream>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <boost/program_options.hpp>

#include "offline_cli.h"
#include "quadcopter_sim/ros/offline/offline.h"

namespace po = boost::program_options;
using namespace quadcopter_sim::ros_adapter;

namespace
{
const char* const kName = "quadcopter_sim_offline";

/// The run of a valid command line; its exit status.
int simulate(int argc, char** argv, const OfflineCommandLine& line, const std::string& command_topic,
             const std::string& csv)
{
  std::string resolved;
  const XmlRpc::XmlRpcValue tree = loadParameterTree(line, argc, argv, kName, &resolved);
  SimulatorConfig config;
  if (reportProblems(kName, loadSimulatorConfig(tree, resolved, &config)))
    return 2;
  ros::Time::init();
  const std::vector<TimedCommand> commands =
      csv.empty() ? readCommandsFromBag(line.command_bag, command_topic) : readCommandsFromCsv(csv);

  const OfflineOptions run = runOptions(line, commands.empty() ? nullptr : &commands.front().stamp,
                                        commands.empty() ? nullptr : &commands.back().stamp, 1.0 / config.odom_rate);
  double wall = 0.0;
  const OfflineSummary summary = runWithProgress(
      line, run, config.options.time_step,
      [&](const OfflineOptions& o) { return runOffline(config, commands, o, line.output); },  // opens, writes, closes
      &wall);
  std::cout << kName << ": " << summary.steps << " steps (" << run.duration << " s simulated) in " << wall
            << " s wall (" << (wall > 0 ? summary.steps / wall : 0.0) << " steps/s); " << summary.messages
            << " messages written to " << line.output << "; commands: " << summary.commands_applied << " applied ("
            << summary.commands_clamped << " clamped), " << summary.commands_rejected << " rejected" << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  po::options_description options(
      "quadcopter_sim_offline: simulate rotor commands from a bag or a CSV schedule and write the outputs to a "
      "bag.\nOptions");
  OfflineCommandLine line;
  std::string command_topic, csv;
  addCommonOptions(&options, &line, "quadcopter", "bag with the rotor commands", "namespace of the topics");
  options.add_options()("command-topic,t",
                        po::value(&command_topic)->default_value("/quadcopter/command/rotor_speeds"),
                        "topic of the commands in the bag")(
      "commands-csv", po::value(&csv), "CSV schedule: time [s], w1, w2, w3, w4 [rad/s] per line");
  return runTool(
      kName, argc, argv, options, &line,
      [&](const po::variables_map&)
      {
        if (line.command_bag.empty() == csv.empty())
          throw po::error("give exactly one of --commands-bag and --commands-csv");
      },
      [&] { return simulate(argc, argv, line, command_topic, csv); });
}
