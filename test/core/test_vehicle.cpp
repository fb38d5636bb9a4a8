// The per-vehicle unit: every input's status and reason, hostile inputs, the
// plausibility bounds, the watchdog, the wrench's duration and frames, reset
// reproducibility, and bit-identity with the Simulator and noise models driven by hand
// the way the node and the offline tool have always driven them.
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/vehicle.h"
#include "test_util.h"

namespace quadcopter_sim
{
namespace
{
using test::kRoundOff;

constexpr double kPhysicsRate = 1000.0;  ///< [Hz]
constexpr double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Whether `text` contains `part` (reason texts are checked by their essential words).
::testing::AssertionResult contains(const std::string& text, const std::string& part)
{
  if (text.find(part) != std::string::npos)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\" does not contain \"" << part << "\"";
}

bool hasKey(const std::vector<ParameterProblem>& problems, const std::string& key)
{
  for (const ParameterProblem& p : problems)
  {
    if (p.field == key)
      return true;
  }
  return false;
}

VehicleConfig defaultConfig()
{
  VehicleConfig c;
  c.options.time_step = 1.0 / kPhysicsRate;
  c.outputs.physics_rate = kPhysicsRate;
  return c;
}

/// Every noise source on (the MEMS preset of config/imu_mems.yaml, a motion-capture
/// odometry sensor), the odometry sensor stream enabled.
VehicleConfig noisyConfig()
{
  VehicleConfig c = defaultConfig();
  ImuNoiseParameters& n = c.imu_noise;
  n.gyroscope.noise_density.setConstant(8.727e-5);
  n.gyroscope.bias_random_walk.setConstant(1.0e-5);
  n.gyroscope.turn_on_bias_stddev.setConstant(0.1164);
  n.accelerometer.noise_density.setConstant(3.923e-3);
  n.accelerometer.bias_random_walk.setConstant(2.0e-4);
  n.accelerometer.turn_on_bias_stddev = Eigen::Vector3d(0.1634, 0.1634, 0.2615);
  n.orientation_noise = Eigen::Vector3d(0.0087, 0.0087, 0.035);
  c.odometry_noise.position_noise.setConstant(1e-3);
  c.odometry_noise.attitude_noise.setConstant(2e-3);
  c.odometry_noise.linear_velocity_noise.setConstant(1e-2);
  c.odometry_noise.angular_velocity_noise.setConstant(3e-3);
  c.outputs.odometry_sensor_enabled = true;
  c.outputs.odometry_sensor = 50.0;
  c.seed = 42;
  return c;
}

/// A hovering vehicle 10 m up.
VehicleConfig flyingConfig()
{
  VehicleConfig c = noisyConfig();
  c.initial_state.position = Eigen::Vector3d(1.0, 2.0, 10.0);
  c.initial_state.rotor_speeds.setConstant(c.params.hoverRotorSpeed());
  return c;
}

StateRequest validRequest()
{
  StateRequest r;
  r.position = Eigen::Vector3d(2.0, 0.0, 5.0);
  r.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  r.body_velocity = Eigen::Vector3d(1.0, 0.0, 0.0);
  r.body_rates = Eigen::Vector3d(0.0, 0.0, 0.1);
  r.rotor_speeds.setConstant(500.0);
  return r;
}

bool sameState(const State& a, const State& b)
{
  return a.position == b.position && a.velocity == b.velocity && a.orientation.coeffs() == b.orientation.coeffs() &&
         a.body_rates == b.body_rates && a.rotor_speeds == b.rotor_speeds;
}

bool sameImu(const ImuSample& a, const ImuSample& b)
{
  return a.angular_velocity == b.angular_velocity && a.linear_acceleration == b.linear_acceleration &&
         a.orientation.coeffs() == b.orientation.coeffs() && a.gyroscope_bias == b.gyroscope_bias &&
         a.accelerometer_bias == b.accelerometer_bias;
}

bool sameOdometry(const OdometrySample& a, const OdometrySample& b)
{
  return a.position == b.position && a.orientation.coeffs() == b.orientation.coeffs() &&
         a.linear_velocity == b.linear_velocity && a.angular_velocity == b.angular_velocity;
}

// --- configuration --------------------------------------------------------------

TEST(VehicleConfig, DefaultsAreValid)
{
  EXPECT_TRUE(defaultConfig().validate().empty());
  EXPECT_TRUE(VehicleLimits().validate().empty());
  EXPECT_NO_THROW(Vehicle { defaultConfig() });
}

TEST(VehicleConfig, NamesEveryBadKey)
{
  VehicleConfig c = defaultConfig();
  c.limits.max_wind = -1.0;
  c.limits.max_position = kInf;
  c.command_timeout = -0.1;
  c.wrench_duration = kNaN;
  c.outputs.imu = 0.0;
  c.params.mass = 0.0;
  const std::vector<ParameterProblem> problems = c.validate();
  for (const char* key :
       { "limits/max_wind", "limits/max_position", "command_timeout", "wrench_duration", "imu_rate", "mass" })
    EXPECT_TRUE(hasKey(problems, key)) << key << " not named in:\n" << formatProblems(problems);
  try
  {
    Vehicle vehicle(c);
    ADD_FAILURE() << "constructed from an invalid configuration";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_TRUE(contains(e.what(), "limits/max_wind"));
    EXPECT_TRUE(contains(e.what(), "command_timeout"));
  }
}

TEST(VehicleConfig, RejectsAnImplausibleInitialState)
{
  VehicleConfig c = defaultConfig();
  c.wind = Eigen::Vector3d(1e300, 0.0, 0.0);
  c.initial_state.position.z() = -1.0;  // below the ground
  const std::vector<ParameterProblem> problems = c.validate();
  ASSERT_TRUE(hasKey(problems, "wind"));
  ASSERT_TRUE(hasKey(problems, "initial_state"));
  for (const ParameterProblem& p : problems)
  {
    if (p.field == "wind")
    {
      EXPECT_TRUE(contains(p.reason, "exceeds limits/max_wind = 200 m/s"));
    }
    if (p.field == "initial_state")
    {
      EXPECT_TRUE(contains(p.reason, "below the ground plane"));
    }
  }
}

TEST(VehicleConfig, TimeStepMustMatchThePhysicsRate)
{
  VehicleConfig c = defaultConfig();
  c.outputs.physics_rate = 500.0;  // but time_step is 1 ms
  EXPECT_TRUE(hasKey(c.validate(), "physics_rate"));
  c.outputs.physics_rate = kPhysicsRate;
  c.options.time_step = 0.5;  // beyond what the simulator accepts
  EXPECT_TRUE(hasKey(c.validate(), "physics_rate"));
}

// --- commands -------------------------------------------------------------------

TEST(VehicleCommand, AcceptedClampedRejected)
{
  Vehicle v(defaultConfig());
  const Eigen::Vector4d hover = Eigen::Vector4d::Constant(620.0);
  InputResult r = v.setCommand(hover);
  EXPECT_EQ(r.status, InputStatus::kAccepted);
  EXPECT_TRUE(r.reason.empty());
  EXPECT_TRUE(r.applied());
  EXPECT_EQ(v.command(), hover);

  r = v.setCommand(Eigen::Vector4d(1e300, 620.0, 620.0, 620.0));
  EXPECT_EQ(r.status, InputStatus::kClamped);
  EXPECT_TRUE(r.applied());
  EXPECT_EQ(r.reason, "clamped: rotor speeds above max_rotor_speed = 1000 rad/s were limited to it");
  EXPECT_EQ(v.command(), Eigen::Vector4d(1000.0, 620.0, 620.0, 620.0));

  v.setCommand(hover);
  for (const Eigen::Vector4d& bad :
       { Eigen::Vector4d(kNaN, 620.0, 620.0, 620.0), Eigen::Vector4d(620.0, -1.0, 620.0, 620.0),
         Eigen::Vector4d(620.0, 620.0, kInf, 620.0) })
  {
    r = v.setCommand(bad);
    EXPECT_EQ(r.status, InputStatus::kRejected);
    EXPECT_FALSE(r.applied());
    EXPECT_TRUE(contains(r.reason, "rejected: every rotor speed must be finite and >= 0 (got ["));
    EXPECT_TRUE(contains(r.reason, "the previous command is kept"));
    EXPECT_EQ(v.command(), hover) << "the previous command is kept";
  }
  EXPECT_TRUE(contains(v.setCommand(Eigen::Vector4d(620.0, -1.0, 620.0, 620.0)).reason, "[620, -1, 620, 620]"));
  const VehicleCounters c = v.counters();
  EXPECT_EQ(c.accepted_commands, 2u);
  EXPECT_EQ(c.clamped_commands, 1u);
  EXPECT_EQ(c.rejected_commands, 4u);
  EXPECT_STREQ(toString(InputStatus::kClamped), "clamped");
}

TEST(VehicleCommand, CheckCountsAndChangesNothing)
{
  Vehicle v(defaultConfig());
  EXPECT_EQ(v.checkCommand(Eigen::Vector4d::Constant(kNaN)).status, InputStatus::kRejected);
  EXPECT_EQ(v.checkCommand(Eigen::Vector4d::Constant(2000.0)).status, InputStatus::kClamped);
  EXPECT_EQ(v.checkCommand(Eigen::Vector4d::Constant(100.0)).status, InputStatus::kAccepted);
  EXPECT_EQ(v.command(), Eigen::Vector4d::Zero());
  const VehicleCounters c = v.counters();
  EXPECT_EQ(c.accepted_commands + c.clamped_commands + c.rejected_commands, 0u);
  // The check and the command give the same answer.
  const Eigen::Vector4d over = Eigen::Vector4d::Constant(2000.0);
  EXPECT_EQ(v.checkCommand(over).reason, v.setCommand(over).reason);
}

// --- watchdog -------------------------------------------------------------------

TEST(VehicleWatchdog, ZeroesTheCommandOnceAfterTheTimeout)
{
  VehicleConfig config = flyingConfig();
  config.command_timeout = 0.1;  // 100 steps
  Vehicle v(config);
  const Eigen::Vector4d hover = config.initial_state.rotor_speeds;
  for (int k = 1; k <= 100; ++k)
  {
    const StepEvents e = v.step();
    ASSERT_FALSE(e.command_timeout) << "step " << k;
  }
  EXPECT_NEAR(v.commandAge(), 0.1, kRoundOff);
  EXPECT_EQ(v.command(), hover);
  // Step 101 starts 0.1 s after the last command: the watchdog fires before it.
  StepEvents e = v.step();
  EXPECT_TRUE(e.command_timeout);
  EXPECT_TRUE(v.timedOut());
  EXPECT_EQ(v.command(), Eigen::Vector4d::Zero());
  for (int k = 0; k < 500; ++k)
    ASSERT_FALSE(v.step().command_timeout) << "reported once";
  EXPECT_EQ(v.counters().command_timeouts, 1u);
  // A command restarts it; a rejected one does not.
  v.setCommand(Eigen::Vector4d::Constant(kNaN));
  EXPECT_TRUE(v.timedOut());
  EXPECT_EQ(v.setCommand(hover).status, InputStatus::kAccepted);
  EXPECT_FALSE(v.timedOut());
  EXPECT_EQ(v.commandAge(), 0.0);
  for (int k = 1; k <= 100; ++k)
    ASSERT_FALSE(v.step().command_timeout);
  EXPECT_TRUE(v.step().command_timeout);
  EXPECT_EQ(v.counters().command_timeouts, 2u);
}

TEST(VehicleWatchdog, OffWithZeroTimeout)
{
  Vehicle v(flyingConfig());  // command_timeout 0
  for (int k = 0; k < 5000; ++k)
    ASSERT_FALSE(v.step().command_timeout);
  EXPECT_EQ(v.counters().command_timeouts, 0u);
  EXPECT_FALSE(v.timedOut());
}

/// The watchdog's step is worked out when a command arrives (Vehicle::armCommandTimeout()),
/// not tested at every step. It must fire at exactly the step at which the per-step test
/// of before would have: at the start of the first step with t - t_command >= timeout - 1e-12,
/// t = n h in the simulator's steps (a held step does not age the command). Checked here
/// against that test, written out, for steps whose multiples round (1/3000 s, 1/1100 s),
/// timeouts that are and are not whole steps (one step, 1e-13 s, 0.0123 s, 0.3 s), and
/// seeded commands, rejected commands, pauses, resets and state requests in between.
TEST(VehicleWatchdog, FiresAtTheStepThePerStepTestGives)
{
  std::uint64_t seed = 0x9e3779b97f4a7c15ull;
  const auto next = [&seed](std::uint64_t n)
  {
    seed ^= seed << 13;
    seed ^= seed >> 7;
    seed ^= seed << 17;
    return seed % n;
  };
  int fired_total = 0;
  for (const double h : { 1e-3, 1.0 / 3000.0, 1.0 / 1100.0 })
  {
    for (const double timeout : { h, 1e-13, 0.0123, 0.3 })
    {
      VehicleConfig config = flyingConfig();
      config.options.time_step = h;
      config.outputs.physics_rate = 1.0 / h;
      config.command_timeout = timeout;
      config.initial_state.position.z() = 1000.0;
      Vehicle v(config);
      const Eigen::Vector4d hover = config.initial_state.rotor_speeds;
      std::uint64_t n = 0;  // the simulator's steps
      double last_command = 0.0;
      bool timed_out = false;
      bool paused = false;
      for (int k = 0; k < 3000; ++k)
      {
        switch (next(40))
        {
          case 0:
          case 1:
            ASSERT_TRUE(v.setCommand(hover).applied());
            last_command = static_cast<double>(n) * h;
            timed_out = false;
            break;
          case 2:
            EXPECT_FALSE(v.setCommand(Eigen::Vector4d::Constant(kNaN)).applied());  // changes nothing
            break;
          case 3:
            paused = !paused;
            v.setPaused(paused);
            break;
          case 4:
            v.reset();
            last_command = static_cast<double>(n) * h;
            timed_out = false;
            break;
          default:
            break;
        }
        const bool fires = !paused && !timed_out && static_cast<double>(n) * h - last_command >= timeout - 1e-12;
        const StepEvents e = v.step();
        ASSERT_EQ(e.command_timeout, fires) << "h " << h << ", timeout " << timeout << ", iteration " << k;
        if (fires)
        {
          timed_out = true;
          ++fired_total;
          ASSERT_EQ(v.command(), Eigen::Vector4d::Zero());
        }
        if (!paused)
          ++n;
        ASSERT_EQ(v.timedOut(), timed_out);
      }
    }
  }
  EXPECT_GT(fired_total, 100) << "the comparison covered many firings";
}

// --- wind and wrench ------------------------------------------------------------

TEST(VehicleWind, HostileWindIsRejected)
{
  Vehicle v(defaultConfig());
  InputResult r = v.setWind(Eigen::Vector3d(1e300, 0.0, 0.0));
  EXPECT_EQ(r.status, InputStatus::kRejected);
  EXPECT_EQ(r.reason, "rejected: |wind| = 1e+300 m/s exceeds limits/max_wind = 200 m/s");
  r = v.setWind(Eigen::Vector3d(kNaN, 0.0, 0.0));
  EXPECT_EQ(r.reason, "rejected: the wind must be finite (got [nan, 0, 0] m/s)");
  r = v.setWind(Eigen::Vector3d(1.0, 0.0, 0.0), "base_link");
  EXPECT_EQ(r.reason, "rejected: the wind must be in the world frame \"world\" (got \"base_link\")");
  EXPECT_EQ(v.wind(), Eigen::Vector3d::Zero()) << "nothing changed";
  EXPECT_EQ(v.counters().rejected_disturbances, 3u);

  r = v.setWind(Eigen::Vector3d(3.0, -4.0, 0.0), "world");
  EXPECT_EQ(r.status, InputStatus::kAccepted);
  EXPECT_TRUE(r.reason.empty());
  EXPECT_EQ(v.wind(), Eigen::Vector3d(3.0, -4.0, 0.0));
  EXPECT_EQ(v.simulator().disturbance().wind_velocity, Eigen::Vector3d(3.0, -4.0, 0.0));
  EXPECT_EQ(v.setWind(Eigen::Vector3d(200.0, 0.0, 0.0)).status, InputStatus::kAccepted)
      << "the bound itself is allowed";
}

TEST(VehicleWind, DragsTheVehicleTowardsTheWindSpeed)
{
  // eq. (21) on the air-relative velocity: a free body (no gravity, no thrust) in a
  // steady wind w approaches it as w (1 - exp(-A t / m)).
  VehicleConfig config = defaultConfig();
  config.params = test::freeBody();
  config.params.linear_drag.setConstant(0.25);
  Vehicle v(config);
  const Eigen::Vector3d wind(5.0, 0.0, 0.0);
  ASSERT_TRUE(v.setWind(wind).applied());
  for (int k = 0; k < 2000; ++k)
    v.step();
  const double t = 2.0;
  const double expected = 5.0 * (1.0 - std::exp(-0.25 * t / config.params.mass));
  EXPECT_NEAR(v.state().velocity.x(), expected, 1e-9);  // RK4 at 1 ms on an exponential
}

TEST(VehicleWrench, HostileAndUnknownFramesAreRejected)
{
  Vehicle v(defaultConfig());
  InputResult r = v.applyWrench(Eigen::Vector3d(0.0, 0.0, 1e300), Eigen::Vector3d::Zero(), WrenchFrame::kWorld);
  EXPECT_EQ(r.reason, "rejected: |force| = 1e+300 N exceeds limits/max_external_force = 10000 N");
  r = v.applyWrench(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 2e3, 0.0), WrenchFrame::kBody);
  EXPECT_EQ(r.reason, "rejected: |torque| = 2000 N m exceeds limits/max_external_torque = 1000 N m");
  r = v.applyWrench(Eigen::Vector3d(kInf, 0.0, 0.0), Eigen::Vector3d::Zero(), WrenchFrame::kWorld);
  EXPECT_TRUE(contains(r.reason, "rejected: the external wrench must be finite"));
  r = v.applyWrench(Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero(), std::string("map"));
  EXPECT_EQ(r.reason, "rejected: the external wrench must be in \"world\" or \"base_link\" (got \"map\")");
  EXPECT_FALSE(v.wrenchActive());
  EXPECT_EQ(v.counters().rejected_disturbances, 4u);
  EXPECT_EQ(v.simulator().disturbance().force_world, Eigen::Vector3d::Zero());
}

TEST(VehicleWrench, WorldForceGivesFOverMAndEndsAfterItsDuration)
{
  VehicleConfig config = defaultConfig();
  config.params = test::freeBody();
  config.wrench_duration = 0.25;  // 250 steps
  Vehicle v(config);
  const Eigen::Vector3d force(0.468, 0.0, 0.0);  // 1 m/s^2 on Table 1's mass
  ASSERT_EQ(v.applyWrench(force, Eigen::Vector3d::Zero(), std::string()).status, InputStatus::kAccepted);
  EXPECT_TRUE(v.wrenchActive());
  for (int k = 0; k < 250; ++k)
  {
    ASSERT_TRUE(v.wrenchActive()) << "step " << k;
    v.step();
  }
  EXPECT_NEAR(v.state().velocity.x(), 0.25, 1e-12);  // a = F / m for 0.25 s, eq. (10)
  v.step();
  EXPECT_FALSE(v.wrenchActive()) << "ended after 0.25 s";
  EXPECT_EQ(v.simulator().disturbance().force_world, Eigen::Vector3d::Zero());
  for (int k = 0; k < 100; ++k)
    v.step();
  EXPECT_NEAR(v.state().velocity.x(), 0.25, 1e-12) << "no force after the end";
}

TEST(VehicleWrench, BodyFrameWrenchTurnsWithTheVehicle)
{
  VehicleConfig config = defaultConfig();
  config.params = test::freeBody();
  config.initial_state.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  Vehicle v(config);  // wrench_duration 0: until the next one
  ASSERT_TRUE(v.applyWrench(Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d(0.0, 0.0, 0.05), "base_link").applied());
  // Body x is world y after the yaw of 90 deg; the torque stays about body z.
  EXPECT_NEAR((v.simulator().disturbance().force_world - Eigen::Vector3d(0.0, 1.0, 0.0)).norm(), 0.0, kRoundOff);
  EXPECT_EQ(v.simulator().disturbance().torque_body, Eigen::Vector3d(0.0, 0.0, 0.05));
  // After the torque has turned the body (by 0.11 rad in 0.2 s, 1.1 mrad per step), the force follows its new x axis.
  for (int k = 0; k < 200; ++k)
    v.step();
  v.step();  // the disturbance of this step was made at the attitude before it
  const Eigen::Vector3d body_x = v.state().orientation * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d applied = v.simulator().disturbance().force_world;
  EXPECT_GT((applied - Eigen::Vector3d(0.0, 1.0, 0.0)).norm(), 0.01) << "the body has turned";
  EXPECT_LT((applied - body_x).norm(), 0.01) << "within one step of the body's x axis";
  EXPECT_TRUE(v.wrenchActive());

  // A world-frame torque is turned into the body frame.
  ASSERT_TRUE(v.applyWrench(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 0.5), "world").applied());
  const Eigen::Vector3d expected_body = v.state().orientation.conjugate() * Eigen::Vector3d(0.0, 0.0, 0.5);
  EXPECT_NEAR((v.simulator().disturbance().torque_body - expected_body).norm(), 0.0, kRoundOff);
}

