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
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>

#include "quadcopter_sim/AttitudeTarget.h"
#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/ros/interface/conversions.h"
#include "quadcopter_sim/ros/offline/offline.h"
#include "quadcopter_sim/ros/config/yaml_parameters.h"

namespace quadcopter_sim
{
namespace ros_adapter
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

TEST(SwarmOffline, AVehicleWithAFaultScheduleWritesWhatTheSingleToolWritesWithIt)
{
  // v2's own schedule (overrides/v2/faults): a rotor at 60 % for 0.5 s, an IMU bias, a
  // stuck rotor; the single tool gets the same schedule, seed and start.
  const std::string schedule =
      "[{at: 0.3, target: rotor/1, type: efficiency, value: 0.6, duration: 0.5}, "
      "{at: 0.6, target: imu, type: bias, value: [0.5, 0, 0, 0, 0, 0.1]}, "
      "{at: 1.0, target: rotor/3, type: stuck, value: 500}]";
  const SwarmConfig config = swarmConfig("overrides: {v2: {faults: " + schedule + "}}");
  ASSERT_EQ(config.vehicles.size(), static_cast<std::size_t>(kVehicles));
  ASSERT_EQ(config.vehicles[2].simulator.faults.size(), 3u);
  EXPECT_TRUE(config.vehicles[0].simulator.faults.empty());
  const double duration = 2.0;
  const std::string commands = tempPath("fault_commands"), swarm_bag = tempPath("fault_swarm"),
                    single_bag = tempPath("fault_single");
  writeCommands(commands, duration, config.vehicles.front().simulator.params.hoverRotorSpeed());
  OfflineOptions options;
  options.ns = "";
  options.duration = duration;
  runSwarmOffline(config, readSwarmInputsFromBag(commands, config, "").inputs, options, swarm_bag);

  SimulatorConfig single;
  const auto problems = loadSimulatorConfig(tree("initial_position: " + yamlVector(start(2)) +
                                                 "\nseed: 102\nbase_frame: v2/base_link\nfaults: " + schedule + "\n"),
                                            "~", &single);
  ASSERT_TRUE(problems.empty()) << formatConfigProblems(problems);
  OfflineOptions single_options;
  single_options.ns = "v2";
  single_options.duration = duration;
  runOffline(single, readCommandsFromBag(commands, "/v2/command/rotor_speeds"), single_options, single_bag);

  const std::vector<std::string> topics = { "/v2/odom", "/v2/imu", "/v2/rotor_speeds", "/v2/odometry_sensor/odom",
                                            "/v2/faults" };
  const std::vector<Record> a = records(swarm_bag, topics), b = records(single_bag, topics);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    ASSERT_TRUE(a[k] == b[k]) << std::get<0>(a[k]) << " at " << std::get<1>(a[k]) << " differs from "
                              << std::get<0>(b[k]) << " at " << std::get<1>(b[k]);
  // The faults topic: one message per change (at 0.3, 0.6, 0.8 and 1.0 s), none at the
  // start and none for a vehicle without faults.
  EXPECT_EQ(records(swarm_bag, { "/v2/faults" }).size(), 4u);
  EXPECT_TRUE(records(swarm_bag, { "/v0/faults" }).empty());
  std::remove(commands.c_str());
  std::remove(swarm_bag.c_str());
  std::remove(single_bag.c_str());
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
  EXPECT_EQ(inputs.setpoints, 8u);  // the wrong ones too: refused at their step, as the swarm node refuses them
  EXPECT_EQ(inputs.commands, 0u);
  EXPECT_EQ(inputs.inputs.size(), 8u);
  EXPECT_EQ(inputs.unread_topics, std::vector<std::string>({ "/v0/command/rotor_speeds" }));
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
  EXPECT_EQ(summary.setpoints_rejected, 4u);  // the frame "map" is not the world frame
  const auto position = static_cast<std::size_t>(CommandLevel::kPosition);
  EXPECT_EQ(summary.controllers.rejected[position], 4u);
  EXPECT_EQ(summary.controllers.armed, 4u);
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

/// One vehicle per command level of the in-process controller (p: setpoint, v: cmd_vel,
/// s: cmd_vel_stamped, a: attitude_target (attitude), r: attitude_target (body rates),
/// w: cmd_rotor_speeds) and x flown from outside with wind and an external wrench;
/// p has wind too. Each level's good messages every 0.1 s for 2 s; with `bad`, one
/// wrong message of each level (and of each disturbance, and a rotor command) at
/// 1.05 s besides.
const char* const kLevelNames[] = { "p", "v", "s", "a", "r", "w", "x" };
constexpr int kLevelVehicles = 7;
constexpr int kLevelMessages = 20;

SwarmConfig levelsConfig()
{
  std::string yaml =
      "vehicles: [p, v, s, a, r, w, x]\ncontroller: {enabled: true}\nground: {enabled: true}\n"
      "overrides:\n";
  for (int i = 0; i < kLevelVehicles; ++i)
    yaml += std::string("  ") + kLevelNames[i] + ": {initial_position: [" + std::to_string(3 * i) +
            ", 0, 0], seed: " + std::to_string(200 + i) + (i == 6 ? ", controller: {enabled: false}" : "") + "}\n";
  SwarmConfig config;
  const auto problems = loadSwarmConfig(tree(yaml), "/swarm", &config);
  EXPECT_TRUE(problems.empty()) << formatConfigProblems(problems);
  return config;
}

void writeLevels(const std::string& path, const SwarmConfig& config, bool bad)
{
  const Parameters& params = config.vehicles.front().simulator.params;
  const double hover_thrust = params.mass * params.gravity / maxThrust(params);  // normalised
  const double climb_speed = 1.1 * params.hoverRotorSpeed();
  const double nan = std::nan("");
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const auto setpoint = [](const ros::Time& stamp, double x, const std::string& frame)
  { return setpointMessage(stamp, Eigen::Vector3d(x, 0.0, 1.0), frame); };
  const auto twist = [](double vx, double vz)
  {
    geometry_msgs::Twist t;
    t.linear.x = vx;
    t.linear.z = vz;
    return t;
  };
  const auto stamped = [&](const ros::Time& stamp, const std::string& frame, double vx, double vz)
  {
    geometry_msgs::TwistStamped t;
    t.header.stamp = stamp;
    t.header.frame_id = frame;
    t.twist = twist(vx, vz);
    return t;
  };
  const auto attitude = [&](const ros::Time& stamp, bool rates, const std::string& frame, double thrust)
  {
    quadcopter_sim::AttitudeTarget t;
    t.header.stamp = stamp;
    t.header.frame_id = frame;
    t.type_mask = rates ? quadcopter_sim::AttitudeTarget::IGNORE_ATTITUDE : 0;
    t.orientation.w = 1.0;
    t.thrust = static_cast<float>(thrust);
    return t;
  };
  const auto wind = [](const ros::Time& stamp, double x)
  {
    geometry_msgs::Vector3Stamped m;
    m.header.stamp = stamp;
    m.vector.x = x;
    return m;
  };
  const auto wrench = [](const ros::Time& stamp, double y, const std::string& frame)
  {
    geometry_msgs::WrenchStamped m;
    m.header.stamp = stamp;
    m.header.frame_id = frame;
    m.wrench.force.y = y;
    return m;
  };
  for (int k = 0; k < kLevelMessages; ++k)
  {
    const ros::Time stamp = stampAt(ros::Time(0, 0), 0.1 * k), at = recordTime(stamp);
    bag.write("/p/setpoint", at, setpoint(stamp, 0.5, "world"));
    bag.write("/v/cmd_vel", at, twist(0.0, 0.5));  // no header: the record time is its stamp
    bag.write("/s/cmd_vel_stamped", at, stamped(stamp, "world", 0.3, 0.4));
    bag.write("/a/attitude_target", at, attitude(stamp, false, "", 1.2 * hover_thrust));
    bag.write("/r/attitude_target", at, attitude(stamp, true, "world", 1.2 * hover_thrust));
    bag.write("/w/cmd_rotor_speeds", at, rotorMessage(stamp, Eigen::Vector4d::Constant(climb_speed)));
    bag.write("/x/command/rotor_speeds", at, rotorMessage(stamp, Eigen::Vector4d::Constant(climb_speed)));
    if (k == 3)
    {
      bag.write("/x/wind", at, wind(stamp, 2.0));
      bag.write("/p/wind", at, wind(stamp, -1.0));
      bag.write("/x/external_wrench", at, wrench(stamp, 0.3, "x/base_link"));
    }
  }
  if (!bad)
    return;
  const ros::Time stamp = stampAt(ros::Time(0, 0), 1.05);
  bag.write("/p/setpoint", stamp, setpoint(stamp, nan, "world"));                      // non-finite
  bag.write("/v/cmd_vel", stamp, twist(nan, 0.5));                                     // non-finite
  bag.write("/s/cmd_vel_stamped", stamp, stamped(stamp, "nowhere", 0.3, 0.4));         // unknown frame
  bag.write("/a/attitude_target", stamp, attitude(stamp, false, "", nan));             // non-finite thrust
  bag.write("/r/attitude_target", stamp, attitude(stamp, true, "map", hover_thrust));  // not the world frame
  bag.write("/w/cmd_rotor_speeds", stamp, rotorMessage(stamp, Eigen::Vector4d(700, -1, 700, 700)));  // negative
  bag.write("/x/command/rotor_speeds", stamp, rotorMessage(stamp, Eigen::Vector4d(700, -1, 700, 700)));
  bag.write("/x/wind", stamp, wind(stamp, nan));                          // non-finite
  bag.write("/x/external_wrench", stamp, wrench(stamp, 0.3, "nowhere"));  // unknown frame
}

std::vector<std::string> levelTopics()
{
  std::vector<std::string> topics { "/tf" };
  for (const char* name : kLevelNames)
    for (const char* stream : { "odom", "imu", "rotor_speeds", "odometry_sensor/odom" })
      topics.push_back(std::string("/") + name + "/" + stream);
  return topics;
}

TEST(SwarmOffline, TakesEveryCommandLevelAndDisturbanceOfTheSwarmNode)
{
  const SwarmConfig config = levelsConfig();
  const std::string good_bag = tempPath("levels_good"), bad_bag = tempPath("levels_bad");
  const std::string good_out = tempPath("levels_good_out"), bad_out = tempPath("levels_bad_out");
  writeLevels(good_bag, config, false);
  writeLevels(bad_bag, config, true);
  OfflineOptions options;
  options.ns = "";
  options.duration = 3.0;

  const SwarmInputs good = readSwarmInputsFromBag(good_bag, config, "");
  EXPECT_TRUE(good.unread_topics.empty());
  EXPECT_EQ(good.inputs.size(), 7u * kLevelMessages + 3u);
  EXPECT_EQ(good.messages[static_cast<std::size_t>(SwarmTopic::kAttitudeTarget)], 2u * kLevelMessages);
  EXPECT_EQ(good.messages[static_cast<std::size_t>(SwarmTopic::kWind)], 2u);
  const OfflineSummary a = runSwarmOffline(config, good.inputs, options, good_out);
  const SwarmInputs bad = readSwarmInputsFromBag(bad_bag, config, "");
  EXPECT_EQ(bad.inputs.size(), good.inputs.size() + 9u);
  const OfflineSummary b = runSwarmOffline(config, bad.inputs, options, bad_out);

  // Every level's messages applied (accepted or clamped), per level as the swarm
  // node's diagnostics count them.
  const auto applied = [](const OfflineSummary& s, CommandLevel level)
  {
    const auto l = static_cast<std::size_t>(level);
    return s.controllers.accepted[l] + s.controllers.clamped[l];
  };
  const auto rejected = [](const OfflineSummary& s, CommandLevel level)
  { return s.controllers.rejected[static_cast<std::size_t>(level)]; };
  for (const OfflineSummary* s : { &a, &b })
  {
    EXPECT_EQ(applied(*s, CommandLevel::kPosition), static_cast<std::uint64_t>(kLevelMessages));
    EXPECT_EQ(applied(*s, CommandLevel::kVelocity), 2u * kLevelMessages);
    EXPECT_EQ(applied(*s, CommandLevel::kAttitude), static_cast<std::uint64_t>(kLevelMessages));
    EXPECT_EQ(applied(*s, CommandLevel::kBodyRates), static_cast<std::uint64_t>(kLevelMessages));
    EXPECT_EQ(applied(*s, CommandLevel::kRotorSpeeds), static_cast<std::uint64_t>(kLevelMessages));
    EXPECT_EQ(s->setpoints_applied, static_cast<std::uint64_t>(kLevelMessages));
    EXPECT_EQ(s->disturbances_applied, 3u);
    EXPECT_EQ(s->commands_applied, static_cast<std::uint64_t>(kLevelMessages));
    EXPECT_EQ(s->controllers.controllers, 6u);
    EXPECT_EQ(s->controllers.armed, 6u);  // each armed by its first input, of its level
  }
  // Without the wrong messages nothing is rejected; with them, each is rejected and
  // counted under its level (two of velocity: cmd_vel and cmd_vel_stamped).
  for (const CommandLevel level : { CommandLevel::kPosition, CommandLevel::kVelocity, CommandLevel::kAttitude,
                                    CommandLevel::kBodyRates, CommandLevel::kRotorSpeeds })
  {
    EXPECT_EQ(rejected(a, level), 0u) << toString(level);
    EXPECT_EQ(rejected(b, level), level == CommandLevel::kVelocity ? 2u : 1u) << toString(level);
  }
  EXPECT_EQ(a.setpoints_rejected, 0u);
  EXPECT_EQ(b.setpoints_rejected, 1u);
  EXPECT_EQ(a.disturbances_rejected, 0u);
  EXPECT_EQ(b.disturbances_rejected, 2u);
  EXPECT_EQ(a.commands_rejected, 0u);
  EXPECT_EQ(b.commands_rejected, 1u);
  // A rejected message changes nothing: the same bag, message for message.
  const std::vector<Record> good_records = records(good_out, levelTopics());
  EXPECT_EQ(good_records.size(), a.messages);
  EXPECT_TRUE(good_records == records(bad_out, levelTopics())) << "a rejected message changed the flight";

  // Each level flew its vehicle: every one has risen from the ground.
  rosbag::Bag bag(good_out, rosbag::bagmode::Read);
  std::vector<nav_msgs::Odometry> last(kLevelVehicles);
  for (int i = 0; i < kLevelVehicles; ++i)
  {
    for (const rosbag::MessageInstance& m :
         rosbag::View(bag, rosbag::TopicQuery(std::string("/") + kLevelNames[i] + "/odom")))
      last[i] = *m.instantiate<nav_msgs::Odometry>();
    EXPECT_GT(last[i].pose.pose.position.z, 0.2) << kLevelNames[i];
  }
  EXPECT_GT(last[2].pose.pose.position.x, 3.0 * 2 + 0.1);  // s: cmd_vel_stamped in the world frame, x forward
  EXPECT_NEAR(last[0].pose.pose.position.z, 1.0, 0.1);     // p: at its setpoint's height
  EXPECT_GT(last[6].pose.pose.position.y, 0.01);           // x: pushed by the wrench along y
  for (const std::string& path : { good_bag, bad_bag, good_out, bad_out })
    std::remove(path.c_str());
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
}  // namespace ros_adapter
}  // namespace quadcopter_sim
