// The swarm: every vehicle steps exactly as a lone Vehicle; in-process controllers
// fly from their setpoints; contacts are counted and answered.
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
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
  ASSERT_EQ(swarm.coupling().setSetpoint(0, target), SetpointStatus::kAccepted);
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
  ASSERT_EQ(swarm.coupling().setSetpoint(0, target), SetpointStatus::kAccepted);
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
  EXPECT_EQ(swarm.coupling().setSetpoint(0, target), SetpointStatus::kRejected);
  EXPECT_EQ(swarm.coupling().setPosition(0, target).reason,
            "rejected: disarmed: arm before sending commands (arm_on_first_setpoint is off)");
  for (int k = 0; k < 500; ++k)
    swarm.step();
  EXPECT_EQ(swarm.vehicle(0).state().position, v.vehicle.initial_state.position);
  EXPECT_TRUE(swarm.coupling().arm(0).applied());
  EXPECT_EQ(swarm.coupling().setSetpoint(0, target), SetpointStatus::kAccepted);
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
  EXPECT_EQ(swarm.coupling().setSetpoint(0, Setpoint()), SetpointStatus::kNoController);
  EXPECT_EQ(swarm.coupling().setSetpoint(0, nan_setpoint), SetpointStatus::kRejected);
  EXPECT_EQ(swarm.coupling().setSetpoint(1, Setpoint()), SetpointStatus::kRejected);
  EXPECT_STREQ(toString(SetpointStatus::kCrashed),
               "rejected: the vehicle has crashed into another one; reset it first");
}

}  // namespace
}  // namespace quadcopter_sim