// --- set_state and reset --------------------------------------------------------

TEST(VehicleSetState, EveryRejectionSaysWhy)
{
  const struct
  {
    const char* name;
    void (*spoil)(StateRequest*);
    const char* reason;
  } cases[] = {
    { "NaN position", [](StateRequest* r) { r->position.x() = std::nan(""); },
      "rejected: every value must be finite (the position is not)" },
    { "Inf twist", [](StateRequest* r) { r->body_velocity.z() = -INFINITY; },
      "rejected: every value must be finite (the velocity is not)" },
    { "NaN body rate", [](StateRequest* r) { r->body_rates.x() = std::nan(""); },
      "rejected: every value must be finite (the body rates are not)" },
    { "zero quaternion", [](StateRequest* r) { r->orientation = Eigen::Quaterniond(0.0, 0.0, 0.0, 0.0); },
      "rejected: the orientation quaternion must have unit norm (|q| = 0)" },
    { "quaternion of norm 1.001", [](StateRequest* r) { r->orientation = Eigen::Quaterniond(1.001, 0.0, 0.0, 0.0); },
      "rejected: the orientation quaternion must have unit norm (|q| = 1.001)" },
    { "1e300 rotor speed", [](StateRequest* r) { r->rotor_speeds[0] = 1e300; },
      "rejected: rotor speeds must be in [0, max_rotor_speed = 1000] rad/s (got [1e+300, 500, 500, 500])" },
    { "below the ground", [](StateRequest* r) { r->position.z() = -0.5; },
      "rejected: the position is below the ground plane (z = -0.5 m < ground/height = 0 m)" },
    { "1e300 m away", [](StateRequest* r) { r->position.x() = 1e300; },
      "rejected: |position| = 1e+300 m exceeds limits/max_position = 100000 m" },
    { "1e300 m/s", [](StateRequest* r) { r->body_velocity.x() = 1e300; },
      "rejected: |velocity| = 1e+300 m/s exceeds limits/max_velocity = 1000 m/s" },
    { "spinning at 2000 rad/s", [](StateRequest* r) { r->body_rates.z() = 2000.0; },
      "rejected: |body rates| = 2000 rad/s exceeds limits/max_body_rate = 1000 rad/s" },
  };
  Vehicle v(flyingConfig());
  const State before = v.state();
  const Eigen::Vector4d command = v.command();
  std::uint64_t rejected = 0;
  for (const auto& c : cases)
  {
    SCOPED_TRACE(c.name);
    StateRequest request = validRequest();
    c.spoil(&request);
    EXPECT_EQ(v.checkState(request).reason, c.reason);
    const InputResult r = v.setState(request);
    EXPECT_EQ(r.status, InputStatus::kRejected);
    EXPECT_EQ(r.reason, c.reason);
    EXPECT_TRUE(sameState(v.state(), before)) << "nothing changed";
    EXPECT_EQ(v.command(), command);
    EXPECT_EQ(v.counters().rejected_state_requests, ++rejected);
  }
  StateRequest nan_rotor = validRequest();
  nan_rotor.rotor_speeds[2] = kNaN;
  EXPECT_EQ(v.setState(nan_rotor).reason, "rejected: every value must be finite (the rotor speeds are not)");
}

