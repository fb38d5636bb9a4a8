// The swarm: every vehicle steps exactly as a lone Vehicle; in-process controllers
// fly from their setpoints; contacts are counted and answered.
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/swarm.h"
#include "test_util.h"

namespace quadcopter_sim
{
namespace
{
/// How close a controlled vehicle must settle to its setpoint [m].
constexpr double kSettledPosition = 0.02;
/// Momentum of two bodies of order one after a handful of operations.
constexpr double kMomentumTolerance = 1e-12;

SwarmVehicleSetup vehicleAt(const std::string& name, const Eigen::Vector3d& position)
{
  SwarmVehicleSetup v;
  v.name = name;
  v.vehicle.initial_state.position = position;
  return v;
}

/// Two vehicles 2 m apart on the x axis, flying at each other at 1 m/s, in free space.
std::vector<SwarmVehicleSetup> headOn(double mass_b = test::freeBody().mass)
{
  std::vector<SwarmVehicleSetup> vehicles = { vehicleAt("a", Eigen::Vector3d(-1, 0, 5)),
                                              vehicleAt("b", Eigen::Vector3d(1, 0, 5)) };
  for (SwarmVehicleSetup& v : vehicles)
    v.vehicle.params = test::freeBody();
  vehicles[1].vehicle.params.mass = mass_b;
  vehicles[0].vehicle.initial_state.velocity = Eigen::Vector3d(1, 0, 0);
  vehicles[1].vehicle.initial_state.velocity = Eigen::Vector3d(-1, 0, 0);
  return vehicles;
}

void expectSameSample(const VehicleSample& a, const VehicleSample& b)
{
  // Exact: the same operations in the same order.
  EXPECT_EQ(a.state.position, b.state.position);
  EXPECT_EQ(a.state.velocity, b.state.velocity);
  EXPECT_EQ(a.state.orientation.coeffs(), b.state.orientation.coeffs());
  EXPECT_EQ(a.state.body_rates, b.state.body_rates);
  EXPECT_EQ(a.state.rotor_speeds, b.state.rotor_speeds);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.has_imu, b.has_imu);
  EXPECT_EQ(a.imu.angular_velocity, b.imu.angular_velocity);
  EXPECT_EQ(a.imu.linear_acceleration, b.imu.linear_acceleration);
}

TEST(Swarm, EachVehicleStepsAndSamplesBitIdenticalToALoneVehicle)
{
  std::mt19937 rng(test::kSeed);
  std::vector<SwarmVehicleSetup> setups;
  for (int i = 0; i < 3; ++i)
  {
    SwarmVehicleSetup v = vehicleAt("uav" + std::to_string(i), Eigen::Vector3d(2.0 * i, 0, 0));
    v.vehicle.params.mass = 0.4 + 0.1 * i;
    v.vehicle.params.motor_time_constant = i == 2 ? 0.02 : 0.0;
    v.vehicle.seed = 7 + static_cast<std::uint64_t>(i);
    v.vehicle.imu_noise.gyroscope.noise_density = Eigen::Vector3d::Constant(1e-3);
    v.vehicle.imu_noise.accelerometer.noise_density = Eigen::Vector3d::Constant(2e-3);
    setups.push_back(v);
  }
  Swarm swarm(setups);
  std::vector<Vehicle> lone = makeVehicles(setups);
  // Commands a little above hover, each rotor on its own: they climb and tumble a bit.
  std::uniform_real_distribution<double> factor(1.04, 1.08);
  VehicleSample in_swarm, alone;
  for (int k = 0; k < 3000; ++k)
  {
    if (k % 10 == 0)
      for (std::size_t i = 0; i < lone.size(); ++i)
      {
        const double hover = setups[i].vehicle.params.hoverRotorSpeed();
        const Eigen::Vector4d command(hover * factor(rng), hover * factor(rng), hover * factor(rng),
                                      hover * factor(rng));
        EXPECT_EQ(swarm.vehicle(i).setCommand(command).status, InputStatus::kAccepted);
        lone[i].setCommand(command);
      }
    swarm.step();
    for (std::size_t i = 0; i < lone.size(); ++i)
    {
      lone[i].step();
      swarm.vehicle(i).sampleDue(&in_swarm);
      lone[i].sampleDue(&alone);
      expectSameSample(in_swarm, alone);
    }
    if (::testing::Test::HasFailure())
      break;
  }
  for (std::size_t i = 0; i < lone.size(); ++i)
    EXPECT_GT(swarm.vehicle(i).state().position.z(), 0.1);  // the commands flew them: the comparison means something
}

TEST(Swarm, ControlledVehiclesStandUntilTheirSetpointThenFlyToIt)
{
  std::vector<SwarmVehicleSetup> setups = { vehicleAt("uav0", Eigen::Vector3d(0, 0, 0)),
                                            vehicleAt("uav1", Eigen::Vector3d(3, 0, 0)) };
  for (SwarmVehicleSetup& v : setups)
    v.controller_enabled = true;
  Swarm swarm(setups);
  for (int k = 0; k < 1000; ++k)
    swarm.step();
  for (std::size_t i = 0; i < 2; ++i)
  {
    EXPECT_EQ(swarm.vehicle(i).state().position, setups[i].vehicle.initial_state.position);
    EXPECT_TRUE(swarm.vehicle(i).simulator().resting());
  }
  Setpoint target;
  target.position = Eigen::Vector3d(1, 1, 2);
  target.yaw = 0.5;
  ASSERT_EQ(swarm.coupling().setPositionWithStatus(0, target), SetpointStatus::kAccepted);
  for (int k = 0; k < 10000; ++k)
    swarm.step();
  EXPECT_NEAR((swarm.vehicle(0).state().position - target.position).norm(), 0.0, kSettledPosition);
  // The other vehicle never got a setpoint: still standing where it started.
  EXPECT_EQ(swarm.vehicle(1).state().position, setups[1].vehicle.initial_state.position);
}

TEST(Swarm, InProcessControllerEqualsTheControllerRunByHand)
{
  SwarmVehicleSetup v = vehicleAt("uav0", Eigen::Vector3d::Zero());
  v.controller_enabled = true;
  v.controller_period_steps = 10;
  Swarm swarm({ v });
  Vehicle vehicle(v.vehicle);
  Controller controller(v.vehicle.params, v.gains);
  Setpoint target;
  target.position = Eigen::Vector3d(0.5, -0.5, 1.5);
  ASSERT_EQ(swarm.coupling().setPositionWithStatus(0, target), SetpointStatus::kAccepted);
  for (int k = 0; k < 4000; ++k)
  {
    if (k % 10 == 0)
      vehicle.setCommand(controller.compute(vehicle.state(), target).rotor_speeds);
    vehicle.step();
    swarm.step();
  }
  EXPECT_EQ(swarm.vehicle(0).state().position, vehicle.state().position);
  EXPECT_EQ(swarm.vehicle(0).state().rotor_speeds, vehicle.state().rotor_speeds);
  EXPECT_GT(vehicle.state().position.z(), 1.0);
}

/// The command levels that take input.
enum class Level
{
  kPosition,
  kVelocity,
  kAttitude,
  kBodyRates,
  kRotorSpeeds
};

/// The inputs of every level, the k-th of a flight.
struct LevelInputs
{
  Setpoint position;
  VelocityCommand velocity;
  AttitudeSetpoint attitude;
  RateSetpoint rates;
  Eigen::Vector4d rotor_speeds;
};

LevelInputs inputsFor(const Parameters& params, int k)
{
  const double hover_thrust = params.mass * params.gravity;
  LevelInputs in;
  in.position.position = Eigen::Vector3d(0.5, -0.5, 1.0 + 0.001 * k);
  in.position.yaw = 0.3;
  in.velocity.velocity = Eigen::Vector3d(0.5, 0.2, 0.4);
  in.velocity.yaw_rate = 0.2;
  in.velocity.frame = VelocityFrame::kBody;
  in.attitude.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()));
  in.attitude.thrust = 1.1 * hover_thrust;
  in.rates.body_rates = Eigen::Vector3d(0.0, 0.0, 0.5);
  in.rates.thrust = 1.05 * hover_thrust;
  in.rotor_speeds = Eigen::Vector4d::Constant(1.03 * params.hoverRotorSpeed());
  return in;
}

