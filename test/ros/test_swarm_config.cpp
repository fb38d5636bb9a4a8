// The swarm's parameter loader, without a master: names from a list or a grid,
// per-vehicle overrides of any vehicle key through the single node's loader, and
// problems that name the vehicle and the fully resolved key.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/ros/config/swarm_config.h"
#include "quadcopter_sim/ros/config/yaml_parameters.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using XmlRpc::XmlRpcValue;

const std::string kNs = "/fleet/swarm";
const std::string kSource = QUADCOPTER_SIM_SOURCE_DIR;

/// What launch/swarm.launch loads: default.yaml, controller.yaml under controller/,
/// swarm.yaml and grid/count 4 as the launch file's default (without grid/ when `grid` is
/// false), then `extra` (YAML text).
XmlRpcValue shipped(const std::string& extra = "", bool grid = true)
{
  XmlRpcValue tree = loadYamlFiles({ kSource + "/config/default.yaml" });
  XmlRpcValue controller;
  controller["controller"] = loadYamlFiles({ kSource + "/config/controller.yaml" });
  tree = overlayParameters(tree, controller);
  const XmlRpcValue swarm = loadYamlFiles({ kSource + "/config/swarm.yaml" });
  XmlRpcValue used;
  for (auto it = swarm.begin(); it != swarm.end(); ++it)
    if (grid || it->first != "grid")
      used[it->first] = it->second;
  tree = overlayParameters(tree, used);
  if (grid)
    tree = overlayParameters(tree, parseYaml("grid: {count: 4}"));
  if (!extra.empty())
    tree = overlayParameters(tree, parseYaml(extra));
  return tree;
}

std::string describe(const std::vector<ConfigProblem>& problems)
{
  return formatConfigProblems(problems);
}

/// Exactly one problem, at `key`, whose reason contains every one of `words`.
void expectOneProblem(const XmlRpcValue& tree, const std::string& key, const std::vector<std::string>& words)
{
  SwarmConfig config;
  const auto problems = loadSwarmConfig(tree, kNs, &config);
  ASSERT_EQ(problems.size(), 1u) << describe(problems);
  EXPECT_EQ(problems[0].key, key) << describe(problems);
  for (const std::string& w : words)
    EXPECT_NE(problems[0].reason.find(w), std::string::npos) << "no \"" << w << "\" in: " << problems[0].reason;
}

TEST(SwarmConfig, ShippedFilesGiveFourVehiclesOnASquareGrid)
{
  SwarmConfig config;
  const auto problems = loadSwarmConfig(shipped(), kNs, &config);
  ASSERT_TRUE(problems.empty()) << describe(problems);
  ASSERT_EQ(config.vehicles.size(), 4u);
  EXPECT_EQ(config.fleet_size, 4u);
  const std::vector<Eigen::Vector3d> expected = { { 0, 0, 0 }, { 2, 0, 0 }, { 0, 2, 0 }, { 2, 2, 0 } };
  for (std::size_t i = 0; i < 4; ++i)
  {
    EXPECT_EQ(config.vehicles[i].name, "uav" + std::to_string(i));
    EXPECT_EQ(config.vehicles[i].simulator.initial_position, expected[i]);
    EXPECT_TRUE(config.vehicles[i].controller_enabled);
    EXPECT_EQ(config.vehicles[i].controller_period_steps, 10);
  }
  EXPECT_FALSE(config.contacts.enabled);
  EXPECT_TRUE(unknownSwarmKeys(shipped(), kNs).empty());
}

TEST(SwarmConfig, AVehicleMatchesTheSingleNodeLoaderOnTheMergedTree)
{
  const XmlRpcValue tree = shipped("overrides: {uav1: {mass: 0.6, imu: {rate: 400}, initial_rpy: [0, 0, 1]}}");
  SwarmConfig config;
  ASSERT_TRUE(loadSwarmConfig(tree, kNs, &config).empty());
  // The single node's loader on default.yaml with the same values set by hand.
  XmlRpcValue single = loadYamlFiles({ kSource + "/config/default.yaml" });
  single = overlayParameters(single, parseYaml("{mass: 0.6, imu: {rate: 400}, initial_rpy: [0, 0, 1], "
                                               "initial_position: [2, 0, 0]}"));
  SimulatorConfig expected;
  ASSERT_TRUE(loadSimulatorConfig(single, kNs, &expected).empty());
  const SimulatorConfig& got = config.vehicles[1].simulator;
  EXPECT_EQ(got.params.mass, 0.6);
  EXPECT_EQ(got.params.mass, expected.params.mass);
  EXPECT_EQ(got.imu_rate, expected.imu_rate);
  EXPECT_EQ(got.initial_rpy, expected.initial_rpy);
  EXPECT_EQ(got.initial_position, expected.initial_position);
  // The others keep the shared values.
  EXPECT_EQ(config.vehicles[0].simulator.params.mass, 0.468);
  EXPECT_EQ(config.vehicles[2].simulator.imu_rate, 200.0);
}

