#include "quadcopter_sim/ros/offline.h"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>

#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/ros/bag_writer.h"
#include "quadcopter_sim/ros/conversions.h"
#include "quadcopter_sim/ros/output_schedule.h"
#include "quadcopter_sim/rotation.h"
#include "quadcopter_sim/simulator.h"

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
/// The messages due after one physics step. The simulating thread fills them, the
/// writing thread writes them; slots are reused, so that in the steady state no
/// message is allocated.
struct StepOutputs
{
  ros::Time record;
  bool odom = false, imu = false, tf = false, rotor_speeds = false, odometry_sensor = false;
  nav_msgs::Odometry odom_message;
  sensor_msgs::Imu imu_message;
  tf2_msgs::TFMessage tf_message;
  RotorSpeeds rotor_speeds_message;
  nav_msgs::Odometry odometry_sensor_message;
};

struct Topics
{
  std::string odom, imu, tf, rotor_speeds, odometry_sensor;
};

/// What rosbag::Bag::write takes to name a stream: its topic.
using RosbagKeys = Topics;

/// What BagWriter::write takes: a typed connection per stream.
struct BagWriterKeys
{
  BagWriterKeys(BagWriter* bag, const Topics& topics)
    : odom(bag->connection<nav_msgs::Odometry>(topics.odom))
    , imu(bag->connection<sensor_msgs::Imu>(topics.imu))
    , tf(bag->connection<tf2_msgs::TFMessage>(topics.tf))
    , rotor_speeds(bag->connection<RotorSpeeds>(topics.rotor_speeds))
    , odometry_sensor(bag->connection<nav_msgs::Odometry>(topics.odometry_sensor))
  {
  }
  BagConnection<nav_msgs::Odometry> odom;
  BagConnection<sensor_msgs::Imu> imu;
  BagConnection<tf2_msgs::TFMessage> tf;
  BagConnection<RotorSpeeds> rotor_speeds;
  BagConnection<nav_msgs::Odometry> odometry_sensor;
};

/// Writes steps into the bag (rosbag::Bag with RosbagKeys or BagWriter with
/// BagWriterKeys), in the order they were committed, either on the calling thread or
/// on a writer thread fed through a bounded ring of batches (the simulation waits
/// when the writer is kBatches batches behind), so that the simulation and the
/// message building run alongside the writing.
template <class Bag, class Keys>
class StepWriter
{
 public:
  StepWriter(Bag* bag, Keys keys, bool thread) : bag_(bag), keys_(std::move(keys)), batches_(kBatches)
  {
    for (Batch& batch : batches_)
      batch.steps.resize(kBatchSize);
    if (thread)
      thread_ = std::thread([this] { run(); });
  }

  StepWriter(const StepWriter&) = delete;
  StepWriter& operator=(const StepWriter&) = delete;

  /// Stops the writer without rethrowing its error (after an exception elsewhere).
  ~StepWriter()
  {
    if (thread_.joinable())
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        done_ = true;
      }
      ready_.notify_one();
      thread_.join();
    }
  }

  /// The slot for the next step with outputs; valid until commit().
  StepOutputs& next() { return batches_[filled_ % kBatches].steps[used_]; }

  void commit()
  {
    if (++used_ == kBatchSize)
      handOver();
  }

  /// Writes everything committed; rethrows an error of the writer.
  void finish()
  {
    if (used_ > 0)
      handOver();
    if (thread_.joinable())
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        done_ = true;
      }
      ready_.notify_one();
      thread_.join();
    }
    if (error_)
      std::rethrow_exception(error_);
  }

 private:
  static constexpr std::size_t kBatchSize = 64, kBatches = 8;

  struct Batch
  {
    std::vector<StepOutputs> steps;
    std::size_t size = 0;
  };

  void writeBatch(const Batch& batch)
  {
    for (std::size_t i = 0; i < batch.size; ++i)
    {
      const StepOutputs& o = batch.steps[i];
      if (o.odom)
        bag_->write(keys_.odom, o.record, o.odom_message);
      if (o.imu)
        bag_->write(keys_.imu, o.record, o.imu_message);
      if (o.tf)
        bag_->write(keys_.tf, o.record, o.tf_message);
      if (o.rotor_speeds)
        bag_->write(keys_.rotor_speeds, o.record, o.rotor_speeds_message);
      if (o.odometry_sensor)
        bag_->write(keys_.odometry_sensor, o.record, o.odometry_sensor_message);
    }
  }

  /// The current batch is complete: write it (no thread) or pass it to the writer
  /// and wait, if need be, until the next one is free.
  void handOver()
  {
    batches_[filled_ % kBatches].size = used_;
    used_ = 0;
    if (!thread_.joinable())
    {
      writeBatch(batches_[filled_ % kBatches]);
      return;
    }
    {
      std::unique_lock<std::mutex> lock(mutex_);
      ++filled_;
      ready_.notify_one();
      free_.wait(lock, [this] { return filled_ - written_ < kBatches || error_; });
      if (error_)
        std::rethrow_exception(error_);
    }
  }

  void run()
  {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true)
    {
      ready_.wait(lock, [this] { return written_ < filled_ || done_; });
      if (written_ == filled_)
        return;  // done and everything written
      const Batch& batch = batches_[written_ % kBatches];
      lock.unlock();
      try
      {
        writeBatch(batch);
      }
      catch (...)
      {
        lock.lock();
        error_ = std::current_exception();
        free_.notify_one();
        return;
      }
      lock.lock();
      ++written_;
      free_.notify_one();
    }
  }

  Bag* bag_;
  const Keys keys_;
  std::vector<Batch> batches_;
  std::size_t used_ = 0;       // slots of the current batch filled (the simulating thread's own)
  std::uint64_t filled_ = 0;   // batches handed over; the current batch is filled_ % kBatches
  std::uint64_t written_ = 0;  // batches written; the writer's batch is written_ % kBatches
  std::mutex mutex_;           // guards filled_, written_, done_, error_ while the thread runs
  std::condition_variable ready_, free_;
  bool done_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