InputResult sendByHand(Level level, const LevelInputs& in, double time, FlightController* c)
{
  switch (level)
  {
    case Level::kPosition:
      return c->setPosition(time, in.position);
    case Level::kVelocity:
      return c->setVelocity(time, in.velocity);
    case Level::kAttitude:
      return c->setAttitude(time, in.attitude);
    case Level::kBodyRates:
      return c->setBodyRates(time, in.rates);
    case Level::kRotorSpeeds:
      return c->setRotorSpeeds(time, in.rotor_speeds);
  }
  return {};
}

InputResult sendToSwarm(Level level, const LevelInputs& in, std::size_t i, SwarmCoupling* coupling)
{
  switch (level)
  {
    case Level::kPosition:
      return coupling->setPosition(i, in.position);
    case Level::kVelocity:
      return coupling->setVelocity(i, in.velocity);
    case Level::kAttitude:
      return coupling->setAttitude(i, in.attitude);
    case Level::kBodyRates:
      return coupling->setBodyRates(i, in.rates);
    case Level::kRotorSpeeds:
      return coupling->setRotorSpeeds(i, in.rotor_speeds);
  }
  return {};
}

TEST(Swarm, EachCommandLevelEqualsAFlightControllerDrivenByHand)
{
  for (const Level level : { Level::kPosition, Level::kVelocity, Level::kAttitude, Level::kBodyRates,
                             Level::kRotorSpeeds })
  {
    SCOPED_TRACE(static_cast<int>(level));
    // A second vehicle flown from outside, to show that the coupling keeps them apart.
    std::vector<SwarmVehicleSetup> setups = { vehicleAt("uav0", Eigen::Vector3d::Zero()),
                                              vehicleAt("uav1", Eigen::Vector3d(3, 0, 0)) };
    setups[0].controller_enabled = true;
    setups[0].controller_period_steps = 10;
    Swarm swarm(setups);
    Vehicle vehicle(setups[0].vehicle);
    FlightController by_hand(setups[0].vehicle.params, setups[0].gains, setups[0].flight);
    const Parameters& params = setups[0].vehicle.params;
    for (int k = 0; k < 3000; ++k)
    {
      if (k % 200 == 0)  // within every level's timeout (0.5 s)
      {
        const LevelInputs in = inputsFor(params, k);
        const InputResult a = sendByHand(level, in, vehicle.time(), &by_hand);
        const InputResult b = sendToSwarm(level, in, 0, &swarm.coupling());
        ASSERT_EQ(a.status, b.status) << b.reason;
        ASSERT_TRUE(b.applied()) << b.reason;
      }
      if (k % 10 == 0)
      {
        const FlightOutput out = by_hand.update(vehicle.time(), vehicle.state());
        if (out.active)
          vehicle.setCommand(out.rotor_speeds);
      }
      vehicle.step();
      swarm.step();
      ASSERT_EQ(swarm.vehicle(0).state().position, vehicle.state().position) << "step " << k;
      ASSERT_EQ(swarm.vehicle(0).state().orientation.coeffs(), vehicle.state().orientation.coeffs());
      ASSERT_EQ(swarm.vehicle(0).state().velocity, vehicle.state().velocity);
      ASSERT_EQ(swarm.vehicle(0).state().body_rates, vehicle.state().body_rates);
      ASSERT_EQ(swarm.vehicle(0).state().rotor_speeds, vehicle.state().rotor_speeds);
    }
    EXPECT_EQ(swarm.coupling().controller(0).level(), by_hand.level());
    EXPECT_TRUE(swarm.coupling().controller(0).armed());
    // It flew (the comparison is not of vehicles at rest); the other one stood.
    EXPECT_GT(vehicle.state().position.z(), 0.1);
    EXPECT_EQ(swarm.vehicle(1).state().position, setups[1].vehicle.initial_state.position);
    const SwarmControllerCounters counters = swarm.coupling().controllerCounters();
    EXPECT_EQ(counters.controllers, 1u);
    EXPECT_EQ(counters.armed, 1u);
    const CommandLevel core_level = by_hand.level();
    EXPECT_EQ(counters.accepted[static_cast<std::size_t>(core_level)] +
                  counters.clamped[static_cast<std::size_t>(core_level)],
              15u);  // one input every 200 of 3000 steps
  }
}

