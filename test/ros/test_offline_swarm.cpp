// The swarm offline (runSwarmOffline, readSwarmInputsFromBag), without a master:
// each vehicle of an offline swarm writes the same messages (bytes, stamps, record
// times) as the single offline tool given that vehicle's configuration and commands;
// in-process controllers fly to the setpoints of the bag; contacts are deterministic
// (two runs, the same bag); the bag's inputs are read from the swarm node's topics.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>

#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/ros/conversions.h"
#include "quadcopter_sim/ros/offline.h"
#include "quadcopter_sim/ros/yaml_parameters.h"

namespace quadcopter_sim
{
namespace ros_layer
{
namespace
{
using XmlRpc::XmlRpcValue;

const std::string kSource = QUADCOPTER_SIM_SOURCE_DIR;
constexpr unsigned kSeed = 20261216;
constexpr int kVehicles = 5;
constexpr double kCommandPeriod = 0.01;  // [s] between commands of a vehicle
constexpr double kArrivalTolerance = 0.05;  // [m] from the setpoint after the flight
constexpr double kFlight = 8.0;             // [s] of simulated time to arrive

/// Noise on every sensor and the odometry sensor on (all five streams), so the seeds
/// matter; no ground (the random commands may sink a vehicle).
const char* const kShared =
    "imu: {gyroscope: {noise_density: [0.01, 0.02, 0.03]}, accelerometer: {noise_density: [0.1, 0.1, 0.2]}}\n"
    "odometry_sensor: {enabled: true, position_noise: [0.01, 0.01, 0.02]}\n"
    "ground: {enabled: false}\n";

std::string tempPath(const std::string& name)
{
  return testing::TempDir() + name + "_" + std::to_string(getpid()) + ".bag";
}

std::string vehicleName(int i)
{
  return "v" + std::to_string(i);
}

Eigen::Vector3d start(int i)
{
  return Eigen::Vector3d(3.0 * i, -1.0 * i, 0.5 * i);
}

std::string yamlVector(const Eigen::Vector3d& v)
{
  std::ostringstream text;
  text.precision(17);
  text << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return text.str();
}

/// default.yaml, then `kShared`, then `extra`: the files a user would give.
XmlRpcValue tree(const std::string& extra)
{
  XmlRpcValue t = loadYamlFiles({ kSource + "/config/default.yaml" });
  t = overlayParameters(t, parseYaml(kShared));
  if (!extra.empty())
    t = overlayParameters(t, parseYaml(extra));
  return t;
}

/// The swarm v0..v4, each with its own start and seed (overrides), flown from outside.
SwarmConfig swarmConfig(const std::string& extra = "")
{
  std::string yaml = "vehicles: [";
  for (int i = 0; i < kVehicles; ++i)
    yaml += (i ? ", " : "") + vehicleName(i);
  yaml += "]\ncontroller: {enabled: false}\noverrides:\n";
  for (int i = 0; i < kVehicles; ++i)
    yaml += "  " + vehicleName(i) + ": {initial_position: " + yamlVector(start(i)) +
            ", seed: " + std::to_string(100 + i) + "}\n";
  XmlRpcValue swarm = tree(yaml);
  if (!extra.empty())
    swarm = overlayParameters(swarm, parseYaml(extra));  // key by key, as a later file
  SwarmConfig config;
  const auto problems = loadSwarmConfig(swarm, "/swarm", &config);
  EXPECT_TRUE(problems.empty()) << formatConfigProblems(problems);
  return config;
}

/// The same vehicle alone, configured by hand as a user of the single tool would:
/// its start, its seed and the frame the swarm gives it.
SimulatorConfig singleConfig(int i)
{
  SimulatorConfig config;
  const auto problems = loadSimulatorConfig(tree("initial_position: " + yamlVector(start(i)) + "\nseed: " +
                                                 std::to_string(100 + i) + "\nbase_frame: " + vehicleName(i) +
                                                 "/base_link\n"),
                                            "~", &config);
  EXPECT_TRUE(problems.empty()) << formatConfigProblems(problems);
  return config;
}

std::vector<std::uint8_t> serialised(const rosbag::MessageInstance& m)
{
  std::vector<std::uint8_t> bytes(m.size());
  ros::serialization::OStream stream(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  m.write(stream);
  return bytes;
}

template <class M>
std::vector<std::uint8_t> serialised(const M& message)
{
  std::vector<std::uint8_t> bytes(ros::serialization::serializationLength(message));
  ros::serialization::OStream stream(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::serialize(stream, message);
  return bytes;
}

/// (topic, record time, bytes) of every message on `topics`, in the bag's order.
using Record = std::tuple<std::string, ros::Time, std::vector<std::uint8_t>>;
std::vector<Record> records(const std::string& path, const std::vector<std::string>& topics)
{
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(topics));
  std::vector<Record> result;
  for (const rosbag::MessageInstance& m : view)
    result.emplace_back(m.getTopic(), m.getTime(), serialised(m));
  return result;
}

std::string fileBytes(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

quadcopter_sim::RotorSpeeds rotorMessage(const ros::Time& stamp, const Eigen::Vector4d& w)
{
  quadcopter_sim::RotorSpeeds m;
  m.header.stamp = stamp;
  for (int r = 0; r < 4; ++r)
    m.angular_velocities[r] = w[r];
  return m;
}

geometry_msgs::PoseStamped setpointMessage(const ros::Time& stamp, const Eigen::Vector3d& p, const std::string& frame)
{
  geometry_msgs::PoseStamped m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.pose.position.x = p.x();
  m.pose.position.y = p.y();
  m.pose.position.z = p.z();
  m.pose.orientation.w = 1.0;
  return m;
}

/// The bag's record time of a stamp (a bag holds nothing before TIME_MIN).
ros::Time recordTime(const ros::Time& stamp)
{
  return stamp.isZero() ? ros::TIME_MIN : stamp;
}

/// Every vehicle's own random rotor commands near hover, every kCommandPeriod, with
/// the cases the engine treats specially: two at one stamp (the last wins), one
/// rejected (negative) and one clamped (above max_rotor_speed).
void writeCommands(const std::string& path, double duration, double hover)
{
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const int count = static_cast<int>(std::lround(duration / kCommandPeriod));
  std::vector<std::mt19937> rng;
  for (int i = 0; i < kVehicles; ++i)
    rng.emplace_back(kSeed + i);
  std::uniform_real_distribution<double> around(-25.0, 25.0);
  for (int k = 0; k < count; ++k)
  {
    const ros::Time stamp = stampAt(ros::Time(0, 0), k * kCommandPeriod);
    for (int i = 0; i < kVehicles; ++i)
    {
      Eigen::Vector4d w;
      for (int r = 0; r < 4; ++r)
        w[r] = hover + 5.0 * i + around(rng[i]);
      const std::string topic = "/" + vehicleName(i) + "/command/rotor_speeds";
      if (k == 50 + i)
        bag.write(topic, recordTime(stamp), rotorMessage(stamp, w + Eigen::Vector4d::Constant(30.0)));  // replaced
      if (k == 70 + i)
        w[1] = -1.0;  // rejected
      if (k == 90 + i)
        w[2] = 1500.0;  // clamped
      bag.write(topic, recordTime(stamp), rotorMessage(stamp, w));
    }
  }
}

TEST(SwarmOffline, EachVehicleWritesWhatTheSingleOfflineToolWritesForIt)
{
  const SwarmConfig config = swarmConfig();
  ASSERT_EQ(config.vehicles.size(), static_cast<std::size_t>(kVehicles));
  // Long enough for the swarm to run in several batches and the single tool in one.
  const double duration = 15.0;
  const std::string commands = tempPath("swarm_commands"), swarm_bag = tempPath("swarm_offline");
  writeCommands(commands, duration, config.vehicles.front().simulator.params.hoverRotorSpeed());

  const SwarmInputs inputs = readSwarmInputsFromBag(commands, config, "");
  const int per_vehicle = static_cast<int>(std::lround(duration / kCommandPeriod)) + 1;
  EXPECT_EQ(inputs.commands, static_cast<std::uint64_t>(kVehicles * per_vehicle));
  EXPECT_EQ(inputs.setpoints, 0u);
  OfflineOptions options;
  options.ns = "";
  options.duration = duration;
  const OfflineSummary swarm = runSwarmOffline(config, inputs.inputs, options, swarm_bag);
  EXPECT_EQ(swarm.vehicles, static_cast<std::uint64_t>(kVehicles));
  EXPECT_EQ(swarm.steps, 15000u);
  EXPECT_EQ(swarm.commands_rejected, static_cast<std::uint64_t>(kVehicles));
  EXPECT_EQ(swarm.commands_clamped, static_cast<std::uint64_t>(kVehicles));
  EXPECT_EQ(swarm.commands_applied, static_cast<std::uint64_t>(kVehicles * (per_vehicle - 1)));

  rosbag::Bag bag(swarm_bag, rosbag::bagmode::Read);
  std::vector<tf2_msgs::TFMessage> swarm_tf;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/tf")))
    swarm_tf.push_back(*m.instantiate<tf2_msgs::TFMessage>());
  ASSERT_EQ(swarm_tf.size(), 1501u);  // one per tf period with every vehicle
  std::vector<std::vector<std::uint8_t>> first_odom;
  for (int i = 0; i < kVehicles; ++i)
  {
    SCOPED_TRACE(vehicleName(i));
    const std::string single_bag = tempPath("single_offline_" + vehicleName(i));
    OfflineOptions single_options;
    single_options.ns = vehicleName(i);  // the same topic names as in the swarm
    single_options.duration = duration;
    const OfflineSummary single =
        runOffline(singleConfig(i), readCommandsFromBag(commands, "/" + vehicleName(i) + "/command/rotor_speeds"),
                   single_options, single_bag);
    EXPECT_EQ(single.commands_rejected, 1u);
    EXPECT_EQ(single.commands_clamped, 1u);

    const std::string ns = "/" + vehicleName(i);
    const std::vector<std::string> topics = { ns + "/odom", ns + "/imu", ns + "/rotor_speeds",
                                              ns + "/odometry_sensor/odom" };
    const std::vector<Record> a = records(swarm_bag, topics), b = records(single_bag, topics);
    EXPECT_EQ(a.size(), 4u * 1501 + 1500);  // odom, rotor_speeds, odometry sensor at 100 Hz, imu at 200 Hz
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k)
      ASSERT_TRUE(a[k] == b[k]) << std::get<0>(a[k]) << " at " << std::get<1>(a[k]) << " differs from "
                                << std::get<0>(b[k]) << " at " << std::get<1>(b[k]);
    first_odom.push_back(std::get<2>(a.back()));

    // Its transform in each /tf message of the swarm is the single tool's.
    rosbag::Bag alone(single_bag, rosbag::bagmode::Read);
    std::size_t k = 0;
    for (const rosbag::MessageInstance& m : rosbag::View(alone, rosbag::TopicQuery("/tf")))
    {
      const auto tf = m.instantiate<tf2_msgs::TFMessage>();
      ASSERT_EQ(tf->transforms.size(), 1u);
      ASSERT_LT(k, swarm_tf.size());
      ASSERT_EQ(swarm_tf[k].transforms.size(), static_cast<std::size_t>(kVehicles));
      EXPECT_EQ(swarm_tf[k].transforms[i].child_frame_id, vehicleName(i) + "/base_link");
      ASSERT_EQ(serialised(swarm_tf[k].transforms[i]), serialised(tf->transforms[0])) << "tf #" << k;
      ++k;
    }
    EXPECT_EQ(k, swarm_tf.size());
    std::remove(single_bag.c_str());
  }
  // Different commands, different flights: no two vehicles wrote the same.
  for (int i = 1; i < kVehicles; ++i)
    EXPECT_NE(first_odom[i], first_odom[0]) << vehicleName(i);
  std::remove(commands.c_str());
  std::remove(swarm_bag.c_str());
}

TEST(SwarmOffline, InProcessControllersFlyToTheSetpointsOfTheBag)
{
  // v0..v3 with controllers; v4 flown from outside, without commands: it stays.
  const SwarmConfig config =
      swarmConfig("controller: {enabled: true}\nground: {enabled: true}\n"
                  "overrides: {v4: {controller: {enabled: false}}}\n");
  const std::string commands = tempPath("swarm_setpoints"), out = tempPath("swarm_flight");
  std::vector<Eigen::Vector3d> targets;
  {
    rosbag::Bag bag(commands, rosbag::bagmode::Write);
    for (int i = 0; i < 4; ++i)
    {
      targets.push_back(start(i) + Eigen::Vector3d(1.0, -0.5, 1.5));
      const ros::Time stamp = stampAt(ros::Time(0, 0), 0.5);
      // A wrong frame first (refused, as the swarm node refuses it), then the setpoint.
      bag.write("/" + vehicleName(i) + "/setpoint", stamp, setpointMessage(stamp, targets[i] + Eigen::Vector3d(9, 9, 9), "map"));
      bag.write("/" + vehicleName(i) + "/setpoint", stamp, setpointMessage(stamp, targets[i], "world"));
    }
    // A command for a vehicle with a controller is not on a topic the swarm reads.
    bag.write("/v0/command/rotor_speeds", ros::TIME_MIN, rotorMessage(ros::Time(0, 0), Eigen::Vector4d::Constant(900)));
  }
  const SwarmInputs inputs = readSwarmInputsFromBag(commands, config, "");
  EXPECT_EQ(inputs.setpoints, 4u);
  EXPECT_EQ(inputs.commands, 0u);
  EXPECT_EQ(inputs.rejected_setpoints, 4u);
  EXPECT_EQ(inputs.unread_topics, std::vector<std::string>({ "/v0/command/rotor_speeds" }));
  EXPECT_NE(inputs.first_rejection.find("/setpoint at 0.5"), std::string::npos) << inputs.first_rejection;
  EXPECT_NE(inputs.first_rejection.find("\"world\""), std::string::npos) << inputs.first_rejection;
  OfflineOptions options;
  options.ns = "";
  options.duration = kFlight;
  std::uint64_t last_done = 0;
  options.progress = [&](std::uint64_t done, std::uint64_t total)
  {
    EXPECT_GT(done, last_done);
    EXPECT_EQ(total, 8000u);
    last_done = done;
  };
  const OfflineSummary summary = runSwarmOffline(config, inputs.inputs, options, out);
  EXPECT_EQ(summary.setpoints_applied, 4u);
  EXPECT_EQ(summary.setpoints_rejected, 0u);
  EXPECT_EQ(last_done, 8000u);  // called at the end too

  rosbag::Bag bag(out, rosbag::bagmode::Read);
  for (int i = 0; i < kVehicles; ++i)
  {
    nav_msgs::Odometry last;
    std::size_t count = 0;
    for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/" + vehicleName(i) + "/odom")))
    {
      last = *m.instantiate<nav_msgs::Odometry>();
      ++count;
    }
    EXPECT_EQ(count, 801u) << vehicleName(i);
    const Eigen::Vector3d p(last.pose.pose.position.x, last.pose.pose.position.y, last.pose.pose.position.z);
    // v4 fell from where it started to the ground (height 0), and stands there.
    const Eigen::Vector3d target = i < 4 ? targets[i] : Eigen::Vector3d(start(i).x(), start(i).y(), 0.0);
    EXPECT_LT((p - target).norm(), kArrivalTolerance) << vehicleName(i) << " at " << p.transpose();
  }
  std::remove(commands.c_str());
  std::remove(out.c_str());
}

TEST(SwarmOffline, ContactsAreDeterministic)
{
  for (const char* response : { "push", "crash" })
  {
    SCOPED_TRACE(response);
    // Two vehicles with controllers fly into each other (swapping places at one height).
    const std::string yaml = std::string("vehicles: [a, b]\ncontroller: {enabled: true}\n"
                                         "contacts: {enabled: true, radius: 0.3, response: ") +
                             response +
                             "}\noverrides: {a: {initial_position: [0, 0, 0], seed: 1}, b: {initial_position: "
                             "[4, 0.05, 0], seed: 2}}\n";
    SwarmConfig config;
    const auto problems = loadSwarmConfig(tree(yaml), "/swarm", &config);
    ASSERT_TRUE(problems.empty()) << formatConfigProblems(problems);
    std::vector<SwarmInput> inputs(2);
    inputs[0].vehicle = 0;
    inputs[0].kind = SwarmInput::Kind::kSetpoint;
    inputs[0].setpoint.position = Eigen::Vector3d(4, 0, 1);
    inputs[1].vehicle = 1;
    inputs[1].kind = SwarmInput::Kind::kSetpoint;
    inputs[1].setpoint.position = Eigen::Vector3d(0, 0.05, 1);
    OfflineOptions options;
    options.ns = "fleet";
    options.duration = 6.0;
    const std::string first = tempPath(std::string("contacts_1_") + response),
                      second = tempPath(std::string("contacts_2_") + response);
    const OfflineSummary a = runSwarmOffline(config, inputs, options, first);
    options.writer_thread = false;  // the other way of writing: still the same bag
    const OfflineSummary b = runSwarmOffline(config, inputs, options, second);
    EXPECT_GE(a.contacts, 1u);
    EXPECT_EQ(a.contacts, b.contacts);
    if (std::string(response) == "push")
    {
      EXPECT_GE(a.pushes, 1u);
      EXPECT_EQ(a.crashes, 0u);
    }
    else
      EXPECT_EQ(a.crashes, 2u);
    EXPECT_EQ(a.pushes, b.pushes);
    EXPECT_EQ(a.messages, b.messages);
    const std::string bytes = fileBytes(first);
    EXPECT_GT(bytes.size(), 100000u);
    EXPECT_TRUE(bytes == fileBytes(second)) << "two runs wrote different bags";
    // The topics are under the swarm's namespace.
    EXPECT_EQ(records(first, { "/fleet/a/odom" }).size(), 601u);
    std::remove(first.c_str());
    std::remove(second.c_str());
  }
}

TEST(SwarmOffline, ReadsTheSwarmNodesTopicsAndRefusesOtherTypes)
{
  const SwarmConfig config = swarmConfig();
  EXPECT_EQ(swarmVehicleNamespace("", "v0"), "/v0");
  EXPECT_EQ(swarmVehicleNamespace("/", "v0"), "/v0");
  EXPECT_EQ(swarmVehicleNamespace("fleet", "v0"), "/fleet/v0");
  EXPECT_EQ(swarmVehicleNamespace("/fleet/", "v0"), "/fleet/v0");
  const std::string path = tempPath("swarm_inputs");
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    // In the namespace "fleet", out of order and unstamped (the record time counts).
    bag.write("/fleet/v1/command/rotor_speeds", ros::Time(3, 0), rotorMessage(ros::Time(2, 0), Eigen::Vector4d(1, 2, 3, 4)));
    bag.write("/fleet/v0/command/rotor_speeds", ros::Time(1, 0), rotorMessage(ros::Time(0, 0), Eigen::Vector4d(5, 6, 7, 8)));
    bag.write("/v0/command/rotor_speeds", ros::Time(1, 0), rotorMessage(ros::Time(0, 0), Eigen::Vector4d(9, 9, 9, 9)));
  }
  const SwarmInputs inputs = readSwarmInputsFromBag(path, config, "fleet");
  EXPECT_EQ(inputs.unread_topics, std::vector<std::string>({ "/v0/command/rotor_speeds" }));  // not in "fleet"
  ASSERT_EQ(inputs.inputs.size(), 2u);
  EXPECT_EQ(inputs.inputs[0].vehicle, 0u);
  EXPECT_EQ(inputs.inputs[0].stamp, ros::Time(1, 0));
  EXPECT_EQ(inputs.inputs[0].rotor_speeds, Eigen::Vector4d(5, 6, 7, 8));
  EXPECT_EQ(inputs.inputs[1].vehicle, 1u);
  EXPECT_EQ(inputs.inputs[1].stamp, ros::Time(2, 0));
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    bag.write("/v2/command/rotor_speeds", ros::Time(1, 0), setpointMessage(ros::Time(1, 0), Eigen::Vector3d::Zero(), ""));
  }
  try
  {
    readSwarmInputsFromBag(path, config, "");
    ADD_FAILURE() << "read a PoseStamped as rotor speeds";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find("/v2/command/rotor_speeds"), std::string::npos) << e.what();
  }
  EXPECT_THROW(readSwarmInputsFromBag(testing::TempDir() + "no-such.bag", config, ""), std::runtime_error);
  // An input for a vehicle the swarm does not have.
  std::vector<SwarmInput> bad(1);
  bad[0].vehicle = kVehicles;
  OfflineOptions options;
  options.duration = 0.1;
  EXPECT_THROW(runSwarmOffline(config, bad, options, tempPath("never")), std::invalid_argument);
  std::remove(tempPath("never").c_str());
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ros_layer
}  // namespace quadcopter_sim