Topics topicsOf(const OfflineOptions& options)
{
  const std::string prefix = options.ns.empty() ? "/" : "/" + options.ns + "/";
  return { prefix + "odom", prefix + "imu", "/tf", prefix + "rotor_speeds", prefix + "odometry_sensor/odom" };
}

template <class Bag, class Keys>
OfflineSummary simulate(const SimulatorConfig& config, const std::vector<TimedCommand>& commands,
                        const OfflineOptions& options, Bag* bag, Keys keys)
{
  Simulator sim(config.params, config.options);
  const State initial = initialState(config);
  if (!sim.setState(initial))
    throw std::runtime_error("invalid initial state");
  sim.setCommand(config.initial_rotor_speeds);
  Disturbance wind;
  wind.wind_velocity = config.wind;
  sim.setDisturbance(wind);
  // The same sensor models, seeds and sampling order as the node.
  ImuModel imu_model(config.imu_noise, config.imu_rate, config.seed);
  OdometryNoiseModel odometry_model(config.odometry_noise, config.seed);

  StepWriter<Bag, Keys> writer(bag, std::move(keys), options.writer_thread);
  OfflineSummary summary;
  auto write = [&](std::uint64_t step)
  {
    const DueOutputs due = dueOutputs(config, step);
    const bool odometry_sensor =
        config.odometry_sensor_enabled && isDue(step, config.odometry_sensor_rate, config.physics_rate);
    if (!due.any() && !odometry_sensor)
      return;
    const ros::Time stamp = stampAt(options.origin, sim.time());
    const State& s = sim.state();
    StepOutputs& out = writer.next();
    // A bag cannot hold a record time of 0; the messages keep their stamps.
    out.record = std::max(stamp, ros::TIME_MIN);
    out.odom = due.odom;
    out.imu = due.imu;
    out.tf = due.tf;
    out.rotor_speeds = due.rotor_speeds;
    out.odometry_sensor = odometry_sensor;
    if (due.odom)
      out.odom_message = toOdometry(s, stamp, config.world_frame, config.base_frame);
    if (due.imu)
      out.imu_message = toImu(imu_model.measure(s.body_rates, sim.specificForce(), s.orientation), imu_model, stamp,
                              config.base_frame);
    if (due.tf)
    {
      out.tf_message.transforms.resize(1);
      out.tf_message.transforms[0] = toTransform(s, stamp, config.world_frame, config.base_frame);
    }
    if (due.rotor_speeds)
      out.rotor_speeds_message = toRotorSpeeds(s.rotor_speeds, stamp, config.base_frame);
    if (odometry_sensor)
      out.odometry_sensor_message =
          toOdometry(odometry_model.measure(s), odometry_model, stamp, config.world_frame, config.base_frame);
    writer.commit();
    summary.messages +=
        static_cast<std::uint64_t>(due.odom) + due.imu + due.tf + due.rotor_speeds + (odometry_sensor ? 1 : 0);
  };

  const double dt = config.options.time_step;
  const auto steps = static_cast<std::uint64_t>(std::llround(options.duration / dt));
  std::size_t next = 0;
  write(0);
  for (std::uint64_t n = 0; n < steps; ++n)
  {
    // Every command stamped at or before the start of this step, in order; the
    // last one wins (as in the node, where each arrival replaces the command).
    const ros::Time step_start = stampAt(options.origin, sim.time());
    while (next < commands.size() && commands[next].stamp <= step_start)
    {
      switch (sim.setCommand(commands[next].rotor_speeds))
      {
        case CommandStatus::kRejected:
          ++summary.commands_rejected;
          break;
        case CommandStatus::kClamped:
          ++summary.commands_clamped;
          ++summary.commands_applied;
          break;
        case CommandStatus::kAccepted:
          ++summary.commands_applied;
          break;
      }
      ++next;
    }
    sim.step();
    write(n + 1);
  }
  writer.finish();
  summary.steps = steps;
  return summary;
}

}  // namespace

OfflineSummary runOffline(const SimulatorConfig& config, const std::vector<TimedCommand>& commands,
                          const OfflineOptions& options, rosbag::Bag* bag)
{
  return simulate(config, commands, options, bag, RosbagKeys(topicsOf(options)));
}

OfflineSummary runOffline(const SimulatorConfig& config, const std::vector<TimedCommand>& commands,
                          const OfflineOptions& options, BagWriter* bag)
{
  return simulate(config, commands, options, bag, BagWriterKeys(bag, topicsOf(options)));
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