TEST(Swarm, ALevelWithoutInputHoldsThenLandsAndDisarms)
{
  SwarmVehicleSetup v = vehicleAt("uav0", Eigen::Vector3d::Zero());
  v.controller_enabled = true;
  v.flight.velocity_timeout = 0.5;
  v.flight.hold_timeout = 1.0;
  Swarm swarm({ v });
  VelocityCommand up;
  up.velocity = Eigen::Vector3d(0.0, 0.0, 1.0);
  ASSERT_TRUE(swarm.coupling().setVelocity(0, up).applied());
  for (int k = 0; k < 500; ++k)  // 0.5 s: climbing
    swarm.step();
  EXPECT_EQ(swarm.coupling().controller(0).level(), CommandLevel::kVelocity);
  EXPECT_GT(swarm.vehicle(0).state().velocity.z(), 0.5);
  for (int k = 0; k < 20; ++k)  // past the timeout: holding where it timed out
    swarm.step();
  EXPECT_EQ(swarm.coupling().controller(0).level(), CommandLevel::kHold);
  for (int k = 0; k < 1000; ++k)  // within the hold timeout (1 s)
    swarm.step();
  EXPECT_EQ(swarm.coupling().controller(0).level(), CommandLevel::kHold);
  EXPECT_GT(swarm.vehicle(0).state().position.z(), 0.2);  // held up there
  for (int k = 0; k < 20; ++k)
    swarm.step();
  EXPECT_EQ(swarm.coupling().controller(0).level(), CommandLevel::kLand);
  for (int k = 0; k < 10000 && swarm.coupling().controller(0).armed(); ++k)
    swarm.step();
  EXPECT_FALSE(swarm.coupling().controller(0).armed()) << "it did not land and disarm";
  EXPECT_NEAR(swarm.vehicle(0).state().position.z(), 0.0, 1e-3);
  EXPECT_EQ(swarm.vehicle(0).command(), Eigen::Vector4d::Zero());
  bool logged_hold = false;
  for (const std::string& event : swarm.coupling().takeEvents(0))
    logged_hold = logged_hold || event.find("-> hold (no velocity input for 0.5 s)") != std::string::npos;
  EXPECT_TRUE(logged_hold);
  EXPECT_EQ(swarm.coupling().controllerCounters().armed, 0u);
}