TEST(SwarmConfig, ANamedListWithOverridesAndNoGrid)
{
  const XmlRpcValue tree = shipped(
      "{vehicles: [alpha, bravo], overrides: {bravo: {initial_position: [5, 1, 0], controller: {enabled: false}}}}",
      false);
  SwarmConfig config;
  const auto problems = loadSwarmConfig(tree, kNs, &config);
  ASSERT_TRUE(problems.empty()) << describe(problems);
  ASSERT_EQ(config.vehicles.size(), 2u);
  EXPECT_EQ(config.vehicles[0].name, "alpha");
  EXPECT_EQ(config.vehicles[0].simulator.initial_position, Eigen::Vector3d::Zero());
  EXPECT_EQ(config.vehicles[1].simulator.initial_position, Eigen::Vector3d(5, 1, 0));
  EXPECT_TRUE(config.vehicles[0].controller_enabled);
  EXPECT_FALSE(config.vehicles[1].controller_enabled);
}

TEST(SwarmConfig, ABadOverrideNamesTheVehicleAndItsKey)
{
  expectOneProblem(shipped("overrides: {uav2: {mass: -1.0}}"), kNs + "/overrides/uav2/mass", { "vehicle uav2" });
  expectOneProblem(shipped("overrides: {uav3: {imu_rate: banana}}"), kNs + "/overrides/uav3/imu_rate",
                   { "vehicle uav3", "number" });
  expectOneProblem(shipped("overrides: {uav0: {controller: {position: {kp_xy: -4}}}}"),
                   kNs + "/overrides/uav0/controller/position/kp_xy", { "vehicle uav0" });
  expectOneProblem(shipped("overrides: {uav0: {controller: {rate: 300}}}"),
                   kNs + "/overrides/uav0/controller/rate", { "vehicle uav0", "whole number" });
  expectOneProblem(shipped("overrides: {uav9: {mass: 1.0}}"), kNs + "/overrides/uav9", { "no vehicle" });
}

TEST(SwarmConfig, AVehicleHasAFaultScheduleOfItsOwn)
{
  SwarmConfig config;
  const auto problems =
      loadSwarmConfig(shipped("overrides: {uav1: {faults: [{at: 2.0, target: rotor/3, type: 'off'}]}}"), kNs, &config);
  ASSERT_TRUE(problems.empty()) << describe(problems);
  ASSERT_EQ(config.vehicles.size(), 4u);
  EXPECT_TRUE(config.vehicles[0].simulator.faults.empty());
  ASSERT_EQ(config.vehicles[1].simulator.faults.size(), 1u);
  EXPECT_EQ(config.vehicles[1].simulator.faults[0].at, 2.0);
  EXPECT_EQ(config.vehicles[1].simulator.faults[0].fault.target, FaultTarget::kRotor3);
  // A bad entry of an override is named under the vehicle's overrides.
  expectOneProblem(shipped("overrides: {uav2: {faults: [{at: 1.0, target: rotor/1, type: efficiency, value: 2}]}}"),
                   kNs + "/overrides/uav2/faults[0]/value", { "vehicle uav2", "must be in [0, 1]" });
}

TEST(SwarmConfig, ASharedBadValueIsReportedOnceNotPerVehicle)
{
  expectOneProblem(shipped("mass: -1.0"), kNs + "/mass", {});
}

TEST(SwarmConfig, AnOverrideThatBreaksACrossKeyRuleNamesTheVehicle)
{
  // The grid's initial position is fine alone but below this vehicle's ground.
  expectOneProblem(shipped("overrides: {uav1: {ground: {height: 1.0}}}"), kNs + "/initial_position",
                   { "vehicle uav1", "overrides" });
}

TEST(SwarmConfig, KeysOfTheWholeSwarmAreNotPerVehicle)
{
  expectOneProblem(shipped("overrides: {uav1: {physics_rate: 2000}}"), kNs + "/overrides/uav1/physics_rate",
                   { "vehicle uav1", "whole swarm" });
  expectOneProblem(shipped("overrides: {uav2: {lockstep: true}}"), kNs + "/overrides/uav2/lockstep",
                   { "vehicle uav2", "whole swarm" });
}

