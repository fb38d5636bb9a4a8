// The per-vehicle services and the diagnostics builder of every front end, on an engine
// with its physics thread (lockstep: it steps only when commanded) and no ROS master.
#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/engine/lockstep_pacer.h"
#include "quadcopter_sim/ros/interface/engine_diagnostics.h"
#include "quadcopter_sim/ros/interface/vehicle_services.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using diagnostic_msgs::DiagnosticStatus;
using diagnostic_updater::DiagnosticStatusWrapper;

constexpr std::uint64_t kPeriodSteps = 10;
/// [s of wall time] for the answers of a stopped engine: the call fails after it.
constexpr double kShortTimeout = 0.05;

VehicleDescription describe(const std::string& name)
{
  VehicleDescription d;
  d.ns = "/" + name;
  d.base_frame = name + "/base_link";
  d.marker_ns = d.ns;
  return d;
}

/// An engine of `count` vehicles ("a", "b", ...) in lockstep, its physics thread running
/// when `start` is set.
class Fixture
{
 public:
  explicit Fixture(std::size_t count, bool start = true) : pacer_(kPeriodSteps, count)
  {
    std::vector<Vehicle> vehicles;
    std::vector<VehicleDescription> descriptions;
    for (std::size_t i = 0; i < count; ++i)
    {
      vehicles.emplace_back(VehicleConfig());
      descriptions.push_back(describe(std::string(1, static_cast<char>('a' + i))));
    }
    engine_ = std::make_unique<Engine>(std::move(vehicles), descriptions, EngineOptions());
    engine_->setPacer(&pacer_);
    if (start)
      engine_->start(&pacer_);
  }
  ~Fixture() { engine_->stop(); }

  Engine& engine() { return *engine_; }

  /// Runs `fn` on the physics thread (the only one that may touch a Vehicle).
  template <class R>
  R onPhysics(std::function<R(Engine&)> fn)
  {
    return engine_->call<R>(std::move(fn));
  }
  State state(std::size_t vehicle)
  {
    return onPhysics<State>([vehicle](Engine& e) { return e.vehicle(vehicle).state(); });
  }
  /// Waits (bounded) until the engine has done `steps` steps.
  bool waitForSteps(std::uint64_t steps)
  {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline)
    {
      if (onPhysics<std::uint64_t>([](Engine& e) { return e.steps(); }) >= steps)
        return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }

 private:
  LockstepPacer pacer_;
  std::unique_ptr<Engine> engine_;
};

SetState::Request stateAt(double z)
{
  SetState::Request request;
  request.pose.position.z = z;
  request.pose.orientation.w = 1.0;
  return request;
}

TEST(VehicleServices, SetStateSaysWhenItTookEffectOrWhyNot)
{
  Fixture f(2);
  const VehicleServices services(&f.engine());
  SetState::Response response;
  services.setState(1, stateAt(2.0), response);
  EXPECT_TRUE(response.success);
  // Lockstep without commands: no step yet.
  EXPECT_EQ(response.message, "state set at simulated time 0.000000 s");
  EXPECT_EQ(f.state(1).position.z(), 2.0);
  EXPECT_EQ(f.state(0).position.z(), 0.0);  // the other vehicle untouched

  SetState::Request bad = stateAt(5.0);
  bad.pose.orientation.w = 0.0;  // a zero quaternion
  services.setState(1, bad, response);
  EXPECT_FALSE(response.success);
  EXPECT_NE(response.message.find("unit norm"), std::string::npos) << response.message;
  EXPECT_EQ(f.state(1).position.z(), 2.0);  // nothing changed
  EXPECT_EQ(f.onPhysics<std::uint64_t>([](Engine& e) { return e.vehicle(1).counters().rejected_state_requests; }),
            1u);
}

