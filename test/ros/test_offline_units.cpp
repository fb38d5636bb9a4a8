// YAML parameter files, CSV schedules and the offline runner, without a master.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "quadcopter_sim/ros/sinks/bag_writer.h"
#include "quadcopter_sim/ros/offline/offline.h"
#include "quadcopter_sim/ros/config/yaml_parameters.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
const std::string kDefaults = std::string(QUADCOPTER_SIM_SOURCE_DIR) + "/config/default.yaml";

std::string writeFile(const std::string& name, const std::string& text)
{
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

SimulatorConfig defaultConfig()
{
  SimulatorConfig config;
  const auto problems = loadSimulatorConfig(loadYamlFiles({ kDefaults }), "~", &config);
  EXPECT_TRUE(problems.empty()) << formatConfigProblems(problems);
  return config;
}

TEST(YamlParameters, TheShippedDefaultsAreValid)
{
  const SimulatorConfig config = defaultConfig();
  EXPECT_EQ(config.params.mass, 0.468);
  EXPECT_EQ(config.params.inertia.z(), 8.801e-3);
  EXPECT_EQ(config.physics_rate, 1000.0);
  EXPECT_EQ(config.world_frame, "world");
  EXPECT_EQ(config.options.model, DynamicsModel::kNewtonEuler);
  EXPECT_TRUE(unknownKeys(loadYamlFiles({ kDefaults }), "~").empty());
}

TEST(YamlParameters, TypesAreThoseOfRosparam)
{
  const XmlRpc::XmlRpcValue t =
      parseYaml("a: 1\nb: 1.5\nc: .nan\nd: true\ne: text\nf: '2'\ng: [1, 2.0]\nh: {x: -.inf}\ni: 1e-3\n");
  EXPECT_EQ(t["a"].getType(), XmlRpc::XmlRpcValue::TypeInt);
  EXPECT_EQ(t["b"].getType(), XmlRpc::XmlRpcValue::TypeDouble);
  EXPECT_TRUE(std::isnan(static_cast<double>(t["c"])));
  EXPECT_EQ(t["d"].getType(), XmlRpc::XmlRpcValue::TypeBoolean);
  EXPECT_EQ(t["e"].getType(), XmlRpc::XmlRpcValue::TypeString);
  EXPECT_EQ(t["f"].getType(), XmlRpc::XmlRpcValue::TypeString);  // quoted
  EXPECT_EQ(t["g"].size(), 2);
  EXPECT_TRUE(std::isinf(static_cast<double>(t["h"]["x"])));
  EXPECT_DOUBLE_EQ(static_cast<double>(t["i"]), 1e-3);
}

TEST(YamlParameters, LaterFilesOverrideKeyByKey)
{
  const std::string overrides = writeFile("override.yaml", "mass: 1\ninertia: {zz: 0.009}\n");
  SimulatorConfig config;
  ASSERT_TRUE(loadSimulatorConfig(loadYamlFiles({ kDefaults, overrides }), "~", &config).empty());
  EXPECT_EQ(config.params.mass, 1.0);
  EXPECT_EQ(config.params.inertia.z(), 0.009);
  EXPECT_EQ(config.params.inertia.x(), 4.856e-3);  // kept from the defaults
  EXPECT_THROW(loadYamlFiles({ writeFile("broken.yaml", "mass: [1,\n") }), std::runtime_error);
}

TEST(CsvSchedule, ParsesAndRejectsMalformedLines)
{
  const auto commands =
      readCommandsFromCsv(writeFile("ok.csv", "time,w1,w2,w3,w4\n# comment\n0.5, 1, 2, 3, 4\n0.0,5,5,5,5\n\n"));
  ASSERT_EQ(commands.size(), 2u);
  EXPECT_EQ(commands[0].stamp, ros::Time(0, 0));  // sorted by time
  EXPECT_EQ(commands[1].stamp, ros::Time(0, 500000000));
  EXPECT_EQ(commands[1].rotor_speeds, Eigen::Vector4d(1, 2, 3, 4));
  try
  {
    readCommandsFromCsv(writeFile("bad.csv", "0.0, 1, 2, 3\n"));
    ADD_FAILURE() << "accepted a line with four values";
  }
  catch (const std::runtime_error& e)
  {
    EXPECT_NE(std::string(e.what()).find("bad.csv:1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(readCommandsFromCsv(writeFile("neg.csv", "-1, 1, 2, 3, 4\n")), std::runtime_error);
}

TEST(Offline, WritesEveryOutputAtItsRateAndLosesNothing)
{
  SimulatorConfig config = defaultConfig();
  config.params.ground_enabled = false;
  const double hover = config.params.hoverRotorSpeed();
  const std::vector<TimedCommand> commands = { { ros::Time(0, 0), Eigen::Vector4d::Constant(hover) },
                                               { ros::Time(1, 0), Eigen::Vector4d(hover, hover, hover, -1.0) } };
  OfflineOptions options;
  options.duration = 2.0;
  options.origin = ros::Time(50, 0);
  const std::string path = testing::TempDir() + "offline.bag";
  OfflineSummary summary;
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    summary = runOffline(config, commands, options, &bag);
  }
  EXPECT_EQ(summary.steps, 2000u);
  EXPECT_EQ(summary.commands_applied, 1u);
  EXPECT_EQ(summary.commands_rejected, 1u);
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  // duration x rate + 1 (the initial state) of each output.
  const std::pair<std::string, std::size_t> expected[] = {
    { "/quadcopter/odom", 201 }, { "/quadcopter/imu", 401 }, { "/quadcopter/rotor_speeds", 201 }, { "/tf", 201 }
  };
  for (const auto& topic : expected)
  {
    rosbag::View view(bag, rosbag::TopicQuery(topic.first));
    EXPECT_EQ(view.size(), topic.second) << topic.first;
  }
  rosbag::View odom(bag, rosbag::TopicQuery("/quadcopter/odom"));
  ros::Time previous;
  for (const rosbag::MessageInstance& m : odom)
  {
    const auto o = m.instantiate<nav_msgs::Odometry>();
    ASSERT_TRUE(o);
    EXPECT_EQ(m.getTime(), o->header.stamp);  // the bag's record time is the stamp
    if (!previous.isZero())
    {
      EXPECT_EQ((o->header.stamp - previous).toNSec(), 10000000u);
    }
    previous = o->header.stamp;
    EXPECT_NEAR(o->pose.pose.position.z, 0.0, 1e-9);  // hovering
  }
  EXPECT_EQ(previous, ros::Time(52, 0));
}

std::vector<std::uint8_t> serialised(const rosbag::MessageInstance& m)
{
  std::vector<std::uint8_t> bytes(m.size());
  ros::serialization::OStream stream(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  m.write(stream);
  return bytes;
}

TEST(Offline, TheWriterThreadWritesTheSameBag)
{
  SimulatorConfig config = defaultConfig();
  config.odometry_sensor_enabled = true;  // all five streams
  const std::vector<TimedCommand> commands = { { ros::Time(0, 0), Eigen::Vector4d(620, 621, 620, 621) },
                                               { ros::Time(2, 500000), Eigen::Vector4d(640, 600, 640, 600) } };
  OfflineOptions options;
  options.duration = 5.0;  // more outputs than the writer's ring holds
  const std::string threaded = testing::TempDir() + "offline_threaded.bag",
                    inline_path = testing::TempDir() + "offline_inline.bag";
  OfflineSummary with_thread, without_thread;
  {
    rosbag::Bag bag(threaded, rosbag::bagmode::Write);
    with_thread = runOffline(config, commands, options, &bag);
  }
  options.writer_thread = false;
  {
    rosbag::Bag bag(inline_path, rosbag::bagmode::Write);
    without_thread = runOffline(config, commands, options, &bag);
  }
  EXPECT_EQ(with_thread.messages, without_thread.messages);
  EXPECT_EQ(with_thread.messages, 4u * 501 + 1001);  // four streams at 100 Hz, imu at 200 Hz, + the initial state
  rosbag::Bag a(threaded, rosbag::bagmode::Read), b(inline_path, rosbag::bagmode::Read);
  rosbag::View va(a), vb(b);
  ASSERT_EQ(va.size(), with_thread.messages);
  ASSERT_EQ(vb.size(), va.size());
  auto ia = va.begin();
  ros::Time previous;
  for (auto ib = vb.begin(); ib != vb.end(); ++ia, ++ib)
  {
    ASSERT_EQ(ia->getTopic(), ib->getTopic());
    ASSERT_EQ(ia->getTime(), ib->getTime());
    ASSERT_EQ(serialised(*ia), serialised(*ib)) << ia->getTopic() << " at " << ia->getTime();
    EXPECT_GE(ia->getTime(), previous);
    previous = ia->getTime();
  }
}

TEST(Offline, BothWritersWriteTheSameBag)
{
  SimulatorConfig config = defaultConfig();
  config.odometry_sensor_enabled = true;  // all five streams
  const std::vector<TimedCommand> commands = { { ros::Time(0, 0), Eigen::Vector4d(620, 621, 620, 621) },
                                               { ros::Time(2, 500000), Eigen::Vector4d(640, 600, 640, 600) } };
  OfflineOptions options;
  options.duration = 30.0;  // 30 000 steps, 5 MB: several chunks
  options.origin = ros::Time(1000, 0);
  for (const bool thread : { true, false })
  {
    options.writer_thread = thread;
    const std::string pid = std::to_string(getpid()), ours = testing::TempDir() + "offline_bag_writer_" + pid + ".bag",
                      theirs = testing::TempDir() + "offline_rosbag_" + pid + ".bag";
    options.writer = OfflineOptions::Writer::kBagWriter;
    const OfflineSummary a = runOffline(config, commands, options, ours);
    options.writer = OfflineOptions::Writer::kRosbag;
    const OfflineSummary b = runOffline(config, commands, options, theirs);
    EXPECT_EQ(a.messages, 4u * 3001 + 6001);
    EXPECT_EQ(a.messages, b.messages);
    std::ifstream fa(ours, std::ios::binary), fb(theirs, std::ios::binary);
    const std::string bytes_a((std::istreambuf_iterator<char>(fa)), std::istreambuf_iterator<char>()),
        bytes_b((std::istreambuf_iterator<char>(fb)), std::istreambuf_iterator<char>());
    EXPECT_GT(bytes_a.size(), 4u << 20);
    EXPECT_TRUE(bytes_a == bytes_b) << "the two writers wrote different files (thread " << thread << ")";
    rosbag::Bag bag_a(ours, rosbag::bagmode::Read), bag_b(theirs, rosbag::bagmode::Read);
    rosbag::View va(bag_a), vb(bag_b);
    ASSERT_EQ(va.size(), a.messages);
    ASSERT_EQ(vb.size(), va.size());
    auto ib = vb.begin();
    for (auto ia = va.begin(); ia != va.end(); ++ia, ++ib)
    {
      ASSERT_EQ(ia->getTopic(), ib->getTopic());
      ASSERT_EQ(ia->getDataType(), ib->getDataType());
      ASSERT_EQ(ia->getMD5Sum(), ib->getMD5Sum());
      ASSERT_EQ(ia->getTime(), ib->getTime());
      ASSERT_EQ(serialised(*ia), serialised(*ib)) << ia->getTopic() << " at " << ia->getTime();
    }
    std::remove(ours.c_str());
    std::remove(theirs.c_str());
  }
}

TEST(Offline, AnErrorWritingTheBagReachesTheCaller)
{
  const SimulatorConfig config = defaultConfig();
  OfflineOptions options;
  options.duration = 1.0;
  for (const bool thread : { true, false })
  {
    options.writer_thread = thread;
    rosbag::Bag closed;  // never opened: every write throws
    EXPECT_THROW(runOffline(config, {}, options, &closed), rosbag::BagException) << thread;
    BagWriter not_open;
    EXPECT_THROW(runOffline(config, {}, options, &not_open), rosbag::BagException) << thread;
    for (const auto writer : { OfflineOptions::Writer::kBagWriter, OfflineOptions::Writer::kRosbag })
    {
      options.writer = writer;
      EXPECT_THROW(runOffline(config, {}, options, std::string("/nonexistent-directory/out.bag")),
                   rosbag::BagException);
    }
  }
  // A full disk (as far as the file system has one).
  if (access("/dev/full", W_OK) == 0)
  {
    options.writer = OfflineOptions::Writer::kBagWriter;
    EXPECT_THROW(runOffline(config, {}, options, std::string("/dev/full")), rosbag::BagIOException);
  }
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