TEST(VehicleSetState, HostileStateOfTheIssueIsRejected)
{
  // set_state to 1e300 m at 1e300 m/s: rejected with the first bound broken, counted.
  Vehicle v(flyingConfig());
  StateRequest r = validRequest();
  r.position = Eigen::Vector3d(1e300, 1e300, 1e300);
  r.body_velocity = Eigen::Vector3d(1e300, 0.0, 0.0);
  const InputResult result = v.setState(r);
  EXPECT_EQ(result.status, InputStatus::kRejected);
  EXPECT_TRUE(contains(result.reason, "limits/max_position"));
  EXPECT_EQ(v.counters().rejected_state_requests, 1u);
  EXPECT_EQ(v.state().position, Eigen::Vector3d(1.0, 2.0, 10.0));
}

TEST(VehicleSetState, AcceptedReplacesStateAndCommand)
{
  VehicleConfig config = flyingConfig();
  config.command_timeout = 0.05;
  Vehicle v(config);
  for (int k = 0; k < 60; ++k)
    v.step();
  ASSERT_TRUE(v.timedOut());
  const double time = v.time();
  const StateRequest request = validRequest();
  const InputResult r = v.setState(request);
  EXPECT_EQ(r.status, InputStatus::kAccepted);
  EXPECT_TRUE(r.reason.empty());
  EXPECT_EQ(v.time(), time) << "simulated time keeps running";
  EXPECT_EQ(v.state().position, request.position);
  // The twist is in the body frame: body x after a yaw of 0.5 rad.
  EXPECT_NEAR((v.state().velocity - Eigen::Vector3d(std::cos(0.5), std::sin(0.5), 0.0)).norm(), 0.0, kRoundOff);
  EXPECT_NEAR((v.state().bodyVelocity() - request.body_velocity).norm(), 0.0, kRoundOff);
  EXPECT_EQ(v.command(), request.rotor_speeds);
  EXPECT_FALSE(v.timedOut());
  EXPECT_EQ(v.commandAge(), 0.0);
}