TEST(Swarm, ArmingOnRequestAndResetStandsTheVehicleAgain)
{
  SwarmVehicleSetup v = vehicleAt("uav0", Eigen::Vector3d::Zero());
  v.controller_enabled = true;
  v.flight.arm_on_first_setpoint = false;
  Swarm swarm({ v, vehicleAt("uav1", Eigen::Vector3d(3, 0, 0)) });
  Setpoint target;
  target.position = Eigen::Vector3d(0, 0, 1);
  // Disarmed: refused with the reason, and the vehicle stands.
  EXPECT_EQ(swarm.coupling().setPositionWithStatus(0, target), SetpointStatus::kRejected);
  EXPECT_EQ(swarm.coupling().setPosition(0, target).reason,
            "rejected: disarmed: arm before sending commands (arm_on_first_setpoint is off)");
  for (int k = 0; k < 500; ++k)
    swarm.step();
  EXPECT_EQ(swarm.vehicle(0).state().position, v.vehicle.initial_state.position);
  EXPECT_TRUE(swarm.coupling().arm(0).applied());
  EXPECT_EQ(swarm.coupling().setPositionWithStatus(0, target), SetpointStatus::kAccepted);
  for (int k = 0; k < 6000; ++k)
    swarm.step();
  EXPECT_NEAR((swarm.vehicle(0).state().position - target.position).norm(), 0.0, kSettledPosition);
  // Inputs for a vehicle without a controller are refused and counted.
  EXPECT_EQ(swarm.coupling().setVelocity(1, VelocityCommand()).reason,
            "rejected: the vehicle has no in-process controller");
  EXPECT_EQ(swarm.coupling().controllerCounters().without_controller, 1u);
  // Disarm: zero rotor speeds from the next control step (within one period).
  EXPECT_TRUE(swarm.coupling().disarm(0).applied());
  for (int k = 0; k < v.controller_period_steps; ++k)
    swarm.step();
  EXPECT_EQ(swarm.vehicle(0).command(), Eigen::Vector4d::Zero());
  // Reset: the vehicle stands at its start until armed again; the counts are kept.
  swarm.reset(0);
  EXPECT_FALSE(swarm.coupling().hasSetpoint(0));
  EXPECT_FALSE(swarm.coupling().controller(0).armed());
  for (int k = 0; k < 500; ++k)
    swarm.step();
  EXPECT_EQ(swarm.vehicle(0).state().position, v.vehicle.initial_state.position);
  const SwarmControllerCounters counters = swarm.coupling().controllerCounters();
  EXPECT_EQ(counters.accepted[static_cast<std::size_t>(CommandLevel::kPosition)], 1u);
  EXPECT_EQ(counters.rejected[static_cast<std::size_t>(CommandLevel::kPosition)], 2u);
}

TEST(Swarm, EachControllerRefusesInputsBeyondItsVehiclesLimits)
{
  // An in-process controller refuses finite but absurd inputs at every level with the
  // limits of the vehicle it flies (here uav1's are smaller), counts them under the
  // level, and its vehicle keeps its target; a reset keeps the bounds.
  std::vector<SwarmVehicleSetup> setups = { vehicleAt("uav0", Eigen::Vector3d(0, 0, 0)),
                                            vehicleAt("uav1", Eigen::Vector3d(3, 0, 0)) };
  for (SwarmVehicleSetup& v : setups)
    v.controller_enabled = true;
  setups[1].vehicle.limits.max_position = 50.0;
  Swarm swarm(setups);
  SwarmCoupling& coupling = swarm.coupling();
  Setpoint target;
  target.position = Eigen::Vector3d(0, 0, 1);
  ASSERT_EQ(coupling.setPositionWithStatus(0, target), SetpointStatus::kAccepted);
  Setpoint far = target;
  far.position.x() = 1e300;
  EXPECT_EQ(coupling.setPositionWithStatus(0, far), SetpointStatus::kRejected);
  EXPECT_EQ(coupling.setPosition(0, far).reason,
            "rejected: |position| = 1e+300 m exceeds limits/max_position = 100000 m");
  VelocityCommand v;
  v.velocity.y() = -1e300;
  EXPECT_EQ(coupling.setVelocity(0, v).reason,
            "rejected: |velocity| = 1e+300 m/s exceeds limits/max_velocity = 1000 m/s");
  AttitudeSetpoint a;
  a.thrust = 5.0;
  a.body_rates.x() = 2e3;
  EXPECT_EQ(coupling.setAttitude(0, a).reason,
            "rejected: |body rate| = 2000 rad/s exceeds limits/max_body_rate = 1000 rad/s");
  RateSetpoint r;
  r.thrust = 5.0;
  r.body_rates.z() = 1e300;
  EXPECT_EQ(coupling.setBodyRates(0, r).reason,
            "rejected: |body rate| = 1e+300 rad/s exceeds limits/max_body_rate = 1000 rad/s");
  Setpoint sixty;
  sixty.position = Eigen::Vector3d(0, 60, 0);  // within uav0's limits, beyond uav1's
  EXPECT_EQ(coupling.setPosition(1, sixty).reason, "rejected: |position| = 60 m exceeds limits/max_position = 50 m");

  for (int k = 0; k < 6000; ++k)
    swarm.step();
  EXPECT_NEAR((swarm.vehicle(0).state().position - target.position).norm(), 0.0, kSettledPosition);
  EXPECT_EQ(coupling.controller(0).level(), CommandLevel::kPosition);
  EXPECT_FALSE(coupling.controller(1).armed());  // a refused input does not arm
  EXPECT_EQ(swarm.vehicle(1).state().position, setups[1].vehicle.initial_state.position);
  const SwarmControllerCounters counters = coupling.controllerCounters();
  EXPECT_EQ(counters.accepted[static_cast<std::size_t>(CommandLevel::kPosition)], 1u);
  EXPECT_EQ(counters.rejected[static_cast<std::size_t>(CommandLevel::kPosition)], 3u);
  EXPECT_EQ(counters.rejected[static_cast<std::size_t>(CommandLevel::kVelocity)], 1u);
  EXPECT_EQ(counters.rejected[static_cast<std::size_t>(CommandLevel::kAttitude)], 1u);
  EXPECT_EQ(counters.rejected[static_cast<std::size_t>(CommandLevel::kBodyRates)], 1u);
  swarm.reset(1);
  EXPECT_EQ(coupling.setPosition(1, sixty).status, InputStatus::kRejected);
  EXPECT_EQ(coupling.controller(1).limits().max_position, 50.0);
}

