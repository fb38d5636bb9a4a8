// The node's parameter loader: every bad key reported by its resolved name.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "quadcopter_sim/ros/config/simulator_config.h"
#include "quadcopter_sim/ros/config/simulator_reconfigure.h"
#include "quadcopter_sim/ros/config/swarm_config.h"
#include "quadcopter_sim/ros/config/yaml_parameters.h"
#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
namespace ros_adapter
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

/// The tree of every default, from the simulator's parameter table (what
/// config/default.yaml holds: test_parameter_table proves it).
XmlRpcValue defaults()
{
  return simulatorParameterTable().defaultsTree();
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
  // Only the keys whose default is another key's value are absent from the defaults.
  EXPECT_EQ(c.defaulted, std::vector<std::string>({ "gyro_rotor_inertia", "tf_rate", "rotor_speeds_rate" }));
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
  expectOneProblem(t, "mass", "must be a finite number > 0 [kg]");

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
  expectOneProblem(t, "odom_rate", "must be > 0 [Hz]");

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
    expectOneProblem(t, "physics_rate", "must be in [10, 100000] [Hz]");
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
  expectOneProblem(t, "initial_rotor_speeds", "element 1 must be >= 0 [rad/s]");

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
  expectOneProblem(t, "seed", "in [0, ");

  t = defaults();
  t["odometry_sensor"]["rate"] = 5000.0;
  expectOneProblem(t, "odometry_sensor/rate", "must not exceed physics_rate");

  t = defaults();
  t["wind"] = list({ 1.0, std::numeric_limits<double>::quiet_NaN(), 0.0 });
  expectOneProblem(t, "wind", "element 1 (y) must be a finite number");

  t = defaults();
  t["wrench_duration"] = -1.0;
  expectOneProblem(t, "wrench_duration", ">= 0");

  t = defaults();
  t["markers"]["rate"] = 0.0;
  expectOneProblem(t, "markers/rate", "> 0");

  t = defaults();
  t["inertia"]["zz"] = 1.0;
  expectOneProblem(t, "inertia/zz", "exceeds the sum of the other two");
}

TEST(SimulatorConfig, SensorSuiteKeysLoadAndBadOnesAreNamed)
{
  XmlRpcValue t = defaults();
  t["baro"]["enabled"] = true;
  t["baro"]["rate"] = 25.0;
  t["baro"]["delay"] = 0.12;
  t["baro"]["noise"] = 2.0;
  t["noise_enabled"] = false;
  SimulatorConfig c;
  ASSERT_TRUE(load(t, &c).empty()) << formatConfigProblems(load(t));
  EXPECT_TRUE(c.baro.enabled);
  EXPECT_EQ(c.baro.rate, 25.0);
  EXPECT_EQ(c.baro.delay, 0.12);
  EXPECT_EQ(c.sensors.baro.noise, 2.0);
  EXPECT_FALSE(c.noise_enabled);
  const VehicleConfig v = vehicleConfig(c, false);
  EXPECT_EQ(v.outputs.baro.delay, 0.12);
  EXPECT_FALSE(v.noise_enabled);
  EXPECT_EQ(Vehicle(v).schedule().delaySteps(OutputStream::kBaro), 120u);

  t = defaults();
  t["baro"]["delay"] = 0.0005;  // half a step at 1 kHz
  expectOneProblem(t, "baro/delay", "whole number of physics steps");
  t = defaults();
  t["baro"]["noise"] = -1.0;
  expectOneProblem(t, "baro/noise", ">= 0");
  t = defaults();
  t["baro"]["rate"] = 5000.0;
  expectOneProblem(t, "baro/rate", "must not exceed physics_rate");
  t = defaults();
  t["baro"]["sea_level_temperature"] = 20.0;  // degrees Celsius, not kelvin
  expectOneProblem(t, "baro/sea_level_temperature", "[180, 340] K");
  t = defaults();
  t["geodetic_origin"] = list({ 91.0, 8.5, 488.0 });
  expectOneProblem(t, "geodetic_origin", "latitude");
  t = defaults();
  t["gnss"]["vertical_drift"] = -1.0;
  expectOneProblem(t, "gnss/vertical_drift", ">= 0");
  t = defaults();
  t["range"]["min_range"] = 50.0;  // above max_range 40
  const auto range_problems = load(t);
  ASSERT_FALSE(range_problems.empty());
  EXPECT_EQ(range_problems[0].key, kNs + "/range/min_range") << formatConfigProblems(range_problems);
  t = defaults();
  t["imu"]["position"] = list({ 0.1, 0.0, 0.0 });  // moved, but still in base_link
  expectOneProblem(t, "imu/frame", "a frame of its own");
  t["imu"]["frame"] = "imu_link";
  SimulatorConfig mounted;
  ASSERT_TRUE(load(t, &mounted).empty()) << formatConfigProblems(load(t));
  EXPECT_EQ(mounted.sensors.imu_mount.frame, "imu_link");
  t = defaults();
  t["mag"]["soft_iron"] = list({ 1.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0 });  // singular
  expectOneProblem(t, "mag/soft_iron", "");
}