TEST(VehicleSetState, SetVelocityKeepsEverythingElse)
{
  VehicleConfig config = flyingConfig();
  config.command_timeout = 0.5;
  Vehicle v(config);
  for (int k = 0; k < 100; ++k)
    v.step();
  const State before = v.state();
  const double age = v.commandAge();
  const VehicleCounters counted = v.counters();
  const Eigen::Vector3d pushed(-3.0, 1.0, 0.5);
  const InputResult r = v.setVelocity(pushed);
  EXPECT_EQ(r.status, InputStatus::kAccepted);
  EXPECT_TRUE(r.reason.empty());
  EXPECT_EQ(v.state().velocity, pushed);
  EXPECT_EQ(v.state().position, before.position);
  EXPECT_EQ(v.state().body_rates, before.body_rates);
  EXPECT_EQ(v.state().rotor_speeds, before.rotor_speeds);
  EXPECT_NEAR((v.state().orientation.coeffs() - before.orientation.coeffs()).norm(), 0.0, kRoundOff);
  EXPECT_EQ(v.commandAge(), age) << "the watchdog is not restarted";
  EXPECT_EQ(v.counters().accepted_commands, counted.accepted_commands);

  EXPECT_EQ(v.setVelocity(Eigen::Vector3d(0.0, 2e3, 0.0)).reason,
            "rejected: |velocity| = 2000 m/s exceeds limits/max_velocity = 1000 m/s");
  EXPECT_EQ(v.setVelocity(Eigen::Vector3d(kNaN, 0.0, 0.0)).reason,
            "rejected: the velocity must be finite (got [nan, 0, 0] m/s)");
  EXPECT_EQ(v.state().velocity, pushed) << "nothing changed";
  EXPECT_EQ(v.counters().rejected_state_requests, 2u);
}