TEST(SwarmConfig, LockstepNeedsAVehicleCommandedFromOutside)
{
  // Mixed: the in-process controllers are their vehicles' command source, the others pace.
  SwarmConfig config;
  EXPECT_TRUE(loadSwarmConfig(shipped("{lockstep: true, overrides: {uav3: {controller: {enabled: true}}}, "
                                      "controller: {enabled: false}}"),
                              kNs, &config)
                  .empty());
  EXPECT_TRUE(config.vehicles[3].controller_enabled);
  EXPECT_FALSE(config.vehicles[0].controller_enabled);
  EXPECT_TRUE(loadSwarmConfig(shipped("{lockstep: true, controller: {enabled: false}}"), kNs, &config).empty());
  // Every vehicle in-process: nothing paces the periods.
  expectOneProblem(shipped("{lockstep: true, controller: {enabled: true}}"), kNs + "/lockstep",
                   { "every vehicle", "in-process controller", "rotor commands from outside" });
}

TEST(SwarmConfig, ControllerOptionsAreTheControllerNodesKeysPerVehicle)
{
  SwarmConfig config;
  const auto problems = loadSwarmConfig(
      shipped("{controller: {enabled: true, timeouts: {velocity: 0.25}, cmd_vel_frame: world}, "
              "overrides: {uav1: {controller: {arm_on_first_setpoint: false, landing: {speed: 0.3}}}}}"),
      kNs, &config);
  ASSERT_TRUE(problems.empty()) << describe(problems);
  EXPECT_EQ(config.vehicles[0].flight.velocity_timeout, 0.25);
  EXPECT_TRUE(config.vehicles[0].flight.arm_on_first_setpoint);
  EXPECT_EQ(config.vehicles[0].cmd_vel_frame, VelocityFrame::kWorld);
  EXPECT_FALSE(config.vehicles[1].flight.arm_on_first_setpoint);
  EXPECT_EQ(config.vehicles[1].flight.landing_speed, 0.3);
  EXPECT_EQ(config.vehicles[1].flight.velocity_timeout, 0.25);
  // The defaults are config/controller.yaml's (the table's).
  EXPECT_EQ(config.vehicles[2].flight.hold_timeout, FlightControllerOptions().hold_timeout);
  EXPECT_EQ(toSwarmVehicleSetup(config.vehicles[1]).flight.landing_speed, 0.3);
  expectOneProblem(shipped("overrides: {uav2: {controller: {enabled: true, timeouts: {hold: -1}}}}"),
                   kNs + "/overrides/uav2/controller/timeouts/hold", { "vehicle uav2" });
}

TEST(SwarmConfig, BadSwarmKeys)
{
  expectOneProblem(shipped("grid: {count: 0}"), kNs + "/grid/count", { "[1, 100000]" });
  expectOneProblem(shipped("vehicles: [a, b]"), kNs + "/grid/count", { "not both" });
  expectOneProblem(shipped("contacts: {response: bounce}"), kNs + "/contacts/response", { "none, crash or push" });
  expectOneProblem(shipped("contacts: {radius: 0}"), kNs + "/contacts/radius", { "> 0" });
  expectOneProblem(shipped("grid: {spacing: -2}"), kNs + "/grid/spacing", { "> 0" });
  expectOneProblem(shipped("select: {first: 10}"), kNs + "/select", { "none of the 4" });
  XmlRpcValue clean = shipped("", false);
  expectOneProblem(clean, kNs + "/vehicles", { "missing" });
  clean["vehicles"].setSize(2);
  clean["vehicles"][0] = "a";
  clean["vehicles"][1] = "a";
  expectOneProblem(clean, kNs + "/vehicles", { "twice" });
  clean["vehicles"][1] = "2b";
  expectOneProblem(clean, kNs + "/vehicles", { "not a valid name" });
}

