// What every front end shares about its vehicles, without a master: the vehicles'
// descriptions for the sinks, the start-up lines, and the swarm's step hook (the
// coupling around each step, the controllers' and disturbances' inputs through the
// engine).
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/ros/config/yaml_parameters.h"
#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/engine/swarm_step_hook.h"
#include "quadcopter_sim/ros/interface/vehicle_description.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
const std::string kSource = QUADCOPTER_SIM_SOURCE_DIR;

SimulatorConfig simulatorConfig(const std::string& extra = "")
{
  XmlRpc::XmlRpcValue tree = loadYamlFiles({ kSource + "/config/default.yaml" });
  if (!extra.empty())
    tree = overlayParameters(tree, parseYaml(extra));
  SimulatorConfig config;
  const auto problems = loadSimulatorConfig(tree, "~", &config);
  EXPECT_TRUE(problems.empty()) << formatConfigProblems(problems);
  return config;
}

/// Two vehicles a and b, 0.2 m apart (touching: contacts radius 0.3 m), b with an
/// in-process controller.
SwarmConfig swarmConfig(const std::string& extra = "")
{
  XmlRpc::XmlRpcValue tree = loadYamlFiles({ kSource + "/config/default.yaml" });
  tree = overlayParameters(tree, parseYaml("vehicles: [a, b]\n"
                                           "ground: {enabled: false}\n"
                                           "contacts: {enabled: true, response: none}\n"
                                           "overrides:\n"
                                           "  a: {initial_position: [0.0, 0.0, 1.0]}\n"
                                           "  b: {initial_position: [0.2, 0.0, 1.0], controller: {enabled: true}}\n"));
  if (!extra.empty())
    tree = overlayParameters(tree, parseYaml(extra));
  SwarmConfig config;
  const auto problems = loadSwarmConfig(tree, "/swarm", &config);
  EXPECT_TRUE(problems.empty()) << formatConfigProblems(problems);
  return config;
}

TEST(VehicleDescription, TheSingleVehicleHasItsFramesAndItsNamespaceForMarkers)
{
  const SimulatorConfig config = simulatorConfig("world_frame: map\nbase_frame: body\n");
  const VehicleDescription d = describeVehicle(config, "/quadcopter");
  EXPECT_EQ(d.ns, "/quadcopter");
  EXPECT_EQ(d.marker_ns, "/quadcopter");
  EXPECT_EQ(d.world_frame, "map");
  EXPECT_EQ(d.base_frame, "body");
  EXPECT_EQ(d.params.mass, config.params.mass);
  EXPECT_EQ(d.params.arm_length, config.params.arm_length);
}

TEST(VehicleDescription, ASwarmVehicleHasItsFrameUnderItsNameAndItsNameForMarkers)
{
  const SwarmConfig config = swarmConfig();
  const VehicleDescription d = describeSwarmVehicle(config.vehicles[1], "/fleet/b");
  EXPECT_EQ(d.ns, "/fleet/b");
  EXPECT_EQ(d.marker_ns, "b");
  EXPECT_EQ(d.world_frame, config.vehicles[1].simulator.world_frame);
  EXPECT_EQ(d.base_frame, "b/" + config.vehicles[1].simulator.base_frame);
  EXPECT_EQ(d.base_frame, swarmBaseFrame(config.vehicles[1]));
}

TEST(VehicleDescription, SwarmVehicleNamespaces)
{
  EXPECT_EQ(swarmVehicleNamespace("", "uav0"), "/uav0");
  EXPECT_EQ(swarmVehicleNamespace("/", "uav0"), "/uav0");
  EXPECT_EQ(swarmVehicleNamespace("fleet", "uav0"), "/fleet/uav0");
  EXPECT_EQ(swarmVehicleNamespace("/fleet/", "uav0"), "/fleet/uav0");
}