TEST(VehicleServices, ResetRunsTheFrontEndsHookAfterTheVehiclesOwnAndDropsItsQueuedPeriods)
{
  Fixture f(2);
  std::vector<std::pair<std::size_t, double>> hooked;  // vehicle, its height in the hook
  const VehicleServices services(&f.engine(), [&](Engine& engine, std::size_t vehicle)
                                 { hooked.emplace_back(vehicle, engine.vehicle(vehicle).state().position.z()); });
  SetState::Response response;
  services.setState(0, stateAt(3.0), response);
  services.setState(1, stateAt(4.0), response);
  ASSERT_TRUE(response.success);

  // Vehicle 0's commands for periods 0, 1 and 2 wait for vehicle 1's; the pacer's reset
  // drops those not yet applied, and its next command is for the current period again.
  const Eigen::Vector4d old_command = Eigen::Vector4d::Constant(500.0), new_command = Eigen::Vector4d::Constant(300.0);
  for (int k = 0; k < 3; ++k)
    f.engine().submitCommand(0, old_command);
  ASSERT_TRUE(services.reset(0));
  ASSERT_EQ(hooked.size(), 1u);
  EXPECT_EQ(hooked[0].first, 0u);
  EXPECT_EQ(hooked[0].second, 0.0);  // the Vehicle was reset before the hook ran
  EXPECT_EQ(f.state(0).position.z(), 0.0);
  EXPECT_EQ(f.state(1).position.z(), 4.0);  // the other vehicle untouched

  // Vehicle 0 commands period 0 only, vehicle 1 periods 0 and 1: one period runs.
  f.engine().submitCommand(0, new_command);
  f.engine().submitCommand(1, new_command);
  f.engine().submitCommand(1, new_command);
  ASSERT_TRUE(f.waitForSteps(kPeriodSteps));
  // A command of period 1 left over would be applied at step 10, before this read.
  EXPECT_EQ(f.onPhysics<Eigen::Vector4d>([](Engine& e) { return e.vehicle(0).command(); }), new_command);
  EXPECT_EQ(f.onPhysics<std::uint64_t>([](Engine& e) { return e.steps(); }), kPeriodSteps);

  hooked.clear();
  ASSERT_TRUE(services.resetAll());
  ASSERT_EQ(hooked.size(), 2u);
  EXPECT_EQ(hooked[0].first, 0u);
  EXPECT_EQ(hooked[1].first, 1u);
  EXPECT_EQ(f.state(1).position.z(), 0.0);
  EXPECT_EQ(f.onPhysics<std::uint64_t>([](Engine& e) { return e.vehicle(0).counters().resets; }), 2u);
}

TEST(VehicleServices, PauseHoldsTheEngineOrOneVehicle)
{
  Fixture f(2);
  const VehicleServices services(&f.engine());
  ASSERT_TRUE(services.pauseVehicle(1, true));
  EXPECT_TRUE(f.onPhysics<bool>([](Engine& e) { return e.vehicle(1).paused() && !e.vehicle(0).paused(); }));
  EXPECT_FALSE(f.onPhysics<bool>([](Engine& e) { return e.paused(); }));
  ASSERT_TRUE(services.pauseVehicle(1, false));
  EXPECT_FALSE(f.onPhysics<bool>([](Engine& e) { return e.vehicle(1).paused(); }));

  ASSERT_TRUE(services.pause(true));
  EXPECT_TRUE(f.onPhysics<bool>([](Engine& e) { return e.paused() && !e.vehicle(0).paused(); }));
  ASSERT_TRUE(services.pause(true));  // again: still paused
  ASSERT_TRUE(services.pause(false));
  EXPECT_FALSE(f.onPhysics<bool>([](Engine& e) { return e.paused(); }));
}

TEST(VehicleServices, AnEngineThatDoesNotAnswerFailsEveryCall)
{
  Fixture f(1, false);  // no physics thread
  const VehicleServices services(&f.engine(), VehicleServices::ResetHook(), kShortTimeout);
  SetState::Response response;
  services.setState(0, stateAt(2.0), response);
  EXPECT_FALSE(response.success);
  EXPECT_NE(response.message.find("did not answer"), std::string::npos) << response.message;
  EXPECT_FALSE(services.reset(0));
  EXPECT_FALSE(services.resetAll());
  EXPECT_FALSE(services.pause(true));
  EXPECT_FALSE(services.pauseVehicle(0, true));
}

std::map<std::string, std::string> valuesOf(const DiagnosticStatusWrapper& status)
{
  std::map<std::string, std::string> values;
  for (const auto& kv : status.values)
    values[kv.key] = kv.value;
  return values;
}

TEST(EngineReport, AVehiclesStatusHasTheKeysOfTheSingleNodesDiagnostics)
{
  Fixture f(1);
  const VehicleServices services(&f.engine());
  EngineReport report(&f.engine(), nullptr, false);
  f.engine().submitCommand(0, Eigen::Vector4d::Constant(300.0));
  f.engine().submitCommand(0, Eigen::Vector4d(300.0, -1.0, 300.0, 300.0));  // rejected: negative
  ASSERT_TRUE(f.waitForSteps(kPeriodSteps));
  DiagnosticStatusWrapper status;
  report.reportVehicle(status, 0);
  EXPECT_EQ(status.level, DiagnosticStatus::OK);
  EXPECT_EQ(status.message, "running");
  std::map<std::string, std::string> v = valuesOf(status);
  for (const char* key :
       { "model", "integrator", "paused", "simulated time [s]", "physics steps", "achieved physics rate [Hz]",
         "achieved real-time factor", "schedule resets", "clock jumps", "command age [s]", "accepted commands",
         "clamped commands", "rejected commands", "command timeouts", "rejected disturbances",
         "rejected state requests", "resets", "numerical failures", "singular steps", "bound excursions" })
    EXPECT_EQ(v.count(key), 1u) << key;
  EXPECT_EQ(v["physics steps"], "10");
  EXPECT_EQ(v["accepted commands"], "1");
  EXPECT_EQ(v["rejected commands"], "1");
  EXPECT_EQ(v["paused"], "False");
  EXPECT_EQ(v["model"], "newton_euler");
  EXPECT_EQ(v.count("publications timed"), 0u);  // not on the wall clock
  EXPECT_EQ(v.count("bound excursion"), 0u);

  ASSERT_TRUE(services.pause(true));
  DiagnosticStatusWrapper paused;
  report.reportVehicle(paused, 0);
  EXPECT_EQ(paused.level, DiagnosticStatus::OK);
  EXPECT_EQ(paused.message, "paused");
  EXPECT_EQ(valuesOf(paused)["paused"], "True");
}

