#include "offline_cli.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>

#include <ros/ros.h>

#include "quadcopter_sim/progress_line.h"
#include "quadcopter_sim/ros/interface/conversions.h"
#include "quadcopter_sim/ros/config/yaml_parameters.h"

namespace po = boost::program_options;

namespace quadcopter_sim
{
namespace ros_adapter
{
void addCommonOptions(po::options_description* options, OfflineCommandLine* line, const std::string& default_ns,
                      const std::string& commands_bag, const std::string& ns)
{
  options->add_options()("help,h", "show this help")(
      "config,c", po::value(&line->configs),
      "YAML parameter file (repeatable; later files override earlier ones). Give config/default.yaml first.")(
      "param-namespace", po::value(&line->param_namespace),
      "read the parameters from this namespace of a running parameter server instead of YAML files")(
      "commands-bag,b", po::value(&line->command_bag), commands_bag.c_str())(
      "output,o", po::value(&line->output)->required(), "output bag")(
      "namespace,n", po::value(&line->ns)->default_value(default_ns), ns.c_str())(
      "duration,d", po::value(&line->duration),
      "simulated time to run [s] (default: until the last command plus one odom period)")(
      "single-thread",
      "write the bag on the simulating thread instead of a second one (same output; slower "
      "where two cores are free)")(
      "writer", po::value(&line->writer)->default_value("bag_writer"),
      "bag writer: bag_writer (the package's own, fast) or rosbag (rosbag::Bag; the same file, slower)")(
      "origin", po::value(&line->origin),
      "ROS time [s] of simulated time 0 (default: the first command's stamp rounded down to a whole second for "
      "bags recorded on a wall clock, 0 otherwise)")(
      "no-progress", "no progress line (there is none anyway when stderr is not a terminal)");
}

void checkCommonOptions(const po::variables_map& vm, OfflineCommandLine* line)
{
  if (line->configs.empty() == line->param_namespace.empty())
    throw po::error("give --config files or --param-namespace");
  if (line->writer != "bag_writer" && line->writer != "rosbag")
    throw po::error("--writer must be bag_writer or rosbag");
  if (vm.count("duration") && !(std::isfinite(line->duration) && line->duration >= 0.0))
    throw po::error("--duration must be a finite number >= 0 [s]");
  if (vm.count("origin") && !(std::isfinite(line->origin) && line->origin >= 0.0))
    throw po::error("--origin must be a finite number >= 0 [s]");
  line->single_thread = vm.count("single-thread") != 0;
  line->progress = vm.count("no-progress") == 0;
}

XmlRpc::XmlRpcValue loadParameterTree(const OfflineCommandLine& line, int argc, char** argv,
                                      const std::string& node_name, std::string* resolved)
{
  XmlRpc::XmlRpcValue tree;
  if (!line.param_namespace.empty())
  {
    ros::init(argc, argv, node_name, ros::init_options::AnonymousName);
    if (!ros::master::check())
      throw std::runtime_error("no ROS master for --param-namespace");
    ros::param::get(line.param_namespace, tree);
    *resolved = line.param_namespace;
  }
  else
  {
    tree = loadYamlFiles(line.configs);
    *resolved = "(parameter files)";
  }
  return tree;
}

OfflineOptions runOptions(const OfflineCommandLine& line, const ros::Time* first, const ros::Time* last, double tail)
{
  OfflineOptions run;
  run.ns = line.ns;
  if (line.origin >= 0.0)
    run.origin = stampAt(ros::Time(0, 0), line.origin);
  else if (first != nullptr && first->sec > 1000000)
    run.origin = ros::Time(first->sec, 0);  // a wall-clock recording
  run.duration = line.duration;
  if (line.duration < 0.0)
  {
    const double end = last == nullptr ? 0.0 : (*last - run.origin).toSec();
    run.duration = std::max(0.0, end) + tail;
  }
  run.writer_thread = !line.single_thread;
  run.writer = line.writer == "rosbag" ? OfflineOptions::Writer::kRosbag : OfflineOptions::Writer::kBagWriter;
  return run;
}

OfflineSummary runWithProgress(const OfflineCommandLine& line, OfflineOptions options, double time_step,
                               const std::function<OfflineSummary(const OfflineOptions&)>& run, double* wall)
{
  using Clock = std::chrono::steady_clock;
  const auto seconds = [] { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); };
  const auto steps = static_cast<std::uint64_t>(std::llround(options.duration / time_step));
  ProgressLine progress(options.duration, steps, seconds, line.progress && isatty(STDERR_FILENO) == 1, &std::cerr);
  options.progress = [&progress](std::uint64_t done, std::uint64_t) { progress.update(done); };
  const auto start = Clock::now();
  OfflineSummary summary;
  try
  {
    summary = run(options);
  }
  catch (...)
  {
    progress.finish();
    throw;
  }
  progress.finish();
  *wall = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

int runTool(const std::string& name, int argc, char** argv, const po::options_description& options,
            OfflineCommandLine* line, const std::function<void(const po::variables_map&)>& check,
            const std::function<int()>& run)
{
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
    check(vm);
    checkCommonOptions(vm, line);
  }
  catch (const po::error& e)
  {
    std::cerr << name << ": " << e.what() << "\n\n" << options << std::endl;
    return 2;
  }
  try
  {
    return run();
  }
  catch (const std::exception& e)
  {
    std::cerr << name << ": " << e.what() << std::endl;
    return 1;
  }
}

bool reportProblems(const std::string& name, const std::vector<ConfigProblem>& problems)
{
  if (problems.empty())
    return false;
  std::cerr << name << ": " << ParameterError(problems).what();
  return true;
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
