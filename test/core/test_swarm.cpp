// The swarm: every vehicle steps exactly as a lone Simulator; in-process
// controllers fly from their setpoints; contacts are counted and answered.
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
  v.initial_state.position = position;
  return v;
}

/// Two vehicles 2 m apart on the x axis, flying at each other at 1 m/s, in free space.
std::vector<SwarmVehicleSetup> headOn(double mass_b = test::freeBody().mass)
{
  std::vector<SwarmVehicleSetup> vehicles = { vehicleAt("a", Eigen::Vector3d(-1, 0, 5)),
                                              vehicleAt("b", Eigen::Vector3d(1, 0, 5)) };
  for (SwarmVehicleSetup& v : vehicles)
    v.params = test::freeBody();
  vehicles[1].params.mass = mass_b;
  vehicles[0].initial_state.velocity = Eigen::Vector3d(1, 0, 0);
  vehicles[1].initial_state.velocity = Eigen::Vector3d(-1, 0, 0);
  return vehicles;
}

TEST(Swarm, EachVehicleStepsBitIdenticalToALoneSimulator)
{
  std::mt19937 rng(test::kSeed);
  std::vector<SwarmVehicleSetup> setups;
  for (int i = 0; i < 3; ++i)
  {
    SwarmVehicleSetup v = vehicleAt("uav" + std::to_string(i), Eigen::Vector3d(2.0 * i, 0, 0));
    v.params.mass = 0.4 + 0.1 * i;
    v.params.motor_time_constant = i == 2 ? 0.02 : 0.0;
    setups.push_back(v);
  }
  Swarm swarm(setups);
  std::vector<Simulator> lone;
  for (const SwarmVehicleSetup& v : setups)
  {
    lone.emplace_back(v.params, v.options);
    ASSERT_TRUE(lone.back().setState(v.initial_state));
    lone.back().setCommand(v.initial_command);
    lone.back().setTime(0.0);
  }
  // Commands a little above hover, each rotor on its own: they climb and tumble a bit.
  std::uniform_real_distribution<double> factor(1.04, 1.08);
  for (int k = 0; k < 3000; ++k)
  {
    if (k % 10 == 0)
      for (std::size_t i = 0; i < lone.size(); ++i)
      {
        const double hover = setups[i].params.hoverRotorSpeed();
        const Eigen::Vector4d command(hover * factor(rng), hover * factor(rng), hover * factor(rng),
                                      hover * factor(rng));
        EXPECT_EQ(swarm.setCommand(i, command), SwarmInputStatus::kAccepted);
        lone[i].setCommand(command);
      }
    swarm.step();
    for (Simulator& s : lone)
      s.step();
  }
  for (std::size_t i = 0; i < lone.size(); ++i)
  {
    const State& a = swarm.simulator(i).state();
    const State& b = lone[i].state();
    EXPECT_EQ(a.position, b.position) << swarm.name(i);  // exact: the same operations in the same order
    EXPECT_EQ(a.velocity, b.velocity);
    EXPECT_EQ(a.orientation.coeffs(), b.orientation.coeffs());
    EXPECT_EQ(a.body_rates, b.body_rates);
    EXPECT_EQ(a.rotor_speeds, b.rotor_speeds);
    EXPECT_EQ(swarm.simulator(i).time(), lone[i].time());
    EXPECT_GT(a.position.z(), 0.1);  // the commands flew them, so the comparison means something
  }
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
    EXPECT_EQ(swarm.simulator(i).state().position, setups[i].initial_state.position);
    EXPECT_TRUE(swarm.simulator(i).resting());
  }
  EXPECT_EQ(swarm.setCommand(0, Eigen::Vector4d::Constant(600)), SwarmInputStatus::kUnderControl);
  Setpoint target;
  target.position = Eigen::Vector3d(1, 1, 2);
  target.yaw = 0.5;
  ASSERT_EQ(swarm.setSetpoint(0, target), SwarmInputStatus::kAccepted);
  for (int k = 0; k < 10000; ++k)
    swarm.step();
  EXPECT_NEAR((swarm.simulator(0).state().position - target.position).norm(), 0.0, kSettledPosition);
  // The other vehicle never got a setpoint: still standing where it started.
  EXPECT_EQ(swarm.simulator(1).state().position, setups[1].initial_state.position);
}