TEST(Swarm, ContactsAreCountedOncePerEncounter)
{
  SwarmContactOptions contacts;
  contacts.enabled = true;
  contacts.radius = 0.3;
  contacts.response = ContactResponse::kNone;
  Swarm swarm(headOn(), contacts);
  std::size_t steps_touching = 0;
  for (int k = 0; k < 2000; ++k)  // 2 s: they meet at t = 0.7 s and pass through
  {
    swarm.step();
    steps_touching += swarm.coupling().contacts().size();
  }
  EXPECT_EQ(swarm.coupling().contactCount(), 1u);
  EXPECT_EQ(swarm.coupling().contactCount(0), 1u);
  EXPECT_EQ(swarm.coupling().contactCount(1), 1u);
  // Touching while |x_b - x_a| < 0.6 m, from t = 0.7 s to 1.3 s: 600 steps (+-1).
  EXPECT_NEAR(static_cast<double>(steps_touching), 600.0, 1.0);
  EXPECT_GT(swarm.vehicle(0).state().position.x(), 0.9);  // passed through each other
  EXPECT_TRUE(swarm.coupling().contacts().empty());
}

TEST(Swarm, CrashStopsTheRotorsAndTheVehiclesFall)
{
  std::vector<SwarmVehicleSetup> setups = { vehicleAt("a", Eigen::Vector3d(0, 0, 3)),
                                            vehicleAt("b", Eigen::Vector3d(0.4, 0, 3)),
                                            vehicleAt("c", Eigen::Vector3d(5, 0, 3)) };
  const double hover = setups[0].vehicle.params.hoverRotorSpeed();
  for (SwarmVehicleSetup& v : setups)
    v.vehicle.initial_state.rotor_speeds = Eigen::Vector4d::Constant(hover);  // also the initial command
  SwarmContactOptions contacts;
  contacts.enabled = true;
  contacts.response = ContactResponse::kCrash;
  Swarm swarm(setups, contacts);
  swarm.step();
  EXPECT_TRUE(swarm.coupling().crashed(0));
  EXPECT_TRUE(swarm.coupling().crashed(1));
  EXPECT_FALSE(swarm.coupling().crashed(2));
  EXPECT_EQ(swarm.coupling().crashCount(), 2u);
  for (int k = 0; k < 3000; ++k)
  {
    swarm.vehicle(0).setCommand(Eigen::Vector4d::Constant(hover));  // a command from outside: held at zero
    swarm.step();
  }
  EXPECT_EQ(swarm.vehicle(0).state().rotor_speeds, Eigen::Vector4d::Zero());
  EXPECT_NEAR(swarm.vehicle(0).state().position.z(), 0.0, test::kRoundOff);  // fell to the ground
  EXPECT_NEAR(swarm.vehicle(1).state().position.z(), 0.0, test::kRoundOff);
  EXPECT_GT(swarm.vehicle(2).state().position.z(), 2.9);  // the third one hovers on
  swarm.reset(0);
  EXPECT_FALSE(swarm.coupling().crashed(0));
  EXPECT_EQ(swarm.vehicle(0).state().position, setups[0].vehicle.initial_state.position);
}

TEST(Swarm, PushExchangesMomentumElastically)
{
  SwarmContactOptions contacts;
  contacts.enabled = true;
  contacts.radius = 0.3;
  contacts.response = ContactResponse::kPush;
  for (const double mass_b : { test::freeBody().mass, 3.0 * test::freeBody().mass })
  {
    // Without drag (freeBody), momentum is conserved over the whole flight.
    Swarm swarm(headOn(mass_b), contacts);
    const double mass_a = swarm.vehicle(0).config().params.mass;
    const Eigen::Vector3d momentum =
        mass_a * swarm.vehicle(0).state().velocity + mass_b * swarm.vehicle(1).state().velocity;
    for (int k = 0; k < 2000; ++k)
      swarm.step();
    const State& a = swarm.vehicle(0).state();
    const State& b = swarm.vehicle(1).state();
    EXPECT_EQ(swarm.coupling().contactCount(), 1u);
    EXPECT_EQ(swarm.coupling().pushCount(), 1u);
    EXPECT_NEAR((mass_a * a.velocity + mass_b * b.velocity - momentum).norm(), 0.0, kMomentumTolerance);
    // 1-D elastic result: v_a = ((m_a - m_b) u_a + 2 m_b u_b) / (m_a + m_b), and for b alike.
    const double total = mass_a + mass_b;
    EXPECT_NEAR(a.velocity.x(), ((mass_a - mass_b) * 1.0 + 2.0 * mass_b * -1.0) / total, kMomentumTolerance);
    EXPECT_NEAR(b.velocity.x(), ((mass_b - mass_a) * -1.0 + 2.0 * mass_a * 1.0) / total, kMomentumTolerance);
    EXPECT_GE(b.position.x() - a.position.x(), 0.6);  // they bounced apart
  }
}

// --- one vehicle paused ---------------------------------------------------------

