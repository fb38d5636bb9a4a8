// quadcopter_sim_offline: rotor commands from a bag or a CSV schedule in, the
// simulator's outputs into a bag, as fast as the machine goes. No master needed
// when the parameters come from YAML files.
#include <chrono>
#include <iostream>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <boost/program_options.hpp>

#include "quadcopter_sim/ros/conversions.h"
#include "quadcopter_sim/ros/offline.h"
#include "quadcopter_sim/ros/yaml_parameters.h"

namespace po = boost::program_options;
using namespace quadcopter_sim::ros_layer;

int main(int argc, char** argv)
{
  po::options_description options(
      "quadcopter_sim_offline: simulate rotor commands from a bag or a CSV schedule and write the outputs to a "
      "bag.\nOptions");
  std::vector<std::string> configs;
  std::string command_bag, command_topic, csv, output, ns, param_namespace, writer;
  double duration = -1.0, origin = -1.0;
  options.add_options()("help,h", "show this help")(
      "config,c", po::value(&configs),
      "YAML parameter file (repeatable; later files override earlier ones). Give config/default.yaml first.")(
      "param-namespace", po::value(&param_namespace),
      "read the parameters from this namespace of a running parameter server instead of YAML files")(
      "commands-bag,b", po::value(&command_bag), "bag with the rotor commands")(
      "command-topic,t", po::value(&command_topic)->default_value("/quadcopter/command/rotor_speeds"),
      "topic of the commands in the bag")("commands-csv", po::value(&csv),
                                          "CSV schedule: time [s], w1, w2, w3, w4 [rad/s] per line")(
      "output,o", po::value(&output)->required(), "output bag")(
      "namespace,n", po::value(&ns)->default_value("quadcopter"), "namespace of the output topics")(
      "duration,d", po::value(&duration),
      "simulated time to run [s] (default: until the last command plus one odom period)")(
      "single-thread",
      "write the bag on the simulating thread instead of a second one (same output; slower "
      "where two cores are free)")(
      "writer", po::value(&writer)->default_value("bag_writer"),
      "bag writer: bag_writer (the package's own, fast) or rosbag (rosbag::Bag; the same file, slower)")(
      "origin", po::value(&origin),
      "ROS time [s] of simulated time 0 (default: the first command's stamp rounded down to a whole second for "
      "bags recorded on a wall clock, 0 otherwise)");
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
    if (command_bag.empty() == csv.empty())
      throw po::error("give exactly one of --commands-bag and --commands-csv");
    if (configs.empty() == param_namespace.empty())
      throw po::error("give --config files or --param-namespace");
    if (writer != "bag_writer" && writer != "rosbag")
      throw po::error("--writer must be bag_writer or rosbag");
  }
  catch (const po::error& e)
  {
    std::cerr << "quadcopter_sim_offline: " << e.what() << "\n\n" << options << std::endl;
    return 2;
  }

  try
  {
    XmlRpc::XmlRpcValue tree;
    std::string resolved = "~";
    if (!param_namespace.empty())
    {
      ros::init(argc, argv, "quadcopter_sim_offline", ros::init_options::AnonymousName);
      if (!ros::master::check())
        throw std::runtime_error("no ROS master for --param-namespace");
      ros::param::get(param_namespace, tree);
      resolved = param_namespace;
    }
    else
    {
      tree = loadYamlFiles(configs);
      resolved = "(parameter files)";
    }
    SimulatorConfig config;
    const auto problems = loadSimulatorConfig(tree, resolved, &config);
    if (!problems.empty())
    {
      std::cerr << "quadcopter_sim_offline: invalid parameters (" << problems.size() << "):\n"
                << formatConfigProblems(problems);
      return 2;
    }
    ros::Time::init();
    const std::vector<TimedCommand> commands =
        csv.empty() ? readCommandsFromBag(command_bag, command_topic) : readCommandsFromCsv(csv);

    OfflineOptions run;
    run.ns = ns;
    if (origin >= 0.0)
      run.origin = stampAt(ros::Time(0, 0), origin);
    else if (!commands.empty() && commands.front().stamp.sec > 1000000)
      run.origin = ros::Time(commands.front().stamp.sec, 0);  // a wall-clock recording
    run.duration = duration;
    run.writer_thread = vm.count("single-thread") == 0;
    run.writer = writer == "rosbag" ? OfflineOptions::Writer::kRosbag : OfflineOptions::Writer::kBagWriter;
    if (duration < 0.0)
    {
      const double last = commands.empty() ? 0.0 : (commands.back().stamp - run.origin).toSec();
      run.duration = std::max(0.0, last) + 1.0 / config.odom_rate;
    }

    const auto start = std::chrono::steady_clock::now();
    const OfflineSummary summary = runOffline(config, commands, run, output);  // opens, writes, closes
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "quadcopter_sim_offline: " << summary.steps << " steps (" << run.duration << " s simulated) in "
              << wall << " s wall (" << (wall > 0 ? summary.steps / wall : 0.0) << " steps/s); " << summary.messages
              << " messages written to " << output << "; commands: " << summary.commands_applied << " applied ("
              << summary.commands_clamped << " clamped), " << summary.commands_rejected << " rejected" << std::endl;
  }
  catch (const std::exception& e)
  {
    std::cerr << "quadcopter_sim_offline: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
