// What the two offline tools (quadcopter_sim_offline for one vehicle,
// quadcopter_sim_swarm_offline for a swarm) share on the command line: the parameter
// files or namespace, the bags, the run's time, the writer, the progress line on a
// terminal, the timing of the summary, and the frame of main() (help, errors and
// exit statuses). Not installed: the tools' own code.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <boost/program_options.hpp>
#include <ros/time.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include "quadcopter_sim/ros/config/parameter_table.h"
#include "quadcopter_sim/ros/offline/offline.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
struct OfflineCommandLine
{
  std::vector<std::string> configs;
  std::string param_namespace;
  std::string command_bag;
  std::string output;
  std::string ns;
  std::string writer = "bag_writer";
  double duration = -1.0;  ///< < 0: not given
  double origin = -1.0;    ///< < 0: not given
  bool single_thread = false;
  bool progress = true;  ///< --no-progress turns it off
};

/// Adds the options of both tools (config, param-namespace, output, namespace with
/// the default `default_ns`, duration, origin, single-thread, writer, no-progress)
/// to `options`, writing into `line`. `commands_bag` and `ns` describe --commands-bag
/// and --namespace.
void addCommonOptions(boost::program_options::options_description* options, OfflineCommandLine* line,
                      const std::string& default_ns, const std::string& commands_bag, const std::string& ns);

/// After notify(): checks the options added above (throws boost::program_options::error).
void checkCommonOptions(const boost::program_options::variables_map& vm, OfflineCommandLine* line);

/// The parameter tree: the YAML files merged in order, or the namespace of a running
/// parameter server (then ROS is initialised as `node_name`). `resolved` is what the
/// keys are reported under. Throws std::runtime_error.
XmlRpc::XmlRpcValue loadParameterTree(const OfflineCommandLine& line, int argc, char** argv,
                                      const std::string& node_name, std::string* resolved);

/// The run's options from the command line. The origin, when not given: the first
/// input's stamp rounded down to a whole second for bags recorded on a wall clock, 0
/// otherwise. The duration, when not given: until the last input plus `tail` seconds.
/// `first`, `last`: the stamps of the first and last input (null: there are none).
OfflineOptions runOptions(const OfflineCommandLine& line, const ros::Time* first, const ros::Time* last, double tail);

/// Runs `run(options)` with a progress line on stderr while it is a terminal (and
/// line.progress), erased before returning. `time_step` [s] is the physics step of
/// the run. `wall` is set to the run's wall time [s].
OfflineSummary runWithProgress(const OfflineCommandLine& line, OfflineOptions options, double time_step,
                               const std::function<OfflineSummary(const OfflineOptions&)>& run, double* wall);

/// The frame of both tools' main(): parses the command line with `options` (--help:
/// prints them and returns 0), runs `check(vm)` for the tool's own options, then
/// checkCommonOptions() (a bad command line, a po::error: the error and the options on
/// stderr, returns 2); then returns what `run()` returns (a std::exception: "<name>:
/// what" on stderr, returns 1).
int runTool(const std::string& name, int argc, char** argv, const boost::program_options::options_description& options,
            OfflineCommandLine* line, const std::function<void(const boost::program_options::variables_map&)>& check,
            const std::function<int()>& run);

/// Prints "<name>: invalid parameters (n):" and `problems` on stderr; true when there
/// are any.
bool reportProblems(const std::string& name, const std::vector<ConfigProblem>& problems);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