/// The swarm of the pause tests: "cmd" flown by rotor commands from outside (noisy IMU
/// and odometry sensor, a command watchdog, a timed wrench), "ctl" by its in-process
/// controller at the velocity level (with its timeouts), "other" by rotor commands.
std::vector<SwarmVehicleSetup> pauseSwarm(DynamicsModel model)
{
  std::vector<SwarmVehicleSetup> setups = { vehicleAt("cmd", Eigen::Vector3d(0, 0, 5)),
                                            vehicleAt("ctl", Eigen::Vector3d(5, 0, 0)),
                                            vehicleAt("other", Eigen::Vector3d(-5, 0, 5)) };
  for (std::size_t i = 0; i < setups.size(); ++i)
  {
    VehicleConfig& c = setups[i].vehicle;
    c.options.model = model;
    c.seed = 11 + i;
    c.imu_noise.gyroscope.noise_density.setConstant(1e-3);
    c.imu_noise.gyroscope.bias_random_walk.setConstant(1e-4);
    c.imu_noise.gyroscope.turn_on_bias_stddev.setConstant(0.01);
    c.imu_noise.accelerometer.noise_density.setConstant(2e-3);
    c.imu_noise.accelerometer.bias_random_walk.setConstant(2e-4);
    c.odometry_noise.position_noise.setConstant(1e-3);
    c.odometry_noise.linear_velocity_noise.setConstant(1e-2);
    c.outputs.odometry_sensor_enabled = true;
    c.outputs.odometry_sensor = 50.0;  // with imu 200 Hz, odom 100 Hz: the outputs repeat every 20 steps
    c.command_timeout = 0.05;
    c.wrench_duration = 0.3;
    if (i != 1)
      c.initial_state.rotor_speeds.setConstant(c.params.hoverRotorSpeed());
  }
  setups[1].controller_enabled = true;
  setups[1].flight.velocity_timeout = 0.5;
  setups[1].flight.hold_timeout = 1.0;
  return setups;
}

/// The inputs of vehicle i at its own step j (a function of j alone, so a paused
/// vehicle gets after the pause what it would have got without it).
void pauseSwarmInputs(Swarm* swarm, std::size_t i, std::uint64_t j)
{
  Vehicle& v = swarm->vehicle(i);
  const double phase = 0.01 * static_cast<double>(j) + static_cast<double>(i);
  if (i == 1)
  {
    if (j % 200 == 0)  // within the velocity timeout (0.5 s)
    {
      VelocityCommand command;
      command.velocity = Eigen::Vector3d(0.3 * std::sin(phase), 0.2, 0.3 * std::cos(phase));
      command.yaw_rate = 0.1;
      ASSERT_TRUE(swarm->coupling().setVelocity(i, command).applied());
    }
    return;
  }
  if (j % 10 == 0)  // within the watchdog (0.05 s)
  {
    const double hover = v.config().params.hoverRotorSpeed();
    const Eigen::Vector4d command(hover * (1.0 + 0.02 * std::sin(phase)), hover * (1.0 + 0.02 * std::cos(phase)),
                                  hover * (1.0 - 0.02 * std::sin(phase)), hover * (1.0 + 0.01 * std::sin(2 * phase)));
    ASSERT_TRUE(v.setCommand(command).applied());
  }
  if (i == 0 && j == 300)  // acting across the pause (0.3 s, to own step 600)
  {
    ASSERT_TRUE(
        v.applyWrench(Eigen::Vector3d(0.2, -0.1, 0.0), Eigen::Vector3d(0, 0, 1e-3), WrenchFrame::kBody).applied());
  }
}

/// Runs the pause swarm for `steps` steps; vehicle `paused` (none when >= 3) is paused
/// from step `from` for `length` steps, and gets the inputs of its own step `from`
/// halfway through the pause (kept for when it runs again). The samples after each step.
std::vector<std::vector<VehicleSample>> runPauseSwarm(DynamicsModel model, std::uint64_t steps, std::size_t paused,
                                                      std::uint64_t from, std::uint64_t length)
{
  Swarm swarm(pauseSwarm(model));
  std::vector<std::vector<VehicleSample>> samples;
  for (std::uint64_t s = 0; s < steps; ++s)
  {
    if (paused < swarm.size())
    {
      if (s == from)
        swarm.vehicle(paused).setPaused(true);
      if (s == from + length / 2)
        pauseSwarmInputs(&swarm, paused, from);
      if (s == from + length)
        swarm.vehicle(paused).setPaused(false);
    }
    for (std::size_t i = 0; i < swarm.size(); ++i)
    {
      const Vehicle& v = swarm.vehicle(i);
      const bool sent_while_paused = i == paused && s >= from + length && v.ownStepCount() == from;
      if (!v.paused() && !sent_while_paused)
        pauseSwarmInputs(&swarm, i, v.ownStepCount());
    }
    swarm.step();
    samples.emplace_back(swarm.size());
    for (std::size_t i = 0; i < swarm.size(); ++i)
      swarm.vehicle(i).sampleDue(&samples.back()[i]);
  }
  for (std::size_t i = 0; i < swarm.size(); ++i)
    EXPECT_EQ(swarm.vehicle(i).counters().command_timeouts, 0u) << swarm.coupling().name(i);
  EXPECT_EQ(swarm.coupling().controller(1).level(), CommandLevel::kVelocity) << "a timeout tripped";
  return samples;
}

