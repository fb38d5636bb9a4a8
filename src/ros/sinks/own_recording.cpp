#include "quadcopter_sim/ros/sinks/own_recording.h"

#include <exception>
#include <utility>

#include <rosbag/exceptions.h>

#include "quadcopter_sim/ros/config/node_parameters.h"
#include "quadcopter_sim/ros/sinks/bag_sink.h"
#include "quadcopter_sim/ros/sinks/bag_writer.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
/// A sink that stops (and says why) instead of stopping the simulation when the
/// sink behind it fails, e.g. the recording's disk is full.
class GuardedSink : public OutputSink
{
 public:
  GuardedSink(OutputSink* sink, const NamedLog& log, std::string what) : sink_(sink), log_(log), what_(std::move(what))
  {
  }
  void write(const StepOutput& outputs) override
  {
    if (failed_)
      return;
    try
    {
      sink_->write(outputs);
    }
    catch (const std::exception& e)
    {
      fail(e);
    }
  }
  void finish() override
  {
    if (failed_)
      return;
    try
    {
      sink_->finish();
    }
    catch (const std::exception& e)
    {
      fail(e);
    }
  }

 private:
  void fail(const std::exception& e)
  {
    failed_ = true;
    log_.error("%s stopped: %s", what_.c_str(), e.what());
  }

  OutputSink* sink_;
  const NamedLog& log_;
  std::string what_;
  bool failed_ = false;
};

bool streamByName(const std::string& name, DueOutputs* streams)
{
  if (name == "odom")
    streams->odom = true;
  else if (name == "imu")
    streams->imu = true;
  else if (name == "tf")
    streams->tf = true;
  else if (name == "rotor_speeds")
    streams->rotor_speeds = true;
  else if (name == "odometry_sensor")
    streams->odometry_sensor = true;
  else if (name == "markers")
    streams->markers = true;
  else if (name == "clock")
    streams->clock = true;
  else if (name == "gnss")
    streams->gnss = true;
  else if (name == "baro")
    streams->baro = true;
  else if (name == "mag")
    streams->mag = true;
  else if (name == "range")
    streams->range = true;
  else
    return false;
  return true;
}
}  // namespace

std::vector<ConfigProblem> loadRecordOptions(const XmlRpc::XmlRpcValue& tree, const std::string& ns,
                                             bool odometry_sensor, RecordOptions* options)
{
  using XmlRpc::XmlRpcValue;
  const std::string prefix = withSlash(ns);
  std::vector<ConfigProblem> problems;
  RecordOptions record;
  if (const XmlRpcValue* value = findParameter(tree, "record/path"))
  {
    if (value->getType() != XmlRpcValue::TypeString)
      problems.push_back({ prefix + "record/path", "must be a string (the bag's path; empty = no recording)" });
    else
      record.path = static_cast<std::string>(XmlRpcValue(*value));
  }
  // By default the outputs the offline tool writes.
  record.streams.odom = record.streams.imu = record.streams.tf = record.streams.rotor_speeds = true;
  record.streams.odometry_sensor = odometry_sensor;
  record.streams.gnss = record.streams.baro = record.streams.mag = record.streams.range = true;
  if (const XmlRpcValue* value = findParameter(tree, "record/topics"))
  {
    const std::string expected =
        "must be a list of output names (odom, imu, tf, rotor_speeds, odometry_sensor, markers, clock, gnss, "
        "baro, mag, range)";
    if (value->getType() != XmlRpcValue::TypeArray)
      problems.push_back({ prefix + "record/topics", expected });
    else
    {
      record.streams = DueOutputs();
      for (int i = 0; i < value->size(); ++i)
      {
        const XmlRpcValue entry((*value)[i]);
        if (entry.getType() != XmlRpcValue::TypeString || !streamByName(static_cast<std::string>(entry), &record.streams))
        {
          problems.push_back({ prefix + "record/topics", expected + "; entry " + std::to_string(i) + " is not one" });
          break;
        }
      }
    }
  }
  if (problems.empty())
    *options = record;
  return problems;
}

RecordOptions loadRecordOptions(const ros::NodeHandle& private_nh, bool odometry_sensor)
{
  const XmlRpc::XmlRpcValue tree = parameterTree(private_nh.getNamespace());
  RecordOptions record;
  throwIfProblems(loadRecordOptions(tree, private_nh.getNamespace(), odometry_sensor, &record));
  return record;
}

OwnRecording::OwnRecording(const RecordOptions& options, const std::string& path_key,
                           const std::vector<ros::NodeHandle>& handles, std::vector<VehicleDescription> vehicles,
                           const std::string& markers_topic, const NamedLog& log)
  : path_(options.path), log_(log)
{
  try
  {
    bag_ = std::make_unique<BagWriter>(options.path);
  }
  catch (const rosbag::BagException& e)
  {
    throw ParameterError({ { path_key, std::string("cannot open the bag for writing: ") + e.what() } });
  }
  BagSinkOptions bag;
  for (const ros::NodeHandle& nh : handles)
    bag.vehicles.push_back({ nh.resolveName("odom"), nh.resolveName("imu"), nh.resolveName("rotor_speeds"),
                             nh.resolveName("odometry_sensor/odom"), nh.resolveName("gnss/fix"), nh.resolveName("gnss/vel"),
                             nh.resolveName("baro/pressure"), nh.resolveName("mag"), nh.resolveName("range"),
                             nh.resolveName("faults") });
  bag.tf_topic = "/tf";
  bag.clock_topic = "/clock";
  bag.markers_topic = markers_topic;
  bag.streams = options.streams;
  bag.writer_thread = true;
  bag_sink_ = std::make_unique<BagSink>(bag_.get(), bag, std::move(vehicles));
  guarded_ = std::make_unique<GuardedSink>(bag_sink_.get(), log_, "recording to " + path_);
}

OwnRecording::~OwnRecording()
{
  close();
}

OutputSink* OwnRecording::sink()
{
  return guarded_.get();
}

void OwnRecording::close()
{
  if (!guarded_)
    return;
  guarded_->finish();  // the last chunk
  try
  {
    bag_->close();
  }
  catch (const std::exception& e)
  {
    log_.error("closing the recording %s: %s", path_.c_str(), e.what());
  }
  guarded_.reset();
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