TEST(SimulatorConfig, TheWindBoundIsTheVehiclesRule)
{
  // One rule (VehicleLimits::windProblem()) for the parameter at start, dynamic_reconfigure
  // and the wind topic: the same reason, the parameter's naming the key.
  const Eigen::Vector3d wind(300.0, 0.0, 0.0);
  const std::string rule = VehicleLimits().windProblem(wind);
  EXPECT_EQ(rule, "|wind| = 300 m/s exceeds limits/max_wind = 200 m/s");

  XmlRpcValue t = defaults();
  t["wind"] = list({ wind.x(), wind.y(), wind.z() });
  expectOneProblem(t, "wind", rule);
  EXPECT_EQ(load(t)[0].reason, rule);

  // A bound of its own is the bound the rule applies.
  t["limits"]["max_wind"] = 400.0;
  EXPECT_TRUE(load(t).empty()) << formatConfigProblems(load(t));
  t["limits"]["max_wind"] = 100.0;
  expectOneProblem(t, "wind", "exceeds limits/max_wind = 100 m/s");

  std::vector<ConfigProblem> problems;
  SimulatorKnobs requested;
  requested.wind = wind;
  checkSimulatorKnobs(SimulatorKnobs(), requested, VehicleLimits().max_wind, kNs, &problems);
  ASSERT_EQ(problems.size(), 1u) << formatConfigProblems(problems);
  EXPECT_EQ(problems[0].reason, rule);

  Vehicle vehicle { VehicleConfig() };
  EXPECT_EQ(vehicle.setWind(wind).reason, "rejected: " + rule);
}

TEST(SimulatorConfig, NothingSetIsTable1)
{
  // No parameter at all: a valid configuration, every key at its default, the model
  // Table 1 of the paper (the defaults of Parameters).
  SimulatorConfig c;
  const auto problems = load(XmlRpcValue(), &c);
  ASSERT_TRUE(problems.empty()) << formatConfigProblems(problems);
  EXPECT_EQ(c.defaulted.size(), simulatorParameterTable().specs().size());
  const Parameters table1;
  EXPECT_EQ(c.params.mass, table1.mass);
  EXPECT_EQ(c.params.thrust_coefficient, table1.thrust_coefficient);
  EXPECT_EQ(c.params.inertia, table1.inertia);
  EXPECT_EQ(c.params.gyro_rotor_inertia, c.params.rotor_inertia);
  EXPECT_EQ(c.physics_rate, 1000.0);
  EXPECT_EQ(c.tf_rate, c.odom_rate);
  EXPECT_EQ(c.lockstep_steps, 10);
  EXPECT_EQ(c.world_frame, "world");
  EXPECT_TRUE(c.imu_noise.isNoiseFree());
  // The hover speed of the start-up line, sqrt(m g / (4 k)) = 620.6 rad/s for Table 1.
  const double kHoverTolerance = 0.05;  // [rad/s], the line's last digit
  EXPECT_NEAR(c.params.hoverRotorSpeed(), 620.6, kHoverTolerance);
  const std::string line = describeSimulatorConfig(c);
  EXPECT_NE(line.find("every key"), std::string::npos) << line;
  EXPECT_NE(line.find("620.6 rad/s"), std::string::npos) << line;
}

