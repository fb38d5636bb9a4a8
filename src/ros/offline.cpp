#include "quadcopter_sim/ros/offline.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/ros/bag_sink.h"
#include "quadcopter_sim/ros/bag_writer.h"
#include "quadcopter_sim/ros/engine.h"
#include "quadcopter_sim/ros/conversions.h"
#include "quadcopter_sim/ros/output_schedule.h"
#include "quadcopter_sim/rotation.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
namespace ros_layer
{
std::vector<TimedCommand> readCommandsFromBag(const std::string& path, const std::string& topic)
{
  rosbag::Bag bag;
  try
  {
    bag.open(path, rosbag::bagmode::Read);
  }
  catch (const rosbag::BagException& e)
  {
    throw std::runtime_error("cannot read the bag " + path + ": " + e.what());
  }
  std::vector<TimedCommand> commands;
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  for (const rosbag::MessageInstance& m : view)
  {
    const RotorSpeeds::ConstPtr message = m.instantiate<RotorSpeeds>();
    if (!message)
      throw std::runtime_error(topic + " in " + path + " is not quadcopter_sim/RotorSpeeds");
    // An unstamped command takes the bag's record time; a record time of TIME_MIN
    // (the smallest a bag holds) stands for 0, e.g. a simulated-time recording
    // that starts at 0.
    ros::Time stamp = message->header.stamp;
    if (stamp.isZero() && m.getTime() > ros::TIME_MIN)
      stamp = m.getTime();
    commands.push_back({ stamp, fromRotorSpeeds(*message) });
  }
  // Stable: commands with equal stamps keep the order in which they were recorded.
  std::stable_sort(commands.begin(), commands.end(),
                   [](const TimedCommand& a, const TimedCommand& b) { return a.stamp < b.stamp; });
  return commands;
}

std::vector<TimedCommand> readCommandsFromCsv(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error("cannot read the CSV schedule " + path);
  std::vector<TimedCommand> commands;
  std::string line;
  int number = 0;
  while (std::getline(in, line))
  {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#')
      continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    double values[5];
    int count = 0;
    while (count < 5 && fields >> values[count])
      ++count;
    std::string rest;
    if (count != 5 || (fields >> rest))
    {
      if (commands.empty() && count == 0)
        continue;  // a header line
      throw std::runtime_error(path + ":" + std::to_string(number) +
                               ": expected \"time, w1, w2, w3, w4\" (numbers), got \"" + line + "\"");
    }
    if (!std::isfinite(values[0]) || values[0] < 0.0)
      throw std::runtime_error(path + ":" + std::to_string(number) + ": the time must be finite and >= 0");
    TimedCommand command;
    command.stamp = stampAt(ros::Time(0, 0), values[0]);
    command.rotor_speeds = Eigen::Vector4d(values[1], values[2], values[3], values[4]);
    commands.push_back(command);
  }
  std::stable_sort(commands.begin(), commands.end(),
                   [](const TimedCommand& a, const TimedCommand& b) { return a.stamp < b.stamp; });
  return commands;
}

namespace
{
BagSinkOptions sinkOptions(const SimulatorConfig& config, const OfflineOptions& options)
{
  BagSinkOptions sink;
  sink.vehicles = { VehicleBagTopics::under(options.ns.empty() ? "" : "/" + options.ns) };
  sink.streams.markers = false;
  sink.writer_thread = options.writer_thread;
  (void)config;
  return sink;
}

std::vector<VehicleDescription> descriptions(const SimulatorConfig& config, const OfflineOptions& options)
{
  VehicleDescription d;
  d.ns = options.ns.empty() ? "" : "/" + options.ns;
  d.world_frame = config.world_frame;
  d.base_frame = config.base_frame;
  d.marker_ns = d.ns;
  d.params = config.params;
  return { d };
}

OfflineSummary simulate(const SimulatorConfig& config, const std::vector<TimedCommand>& commands,
                        const OfflineOptions& options, BagSink* sink)
{
  // The engine of the node, with the bag sink and no pacer: as fast as it goes. No
  // command watchdog (the commands are the schedule, as in lockstep).
  std::vector<Vehicle> vehicles;
  vehicles.emplace_back(vehicleConfig(config, true));
  Engine engine(std::move(vehicles), descriptions(config, options), EngineOptions());
  engine.addSink(sink);
  engine.setOrigin(options.origin);
  const double dt = config.options.time_step;
  const auto steps = static_cast<std::uint64_t>(std::llround(options.duration / dt));
  // Each command from the first step that starts at or after its stamp (in order; of
  // several at one step the last one wins, as in the node, where each arrival
  // replaces the command). The start of step n is n dt, as the simulator counts it.
  std::uint64_t n = 0;
  for (const TimedCommand& command : commands)
  {
    while (n < steps && stampAt(options.origin, static_cast<double>(n) * dt) < command.stamp)
      ++n;
    if (n >= steps)
      break;  // after the end of the run
    EngineInput input;
    input.kind = EngineInput::Kind::kCommand;
    input.command = command.rotor_speeds;
    engine.queue().push(std::move(input), [n](const EngineInput&, std::uint64_t) { return n; }, false);
  }
  engine.begin();
  engine.advance(steps);
  sink->finish();
  const VehicleCounters counters = engine.vehicle(0).counters();
  OfflineSummary summary;
  summary.steps = steps;
  summary.messages = sink->messages();
  summary.commands_applied = counters.accepted_commands + counters.clamped_commands;
  summary.commands_clamped = counters.clamped_commands;
  summary.commands_rejected = counters.rejected_commands;
  return summary;
}

}  // namespace

OfflineSummary runOffline(const SimulatorConfig& config, const std::vector<TimedCommand>& commands,
                          const OfflineOptions& options, rosbag::Bag* bag)
{
  BagSink sink(bag, sinkOptions(config, options), descriptions(config, options));
  return simulate(config, commands, options, &sink);
}

OfflineSummary runOffline(const SimulatorConfig& config, const std::vector<TimedCommand>& commands,
                          const OfflineOptions& options, BagWriter* bag)
{
  BagSink sink(bag, sinkOptions(config, options), descriptions(config, options));
  return simulate(config, commands, options, &sink);
}

OfflineSummary runOffline(const SimulatorConfig& config, const std::vector<TimedCommand>& commands,
                          const OfflineOptions& options, const std::string& path)
{
  if (options.writer == OfflineOptions::Writer::kRosbag)
  {
    rosbag::Bag bag;
    bag.open(path, rosbag::bagmode::Write);
    const OfflineSummary summary = runOffline(config, commands, options, &bag);
    bag.close();
    return summary;
  }
  BagWriter bag(path);
  const OfflineSummary summary = runOffline(config, commands, options, &bag);
  bag.close();
  return summary;
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