TEST(VehicleReset, ReproducesTheSamplesOfTheStart)
{
  VehicleConfig config = flyingConfig();
  config.wind = Eigen::Vector3d(1.0, 0.0, 0.0);
  Vehicle v(config);
  const auto run = [&v](std::vector<VehicleSample>* samples)
  {
    v.setCommand(Eigen::Vector4d(630.0, 610.0, 630.0, 610.0));
    VehicleSample s;
    v.sampleDue(&s);
    samples->push_back(s);
    for (int k = 0; k < 1000; ++k)
    {
      v.step();
      if (v.schedule().anyDue(v.stepCount()))
      {
        v.sampleDue(&s);
        samples->push_back(s);
      }
    }
  };
  std::vector<VehicleSample> first, second;
  run(&first);
  v.setWind(Eigen::Vector3d(0.0, 7.0, 0.0));
  v.applyWrench(Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero(), WrenchFrame::kWorld);
  const InputResult r = v.reset();
  EXPECT_EQ(r.status, InputStatus::kAccepted);
  EXPECT_EQ(v.wind(), config.wind);
  EXPECT_FALSE(v.wrenchActive());
  EXPECT_NEAR(v.time(), 1.0, kRoundOff) << "time keeps running";
  run(&second);
  ASSERT_EQ(first.size(), second.size());
  int imu = 0, odometry = 0;
  for (std::size_t i = 0; i < first.size(); ++i)
  {
    ASSERT_TRUE(sameState(first[i].state, second[i].state)) << "sample " << i;
    ASSERT_EQ(first[i].has_imu, second[i].has_imu);
    if (first[i].has_imu)
    {
      ASSERT_TRUE(sameImu(first[i].imu, second[i].imu)) << "sample " << i;
      ++imu;
    }
    if (first[i].has_odometry_sensor)
    {
      ASSERT_TRUE(sameOdometry(first[i].odometry_sensor, second[i].odometry_sensor)) << "sample " << i;
      ++odometry;
    }
  }
  EXPECT_EQ(imu, 201);      // 1 s at 200 Hz and the initial sample
  EXPECT_EQ(odometry, 51);  // 1 s at 50 Hz and the initial sample
  EXPECT_EQ(v.counters().resets, 1u);
}

TEST(VehicleReset, SameSeedSameSamplesOtherSeedOthers)
{
  VehicleConfig config = flyingConfig();
  Vehicle a(config), b(config);
  config.seed = 43;
  Vehicle c(config);
  VehicleSample sa, sb, sc;
  const DueOutputs imu_only = []
  {
    DueOutputs d;
    d.imu = true;
    return d;
  }();
  a.sample(imu_only, &sa);
  b.sample(imu_only, &sb);
  c.sample(imu_only, &sc);
  EXPECT_TRUE(sameImu(sa.imu, sb.imu));
  EXPECT_FALSE(sameImu(sa.imu, sc.imu));
  EXPECT_FALSE(sa.has_odometry_sensor);
}