/// The values of two samples, bit for bit (not their step and time).
::testing::AssertionResult sameValues(const VehicleSample& a, const VehicleSample& b)
{
  const bool same =
      a.state.position == b.state.position && a.state.velocity == b.state.velocity &&
      a.state.orientation.coeffs() == b.state.orientation.coeffs() && a.state.body_rates == b.state.body_rates &&
      a.state.rotor_speeds == b.state.rotor_speeds && a.has_imu == b.has_imu &&
      a.has_odometry_sensor == b.has_odometry_sensor &&
      (!a.has_imu || (a.imu.angular_velocity == b.imu.angular_velocity &&
                      a.imu.linear_acceleration == b.imu.linear_acceleration &&
                      a.imu.orientation.coeffs() == b.imu.orientation.coeffs() &&
                      a.imu.gyroscope_bias == b.imu.gyroscope_bias)) &&
      (!a.has_odometry_sensor || (a.odometry_sensor.position == b.odometry_sensor.position &&
                                  a.odometry_sensor.linear_velocity == b.odometry_sensor.linear_velocity &&
                                  a.odometry_sensor.orientation.coeffs() == b.odometry_sensor.orientation.coeffs()));
  if (same)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "samples of steps " << a.step << " and " << b.step << " differ (position "
                                       << a.state.position.transpose() << " vs " << b.state.position.transpose() << ")";
}

/// The states of two samples, bit for bit.
::testing::AssertionResult sameState(const VehicleSample& a, const VehicleSample& b)
{
  VehicleSample a_state = a, b_state = b;
  a_state.has_imu = b_state.has_imu = a_state.has_odometry_sensor = b_state.has_odometry_sensor = false;
  return sameValues(a_state, b_state);
}

TEST(SwarmPause, APausedVehicleGoesOnBitIdenticallyShiftedByThePauseAndTheOthersAsWithoutIt)
{
  constexpr std::uint64_t kFrom = 400, kAfter = 2000;
  // A pause of a whole number of output periods (20 steps: the samples too are those of
  // the run without it), and one of no whole number of control periods either (10
  // steps: the states).
  std::vector<std::pair<DynamicsModel, std::uint64_t>> cases;
  for (const DynamicsModel model : { DynamicsModel::kNewtonEuler, DynamicsModel::kEulerLagrange })
    for (const std::uint64_t length : { 1500, 1503 })
      cases.emplace_back(model, length);
  for (const auto& [model, length] : cases)
  {
    const bool samples_too = length % 20 == 0;
    const auto reference = runPauseSwarm(model, kFrom + length + kAfter, 3, 0, 0);
    for (const std::size_t paused : { std::size_t { 0 }, std::size_t { 1 } })
    {
      SCOPED_TRACE(std::string(toString(model)) + ", vehicle " + std::to_string(paused) + " paused for " +
                   std::to_string(length) + " steps");
      const auto run = runPauseSwarm(model, kFrom + length + kAfter, paused, kFrom, length);
      ASSERT_EQ(run.size(), reference.size());
      std::size_t imu_after = 0;
      for (std::uint64_t t = 0; t < run.size(); ++t)  // run[t]: after swarm step t + 1
      {
        for (std::size_t i = 0; i < 3; ++i)
        {
          const VehicleSample& got = run[t][i];
          // The stamps are the swarm's, always.
          ASSERT_EQ(got.step, reference[t][i].step);
          ASSERT_EQ(got.time, reference[t][i].time);
          if (i != paused || t + 1 <= kFrom)
            ASSERT_TRUE(sameValues(got, reference[t][i])) << "vehicle " << i << " at step " << t + 1;
          else if (t + 1 <= kFrom + length)
          {
            // Held: the state of its pause, bit for bit, and no sensor sample.
            ASSERT_EQ(got.state.position, reference[kFrom - 1][i].state.position) << "step " << t + 1;
            ASSERT_EQ(got.state.velocity, reference[kFrom - 1][i].state.velocity);
            ASSERT_EQ(got.state.orientation.coeffs(), reference[kFrom - 1][i].state.orientation.coeffs());
            ASSERT_FALSE(got.has_imu || got.has_odometry_sensor);
          }
          else
          {
            const VehicleSample& without = reference[t - length][i];
            ASSERT_TRUE(samples_too ? sameValues(got, without) : sameState(got, without))
                << "vehicle " << i << " at step " << t + 1;
            imu_after += got.has_imu ? 1 : 0;
          }
        }
      }
      EXPECT_EQ(imu_after, kAfter / 5);  // the comparison covered the noisy samples (or could have)
      // It flew after the pause (the comparison is not of a vehicle at rest).
      EXPECT_GT((run.back()[paused].state.position - run[kFrom + length][paused].state.position).norm(), 0.05);
    }
  }
}

TEST(SwarmPause, APausedVehicleHoldsNoPeriodOfItsControllerAndTakesNoContacts)
{
  // Two vehicles at the same place: with contacts on they touch; paused, one is out.
  SwarmContactOptions contacts;
  contacts.enabled = true;
  contacts.response = ContactResponse::kPush;
  std::vector<SwarmVehicleSetup> setups = headOn();
  Swarm swarm(setups, contacts);
  swarm.vehicle(1).setPaused(true);
  for (int k = 0; k < 2000; ++k)  // a flies through b's place (2 m at 1 m/s)
    swarm.step();
  EXPECT_EQ(swarm.coupling().contactCount(), 0u);
  EXPECT_EQ(swarm.coupling().pushCount(), 0u);
  EXPECT_EQ(swarm.vehicle(1).state().velocity, setups[1].vehicle.initial_state.velocity);  // held, not pushed
  EXPECT_EQ(swarm.vehicle(1).state().position, setups[1].vehicle.initial_state.position);
}