TEST(SwarmConfig, SwarmKeysAreCheckedByTheParameterTablesReader)
{
  // The reasons are those of every node's keys (ParameterReader), resolved in the swarm's namespace.
  expectOneProblem(shipped("grid: {spacing: wide}"), kNs + "/grid/spacing", { "must be a number [m], got a string" });
  expectOneProblem(shipped("grid: {origin: [0, .nan, 0]}"), kNs + "/grid/origin",
                   { "element 1 (y) must be a finite number [m]" });
  expectOneProblem(shipped("grid: {columns: 1.5}"), kNs + "/grid/columns", { "whole number" });
  expectOneProblem(shipped("contacts: {enabled: 'yes'}"), kNs + "/contacts/enabled",
                   { "must be true or false, got a string" });
  expectOneProblem(shipped("select: {count: 0}"), kNs + "/select/count", { "must be in [1, 100000] (got 0)" });
  expectOneProblem(shipped("controller: {enabled: true, rate: -100}"), kNs + "/controller/rate",
                   { "must be > 0 [Hz] (got -100)" });
  // A whole number written as a real is a whole number, as for every integer key.
  SwarmConfig config;
  const auto problems = loadSwarmConfig(shipped("grid: {count: 3.0}"), kNs, &config);
  ASSERT_TRUE(problems.empty()) << describe(problems);
  EXPECT_EQ(config.vehicles.size(), 3u);
  // Every bad name of the list is named, in the one problem of the key.
  expectOneProblem(shipped("vehicles: [a, 2b, a, _c]", false), kNs + "/vehicles",
                   { "\"2b\" is not a valid name", "\"a\" is listed twice", "\"_c\" is not a valid name" });
}

TEST(SwarmConfig, SwarmYamlHoldsTheSwarmTablesDefaults)
{
  // config/swarm.yaml documents the swarm's keys with the table's defaults; its
  // controller/ keys are the launch file's choice (an in-process controller at 100 Hz).
  const XmlRpcValue yaml = loadYamlFiles({ kSource + "/config/swarm.yaml" });
  for (const ParameterSpec& spec : swarmParameterTable().specs())
  {
    if (spec.key.compare(0, 11, "controller/") == 0)
      continue;
    const XmlRpcValue* value = findParameter(yaml, spec.key);
    if (!spec.hasOwnDefault())
    {
      EXPECT_EQ(value, nullptr) << spec.key << " has no default and must be left out (commented)";
      continue;
    }
    ASSERT_NE(value, nullptr) << "config/swarm.yaml lacks " << spec.key << " (default " << spec.defaultText() << ")";
    EXPECT_TRUE(ParameterTable::isDefault(spec, *value))
        << spec.key << " is " << XmlRpcValue(*value).toXml() << ", the table says " << spec.defaultText();
  }
  EXPECT_TRUE(unknownSwarmKeys(yaml, kNs).empty());
}

TEST(SwarmConfig, OwnRecordingKeysAreTheSwarmsAsTheSingleNodes)
{
  SwarmConfig config;
  ASSERT_TRUE(loadSwarmConfig(shipped(), kNs, &config).empty());
  EXPECT_TRUE(config.record.path.empty());  // off by default
  // By default the offline tool's outputs; odometry_sensor/odom when a vehicle has it.
  EXPECT_TRUE(config.record.streams.odom && config.record.streams.imu && config.record.streams.tf &&
              config.record.streams.rotor_speeds);
  EXPECT_FALSE(config.record.streams.odometry_sensor || config.record.streams.clock || config.record.streams.markers);
  ASSERT_TRUE(loadSwarmConfig(shipped("overrides: {uav2: {odometry_sensor: {enabled: true}}}"), kNs, &config).empty());
  EXPECT_TRUE(config.record.streams.odometry_sensor);

  ASSERT_TRUE(loadSwarmConfig(shipped("record: {path: swarm.bag, topics: [odom, clock]}"), kNs, &config).empty());
  EXPECT_EQ(config.record.path, "swarm.bag");
  EXPECT_TRUE(config.record.streams.odom && config.record.streams.clock);
  EXPECT_FALSE(config.record.streams.imu || config.record.streams.tf || config.record.streams.rotor_speeds);
  EXPECT_TRUE(unknownSwarmKeys(shipped("record: {path: swarm.bag, topics: [odom]}"), kNs).empty());

  expectOneProblem(shipped("record: {path: 3}"), kNs + "/record/path", { "must be a string" });
  expectOneProblem(shipped("record: {topics: odom}"), kNs + "/record/topics", { "list of output names" });
  expectOneProblem(shipped("record: {topics: [odom, sonar]}"), kNs + "/record/topics", { "entry 1 is not one" });
  expectOneProblem(shipped("record: on"), kNs + "/record", { "must be a map" });
  // One bag for the whole swarm, not per vehicle.
  expectOneProblem(shipped("overrides: {uav1: {record: {path: uav1.bag}}}"), kNs + "/overrides/uav1/record",
                   { "vehicle uav1", "whole swarm" });
  const auto unknown = unknownSwarmKeys(shipped("record: {paht: swarm.bag}"), kNs);
  ASSERT_EQ(unknown.size(), 1u);
  EXPECT_EQ(unknown[0], kNs + "/record/paht");
}