TEST(VehicleNoise, SwitchedOffGivesTheTruthAndOnAgainGoesOn)
{
  // Vehicle a switches its noise off for steps 100..199; vehicle b keeps it on but
  // takes no samples then. Off, a's samples are the truth; on again, a's samples are
  // b's: the models stopped where they were.
  const VehicleConfig config = flyingConfig();
  Vehicle a(config), b(config);
  DueOutputs due;
  due.imu = true;
  due.odometry_sensor = true;
  VehicleSample sa, sb;
  int truths = 0, compared = 0;
  for (int k = 1; k <= 300; ++k)
  {
    a.step();
    b.step();
    a.setNoiseEnabled(k < 100 || k >= 200);
    if (k % 5 != 0)
      continue;
    a.sample(due, &sa);
    if (!a.noiseEnabled())
    {
      EXPECT_FALSE(sa.noisy);
      EXPECT_EQ(sa.imu.angular_velocity, a.state().body_rates);
      EXPECT_EQ(sa.imu.linear_acceleration, a.specificForce());
      EXPECT_EQ(sa.imu.gyroscope_bias, Eigen::Vector3d::Zero());
      EXPECT_EQ(sa.odometry_sensor.position, a.state().position);
      EXPECT_EQ(sa.odometry_sensor.linear_velocity, a.state().bodyVelocity());
      ++truths;
      continue;
    }
    b.sample(due, &sb);
    EXPECT_TRUE(sa.noisy);
    ASSERT_TRUE(sameImu(sa.imu, sb.imu)) << "step " << k;
    ASSERT_TRUE(sameOdometry(sa.odometry_sensor, sb.odometry_sensor)) << "step " << k;
    EXPECT_NE(sa.imu.angular_velocity, a.state().body_rates) << "noisy";
    ++compared;
  }
  EXPECT_EQ(truths, 20);
  EXPECT_EQ(compared, 40);
}

// --- bounds ---------------------------------------------------------------------

TEST(VehicleBounds, AnExcursionInFlightIsReportedOnceAndLatched)
{
  // Free fall without drag or ground: v = g t passes 10 m/s at t = 1.02 s.
  VehicleConfig config = defaultConfig();
  config.params.linear_drag.setZero();
  config.params.ground_enabled = false;
  config.limits.max_velocity = 10.0;
  Vehicle v(config);
  int reported_at = -1;
  for (int k = 1; k <= 2000; ++k)
  {
    const StepEvents e = v.step();
    if (e.bound_excursion)
    {
      ASSERT_EQ(reported_at, -1) << "reported twice";
      reported_at = k;
    }
  }
  const int expected = static_cast<int>(std::ceil(10.0 / config.params.gravity * kPhysicsRate));
  EXPECT_EQ(reported_at, expected);
  EXPECT_TRUE(v.outOfBounds());
  EXPECT_TRUE(contains(v.boundExcursion(), "the state left the plausibility bounds at t = 1.02 s: |velocity| = "));
  EXPECT_TRUE(contains(v.boundExcursion(), " m/s exceeds limits/max_velocity = 10 m/s"));
  EXPECT_TRUE(v.state().isValid());
  EXPECT_EQ(v.counters().bound_excursions, 1u);
  // Back within the bounds, the latch stays (diagnostics stay ERROR); a new excursion
  // is counted again.
  const std::string latched = v.boundExcursion();
  v.reset();
  EXPECT_FALSE(v.outOfBounds());
  EXPECT_EQ(v.boundExcursion(), latched);
  for (int k = 0; k < 2000; ++k)
    v.step();
  EXPECT_EQ(v.counters().bound_excursions, 2u);
  EXPECT_EQ(v.boundExcursion(), latched) << "the first reason is kept";
}

TEST(VehicleBounds, PositionAndBodyRateExcursions)
{
  VehicleConfig config = defaultConfig();
  config.params = test::freeBody();
  config.limits.max_position = 1.0;
  Vehicle drifting(config);
  StateRequest r;
  r.position = Eigen::Vector3d(0.9, 0.0, 0.0);
  r.body_velocity = Eigen::Vector3d(1.0, 0.0, 0.0);
  ASSERT_TRUE(drifting.setState(r).applied());
  for (int k = 0; k < 200; ++k)
    drifting.step();
  EXPECT_TRUE(contains(drifting.boundExcursion(), "|position| = 1"));
  EXPECT_TRUE(contains(drifting.boundExcursion(), " m exceeds limits/max_position = 1 m"));

  config.limits = VehicleLimits();
  config.limits.max_body_rate = 5.0;
  Vehicle spinning(config);
  ASSERT_TRUE(
      spinning.applyWrench(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 0.1), WrenchFrame::kBody).applied());
  for (int k = 0; k < 1000; ++k)
    spinning.step();
  EXPECT_TRUE(contains(spinning.boundExcursion(), "exceeds limits/max_body_rate = 5 rad/s"));
}

// --- bit-identity with the hand-driven core ---------------------------------------

/// The node's simulation logic as src/ros/nodes/simulator_node.cpp has written it out
/// (stepLocked, updateDisturbance, collectOutputsLocked, onReset, onSetState):
/// Simulator, ImuModel and OdometryNoiseModel driven by hand.
struct HandDriven
{
  explicit HandDriven(const VehicleConfig& c)
    : config(c)
    , sim(c.params, c.options)
    , imu(c.imu_noise, c.outputs.imu, c.seed)
    , odometry(c.odometry_noise, c.seed)
    , wind(c.wind)
  {
    sim.setState(c.initial_state);
    sim.setCommand(c.initial_state.rotor_speeds);
    updateDisturbance();
  }

  void updateDisturbance()
  {
    Disturbance d;
    d.wind_velocity = wind;
    if (wrench_active && config.wrench_duration > 0.0 && sim.time() >= wrench_until - 1e-12)
      wrench_active = false;
    if (wrench_active)
    {
      const Eigen::Quaterniond& q = sim.state().orientation;
      d.force_world = wrench_body ? Eigen::Vector3d(q * force) : force;
      d.torque_body = wrench_body ? torque : Eigen::Vector3d(q.conjugate() * torque);
    }
    sim.setDisturbance(d);
  }

  void step()
  {
    if (config.command_timeout > 0.0 && !timed_out && sim.time() - last_command_time >= config.command_timeout - 1e-12)
    {
      timed_out = true;
      sim.setCommand(Eigen::Vector4d::Zero());
    }
    updateDisturbance();
    sim.step();
  }

  void command(const Eigen::Vector4d& w)
  {
    if (sim.setCommand(w) == CommandStatus::kRejected)
      return;
    last_command_time = sim.time();
    timed_out = false;
  }