TEST(SwarmPause, AnInputWhilePausedCountsFromTheVehiclesOwnTime)
{
  Swarm swarm(pauseSwarm(DynamicsModel::kNewtonEuler));  // ctl: velocity timeout 0.5 s
  ASSERT_TRUE(swarm.coupling().setVelocity(1, VelocityCommand()).applied());
  for (int k = 0; k < 100; ++k)
    swarm.step();
  swarm.vehicle(1).setPaused(true);
  for (int k = 0; k < 1000; ++k)
    swarm.step();
  // At its own time 0.1 s (the swarm's is 1.1 s): it times out at its own 0.6 s.
  EXPECT_EQ(swarm.coupling().time(1), 0.1);
  ASSERT_TRUE(swarm.coupling().setVelocity(1, VelocityCommand()).applied());
  for (int k = 0; k < 1000; ++k)
    swarm.step();
  swarm.vehicle(1).setPaused(false);
  for (int k = 0; k < 490; ++k)
    swarm.step();
  EXPECT_EQ(swarm.coupling().controller(1).level(), CommandLevel::kVelocity);
  for (int k = 0; k < 30; ++k)  // its controller's update at its own 0.61 s: 0.51 s without input
    swarm.step();
  EXPECT_EQ(swarm.coupling().controller(1).level(), CommandLevel::kHold);
}

TEST(SwarmPause, SetStateAndResetOfAPausedVehicleApplyAndItStaysPaused)
{
  std::vector<SwarmVehicleSetup> setups = pauseSwarm(DynamicsModel::kNewtonEuler);
  Swarm swarm(setups);
  ASSERT_TRUE(swarm.coupling().setVelocity(1, VelocityCommand()).applied());
  for (int k = 0; k < 100; ++k)
    swarm.step();
  swarm.vehicle(1).setPaused(true);
  StateRequest request;
  request.position = Eigen::Vector3d(1.0, 2.0, 3.0);
  request.body_velocity = Eigen::Vector3d(0.5, 0.0, 0.0);
  request.rotor_speeds.setConstant(setups[1].vehicle.params.hoverRotorSpeed());
  ASSERT_TRUE(swarm.vehicle(1).setState(request).applied());
  for (int k = 0; k < 3000; ++k)  // 3 s held: beyond the velocity and hold timeouts
    swarm.step();
  EXPECT_TRUE(swarm.vehicle(1).paused());
  EXPECT_EQ(swarm.vehicle(1).state().position, request.position);
  EXPECT_EQ(swarm.coupling().controller(1).level(), CommandLevel::kVelocity);
  swarm.vehicle(1).setPaused(false);
  for (int k = 0; k < 50; ++k)
    swarm.step();
  // It flies on from the state set, under its controller (still at the velocity level:
  // 0.15 s of its own time since its input).
  EXPECT_EQ(swarm.coupling().controller(1).level(), CommandLevel::kVelocity);
  EXPECT_NEAR((swarm.vehicle(1).state().position - request.position).norm(), 0.0, 0.05);
  EXPECT_NE(swarm.vehicle(1).state().position, request.position);
  // Reset while paused: back at its start and disarmed, still paused.
  swarm.vehicle(1).setPaused(true);
  swarm.reset(1);
  EXPECT_TRUE(swarm.vehicle(1).paused());
  for (int k = 0; k < 100; ++k)
    swarm.step();
  EXPECT_EQ(swarm.vehicle(1).state().position, setups[1].vehicle.initial_state.position);
  EXPECT_FALSE(swarm.coupling().controller(1).armed());
}

TEST(Swarm, RejectsABadSwarm)
{
  EXPECT_THROW(Swarm({}), std::invalid_argument);
  EXPECT_THROW(Swarm({ vehicleAt("a", Eigen::Vector3d::Zero()), vehicleAt("a", Eigen::Vector3d(1, 0, 0)) }),
               std::invalid_argument);
  std::vector<SwarmVehicleSetup> mass = { vehicleAt("a", Eigen::Vector3d::Zero()) };
  mass[0].vehicle.params.mass = -1.0;
  try
  {
    Swarm swarm(mass);
    ADD_FAILURE() << "a negative mass accepted";
  }
  catch (const std::invalid_argument& error)
  {
    EXPECT_NE(std::string(error.what()).find("vehicle a:"), std::string::npos) << error.what();
  }
  Swarm swarm({ vehicleAt("a", Eigen::Vector3d::Zero()) });
  Setpoint nan_setpoint;
  nan_setpoint.yaw = std::nan("");
  EXPECT_EQ(swarm.coupling().setPositionWithStatus(0, Setpoint()), SetpointStatus::kNoController);
  EXPECT_EQ(swarm.coupling().setPositionWithStatus(0, nan_setpoint), SetpointStatus::kRejected);
  EXPECT_EQ(swarm.coupling().setPositionWithStatus(1, Setpoint()), SetpointStatus::kRejected);
  EXPECT_STREQ(toString(SetpointStatus::kCrashed),
               "rejected: the vehicle has crashed into another one; reset it first");
}

}  // namespace
}  // namespace quadcopter_sim