TEST(SimulatorConfig, AbsentKeysTakeTheirDefaultsAndAreListed)
{
  XmlRpcValue t;
  t["mass"] = 1.0;
  t["odom_rate"] = 50.0;
  t["inertia"]["zz"] = 9e-3;
  SimulatorConfig c;
  const auto problems = load(t, &c);
  ASSERT_TRUE(problems.empty()) << formatConfigProblems(problems);
  EXPECT_EQ(c.params.mass, 1.0);
  EXPECT_EQ(c.params.inertia.z(), 9e-3);
  EXPECT_EQ(c.params.inertia.x(), Parameters().inertia.x());
  EXPECT_EQ(c.tf_rate, 50.0);  // = odom_rate, the one set
  EXPECT_EQ(c.rotor_speeds_rate, 50.0);
  EXPECT_EQ(c.defaulted.size(), simulatorParameterTable().specs().size() - 3);
  for (const std::string& key : c.defaulted)
  {
    EXPECT_NE(key, "mass");
    EXPECT_NE(key, "inertia/zz");
  }
  const std::string line = describeSimulatorConfig(c);
  EXPECT_NE(line.find("inertia/xx"), std::string::npos) << line;
  EXPECT_EQ(line.find("mass,"), std::string::npos) << line;
  // sqrt(1 * 9.81 / (4 * 2.98e-6)) = 907.2 rad/s.
  EXPECT_NE(line.find("907.2 rad/s"), std::string::npos) << line;
}