  void setWind(const Eigen::Vector3d& w)
  {
    wind = w;
    updateDisturbance();
  }

  void applyWrench(const Eigen::Vector3d& f, const Eigen::Vector3d& t, bool body)
  {
    wrench_active = true;
    wrench_body = body;
    force = f;
    torque = t;
    wrench_until = sim.time() + config.wrench_duration;
    updateDisturbance();
  }

  void setState(const StateRequest& r)
  {
    State s;
    s.position = r.position;
    s.orientation = r.orientation;
    s.body_rates = r.body_rates;
    s.rotor_speeds = r.rotor_speeds;
    s.orientation.normalize();
    s.velocity = s.orientation * r.body_velocity;
    sim.setState(s);
    sim.setCommand(s.rotor_speeds);
    last_command_time = sim.time();
    timed_out = false;
  }

  void reset()
  {
    sim.setState(config.initial_state);
    sim.setCommand(config.initial_state.rotor_speeds);
    last_command_time = sim.time();
    timed_out = false;
    imu.reset(config.seed);
    odometry.reset(config.seed);
    wind = config.wind;
    wrench_active = false;
    updateDisturbance();
  }

  VehicleConfig config;
  Simulator sim;
  ImuModel imu;
  OdometryNoiseModel odometry;
  Eigen::Vector3d wind;
  bool wrench_active = false, wrench_body = false;
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
  double wrench_until = 0.0;
  double last_command_time = 0.0;
  bool timed_out = false;
};

class VehicleBitIdentity : public ::testing::TestWithParam<std::pair<DynamicsModel, double>>
{
};

TEST_P(VehicleBitIdentity, EqualsTheHandDrivenCore)
{
  VehicleConfig config = flyingConfig();
  config.options.model = GetParam().first;
  config.params.motor_time_constant = GetParam().second;
  config.command_timeout = 0.3;
  config.wrench_duration = 0.2;
  config.wind = Eigen::Vector3d(0.5, 0.0, 0.0);
  // High up and turning, so that the attitude changes at every step (a body-frame
  // wrench is turned anew each step) and the vehicle never lands in the 4 s.
  config.initial_state.position.z() = 100.0;
  config.initial_state.body_rates = Eigen::Vector3d(0.2, -0.1, 0.5);
  Vehicle vehicle(config);
  HandDriven hand(config);
  const OutputSchedule& schedule = vehicle.schedule();
  const double hover = config.params.hoverRotorSpeed();
  VehicleSample sample;
  int compared_imu = 0, compared_odometry = 0;
  for (std::uint64_t k = 0; k <= 4000; ++k)
  {
    // Inputs between steps, in the same order to both.
    if (k % 37 == 0 && k < 2500)
    {
      const double kd = static_cast<double>(k);
      const Eigen::Vector4d w(hover + 0.3 * std::sin(0.01 * kd), hover - 0.2, hover + 0.1,
                              hover - 0.2 * std::cos(0.02 * kd));
      vehicle.setCommand(w);
      hand.command(w);
    }
    if (k == 500)
    {
      vehicle.setWind(Eigen::Vector3d(2.0, -1.0, 0.3));
      hand.setWind(Eigen::Vector3d(2.0, -1.0, 0.3));
    }
    if (k == 800)
    {
      vehicle.applyWrench(Eigen::Vector3d(0.3, 0.0, 0.1), Eigen::Vector3d(0.0, 0.0, 0.002), WrenchFrame::kBody);
      hand.applyWrench(Eigen::Vector3d(0.3, 0.0, 0.1), Eigen::Vector3d(0.0, 0.0, 0.002), true);
    }
    if (k == 1200)
    {
      vehicle.applyWrench(Eigen::Vector3d(0.0, 0.2, 0.0), Eigen::Vector3d(0.001, 0.0, 0.0), WrenchFrame::kWorld);
      hand.applyWrench(Eigen::Vector3d(0.0, 0.2, 0.0), Eigen::Vector3d(0.001, 0.0, 0.0), false);
    }
    if (k == 1600)
    {
      StateRequest r = validRequest();
      r.orientation = Eigen::Quaterniond(0.9999999, 0.0, 0.0, 0.0002);  // normalised on the way
      ASSERT_TRUE(vehicle.setState(r).applied());
      hand.setState(r);
    }
    if (k == 2000)
    {
      vehicle.reset();
      hand.reset();
    }
    // Step k's outputs (k = 0: the initial state), as collectOutputsLocked did.
    if (schedule.anyDue(k))
    {
      const DueOutputs due = schedule.due(k);
      vehicle.sample(due, &sample);
      ASSERT_EQ(sample.step, k);
      ASSERT_TRUE(sameState(sample.state, hand.sim.state())) << "step " << k;
      ASSERT_EQ(sample.time, hand.sim.time());
      if (due.imu)
      {
        const State& s = hand.sim.state();
        const ImuSample expected = hand.imu.measure(s.body_rates, hand.sim.specificForce(), s.orientation);
        ASSERT_TRUE(sameImu(sample.imu, expected)) << "step " << k;
        ++compared_imu;
      }
      if (due.odometry_sensor)
      {
        ASSERT_TRUE(sameOdometry(sample.odometry_sensor, hand.odometry.measure(hand.sim.state()))) << "step " << k;
        ++compared_odometry;
      }
    }
    vehicle.step();
    hand.step();
    ASSERT_TRUE(sameState(vehicle.state(), hand.sim.state())) << "after step " << k;
    ASSERT_EQ(vehicle.command(), hand.sim.command()) << "after step " << k;
  }
  EXPECT_EQ(compared_imu, 801);
  EXPECT_EQ(compared_odometry, 201);
  EXPECT_EQ(vehicle.counters().command_timeouts, 1u) << "no command after step 2500";
  EXPECT_FALSE(vehicle.simulator().inContact()) << "the scenario flies throughout";
}

INSTANTIATE_TEST_SUITE_P(VehicleModelsAndMotors, VehicleBitIdentity,
                         ::testing::Values(std::make_pair(DynamicsModel::kNewtonEuler, 0.0),
                                           std::make_pair(DynamicsModel::kNewtonEuler, 0.02),
                                           std::make_pair(DynamicsModel::kEulerLagrange, 0.0),
                                           std::make_pair(DynamicsModel::kEulerLagrange, 0.02)));

// --- many vehicles ----------------------------------------------------------------

// --- pause ----------------------------------------------------------------------