TEST(Swarm, InProcessControllerEqualsTheControllerRunByHand)
{
  SwarmVehicleSetup v = vehicleAt("uav0", Eigen::Vector3d::Zero());
  v.controller_enabled = true;
  v.controller_period_steps = 10;
  Swarm swarm({ v });
  Simulator simulator(v.params, v.options);
  ASSERT_TRUE(simulator.setState(v.initial_state));
  Controller controller(v.params, v.gains);
  Setpoint target;
  target.position = Eigen::Vector3d(0.5, -0.5, 1.5);
  ASSERT_EQ(swarm.setSetpoint(0, target), SwarmInputStatus::kAccepted);
  for (int k = 0; k < 4000; ++k)
  {
    if (k % 10 == 0)
      simulator.setCommand(controller.compute(simulator.state(), target).rotor_speeds);
    simulator.step();
    swarm.step();
  }
  EXPECT_EQ(swarm.simulator(0).state().position, simulator.state().position);
  EXPECT_EQ(swarm.simulator(0).state().rotor_speeds, simulator.state().rotor_speeds);
  EXPECT_GT(simulator.state().position.z(), 1.0);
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
    steps_touching += swarm.contacts().size();
  }
  EXPECT_EQ(swarm.contactCount(), 1u);
  EXPECT_EQ(swarm.contactCount(0), 1u);
  EXPECT_EQ(swarm.contactCount(1), 1u);
  // Touching while |x_b - x_a| < 0.6 m, from t = 0.7 s to 1.3 s: 600 steps (+-1).
  EXPECT_NEAR(static_cast<double>(steps_touching), 600.0, 1.0);
  EXPECT_GT(swarm.simulator(0).state().position.x(), 0.9);  // passed through each other
  EXPECT_TRUE(swarm.contacts().empty());
}

TEST(Swarm, CrashStopsTheRotorsAndTheVehiclesFall)
{
  std::vector<SwarmVehicleSetup> setups = { vehicleAt("a", Eigen::Vector3d(0, 0, 3)),
                                            vehicleAt("b", Eigen::Vector3d(0.4, 0, 3)),
                                            vehicleAt("c", Eigen::Vector3d(5, 0, 3)) };
  const double hover = setups[0].params.hoverRotorSpeed();
  for (SwarmVehicleSetup& v : setups)
  {
    v.initial_command = Eigen::Vector4d::Constant(hover);
    v.initial_state.rotor_speeds = v.initial_command;
  }
  SwarmContactOptions contacts;
  contacts.enabled = true;
  contacts.response = ContactResponse::kCrash;
  Swarm swarm(setups, contacts);
  swarm.step();
  EXPECT_TRUE(swarm.crashed(0));
  EXPECT_TRUE(swarm.crashed(1));
  EXPECT_FALSE(swarm.crashed(2));
  EXPECT_EQ(swarm.crashCount(), 2u);
  EXPECT_EQ(swarm.setCommand(0, Eigen::Vector4d::Constant(hover)), SwarmInputStatus::kCrashed);
  for (int k = 0; k < 3000; ++k)
    swarm.step();
  EXPECT_EQ(swarm.simulator(0).state().rotor_speeds, Eigen::Vector4d::Zero());
  EXPECT_NEAR(swarm.simulator(0).state().position.z(), 0.0, test::kRoundOff);  // fell to the ground
  EXPECT_NEAR(swarm.simulator(1).state().position.z(), 0.0, test::kRoundOff);
  EXPECT_GT(swarm.simulator(2).state().position.z(), 2.9);  // the third one hovers on
  swarm.reset(0, swarm.simulator(0).time());
  EXPECT_FALSE(swarm.crashed(0));
  EXPECT_EQ(swarm.setCommand(0, Eigen::Vector4d::Constant(hover)), SwarmInputStatus::kAccepted);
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
    const double mass_a = swarm.simulator(0).parameters().mass;
    const Eigen::Vector3d momentum = mass_a * swarm.setup(0).initial_state.velocity +
                                     mass_b * swarm.setup(1).initial_state.velocity;
    for (int k = 0; k < 2000; ++k)
      swarm.step();
    const State& a = swarm.simulator(0).state();
    const State& b = swarm.simulator(1).state();
    EXPECT_EQ(swarm.contactCount(), 1u);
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
  std::vector<SwarmVehicleSetup> steps = { vehicleAt("a", Eigen::Vector3d::Zero()),
                                           vehicleAt("b", Eigen::Vector3d(1, 0, 0)) };
  steps[1].options.time_step = 2e-3;
  try
  {
    Swarm swarm(steps);
    ADD_FAILURE() << "different time steps accepted";
  }
  catch (const std::invalid_argument& error)
  {
    EXPECT_NE(std::string(error.what()).find("b: time step"), std::string::npos) << error.what();
  }
  std::vector<SwarmVehicleSetup> mass = { vehicleAt("a", Eigen::Vector3d::Zero()) };
  mass[0].params.mass = -1.0;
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
  EXPECT_EQ(swarm.setSetpoint(0, Setpoint()), SwarmInputStatus::kNoController);
  EXPECT_EQ(swarm.setSetpoint(0, nan_setpoint), SwarmInputStatus::kRejected);
  EXPECT_EQ(swarm.setCommand(1, Eigen::Vector4d::Zero()), SwarmInputStatus::kRejected);
  EXPECT_EQ(swarm.setCommand(0, Eigen::Vector4d(1, 2, -3, 4)), SwarmInputStatus::kRejected);
  EXPECT_STREQ(toString(SwarmInputStatus::kCrashed),
               "rejected: the vehicle has crashed into another one; reset it first");
}

}  // namespace
}  // namespace quadcopter_sim