TEST(SimulatorConfig, EveryBadKeyIsReportedAtOnce)
{
  XmlRpcValue t;
  t["mass"] = "heavy";
  t["inertia"]["xx"] = -1.0;
  t["world_frame"] = 3;
  t["physics_rate"] = 5.0;
  t["model"] = "lagrange";
  const auto problems = load(t);
  std::string keys;
  for (const auto& p : problems)
    keys += p.key + " ";
  for (const char* key : { "mass", "inertia/xx", "world_frame", "physics_rate", "model" })
    EXPECT_NE(keys.find(kNs + "/" + key + " "), std::string::npos) << keys;
  EXPECT_EQ(problems.size(), 5u) << formatConfigProblems(problems);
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

/// The defaults with `faults` set to the YAML list `yaml` (and `extra` on top).
XmlRpcValue withFaults(const std::string& yaml, const std::string& extra = "")
{
  XmlRpcValue tree = defaults();
  tree = overlayParameters(tree, parseYaml("faults: " + yaml));
  if (!extra.empty())
    tree = overlayParameters(tree, parseYaml(extra));
  return tree;
}

TEST(SimulatorConfig, TheFaultScheduleLoadsEveryEntryThroughMakeFault)
{
  SimulatorConfig c;
  const auto problems = load(withFaults("[{at: 5.0, target: rotor/2, type: efficiency, value: 0.5},"
                                        " {at: 1.5, target: imu, type: bias, value: [0.1, 0, 0, 0, 0, 0.2], duration: 2},"
                                        " {at: 0, target: rotor/4, type: stuck}]"),
                             &c);
  ASSERT_TRUE(problems.empty()) << formatConfigProblems(problems);
  ASSERT_EQ(c.faults.size(), 3u);
  EXPECT_EQ(c.faults[0].at, 5.0);
  EXPECT_EQ(c.faults[0].fault.target, FaultTarget::kRotor2);
  EXPECT_EQ(c.faults[0].fault.type, FaultType::kEfficiency);
  EXPECT_EQ(c.faults[0].fault.value_count, 1);
  EXPECT_EQ(c.faults[0].fault.value[0], 0.5);
  EXPECT_EQ(c.faults[0].fault.duration, 0.0);
  EXPECT_EQ(c.faults[1].fault.value_count, 6);
  EXPECT_EQ(c.faults[1].fault.value[5], 0.2);
  EXPECT_EQ(c.faults[1].fault.duration, 2.0);
  EXPECT_EQ(c.faults[2].fault.value_count, 0);  // stuck at the speed it has
  // Into the engine's vehicle configuration, which the Vehicle accepts.
  const VehicleConfig v = vehicleConfig(c, false);
  ASSERT_EQ(v.faults.size(), 3u);
  EXPECT_TRUE(v.validate().empty());
  // Absent or empty: no fault, and `faults` took its default.
  SimulatorConfig none;
  ASSERT_TRUE(load(XmlRpcValue(), &none).empty());
  EXPECT_TRUE(none.faults.empty());
  EXPECT_NE(std::find(none.defaulted.begin(), none.defaulted.end(), "faults"), none.defaulted.end());
}

TEST(SimulatorConfig, EachBadFaultEntryIsNamedByItsField)
{
  expectOneProblem(withFaults("[{at: 1, target: rotor/5, type: 'off'}]"), "faults[0]/target",
                   "unknown fault target \"rotor/5\"");
  expectOneProblem(withFaults("[{at: 1, target: rotor/1, type: 'off'}, {at: 2, target: rotor/2, type: efficiency, "
                              "value: 1.5}]"),
                   "faults[1]/value", "efficiency of rotor/2 must be in [0, 1] (got 1.5)");
  expectOneProblem(withFaults("[{at: 1, target: rotor/2, type: efficiency, value: .nan}]"), "faults[0]/value",
                   "must be finite");
  expectOneProblem(withFaults("[{at: 1, target: rotor/2, type: 'off', duration: -1}]"), "faults[0]/duration",
                   "duration must be finite and >= 0");
  expectOneProblem(withFaults("[{at: -1, target: rotor/2, type: 'off'}]"), "faults[0]/at", "finite number >= 0");
  expectOneProblem(withFaults("[{at: .inf, target: rotor/2, type: 'off'}]"), "faults[0]/at", "finite number >= 0");
  expectOneProblem(withFaults("[{target: rotor/2, type: 'off'}]"), "faults[0]/at", "is missing");
  expectOneProblem(withFaults("[{at: 1, target: rotor/2, type: off}]"), "faults[0]/type", "quote it");
  expectOneProblem(withFaults("[{at: 1, target: rotor/2, type: wobble}]"), "faults[0]/type", "unknown fault type");
  expectOneProblem(withFaults("[{at: 1, target: baro, type: efficiency, value: 0.5}]", "baro: {enabled: true}"),
                   "faults[0]/type", "does not apply to baro");
  expectOneProblem(withFaults("[{at: 1, target: gnss, type: 'off'}]"), "faults[0]/target", "gnss is not enabled");
  expectOneProblem(withFaults("[{at: 1, target: imu, type: bias, value: [1, 2]}]"), "faults[0]/value",
                   "takes 6 values (got 2)");
  expectOneProblem(withFaults("[{at: 1, target: imu, type: delay, value: 0.0123}]"), "faults[0]/value",
                   "whole number");
  expectOneProblem(withFaults("[{at: 1, target: rotor/1, type: 'off', value: [a]}]"), "faults[0]/value",
                   "a number or a list of numbers");
  expectOneProblem(withFaults("[{at: 1, target: rotor/1, type: 'off', when: 2}]"), "faults[0]/when",
                   "not a key of a fault");
  expectOneProblem(withFaults("[3.0]"), "faults[0]", "must be a map");
  expectOneProblem(withFaults("{at: 1}"), "faults", "a list of maps");
  // A stuck speed beyond this vehicle's max_rotor_speed (the limit read from the same tree).
  expectOneProblem(withFaults("[{at: 1, target: rotor/3, type: stuck, value: 900}]", "max_rotor_speed: 800"),
                   "faults[0]/value", "max_rotor_speed = 800");
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
