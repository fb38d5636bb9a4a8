// The simulator against analytic solutions: free fall, drag, spin-up, torque-free
// motion, integrator order, motor lag, ground contact, input rejection.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "quadcopter_sim/rotation.h"
#include "quadcopter_sim/simulator.h"
#include "test_util.h"

namespace quadcopter_sim
{
namespace
{
using test::kRoundOff;
using test::kSeed;

/// Error allowed against closed-form solutions integrated with RK4 at 1 kHz.
constexpr double kAnalyticTolerance = 1e-9;

SimulatorOptions withStep(double dt, IntegratorType integrator = IntegratorType::kRk4)
{
  SimulatorOptions options;
  options.time_step = dt;
  options.integrator = integrator;
  return options;
}

void run(Simulator* sim, double duration)
{
  const auto steps = static_cast<long>(std::llround(duration / sim->options().time_step));
  for (long i = 0; i < steps; ++i)
    sim->step();
}

State at(const Eigen::Vector3d& position)
{
  State s;
  s.position = position;
  return s;
}

TEST(Simulator, HoverHoldsItsPosition)
{
  Parameters p;
  p.ground_enabled = false;
  Simulator sim(p);
  State s = at(Eigen::Vector3d(1, 2, 1));
  s.rotor_speeds.setConstant(p.hoverRotorSpeed());
  ASSERT_TRUE(sim.setState(s));
  sim.setCommand(Eigen::Vector4d::Constant(p.hoverRotorSpeed()));
  run(&sim, 5.0);
  EXPECT_LT((sim.state().position - Eigen::Vector3d(1, 2, 1)).norm(), 1e-9);
  EXPECT_LT(sim.state().velocity.norm(), 1e-10);
  EXPECT_LT(sim.state().body_rates.norm(), kRoundOff);
  EXPECT_NEAR(sim.time(), 5.0, kRoundOff);
  EXPECT_EQ(sim.stepCount(), 5000u);
}

TEST(Simulator, FreeFallWithoutDrag)
{
  Parameters p;
  p.linear_drag.setZero();
  p.ground_enabled = false;
  Simulator sim(p);
  ASSERT_TRUE(sim.setState(at(Eigen::Vector3d(0, 0, 10))));
  for (int k = 1; k <= 20; ++k)
  {
    run(&sim, 0.1);
    const double t = 0.1 * k;
    ASSERT_NEAR(sim.state().position.z(), 10.0 - 0.5 * p.gravity * t * t, kAnalyticTolerance) << t;
    ASSERT_NEAR(sim.state().velocity.z(), -p.gravity * t, kAnalyticTolerance) << t;
    ASSERT_LT(sim.specificForce().norm(), kRoundOff);
  }
}

TEST(Simulator, FreeFallWithDragApproachesTerminalVelocity)
{
  // m dv/dt = -m g - A_z v: v(t) = -v_T (1 - e^(-t/T)), v_T = m g / A_z, T = m / A_z.
  Parameters p;
  p.ground_enabled = false;
  Simulator sim(p);
  ASSERT_TRUE(sim.setState(at(Eigen::Vector3d(0, 0, 10))));
  const double v_terminal = p.mass * p.gravity / p.linear_drag.z();
  const double T = p.mass / p.linear_drag.z();
  for (int k = 1; k <= 30; ++k)
  {
    run(&sim, 0.5);
    const double t = 0.5 * k;
    const double decay = std::exp(-t / T);
    ASSERT_NEAR(sim.state().velocity.z(), -v_terminal * (1 - decay), kAnalyticTolerance * v_terminal) << t;
    ASSERT_NEAR(sim.state().position.z(), 10.0 - v_terminal * t + v_terminal * T * (1 - decay),
                kAnalyticTolerance * 100)
        << t;
  }
  EXPECT_NEAR(sim.state().velocity.z(), -v_terminal, 0.01 * v_terminal);  // after 15 s = 8 T
  EXPECT_NEAR(v_terminal, 18.36, 0.01);
}

TEST(Simulator, PureYawSpinUp)
{
  // I_xx = I_yy, rotors 1,3 at one speed and 2,4 at another: only tau_psi acts, r(t) = tau_psi t / I_zz.
  Parameters p;
  p.ground_enabled = false;
  ASSERT_EQ(p.inertia.x(), p.inertia.y());
  Simulator sim(p);
  const double slow = 550.0, fast = 650.0;
  const Eigen::Vector4d w(slow, fast, slow, fast);
  State s = at(Eigen::Vector3d(0, 0, 5));
  s.rotor_speeds = w;
  ASSERT_TRUE(sim.setState(s));
  sim.setCommand(w);
  const double tau_psi = 2 * p.torque_coefficient * (fast * fast - slow * slow);
  run(&sim, 1.0);
  EXPECT_NEAR(sim.state().body_rates.z(), tau_psi * 1.0 / p.inertia.z(), kAnalyticTolerance);
  EXPECT_GT(sim.state().body_rates.z(), 0.0);
  EXPECT_LT(sim.state().body_rates.head<2>().norm(), kRoundOff);
  // The heading follows psi = tau t^2 / (2 I_zz).
  const double psi = eulerFromQuaternion(sim.state().orientation).z();
  ASSERT_LT(tau_psi / (2 * p.inertia.z()), M_PI);  // no wrap-around of psi
  EXPECT_NEAR(psi, tau_psi * 1.0 / (2 * p.inertia.z()), 1e-9);
}

TEST(Simulator, MotorLagYawReactionMatchesClosedForm)
{
  // Rotors 2 and 4 start from rest towards c with time constant tau: w = c (1 - e^(-t/tau)).
  // tau_psi = 2 b w^2 + 2 I_M dw/dt (eq. 6 and 8), so
  // I_zz r(t) = 2 b c^2 [t - 2 tau (1 - e) + tau/2 (1 - e^2)] + 2 I_M w(t), e = e^(-t/tau).
  Parameters p;
  p.ground_enabled = false;
  p.gravity = 0.0;
  p.motor_time_constant = 0.05;
  Simulator sim(p);
  const double c = 700.0;
  sim.setCommand(Eigen::Vector4d(0, c, 0, c));
  const double t = 0.3;
  run(&sim, t);
  const double tau = p.motor_time_constant, e = std::exp(-t / tau);
  const double w = c * (1 - e);
  EXPECT_NEAR(sim.state().rotor_speeds[1], w, 1e-9 * c);
  const double integral_w2 = c * c * (t - 2 * tau * (1 - e) + 0.5 * tau * (1 - e * e));
  const double r = (2 * p.torque_coefficient * integral_w2 + 2 * p.rotor_inertia * w) / p.inertia.z();
  EXPECT_NEAR(sim.state().body_rates.z(), r, 1e-8 * std::abs(r));
  EXPECT_GT(2 * p.rotor_inertia * w / p.inertia.z(), 1e-3 * r);  // the I_M term is visible at this tolerance
}

TEST(Simulator, MotorLagStepResponseNeverOvershoots)
{
  for (double tau : { 0.05, 1e-4 })  // also much shorter than the step
  {
    Parameters p;
    p.motor_time_constant = tau;
    Simulator sim(p);
    const double c = 800.0;
    sim.setCommand(Eigen::Vector4d::Constant(c));
    for (int i = 1; i <= 500; ++i)
    {
      sim.step();
      const double t = i * 1e-3;
      const double w = sim.state().rotor_speeds[0];
      ASSERT_LE(w, c) << tau;
      ASSERT_NEAR(w, c * (1 - std::exp(-t / tau)), 1e-9 * c) << tau << " " << t;
    }
    // And down again.
    sim.setCommand(Eigen::Vector4d::Zero());
    for (int i = 0; i < 500; ++i)
    {
      sim.step();
      ASSERT_GE(sim.state().rotor_speeds.minCoeff(), 0.0);
    }
  }
}

/// Kinetic energy of rotation and world-frame angular momentum of a free body.
double energy(const Parameters& p, const State& s)
{
  return 0.5 * s.body_rates.dot(p.inertia.cwiseProduct(s.body_rates));
}
Eigen::Vector3d momentum(const Parameters& p, const State& s)
{
  return s.orientation * p.inertia.cwiseProduct(s.body_rates);
}

TEST(Simulator, TorqueFreeTumblingConservesEnergyAndMomentum)
{
  Parameters p = test::freeBody();
  p.inertia = Eigen::Vector3d(3e-3, 5e-3, 7e-3);
  Simulator sim(p);
  std::mt19937 rng(kSeed);
  State s;
  s.orientation = test::randomQuaternion(&rng);
  s.body_rates = test::randomVector(&rng, 6.0);
  ASSERT_TRUE(sim.setState(s));
  const double e0 = energy(p, sim.state());
  const Eigen::Vector3d L0 = momentum(p, sim.state());
  for (int k = 0; k < 10; ++k)
  {
    run(&sim, 1.0);
    ASSERT_NEAR(energy(p, sim.state()), e0, 1e-9 * e0);
    ASSERT_LT((momentum(p, sim.state()) - L0).norm(), 1e-9 * L0.norm());
  }
}

TEST(Simulator, FlipThroughNinetyDegreesOfPitch)
{
  // Pure rotation about a principal axis is a torque-free solution: R(t) = Ry(q t).
  // Euler angles would be singular at theta = +-90 deg; the quaternion state is not.
  for (double rate : { 4.0, -4.0 })
  {
    Simulator sim(test::freeBody());
    State s;
    s.body_rates = Eigen::Vector3d(0, rate, 0);
    ASSERT_TRUE(sim.setState(s));
    for (int i = 1; i <= 1000; ++i)  // 1 s: through 90 deg and on to 229 deg
    {
      sim.step();
      ASSERT_TRUE(sim.state().isValid());
      const Eigen::Quaterniond expected(Eigen::AngleAxisd(rate * i * 1e-3, Eigen::Vector3d::UnitY()));
      ASSERT_LT(sim.state().orientation.angularDistance(expected), 1e-9) << i;
    }
    EXPECT_LT((sim.state().body_rates - Eigen::Vector3d(0, rate, 0)).norm(), kRoundOff);
    EXPECT_EQ(sim.numericalFailures(), 0u);
  }
}

/// A manoeuvre that exercises every term: asymmetric rotors, drag, tumbling.
State manoeuvre(double dt, IntegratorType integrator, double duration)
{
  Parameters p;
  p.ground_enabled = false;
  Simulator sim(p, withStep(dt, integrator));
  State s = at(Eigen::Vector3d(0, 0, 5));
  s.velocity = Eigen::Vector3d(1.0, -0.5, 0.3);
  s.body_rates = Eigen::Vector3d(2.0, -1.0, 3.0);
  s.rotor_speeds = Eigen::Vector4d(600, 640, 610, 630);
  sim.setState(s);
  sim.setCommand(s.rotor_speeds);
  run(&sim, duration);
  return sim.state();
}

double difference(const State& a, const State& b)
{
  return (a.position - b.position).norm() + (a.velocity - b.velocity).norm() +
         a.orientation.angularDistance(b.orientation) + (a.body_rates - b.body_rates).norm();
}

TEST(Simulator, Rk4IsFourthOrder)
{
  const State reference = manoeuvre(0.01 / 32, IntegratorType::kRk4, 1.0);
  const double e1 = difference(manoeuvre(0.01, IntegratorType::kRk4, 1.0), reference);
  const double e2 = difference(manoeuvre(0.005, IntegratorType::kRk4, 1.0), reference);
  EXPECT_GT(e1, 1e-10);  // the error is measurable above round-off
  EXPECT_NEAR(e1 / e2, 16.0, 3.0) << e1 << " " << e2;
}

TEST(Simulator, EulerIsFirstOrder)
{
  const State reference = manoeuvre(0.01 / 64, IntegratorType::kRk4, 1.0);
  const double e1 = difference(manoeuvre(0.002, IntegratorType::kEuler, 1.0), reference);
  const double e2 = difference(manoeuvre(0.001, IntegratorType::kEuler, 1.0), reference);
  EXPECT_NEAR(e1 / e2, 2.0, 0.3) << e1 << " " << e2;
}

TEST(Simulator, QuaternionStaysUnitOverAMillionSteps)
{
  Simulator sim(test::freeBody());
  std::mt19937 rng(kSeed + 7);
  State s;
  s.orientation = test::randomQuaternion(&rng);
  s.body_rates = test::randomVector(&rng, 10.0);
  ASSERT_TRUE(sim.setState(s));
  for (int i = 0; i < 1000000; ++i)
  {
    sim.step();
    if (i % 1000 == 0)
    {
      ASSERT_NEAR(sim.state().orientation.norm(), 1.0, kRoundOff) << i;
    }
  }
  EXPECT_NEAR(sim.state().orientation.norm(), 1.0, kRoundOff);
  EXPECT_TRUE(sim.state().isValid());
}

TEST(Ground, RestsWithoutSinkingJitterOrDrift)
{
  Parameters p;
  p.ground_height = 0.5;
  Simulator sim(p);
  EXPECT_EQ(sim.state().position.z(), 0.5);  // starts on the ground
  EXPECT_TRUE(sim.inContact());
  const double below_hover = 0.9 * p.hoverRotorSpeed();
  sim.setCommand(Eigen::Vector4d(below_hover, below_hover * 0.95, below_hover, below_hover * 1.05));  // yaw torque too
  for (int i = 0; i < 10000; ++i)
  {
    sim.step();
    ASSERT_EQ(sim.state().position, Eigen::Vector3d(0, 0, 0.5)) << i;
    ASSERT_EQ(sim.state().velocity, Eigen::Vector3d::Zero()) << i;
    ASSERT_EQ(sim.state().body_rates, Eigen::Vector3d::Zero()) << i;
  }
  EXPECT_TRUE(sim.resting());
  EXPECT_EQ(sim.linearAcceleration(), Eigen::Vector3d::Zero());
  EXPECT_LT((sim.specificForce() - Eigen::Vector3d(0, 0, p.gravity)).norm(), kRoundOff);
}

TEST(Ground, LiftsOffWhenThrustExceedsWeight)
{
  // Thrust 1.21 m g: a = 0.21 g upward, with drag v(t) = a T (1 - e^(-t/T)), T = m / A_z.
  Parameters p;
  Simulator sim(p);
  sim.setCommand(Eigen::Vector4d::Constant(1.1 * p.hoverRotorSpeed()));
  EXPECT_FALSE(sim.resting());
  run(&sim, 1.0);
  const double a = 0.21 * p.gravity, T = p.mass / p.linear_drag.z();
  EXPECT_NEAR(sim.state().velocity.z(), a * T * (1 - std::exp(-1.0 / T)), 1e-9);
  EXPECT_GT(sim.state().position.z(), 0.5);
  EXPECT_FALSE(sim.inContact());
}

TEST(Ground, LandsFromTwentyMetresPerSecondAndComesToRest)
{
  Parameters p;
  Simulator sim(p);
  State s = at(Eigen::Vector3d(1, -1, 0.3));
  s.velocity = Eigen::Vector3d(0.5, 0.0, -20.0);
  s.body_rates = Eigen::Vector3d(0.1, 0.2, 0.3);
  ASSERT_TRUE(sim.setState(s));
  bool touched = false;
  for (int i = 0; i < 2000; ++i)
  {
    sim.step();
    ASSERT_GE(sim.state().position.z(), p.ground_height) << i;  // never below the plane
    touched = touched || sim.inContact();
  }
  EXPECT_TRUE(touched);
  EXPECT_EQ(sim.state().position.z(), p.ground_height);
  EXPECT_EQ(sim.state().velocity, Eigen::Vector3d::Zero());
  EXPECT_EQ(sim.state().body_rates, Eigen::Vector3d::Zero());
  EXPECT_TRUE(sim.resting());
}

TEST(Ground, CanBeSwitchedOff)
{
  Parameters p;
  p.ground_enabled = false;
  Simulator sim(p);
  run(&sim, 1.0);
  EXPECT_LT(sim.state().position.z(), -1.0);
  EXPECT_FALSE(sim.inContact());
}

TEST(Input, NewCommandsAndDisturbancesTakeEffectAtTheNextStep)
{
  // With ideal motors the simulator keeps the rotors' wrench and the stage forces from
  // step to step; setCommand() and setDisturbance() must drop them. A simulator that
  // changes its inputs in flight must agree bit for bit with a fresh one started from
  // the same state with the new inputs, for both models.
  for (const DynamicsModel model : { DynamicsModel::kNewtonEuler, DynamicsModel::kEulerLagrange })
  {
    Parameters p;
    SimulatorOptions options;
    options.model = model;
    Simulator a(p, options);
    State s;
    s.position = Eigen::Vector3d(0.0, 0.0, 10.0);
    s.orientation = quaternionFromEuler(Eigen::Vector3d(0.1, -0.2, 0.3));
    s.body_rates = Eigen::Vector3d(0.2, -0.1, 0.05);
    ASSERT_TRUE(a.setState(s));
    const double hover = p.hoverRotorSpeed();
    a.setCommand(Eigen::Vector4d(hover + 5.0, hover, hover - 5.0, hover));
    for (int i = 0; i < 50; ++i)
      a.step();
    Disturbance d;
    d.wind_velocity = Eigen::Vector3d(2.0, -1.0, 0.0);
    d.force_world = Eigen::Vector3d(0.1, 0.0, -0.2);
    d.torque_body = Eigen::Vector3d(0.0, 1e-3, -2e-3);
    const Eigen::Vector4d command(hover, hover + 3.0, hover, hover - 3.0);
    EXPECT_EQ(a.setCommand(-command), CommandStatus::kRejected);  // rejected: changes nothing
    Simulator b(p, options);
    ASSERT_TRUE(b.setState(a.state()));
    for (Simulator* sim : { &a, &b })
    {
      sim->setCommand(command);
      ASSERT_TRUE(sim->setDisturbance(d));
    }
    for (int i = 0; i < 50; ++i)
    {
      a.step();
      b.step();
      if (i == 20)
      {
        d.wind_velocity.x() = -3.0;
        a.setDisturbance(d);
        b.setDisturbance(d);
      }
    }
    EXPECT_EQ(a.state().position, b.state().position) << toString(model);
    EXPECT_EQ(a.state().velocity, b.state().velocity) << toString(model);
    EXPECT_EQ(a.state().orientation.coeffs(), b.state().orientation.coeffs()) << toString(model);
    EXPECT_EQ(a.state().body_rates, b.state().body_rates) << toString(model);
  }
}

TEST(Input, CommandsAreRejectedOrClamped)
{
  Parameters p;
  Simulator sim(p);
  EXPECT_EQ(sim.setCommand(Eigen::Vector4d(500, 500, 500, 500)), CommandStatus::kAccepted);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector4d& bad : { Eigen::Vector4d(nan, 1, 1, 1), Eigen::Vector4d(1, inf, 1, 1),
                                      Eigen::Vector4d(1, 1, -inf, 1), Eigen::Vector4d(1, 1, 1, -0.1) })
  {
    EXPECT_EQ(sim.setCommand(bad), CommandStatus::kRejected);
    EXPECT_EQ(sim.command(), Eigen::Vector4d::Constant(500));
  }
  EXPECT_EQ(sim.setCommand(Eigen::Vector4d(1e300, 0, 500, 500)), CommandStatus::kClamped);
  EXPECT_EQ(sim.command(), Eigen::Vector4d(p.max_rotor_speed, 0, 500, 500));
}

TEST(Input, BadStatesAndDisturbancesAreRefused)
{
  Simulator sim { Parameters() };
  State s = at(Eigen::Vector3d(0, 0, 3));
  ASSERT_TRUE(sim.setState(s));
  State bad = s;
  bad.orientation.coeffs() << 0, 0, 0, 2;
  EXPECT_FALSE(sim.setState(bad));
  bad = s;
  bad.velocity.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(sim.setState(bad));
  EXPECT_EQ(sim.state().position.z(), 3.0);
  Disturbance d;
  d.torque_body.z() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(sim.setDisturbance(d));
  EXPECT_EQ(sim.disturbance().torque_body, Eigen::Vector3d::Zero());
}

TEST(Input, ANonFiniteStepKeepsTheLastFiniteState)
{
  Parameters p;
  p.ground_enabled = false;
  Simulator sim(p);
  ASSERT_TRUE(sim.setState(at(Eigen::Vector3d(0, 0, 2))));
  Disturbance d;
  d.force_world.x() = 1e308;  // finite, but the acceleration overflows
  ASSERT_TRUE(sim.setDisturbance(d));
  sim.step();
  EXPECT_EQ(sim.numericalFailures(), 1u);
  EXPECT_TRUE(sim.state().isValid());
  EXPECT_EQ(sim.state().position, Eigen::Vector3d(0, 0, 2));
}

}  // namespace
}  // namespace quadcopter_sim