TEST(StartupLine, TheSingleNodeSaysItsModelRatesPacingAirframeAndRecording)
{
  SimulatorConfig config = simulatorConfig();
  std::string expected = std::string(toString(config.options.model)) + "/" + toString(config.options.integrator) +
                         " at 1000 Hz; odom 100 Hz, imu 200 Hz, tf 100 Hz; lockstep; hover speed 620.";
  const std::string line = startupLine(config, "lockstep", "");
  EXPECT_EQ(line.substr(0, expected.size()), expected) << line;
  EXPECT_NE(line.find(" rad/s; frames world -> base_link"), std::string::npos) << line;
  EXPECT_EQ(line.find("recording"), std::string::npos) << line;
  EXPECT_EQ(line.find("/clock"), std::string::npos) << line;
  config.publish_clock = true;
  const std::string recording = startupLine(config, "paced by the wall clock", "run.bag");
  EXPECT_NE(recording.find("; paced by the wall clock, publishing /clock; hover speed"), std::string::npos)
      << recording;
  EXPECT_EQ(recording.substr(recording.size() - 22), "; recording to run.bag") << recording;
}

TEST(StartupLine, TheSwarmSaysTheSameTimeKeysAndItsVehicles)
{
  const SwarmConfig config = swarmConfig();
  const std::string line = startupLine(config, "lockstep");
  const std::string timing = startupLine(config.vehicles.front().simulator, "lockstep", "");
  EXPECT_EQ(line.substr(0, line.find("; 2 vehicles")), timing.substr(0, timing.find("; hover speed"))) << line;
  EXPECT_NE(line.find("; 2 vehicles (of a fleet of 2; 1 with in-process controllers); contacts none"),
            std::string::npos)
      << line;
  EXPECT_EQ(line.find("recording"), std::string::npos) << line;
}

/// The engine of the swarm of `config` (no pacer: inputs at the first open step).
Engine swarmEngine(const std::vector<SwarmVehicleSetup>& setups, const SwarmConfig& config)
{
  std::vector<VehicleDescription> descriptions;
  for (const SwarmVehicleConfig& v : config.vehicles)
    descriptions.push_back(describeSwarmVehicle(v, swarmVehicleNamespace("", v.name)));
  return Engine(makeVehicles(setups), descriptions, EngineOptions());
}

TEST(SwarmStepHook, ReportsTheContactsBegunAfterAStep)
{
  const SwarmConfig config = swarmConfig();
  const std::vector<SwarmVehicleSetup> setups = toSwarmVehicleSetups(config, true);
  SwarmCoupling coupling(setups, config.contacts);
  Engine engine(swarmEngine(setups, config));
  SwarmStepHook hook(&coupling, &engine);
  std::vector<std::uint64_t> reported;
  hook.onContacts([&](std::uint64_t total) { reported.push_back(total); });
  engine.begin();
  engine.advance(5);
  // The two touch from the first step on: one contact begun, reported once.
  EXPECT_EQ(coupling.contactCount(), 1u);
  EXPECT_EQ(reported, std::vector<std::uint64_t> { 1 });
}

TEST(SwarmStepHook, RunsInputsOnThePhysicsThreadAtTheirStepAndCountsAppliedDisturbances)
{
  const SwarmConfig config = swarmConfig("contacts: {enabled: false}\n");
  const std::vector<SwarmVehicleSetup> setups = toSwarmVehicleSetups(config, true);
  SwarmCoupling coupling(setups, config.contacts);
  Engine engine(swarmEngine(setups, config));
  SwarmStepHook hook(&coupling, &engine);
  engine.begin();
  engine.advance(2);
  std::uint64_t controller_step = 0, disturbance_step = 0;
  hook.postControllerInput(1, SwarmTopic::kSetpoint,
                           [&](SwarmCoupling& c)
                           {
                             controller_step = engine.steps();
                             EXPECT_EQ(&c, &coupling);
                             return InputResult();
                           });
  hook.postDisturbance(0, SwarmTopic::kWind,
                       [&](Vehicle&)
                       {
                         disturbance_step = engine.steps();
                         return InputResult();
                       });
  hook.postDisturbance(0, SwarmTopic::kWind,
                       [](Vehicle&) { return InputResult { InputStatus::kRejected, "rejected: a test" }; });
  EXPECT_EQ(controller_step, 0u);  // queued, not run
  EXPECT_EQ(hook.appliedDisturbances(), 0u);
  engine.advance(4);
  EXPECT_EQ(controller_step, 2u);
  EXPECT_EQ(disturbance_step, 2u);
  EXPECT_EQ(hook.appliedDisturbances(), 1u);  // the refused one is not counted
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