TEST(EngineReport, AnEngineThatDoesNotAnswerIsAnError)
{
  Fixture f(1, false);
  EngineReport report(&f.engine(), nullptr, false);
  DiagnosticStatusWrapper status;
  report.reportVehicle(status, 0);
  EXPECT_EQ(status.level, DiagnosticStatus::ERROR);
  EXPECT_EQ(status.message.find("no answer from the simulation: "), 0u) << status.message;
}

TEST(FleetStatus, SumsTheCountersAndNamesThePausedAndTheFirstOutOfBounds)
{
  VehicleStatus a, b, c;
  a.counters.rejected_commands = 2;
  b.counters.rejected_commands = 3;
  b.counters.rejected_disturbances = 1;
  b.paused = true;
  c.paused = true;
  c.bound_excursion = "position beyond 1e+06 m";
  FleetStatus fleet;
  fleet.add(a, "uav0");
  fleet.add(b, "uav1");
  fleet.add(c, "uav2");
  EXPECT_EQ(fleet.vehicles, 3u);
  EXPECT_EQ(fleet.counters.rejected_commands, 5u);
  EXPECT_EQ(fleet.paused, 2u);
  EXPECT_EQ(fleet.paused_names, "uav1, uav2");
  EXPECT_EQ(fleet.bound_excursion, "uav2: position beyond 1e+06 m");

  DiagnosticStatusWrapper status;
  addPausedValues(status, fleet);
  addCounterValues(status, fleet);
  std::map<std::string, std::string> v = valuesOf(status);
  EXPECT_EQ(v["paused vehicles"], "2");
  EXPECT_EQ(v["paused vehicle names"], "uav1, uav2");
  EXPECT_EQ(v["rejected commands"], "5");
  EXPECT_EQ(v["rejected disturbances"], "1");
  EXPECT_EQ(v["bound excursion"], "uav2: position beyond 1e+06 m");
}

TEST(FleetStatus, TheSummaryTakesTheFirstThatHolds)
{
  const EngineStatus running;
  EngineStatus paused;
  paused.paused = true;
  const auto summary = [](const EngineStatus& engine, const FleetStatus& fleet, const std::string& warning)
  {
    DiagnosticStatusWrapper status;
    summarize(status, engine, fleet, warning);
    return std::make_pair(static_cast<int>(status.level), status.message);
  };
  VehicleStatus ok, held, timed_out, failed, outside;
  held.paused = true;
  timed_out.timed_out = true;
  failed.counters.numerical_failures = 1;
  outside.bound_excursion = "speed";
  const auto fleetOf = [](const std::vector<std::pair<VehicleStatus, std::string>>& vehicles)
  {
    FleetStatus fleet;
    for (const auto& v : vehicles)
      fleet.add(v.first, v.second);
    return fleet;
  };
  // One unnamed vehicle: the single node's texts.
  EXPECT_EQ(summary(running, fleetOf({ { ok, "" } }), ""), std::make_pair(0, std::string("running")));
  EXPECT_EQ(summary(paused, fleetOf({ { ok, "" } }), ""), std::make_pair(0, std::string("paused")));
  EXPECT_EQ(summary(running, fleetOf({ { timed_out, "" } }), ""),
            std::make_pair(1, std::string("command timeout: rotors commanded to zero")));
  EXPECT_EQ(summary(running, fleetOf({ { outside, "" } }), ""),
            std::make_pair(2, std::string("the state left the plausibility bounds: speed")));
  EXPECT_EQ(summary(running, fleetOf({ { outside, "" }, { failed, "" } }), "").second,
            "a physics step was not finite; last finite state kept");
  // A fleet: the paused vehicles by name, the front end's warning before a timeout.
  EXPECT_EQ(summary(running, fleetOf({ { ok, "a" }, { held, "b" } }), ""),
            std::make_pair(0, std::string("running, 1 vehicles paused: b")));
  EXPECT_EQ(summary(paused, fleetOf({ { ok, "a" }, { held, "b" } }), "").second, "paused");
  EXPECT_EQ(summary(running, fleetOf({ { timed_out, "a" }, { ok, "b" } }), "2 vehicles crashed"),
            std::make_pair(1, std::string("2 vehicles crashed")));
  EXPECT_EQ(summary(running, fleetOf({ { timed_out, "a" }, { ok, "b" } }), "").second,
            "command timeout: rotors commanded to zero (1 vehicles)");
  EXPECT_EQ(summary(running, fleetOf({ { ok, "a" }, { outside, "b" } }), "2 vehicles crashed"),
            std::make_pair(2, std::string("the state left the plausibility bounds: b: speed")));
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