TEST(SwarmConfig, SelectSplitsTheFleetByIndexAndByPrefix)
{
  SwarmConfig config;
  ASSERT_TRUE(loadSwarmConfig(shipped("{grid: {count: 10}, select: {first: 4, count: 3}}"), kNs, &config).empty());
  ASSERT_EQ(config.vehicles.size(), 3u);
  EXPECT_EQ(config.fleet_size, 10u);
  EXPECT_EQ(config.vehicles[0].name, "uav4");
  EXPECT_EQ(config.vehicles[0].index, 4u);
  // Grid positions come from the fleet's index, so the processes agree on the layout.
  EXPECT_EQ(config.vehicles[0].simulator.initial_position, Eigen::Vector3d(2.0 * (4 % 4), 2.0 * (4 / 4), 0));
  ASSERT_TRUE(loadSwarmConfig(shipped("{grid: {count: 12}, select: {name_prefix: uav1}}"), kNs, &config).empty());
  ASSERT_EQ(config.vehicles.size(), 3u);  // uav1, uav10, uav11
  EXPECT_EQ(config.vehicles[2].name, "uav11");
}

TEST(SwarmConfig, EachVehicleHasItsOwnSeedFromItsFleetIndexUnlessItSetsOne)
{
  SwarmConfig config;
  ASSERT_TRUE(loadSwarmConfig(shipped("{seed: 40, grid: {count: 5}, overrides: {uav3: {seed: 7}}}"), kNs, &config)
                  .empty());
  ASSERT_EQ(config.vehicles.size(), 5u);
  EXPECT_EQ(config.vehicles[0].simulator.seed, 40u);
  EXPECT_EQ(config.vehicles[1].simulator.seed, 41u);
  EXPECT_EQ(config.vehicles[2].simulator.seed, 42u);
  EXPECT_EQ(config.vehicles[3].simulator.seed, 7u);  // its own
  EXPECT_EQ(config.vehicles[4].simulator.seed, 44u);
  // Another process of the fleet gives its vehicles the same seeds: the fleet's index.
  ASSERT_TRUE(loadSwarmConfig(shipped("{seed: 40, grid: {count: 5}, select: {first: 3}}"), kNs, &config).empty());
  ASSERT_EQ(config.vehicles.size(), 2u);
  EXPECT_EQ(config.vehicles[0].simulator.seed, 43u);
  EXPECT_EQ(config.vehicles[1].simulator.seed, 44u);
  // The top of the seed's range wraps to its bottom.
  ASSERT_TRUE(loadSwarmConfig(shipped("{seed: 9007199254740991, grid: {count: 3}}"), kNs, &config).empty());
  EXPECT_EQ(config.vehicles[1].simulator.seed, 9007199254740992u);
  EXPECT_EQ(config.vehicles[2].simulator.seed, 0u);
  EXPECT_EQ(fleetSeed(9007199254740992u, 1), 0u);
  EXPECT_EQ(fleetSeed(0, 0), 0u);
}

TEST(SwarmConfig, UnknownKeysAreFoundInTheSwarmAndInOverrides)
{
  const auto unknown = unknownSwarmKeys(shipped("{grid: {colums: 3}, overrides: {uav1: {mas: 1}}}"), kNs);
  ASSERT_EQ(unknown.size(), 2u);
  EXPECT_EQ(unknown[0], kNs + "/grid/colums");
  EXPECT_EQ(unknown[1], kNs + "/overrides/uav1/mas");
}

TEST(SwarmConfig, OverlayMergesMapsAndReplacesTheRest)
{
  const XmlRpcValue merged = overlayParameters(parseYaml("{a: 1, m: {x: 1, y: 2}, l: [1, 2]}"),
                                               parseYaml("{b: 2, m: {y: 3}, l: [7]}"));
  EXPECT_EQ(static_cast<int>(XmlRpcValue(merged["a"])), 1);
  EXPECT_EQ(static_cast<int>(XmlRpcValue(merged["b"])), 2);
  EXPECT_EQ(static_cast<int>(XmlRpcValue(merged["m"]["x"])), 1);
  EXPECT_EQ(static_cast<int>(XmlRpcValue(merged["m"]["y"])), 3);
  EXPECT_EQ(XmlRpcValue(merged["l"]).size(), 1);
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