TEST(VehiclePause, HeldStepsKeepTheStateAndCountOnlyOnTheFrontEndsClock)
{
  Vehicle v(flyingConfig());
  v.setCommand(Eigen::Vector4d::Constant(1.05 * v.config().params.hoverRotorSpeed()));
  for (int k = 0; k < 30; ++k)
    v.step();
  const State before = v.state();
  const double own = v.ownTime();
  v.setPaused(true);
  EXPECT_TRUE(v.paused());
  for (int k = 0; k < 1000; ++k)
    EXPECT_FALSE(v.step().any());
  EXPECT_TRUE(sameState(v.state(), before));
  EXPECT_EQ(v.ownTime(), own);
  EXPECT_EQ(v.ownStepCount(), 30u);
  EXPECT_EQ(v.heldSteps(), 1000u);
  EXPECT_EQ(v.stepCount(), 1030u);
  // The front end's clock reads exactly what an unpaused vehicle's reads.
  Vehicle unpaused(flyingConfig());
  for (int k = 0; k < 1030; ++k)
    unpaused.step();
  EXPECT_EQ(v.time(), unpaused.time());
  EXPECT_EQ(v.counters().steps, 30u);
  EXPECT_EQ(v.counters().held_steps, 1000u);
  // Nothing sampled: no random number drawn.
  VehicleSample sample;
  DueOutputs due;
  due.imu = due.odometry_sensor = due.odom = true;
  v.sample(due, &sample);
  EXPECT_FALSE(sample.has_imu);
  EXPECT_FALSE(sample.has_odometry_sensor);
  EXPECT_EQ(sample.step, 1030u);
  EXPECT_EQ(sample.time, v.time());
  EXPECT_TRUE(sameState(sample.state, before));
  v.setPaused(false);
  v.step();
  EXPECT_FALSE(sameState(v.state(), before));  // it runs again
  EXPECT_EQ(v.ownStepCount(), 31u);
}

TEST(VehiclePause, APauseOfAnyLengthTripsNeitherTheWatchdogNorTheWrenchsEnd)
{
  VehicleConfig config = flyingConfig();
  config.command_timeout = 0.1;  // 100 steps
  config.wrench_duration = 0.2;  // 200 steps
  Vehicle v(config);
  ASSERT_TRUE(v.applyWrench(Eigen::Vector3d(0.5, 0, 0), Eigen::Vector3d::Zero(), WrenchFrame::kWorld).applied());
  for (int k = 0; k < 60; ++k)
    ASSERT_FALSE(v.step().command_timeout);
  v.setPaused(true);
  for (int k = 0; k < 100000; ++k)  // 100 s held
    v.step();
  v.setPaused(false);
  EXPECT_NEAR(v.commandAge(), 0.06, kRoundOff);
  EXPECT_TRUE(v.wrenchActive());
  for (int k = 61; k <= 100; ++k)
    ASSERT_FALSE(v.step().command_timeout) << "own step " << k;
  // 100 steps of its own time after the last command: the watchdog fires now.
  EXPECT_TRUE(v.step().command_timeout);
  EXPECT_EQ(v.counters().command_timeouts, 1u);
  for (int k = 102; k < 200; ++k)
    v.step();
  EXPECT_TRUE(v.wrenchActive());
  v.step();  // own step 200: still acting
  EXPECT_TRUE(v.wrenchActive());
  v.step();  // 0.2 s of its own time after it began: over before own step 201
  EXPECT_FALSE(v.wrenchActive());
}

TEST(VehiclePause, InputsWhilePausedApplyAndItStaysPaused)
{
  Vehicle v(flyingConfig());
  Vehicle reference(flyingConfig());
  for (int k = 0; k < 20; ++k)
  {
    v.step();
    reference.step();
  }
  v.setPaused(true);
  for (int k = 0; k < 50; ++k)
    v.step();
  // set_state while paused: applied at once (the state it holds), still paused.
  ASSERT_TRUE(v.setState(validRequest()).applied());
  ASSERT_TRUE(reference.setState(validRequest()).applied());
  EXPECT_TRUE(v.paused());
  EXPECT_TRUE(sameState(v.state(), reference.state()));
  for (int k = 0; k < 50; ++k)
    v.step();
  EXPECT_TRUE(sameState(v.state(), reference.state()));  // held at the state set
  // A command while paused is kept for when it runs again.
  const Eigen::Vector4d command = Eigen::Vector4d::Constant(520.0);
  v.setCommand(command);
  reference.setCommand(command);
  v.setPaused(false);
  for (int k = 0; k < 100; ++k)
  {
    v.step();
    reference.step();
  }
  EXPECT_TRUE(sameState(v.state(), reference.state()));
  // reset while paused: the initial state, still paused.
  v.setPaused(true);
  EXPECT_TRUE(v.reset().applied());
  EXPECT_TRUE(v.paused());
  v.step();
  EXPECT_TRUE(sameState(v.state(), Vehicle(flyingConfig()).state()));
}

TEST(VehicleMove, AVectorOfVehiclesStepsLikeSingleOnes)
{
  // Moved into a vector (and reallocated as it grows), each vehicle goes on exactly as
  // one that stayed put.
  std::vector<Vehicle> fleet;
  std::vector<Vehicle> alone;
  alone.reserve(5);  // never reallocated
  for (int i = 0; i < 5; ++i)
  {
    VehicleConfig config = flyingConfig();
    config.seed = static_cast<std::uint64_t>(i);
    config.initial_state.position.x() = 3.0 * i;
    alone.emplace_back(config);
    Vehicle v(config);
    fleet.push_back(std::move(v));
  }
  VehicleSample a, b;
  for (int k = 0; k < 500; ++k)
  {
    for (std::size_t i = 0; i < fleet.size(); ++i)
    {
      fleet[i].step();
      alone[i].step();
      if (fleet[i].schedule().anyDue(fleet[i].stepCount()))
      {
        fleet[i].sampleDue(&a);
        alone[i].sampleDue(&b);
        ASSERT_TRUE(sameState(a.state, b.state));
        ASSERT_EQ(a.has_imu, b.has_imu);
        if (a.has_imu)
        {
          ASSERT_TRUE(sameImu(a.imu, b.imu));
        }
      }
    }
  }
  EXPECT_NE(fleet[0].state().position.x(), fleet[1].state().position.x());
}

}  // namespace
}  // namespace quadcopter_sim
