// The node's parameter loader: every bad key reported by its resolved name.
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "quadcopter_sim/ros/simulator_config.h"

namespace quadcopter_sim
{
namespace ros_layer
{
namespace
{
using XmlRpc::XmlRpcValue;

const std::string kNs = "/uav/sim";

XmlRpcValue list(std::initializer_list<double> values)
{
  XmlRpcValue v;
  v.setSize(static_cast<int>(values.size()));
  int i = 0;
  for (double x : values)
    v[i++] = x;
  return v;
}

/// The tree that config/default.yaml produces.
XmlRpcValue defaults()
{
  XmlRpcValue t;
  t["gravity"] = 9.81;
  t["mass"] = 0.468;
  t["arm_length"] = 0.225;
  t["thrust_coefficient"] = 2.980e-6;
  t["torque_coefficient"] = 1.140e-7;
  t["rotor_inertia"] = 3.357e-5;
  t["inertia"]["xx"] = 4.856e-3;
  t["inertia"]["yy"] = 4.856e-3;
  t["inertia"]["zz"] = 8.801e-3;
  t["linear_drag"]["x"] = 0.25;
  t["linear_drag"]["y"] = 0.25;
  t["linear_drag"]["z"] = 0.25;
  t["motor_time_constant"] = 0.0;
  t["max_rotor_speed"] = 1000.0;
  t["model"] = "newton_euler";
  t["integrator"] = "rk4";
  t["ground"]["enabled"] = true;
  t["ground"]["height"] = 0.0;
  t["physics_rate"] = 1000.0;
  t["odom_rate"] = 100.0;
  t["imu_rate"] = 200.0;
  t["command_timeout"] = 0.0;
  t["world_frame"] = "world";
  t["base_frame"] = "base_link";
  t["initial_position"] = list({ 0.0, 0.0, 0.0 });
  t["initial_rpy"] = list({ 0.0, 0.0, 0.0 });
  t["initial_rotor_speeds"] = list({ 0.0, 0.0, 0.0, 0.0 });
  t["publish_clock"] = false;
  t["clock_rate"] = 1000.0;
  t["real_time_factor"] = 1.0;
  t["lossless_real_time_factor"] = 100.0;
  t["start_paused"] = false;
  t["lockstep"] = false;
  t["lockstep_period"] = 0.01;
  return t;
}

std::vector<ConfigProblem> load(const XmlRpcValue& tree, SimulatorConfig* config = nullptr)
{
  SimulatorConfig scratch;
  return loadSimulatorConfig(tree, kNs, config ? config : &scratch);
}

/// Exactly one problem, for `key`, whose reason contains `words`.
void expectOneProblem(const XmlRpcValue& tree, const std::string& key, const std::string& words)
{
  const auto problems = load(tree);
  ASSERT_EQ(problems.size(), 1u) << formatConfigProblems(problems);
  EXPECT_EQ(problems[0].key, kNs + "/" + key);
  EXPECT_NE(problems[0].reason.find(words), std::string::npos) << problems[0].reason;
}

TEST(SimulatorConfig, DefaultsLoad)
{
  SimulatorConfig c;
  const auto problems = load(defaults(), &c);
  ASSERT_TRUE(problems.empty()) << formatConfigProblems(problems);
  EXPECT_EQ(c.params.mass, 0.468);
  EXPECT_EQ(c.params.inertia.z(), 8.801e-3);
  EXPECT_EQ(c.params.gyro_rotor_inertia, c.params.rotor_inertia);  // I_r defaults to I_M
  EXPECT_EQ(c.tf_rate, c.odom_rate);                               // tf_rate defaults to odom_rate
  EXPECT_DOUBLE_EQ(c.options.time_step, 1e-3);
  EXPECT_EQ(c.options.model, DynamicsModel::kNewtonEuler);
  EXPECT_EQ(c.world_frame, "world");
  EXPECT_TRUE(c.params.ground_enabled);
  EXPECT_EQ(c.lockstep_steps, 10);
  EXPECT_FALSE(c.publish_clock);
}

TEST(SimulatorConfig, OptionalKeysOverride)
{
  XmlRpcValue t = defaults();
  t["gyro_rotor_inertia"] = 1e-5;
  t["tf_rate"] = 50.0;
  t["initial_position"] = list({ 1.0, 2.0, 3.0 });
  t["model"] = "euler_lagrange";
  SimulatorConfig c;
  ASSERT_TRUE(load(t, &c).empty());
  EXPECT_EQ(c.params.gyro_rotor_inertia, 1e-5);
  EXPECT_EQ(c.tf_rate, 50.0);
  EXPECT_EQ(c.initial_position, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(c.options.model, DynamicsModel::kEulerLagrange);
}

TEST(SimulatorConfig, SensorNoiseAndDisturbancesLoad)
{
  XmlRpcValue t = defaults();
  t["seed"] = 7;
  t["imu"]["gyroscope"]["noise_density"] = list({ 1e-4, 2e-4, 3e-4 });
  t["imu"]["orientation_noise"] = list({ 0.01, 0.01, 0.02 });
  t["odometry_sensor"]["enabled"] = true;
  t["odometry_sensor"]["position_noise"] = list({ 0.1, 0.1, 0.2 });
  t["wind"] = list({ 1.0, -2.0, 0.0 });
  SimulatorConfig c;
  ASSERT_TRUE(load(t, &c).empty()) << formatConfigProblems(load(t));
  EXPECT_EQ(c.seed, 7u);
  EXPECT_EQ(c.imu_noise.gyroscope.noise_density, Eigen::Vector3d(1e-4, 2e-4, 3e-4));
  EXPECT_EQ(c.imu_noise.orientation_noise.z(), 0.02);
  EXPECT_TRUE(c.odometry_sensor_enabled);
  EXPECT_EQ(c.odometry_noise.position_noise.z(), 0.2);
  EXPECT_EQ(c.wind, Eigen::Vector3d(1.0, -2.0, 0.0));
  // Absent: noise-free.
  SimulatorConfig d;
  ASSERT_TRUE(load(defaults(), &d).empty());
  EXPECT_TRUE(d.imu_noise.isNoiseFree());
  EXPECT_TRUE(d.odometry_noise.isNoiseFree());
  EXPECT_FALSE(d.odometry_sensor_enabled);
}

TEST(SimulatorConfig, IntegersAreAcceptedForReals)
{
  XmlRpcValue t = defaults();
  t["mass"] = 1;
  t["physics_rate"] = 500;
  t["clock_rate"] = 500;
  t["initial_position"][2] = 2;
  SimulatorConfig c;
  ASSERT_TRUE(load(t, &c).empty()) << formatConfigProblems(load(t));
  EXPECT_EQ(c.params.mass, 1.0);
  EXPECT_EQ(c.physics_rate, 500.0);
  EXPECT_EQ(c.initial_position.z(), 2.0);
}

TEST(SimulatorConfig, EachBadValueIsNamedWithItsReason)
{
  XmlRpcValue t = defaults();
  t["mass"] = "heavy";
  expectOneProblem(t, "mass", "must be a number [kg], got a string");

  t = defaults();
  t["inertia"]["yy"] = list({ 1.0 });
  expectOneProblem(t, "inertia/yy", "got a list");

  t = defaults();
  t["gravity"] = XmlRpcValue();
  t["gravity"]["x"] = 1.0;
  expectOneProblem(t, "gravity", "got a map");

  t = defaults();
  t["mass"] = std::numeric_limits<double>::quiet_NaN();
  expectOneProblem(t, "mass", "finite");

  t = defaults();
  t["arm_length"] = -0.2;
  expectOneProblem(t, "arm_length", "> 0");

  t = defaults();
  t["linear_drag"]["z"] = -1;
  expectOneProblem(t, "linear_drag/z", ">= 0");

  t = defaults();
  t["initial_position"] = list({ 1.0, 2.0 });
  expectOneProblem(t, "initial_position", "a list of 3 numbers [m], got a list of 2");

  t = defaults();
  t["initial_rpy"] = 0.5;
  expectOneProblem(t, "initial_rpy", "got a real number");

  t = defaults();
  t["imu_rate"] = 2000.0;
  expectOneProblem(t, "imu_rate", "must not exceed physics_rate");

  t = defaults();
  t["odom_rate"] = 0;
  expectOneProblem(t, "odom_rate", "positive");

  t = defaults();
  t["physics_rate"] = -1000.0;
  const auto rate_problems = load(t);
  ASSERT_FALSE(rate_problems.empty());
  EXPECT_EQ(rate_problems[0].key, kNs + "/physics_rate");

  // A bad physics rate is one problem, not one more for every rate compared with it.
  for (double bad : { 0.0, 5.0, 1e6, std::nan("") })
  {
    t = defaults();
    t["physics_rate"] = bad;
    expectOneProblem(t, "physics_rate", "must be in [10, 100000] Hz");
  }

  t = defaults();
  t["base_frame"] = "world";
  expectOneProblem(t, "base_frame", "must differ from world_frame");

  t = defaults();
  t["world_frame"] = "";
  expectOneProblem(t, "world_frame", "empty");

  t = defaults();
  t["world_frame"] = "/world";
  expectOneProblem(t, "world_frame", "'/'");

  t = defaults();
  t["model"] = "lagrange";
  expectOneProblem(t, "model", "newton_euler");

  t = defaults();
  t["integrator"] = "rk45";
  expectOneProblem(t, "integrator", "rk4");

  t = defaults();
  t["ground"]["enabled"] = 1;
  expectOneProblem(t, "ground/enabled", "true or false");

  t = defaults();
  t["command_timeout"] = -0.5;
  expectOneProblem(t, "command_timeout", ">= 0");

  t = defaults();
  t["initial_position"] = list({ 0.0, 0.0, -1.0 });
  expectOneProblem(t, "initial_position", "below ground/height");

  t = defaults();
  t["initial_rotor_speeds"] = list({ 0.0, -1.0, 0.0, 0.0 });
  expectOneProblem(t, "initial_rotor_speeds", "negative");

  t = defaults();
  t["max_rotor_speed"] = 100.0;
  expectOneProblem(t, "max_rotor_speed", "hover speed");

  t = defaults();
  t["lockstep_period"] = 0.0105;
  expectOneProblem(t, "lockstep_period", "whole number of physics steps");

  t = defaults();
  t["real_time_factor"] = -1.0;
  expectOneProblem(t, "real_time_factor", ">= 0");

  t = defaults();
  t["clock_rate"] = 5000.0;
  expectOneProblem(t, "clock_rate", "must not exceed physics_rate");

  t = defaults();
  t["publish_clock"] = "yes";
  expectOneProblem(t, "publish_clock", "true or false");

  t = defaults();
  t["imu"]["gyroscope"]["noise_density"] = list({ 1e-4, -1e-4, 1e-4 });
  expectOneProblem(t, "imu/gyroscope/noise_density", "y");

  t = defaults();
  t["imu"]["accelerometer"]["turn_on_bias"] = list({ 0.1, 0.1 });
  expectOneProblem(t, "imu/accelerometer/turn_on_bias", "a list of 3 numbers");

  t = defaults();
  t["seed"] = -3;
  expectOneProblem(t, "seed", "whole number");

  t = defaults();
  t["odometry_sensor"]["rate"] = 5000.0;
  expectOneProblem(t, "odometry_sensor/rate", "must not exceed physics_rate");

  t = defaults();
  t["wind"] = list({ 1.0, std::numeric_limits<double>::quiet_NaN(), 0.0 });
  expectOneProblem(t, "wind", "element 1");

  t = defaults();
  t["wrench_duration"] = -1.0;
  expectOneProblem(t, "wrench_duration", ">= 0");

  t = defaults();
  t["markers"]["rate"] = 0.0;
  expectOneProblem(t, "markers/rate", "positive");

  t = defaults();
  t["inertia"]["zz"] = 1.0;
  expectOneProblem(t, "inertia/zz", "exceeds the sum of the other two");
}

TEST(SimulatorConfig, MissingKeysAreAllReportedAtOnce)
{
  XmlRpcValue t = defaults();
  XmlRpcValue smaller;
  for (auto it = t.begin(); it != t.end(); ++it)
    if (it->first != "mass" && it->first != "inertia" && it->first != "world_frame")
      smaller[it->first] = it->second;
  const auto problems = load(smaller);
  std::string keys;
  for (const auto& p : problems)
    keys += p.key + " ";
  EXPECT_NE(keys.find(kNs + "/mass "), std::string::npos) << keys;
  EXPECT_NE(keys.find(kNs + "/inertia/xx "), std::string::npos) << keys;
  EXPECT_NE(keys.find(kNs + "/inertia/zz "), std::string::npos) << keys;
  EXPECT_NE(keys.find(kNs + "/world_frame "), std::string::npos) << keys;
  EXPECT_EQ(problems.size(), 5u) << formatConfigProblems(problems);

  // Nothing set at all: every required key, not a crash.
  EXPECT_GE(load(XmlRpcValue()).size(), 20u);
}

TEST(SimulatorConfig, NothingIsLoadedWhenSomethingIsWrong)
{
  XmlRpcValue t = defaults();
  t["mass"] = 2.0;
  t["odom_rate"] = "fast";
  SimulatorConfig c;
  EXPECT_FALSE(load(t, &c).empty());
  EXPECT_EQ(c.params.mass, Parameters().mass);  // untouched, not half-loaded
}

TEST(SimulatorConfig, UnknownKeysAreFound)
{
  XmlRpcValue t = defaults();
  t["mas"] = 1.0;
  t["inertia"]["xy"] = 0.0;
  const auto unknown = unknownKeys(t, kNs);
  ASSERT_EQ(unknown.size(), 2u);
  EXPECT_EQ(unknown[0], kNs + "/inertia/xy");
  EXPECT_EQ(unknown[1], kNs + "/mas");
  EXPECT_TRUE(unknownKeys(defaults(), kNs).empty());
}

}  // namespace
}  // namespace ros_layer
}  // namespace quadcopter_sim
