// The fault rule and the Vehicle's fault bookkeeping (faults.h): names, the one check
// of a fault with its reasons, the schedule's steps, durations, replacement, clear and
// reset. The faults' effects are tested with the dynamics and the sensors.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/faults.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
namespace
{
::testing::AssertionResult contains(const std::string& text, const std::string& part)
{
  if (text.find(part) != std::string::npos)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

VehicleConfig hovering()
{
  VehicleConfig c;
  c.options.time_step = 1e-3;
  c.initial_state.position.z() = 5.0;
  c.initial_state.rotor_speeds.setConstant(c.params.hoverRotorSpeed());
  c.outputs.gnss.enabled = true;
  return c;
}

Fault make(const std::string& target, const std::string& type, const std::vector<double>& value,
           double duration = 0.0)
{
  Fault f;
  const InputResult r = makeFault(target, type, value, duration, faultLimits(hovering()), &f);
  EXPECT_TRUE(r.applied()) << r.reason;
  return f;
}

TEST(FaultRule, NamesRoundTrip)
{
  for (int i = 0; i < kFaultTargetCount; ++i)
  {
    FaultTarget t;
    ASSERT_TRUE(parseFaultTarget(toString(static_cast<FaultTarget>(i)), &t));
    EXPECT_EQ(static_cast<int>(t), i);
  }
  for (int i = 0; i < kFaultTypeCount; ++i)
  {
    FaultType t;
    ASSERT_TRUE(parseFaultType(toString(static_cast<FaultType>(i)), &t));
    EXPECT_EQ(static_cast<int>(t), i);
  }
  EXPECT_STREQ(toString(FaultTarget::kRotor2), "rotor/2");
  EXPECT_EQ(rotorIndex(FaultTarget::kRotor3), 2);
  EXPECT_EQ(sensorIndex(FaultTarget::kRange), 5);
}

TEST(FaultRule, RejectsWithReasons)
{
  const FaultLimits limits = faultLimits(hovering());
  Fault f;
  f.target = FaultTarget::kImu;  // left as it is by every rejection
  const struct
  {
    const char* target;
    const char* type;
    std::vector<double> value;
    double duration;
    const char* reason;
  } cases[] = {
    { "rotor/5", "off", {}, 0.0, "unknown fault target \"rotor/5\"" },
    { "rotor/1", "melt", {}, 0.0, "unknown fault type \"melt\"" },
    { "rotor/1", "efficiency", { 1.5 }, 0.0, "efficiency of rotor/1 must be in [0, 1] (got 1.5)" },
    { "rotor/1", "efficiency", { std::nan("") }, 0.0, "must be finite" },
    { "rotor/1", "efficiency", {}, 0.0, "takes 1 value (got 0)" },
    { "rotor/1", "efficiency", { 0.5 }, -1.0, "duration must be finite and >= 0" },
    { "rotor/1", "bias", { 1.0 }, 0.0, "bias does not apply to rotor/1" },
    { "rotor/2", "stuck", { 2000.0 }, 0.0, "max_rotor_speed" },
    { "baro", "efficiency", { 0.5 }, 0.0, "does not apply to baro" },
    { "baro", "off", {}, 0.0, "baro is not enabled" },
    { "gnss", "bias", { 1.0, 2.0 }, 0.0, "takes 3 values (got 2)" },
    { "gnss", "delay", { 0.05 }, 0.0, "whole number of its 0.1 s period" },
    { "imu", "intermittent", { -0.1 }, 0.0, "must be in [0, 1]" },
    { "imu", "garbage", { 3.0 }, 0.0, "0 (NaN), 1 (+Inf) or 2" },
  };
  for (const auto& c : cases)
  {
    const InputResult r = makeFault(c.target, c.type, c.value, c.duration, limits, &f);
    EXPECT_EQ(r.status, InputStatus::kRejected) << c.target << " " << c.type;
    EXPECT_TRUE(contains(r.reason, "rejected: "));
    EXPECT_TRUE(contains(r.reason, c.reason));
    EXPECT_EQ(f.target, FaultTarget::kImu);
  }
  EXPECT_TRUE(makeFault("gnss", "delay", { 0.3 }, 0.0, limits, &f).applied());
  EXPECT_TRUE(makeFault("rotor/4", "stuck", {}, 2.0, limits, &f).applied());
  EXPECT_EQ(describe(f), "rotor/4 stuck for 2 s");
  EXPECT_EQ(describe(make("gnss", "bias", { 1.0, 0.0, -2.5 })), "gnss bias [1, 0, -2.5]");
}

TEST(VehicleFaults, InjectedActFromTheNextStepForTheirDuration)
{
  Vehicle v(hovering());
  for (int i = 0; i < 10; ++i)
    v.step();
  const std::uint64_t changes = v.faultChanges();
  ASSERT_TRUE(v.injectFault(make("rotor/2", "efficiency", { 0.5 }, 0.005)).applied());
  ASSERT_EQ(v.activeFaults().size(), 1u);
  EXPECT_EQ(v.activeFaults()[0].since_step, 10u);
  EXPECT_EQ(v.activeFaults()[0].until_step, 15u);
  EXPECT_EQ(v.simulator().rotorFaults().efficiency[1], 0.5);
  EXPECT_GT(v.faultChanges(), changes);
  for (int i = 0; i < 5; ++i)
    v.step();
  EXPECT_EQ(v.activeFaults().size(), 1u);  // the step of until_step has not been taken
  v.step();
  EXPECT_TRUE(v.activeFaults().empty());
  EXPECT_FALSE(v.simulator().rotorFaults().any());
  EXPECT_EQ(v.counters().injected_faults, 1u);
}

TEST(VehicleFaults, RejectedChangesNothing)
{
  Vehicle v(hovering());
  Fault f = make("rotor/1", "efficiency", { 0.5 });
  f.value[0] = 2.0;
  const InputResult r = v.injectFault(f);
  EXPECT_FALSE(r.applied());
  EXPECT_TRUE(contains(r.reason, "must be in [0, 1] (got 2)"));
  EXPECT_TRUE(v.activeFaults().empty());
  EXPECT_EQ(v.faultChanges(), 0u);
  EXPECT_EQ(v.counters().rejected_faults, 1u);
}

TEST(VehicleFaults, ReplaceClearAndReset)
{
  Vehicle v(hovering());
  v.injectFault(make("rotor/3", "off", {}));
  v.injectFault(make("rotor/3", "efficiency", { 0.7 }));
  v.injectFault(make("rotor/3", "stuck", { 300.0 }));  // replaces off, keeps efficiency
  ASSERT_EQ(v.activeFaults().size(), 2u);
  EXPECT_FALSE(v.simulator().rotorFaults().off[2]);
  EXPECT_TRUE(v.simulator().rotorFaults().stuck[2]);
  EXPECT_EQ(v.simulator().rotorFaults().stuck_speed[2], 300.0);
  EXPECT_EQ(v.simulator().rotorFaults().efficiency[2], 0.7);
  v.clearFaults();
  EXPECT_TRUE(v.activeFaults().empty());
  EXPECT_FALSE(v.simulator().rotorFaults().any());
  v.injectFault(make("rotor/1", "stuck", {}));  // the speed it has
  EXPECT_EQ(v.activeFaults()[0].fault.value[0], v.state().rotor_speeds[0]);
  v.reset();
  EXPECT_TRUE(v.activeFaults().empty());
}

TEST(VehicleFaults, ResetEndsAStuckRotorBeforeRestoringTheInitialState)
{
  Vehicle v(hovering());
  v.injectFault(make("rotor/2", "stuck", { 100.0 }));
  v.step();
  ASSERT_EQ(v.state().rotor_speeds[1], 100.0);
  v.reset();
  EXPECT_TRUE(v.activeFaults().empty());
  EXPECT_EQ(v.state().rotor_speeds[1], hovering().initial_state.rotor_speeds[1]);
}

TEST(VehicleFaults, ScheduleStartsAtTheStepOfAt)
{
  VehicleConfig c = hovering();
  ScheduledFault late, early;
  late.at = 0.02;
  late.fault = make("rotor/1", "off", {});
  early.at = 0.0104;  // rounds to step 10
  early.fault = make("gnss", "bias", { 1.0, 2.0, 3.0 }, 0.003);
  c.faults = { late, early };
  ASSERT_TRUE(c.validate().empty());
  Vehicle v(c);
  while (v.stepCount() < 10)
    v.step();
  EXPECT_TRUE(v.activeFaults().empty());
  v.step();  // step 10 -> 11: integrated with the fault
  ASSERT_EQ(v.activeFaults().size(), 1u);
  EXPECT_EQ(v.activeFaults()[0].fault.target, FaultTarget::kGnss);
  EXPECT_EQ(v.activeFaults()[0].since_step, 10u);
  while (v.stepCount() < 20)
    v.step();
  EXPECT_TRUE(v.activeFaults().empty());  // ended at step 13
  v.step();
  ASSERT_EQ(v.activeFaults().size(), 1u);
  EXPECT_TRUE(v.simulator().rotorFaults().off[0]);
}

TEST(VehicleFaults, BadScheduleNamesTheEntry)
{
  VehicleConfig c = hovering();
  ScheduledFault f;
  f.at = -1.0;
  f.fault.target = FaultTarget::kBaro;  // not enabled
  c.faults = { ScheduledFault(), f };
  const std::vector<ParameterProblem> problems = c.validate();
  bool at = false, baro = false;
  for (const ParameterProblem& p : problems)
  {
    at = at || p.field == "faults[1]/at";
    baro = baro || (p.field == "faults[1]" && contains(p.reason, "baro is not enabled"));
  }
  EXPECT_TRUE(at);
  EXPECT_TRUE(baro);
  EXPECT_THROW(Vehicle v(c), std::invalid_argument);
}

}  // namespace
}  // namespace quadcopter_sim
