// Rotor faults in the dynamics (Simulator::setRotorFaults(), faults.h): off, stuck,
// efficiency and time_constant against eqs. (6)-(11) evaluated by hand and the exact
// solution of the motor lag, in both dynamics models and both integrators; and the
// no-fault path, which must stay bit-for-bit the nominal one.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/dynamics.h"
#include "quadcopter_sim/faults.h"
#include "quadcopter_sim/motor_model.h"
#include "quadcopter_sim/simulator.h"
#include "quadcopter_sim/vehicle.h"
#include "test_util.h"

namespace quadcopter_sim
{
namespace
{
const DynamicsModel kModels[] = { DynamicsModel::kNewtonEuler, DynamicsModel::kEulerLagrange };
const IntegratorType kIntegrators[] = { IntegratorType::kRk4, IntegratorType::kEuler };

std::string name(DynamicsModel model, IntegratorType integrator = IntegratorType::kRk4)
{
  return std::string(model == DynamicsModel::kNewtonEuler ? "newton_euler" : "euler_lagrange") +
         (integrator == IntegratorType::kRk4 ? " rk4" : " euler");
}

/// Table 1 parameters (the defaults) with a motor time constant `tau`.
Parameters table1(double tau = 0.0)
{
  Parameters p;
  p.motor_time_constant = tau;
  return p;
}

/// A simulator hovering 5 m above the ground: level, at rest, every rotor at the hover
/// speed and commanded it.
Simulator hovering(const Parameters& p, DynamicsModel model, IntegratorType integrator = IntegratorType::kRk4,
                   double time_step = 1e-3)
{
  SimulatorOptions options;
  options.time_step = time_step;
  options.model = model;
  options.integrator = integrator;
  Simulator sim(p, options);
  State s;
  s.position.z() = 5.0;
  s.rotor_speeds.setConstant(p.hoverRotorSpeed());
  EXPECT_TRUE(sim.setState(s));
  EXPECT_EQ(sim.setCommand(s.rotor_speeds), CommandStatus::kAccepted);
  return sim;
}

/// The accelerations of eqs. (6)-(11), by hand.
struct Accelerations
{
  Eigen::Vector3d linear;   ///< d^2 xi / dt^2, world [m/s^2]
  Eigen::Vector3d angular;  ///< d nu / dt, body [rad/s^2]
};

/// eqs. (6)-(8) with k_i = eta_i k, b_i = eta_i b for rotor speeds w and accelerations
/// w_dot, then eq. (10) with the drag of eq. (21) (no wind, no external force) and eq.
/// (11) at the state s (its attitude, velocity and body rates).
Accelerations byHand(const Parameters& p, const State& s, const Eigen::Vector4d& w, const Eigen::Vector4d& w_dot,
                     const Eigen::Vector4d& eta = Eigen::Vector4d::Ones())
{
  double f[4], tau_m[4];
  for (int i = 0; i < 4; ++i)
  {
    f[i] = eta[i] * p.thrust_coefficient * w[i] * w[i];                                  // eq. (6)
    tau_m[i] = eta[i] * p.torque_coefficient * w[i] * w[i] + p.rotor_inertia * w_dot[i];  // eq. (6)
  }
  const double thrust = f[0] + f[1] + f[2] + f[3];                                      // eq. (7)
  const Eigen::Vector3d tau(p.arm_length * (f[3] - f[1]), p.arm_length * (f[2] - f[0]),  // eq. (8); rotors 1, 3
                            -tau_m[0] + tau_m[1] - tau_m[2] + tau_m[3]);                 // spin about +z
  const Eigen::Matrix3d R = s.orientation.toRotationMatrix();
  Accelerations a;
  a.linear = -p.gravity * Eigen::Vector3d::UnitZ() + (thrust / p.mass) * R.col(2) -
             p.linear_drag.cwiseProduct(s.velocity) / p.mass;  // eqs. (10), (21)
  const double omega_gamma = w[0] - w[1] + w[2] - w[3];
  const Eigen::Vector3d& nu = s.body_rates;
  const Eigen::Vector3d I_nu = p.inertia.cwiseProduct(nu);
  a.angular = (-nu.cross(I_nu) - p.gyro_rotor_inertia * nu.cross(Eigen::Vector3d::UnitZ()) * omega_gamma + tau)
                  .cwiseQuotient(p.inertia);  // eq. (11)
  return a;
}

::testing::AssertionResult closeRelative(const Eigen::Vector3d& got, const Eigen::Vector3d& expected,
                                         double relative)
{
  const double error = (got - expected).norm();
  if (error <= relative * expected.norm())
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "got (" << got.transpose() << "), expected (" << expected.transpose()
                                       << "), relative error " << error / expected.norm();
}

::testing::AssertionResult same(const State& a, const State& b)
{
  if (a.position == b.position && a.velocity == b.velocity && a.orientation.coeffs() == b.orientation.coeffs() &&
      a.body_rates == b.body_rates && a.rotor_speeds == b.rotor_speeds)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "states differ: position (" << a.position.transpose() << ") vs ("
                                       << b.position.transpose() << "), rotor speeds (" << a.rotor_speeds.transpose()
                                       << ") vs (" << b.rotor_speeds.transpose() << ")";
}

RotorFaults off(int rotor)
{
  RotorFaults f;
  f.off[rotor] = true;
  return f;
}

TEST(RotorFaults, OffRotorAtHoverIdealMotorsIsEquations9To11WithItsSpeedZero)
{
  const Parameters p = table1();
  const double h = 1e-6;  // short, so that the increments of one step give the accelerations
  const double hover = p.hoverRotorSpeed();
  for (const DynamicsModel model : kModels)
  {
    for (int i = 0; i < 4; ++i)
    {
      SCOPED_TRACE(name(model) + ", rotor " + std::to_string(i + 1));
      Simulator sim = hovering(p, model, IntegratorType::kRk4, h);
      for (int k = 0; k < 10; ++k)
        sim.step();
      sim.setRotorFaults(off(i));
      EXPECT_EQ(sim.command(), Eigen::Vector4d::Constant(hover));  // the controller is not told
      Eigen::Vector4d w = Eigen::Vector4d::Constant(hover);
      w[i] = 0.0;
      const State s0 = sim.state();
      const Accelerations expected = byHand(p, s0, w, Eigen::Vector4d::Zero());
      EXPECT_TRUE(closeRelative(sim.linearAcceleration(), expected.linear, 1e-9));
      EXPECT_TRUE(closeRelative(sim.angularAcceleration(), expected.angular, 1e-9));

      // From two states: over one step at rest and level, with constant rotor speeds,
      // v(h) - v0 = a h + a_dot h^2 / 2 + O(h^3) with a_dot = -(A / m) a (R e_z does not
      // turn to first order at nu = 0), and nu(h) = nu_dot h + nu_ddot h^2 / 2 + O(h^3)
      // with nu_ddot = -I^-1 I_r (nu_dot x e_z) omega_Gamma (eq. (11) differentiated at nu = 0).
      sim.step();
      EXPECT_EQ(sim.state().rotor_speeds, w);  // at once with ideal motors
      const Eigen::Vector3d a = expected.linear;
      const Eigen::Vector3d dv = a * h - p.linear_drag.cwiseProduct(a) / p.mass * (0.5 * h * h);
      const double omega_gamma = w[0] - w[1] + w[2] - w[3];
      const Eigen::Vector3d nu_ddot =
          -(p.gyro_rotor_inertia * omega_gamma) * expected.angular.cross(Eigen::Vector3d::UnitZ()).cwiseQuotient(p.inertia);
      const Eigen::Vector3d dnu = expected.angular * h + nu_ddot * (0.5 * h * h);
      EXPECT_TRUE(closeRelative(sim.state().velocity - s0.velocity, dv, 1e-9));
      EXPECT_TRUE(closeRelative(sim.state().body_rates - s0.body_rates, dnu, 1e-9));
    }
  }
}

TEST(RotorFaults, OffRotorDecaysThroughTheMotorLagAndActsWithItsDecayedSpeed)
{
  const double tau = 0.02, h = 1e-3;
  const Parameters p = table1(tau);
  const double hover = p.hoverRotorSpeed();
  const int n = 50;
  for (const DynamicsModel model : kModels)
  {
    for (int i = 0; i < 4; ++i)
    {
      SCOPED_TRACE(name(model) + ", rotor " + std::to_string(i + 1));
      Simulator sim = hovering(p, model, IntegratorType::kRk4, h);
      for (int k = 0; k < 10; ++k)
        sim.step();
      sim.setRotorFaults(off(i));
      for (int k = 0; k < n; ++k)
        sim.step();
      const State& s = sim.state();
      EXPECT_NEAR(s.rotor_speeds[i], hover * std::exp(-n * h / tau), 1e-12 * hover * std::exp(-n * h / tau));
      for (int j = 0; j < 4; ++j)
      {
        if (j != i)
        {
          EXPECT_EQ(s.rotor_speeds[j], hover);  // commanded what they turn at: no change
        }
      }
      EXPECT_GT(s.body_rates.norm(), 1e-3);      // the fault has turned the body
      // The accelerations at the decayed speed, with dw_i/dt = -w_i / tau in I_M dw/dt.
      Eigen::Vector4d w_dot = Eigen::Vector4d::Zero();
      w_dot[i] = -s.rotor_speeds[i] / tau;
      const Accelerations expected = byHand(p, s, s.rotor_speeds, w_dot);
      EXPECT_TRUE(closeRelative(sim.linearAcceleration(), expected.linear, 1e-9));
      EXPECT_TRUE(closeRelative(sim.angularAcceleration(), expected.angular, 1e-9));
    }
  }
}

TEST(RotorFaults, EfficiencyScalesThatRotorsThrustAndDragCoefficients)
{
  const Parameters p = table1();
  const double w = 500.0;
  for (int i = 0; i < 4; ++i)
  {
    SCOPED_TRACE("rotor " + std::to_string(i + 1));
    Eigen::Vector4d speeds = Eigen::Vector4d::Zero();
    speeds[i] = w;
    Eigen::Vector4d eta = Eigen::Vector4d::Ones();
    eta[i] = 0.7;
    const RotorWrench wrench = rotorWrench(p, speeds, Eigen::Vector4d::Zero(), eta);
    const RotorWrench nominal = rotorWrench(p, speeds, Eigen::Vector4d::Zero());
    EXPECT_DOUBLE_EQ(wrench.thrust, 0.7 * p.thrust_coefficient * w * w);
    const double spin = (i == 0 || i == 2) ? -1.0 : 1.0;  // reaction of rotors 1, 3 (about +z) is -z
    EXPECT_DOUBLE_EQ(wrench.torque.z(), spin * 0.7 * p.torque_coefficient * w * w);
    EXPECT_DOUBLE_EQ(wrench.torque.x(), 0.7 * nominal.torque.x());
    EXPECT_DOUBLE_EQ(wrench.torque.y(), 0.7 * nominal.torque.y());
    EXPECT_EQ(wrench.net_spin, nominal.net_spin);  // the motor still spins at w
  }
  // Every eta_i = 1: the same doubles as the nominal wrench; I_M dw/dt unscaled.
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> speed(0.0, p.max_rotor_speed), acceleration(-1e4, 1e4);
  for (int k = 0; k < 100; ++k)
  {
    const Eigen::Vector4d s(speed(rng), speed(rng), speed(rng), speed(rng));
    const Eigen::Vector4d a(acceleration(rng), acceleration(rng), acceleration(rng), acceleration(rng));
    const RotorWrench one = rotorWrench(p, s, a, Eigen::Vector4d::Ones());
    const RotorWrench nominal = rotorWrench(p, s, a);
    EXPECT_EQ(one.thrust, nominal.thrust);
    EXPECT_EQ(one.torque, nominal.torque);
    EXPECT_EQ(one.net_spin, nominal.net_spin);
    const RotorWrench none = rotorWrench(p, s, a, Eigen::Vector4d::Zero());
    EXPECT_EQ(none.thrust, 0.0);
    EXPECT_DOUBLE_EQ(none.torque.z(), p.rotor_inertia * (-a[0] + a[1] - a[2] + a[3]));
  }

  // In the simulator, at hover, for both models.
  for (const DynamicsModel model : kModels)
  {
    for (int i = 0; i < 4; ++i)
    {
      SCOPED_TRACE(name(model) + ", rotor " + std::to_string(i + 1));
      Simulator sim = hovering(p, model);
      RotorFaults f;
      f.efficiency[i] = 0.7;
      sim.setRotorFaults(f);
      Eigen::Vector4d eta = Eigen::Vector4d::Ones();
      eta[i] = 0.7;
      for (int k = 0; k < 20; ++k)
      {
        const State& s = sim.state();
        const Accelerations expected = byHand(p, s, s.rotor_speeds, Eigen::Vector4d::Zero(), eta);
        ASSERT_TRUE(closeRelative(sim.linearAcceleration(), expected.linear, 1e-9)) << "step " << k;
        ASSERT_TRUE(closeRelative(sim.angularAcceleration(), expected.angular, 1e-9)) << "step " << k;
        sim.step();
      }
    }
  }
}

TEST(RotorFaults, EfficiencyThroughTheVehiclesInjectFault)
{
  VehicleConfig c;
  c.options.time_step = 1e-3;
  c.initial_state.position.z() = 5.0;
  c.initial_state.rotor_speeds.setConstant(c.params.hoverRotorSpeed());
  Vehicle v(c);
  for (int k = 0; k < 5; ++k)
    v.step();
  Fault fault;
  ASSERT_TRUE(makeFault("rotor/2", "efficiency", { 0.7 }, 0.0, faultLimits(c), &fault).applied());
  ASSERT_TRUE(v.injectFault(fault).applied());
  const Eigen::Vector4d eta(1.0, 0.7, 1.0, 1.0);
  for (int k = 0; k < 20; ++k)
  {
    v.step();
    const State& s = v.state();
    const Accelerations expected = byHand(c.params, s, s.rotor_speeds, Eigen::Vector4d::Zero(), eta);
    ASSERT_TRUE(closeRelative(v.simulator().linearAcceleration(), expected.linear, 1e-9)) << "step " << k;
    ASSERT_TRUE(closeRelative(v.simulator().angularAcceleration(), expected.angular, 1e-9)) << "step " << k;
  }
  EXPECT_GT(v.state().body_rates.norm(), 1e-3);  // rotor 2 (-y) weaker: it rolls
  // The wrench exactly: 0.7 k w^2 and 0.7 b w^2 for rotor 2.
  const double w = v.state().rotor_speeds[1];
  Eigen::Vector4d only2 = Eigen::Vector4d::Zero();
  only2[1] = w;
  const RotorWrench wrench = rotorWrench(c.params, only2, Eigen::Vector4d::Zero(), eta);
  EXPECT_DOUBLE_EQ(wrench.thrust, 0.7 * c.params.thrust_coefficient * w * w);
  EXPECT_DOUBLE_EQ(wrench.torque.z(), 0.7 * c.params.torque_coefficient * w * w);
}

TEST(RotorFaults, StuckRotorHoldsItsSpeedUnderAnyCommand)
{
  std::mt19937 rng(test::kSeed);
  for (const double tau : { 0.0, 0.02 })
  {
    const Parameters p = table1(tau);
    const MotorModel motor(tau, p.max_rotor_speed, 1e-3);
    std::uniform_real_distribution<double> command(0.0, 1.2 * p.max_rotor_speed);  // some clamped
    for (const DynamicsModel model : kModels)
    {
      for (const IntegratorType integrator : kIntegrators)
      {
        SCOPED_TRACE(name(model, integrator) + ", tau " + std::to_string(tau));
        Simulator sim = hovering(p, model, integrator);
        RotorFaults f;
        f.stuck[2] = true;
        f.stuck_speed[2] = 400.0;
        sim.setRotorFaults(f);
        EXPECT_EQ(sim.state().rotor_speeds[2], 400.0);  // at once
        for (int k = 0; k < 200; ++k)
        {
          const Eigen::Vector4d before = sim.state().rotor_speeds;
          const Eigen::Vector4d c(command(rng), command(rng), command(rng), command(rng));
          sim.setCommand(c);
          EXPECT_EQ(sim.command(), motor.saturate(c));  // what was commanded
          sim.step();
          ASSERT_EQ(sim.state().rotor_speeds[2], 400.0) << "step " << k;
          const Eigen::Vector4d others = motor.speedAt(2, before, sim.command());
          for (int j : { 0, 1, 3 })
            ASSERT_EQ(sim.state().rotor_speeds[j], others[j]) << "rotor " << j + 1 << ", step " << k;
        }
        // setState: the stuck speed wins.
        State s = sim.state();
        s.rotor_speeds.setConstant(100.0);
        ASSERT_TRUE(sim.setState(s));
        EXPECT_EQ(sim.state().rotor_speeds, Eigen::Vector4d(100.0, 100.0, 400.0, 100.0));
        // Released: it goes on from its stuck speed through the motor model.
        sim.setRotorFaults(RotorFaults());
        sim.setCommand(Eigen::Vector4d::Constant(300.0));
        sim.step();
        EXPECT_EQ(sim.state().rotor_speeds[2], motor.speedAt(2, Eigen::Vector4d::Constant(400.0),
                                                             Eigen::Vector4d::Constant(300.0))[2]);
      }
    }
  }
}

TEST(RotorFaults, TimeConstantFaultIsThatRotorsLag)
{
  const double h = 1e-3;
  const int n = 40;
  for (const DynamicsModel model : kModels)
  {
    SCOPED_TRACE(name(model));
    {
      // The vehicle lags with 0.02 s; rotor 2 gets 0.05 s, rotor 1 becomes ideal.
      const Parameters p = table1(0.02);
      Simulator sim = hovering(p, model);
      const double w0 = p.hoverRotorSpeed(), c = w0 + 50.0;
      RotorFaults f;
      f.time_constant[1] = 0.05;
      f.time_constant[0] = 0.0;
      sim.setRotorFaults(f);
      sim.setCommand(Eigen::Vector4d::Constant(c));
      for (int k = 0; k < n; ++k)
      {
        sim.step();
        ASSERT_EQ(sim.state().rotor_speeds[0], c) << "step " << k;  // ideal: the command at once
      }
      const Eigen::Vector4d& w = sim.state().rotor_speeds;
      EXPECT_NEAR(w[1], c + (w0 - c) * std::exp(-n * h / 0.05), 1e-12 * c);
      EXPECT_NEAR(w[2], c + (w0 - c) * std::exp(-n * h / 0.02), 1e-12 * c);
      EXPECT_NEAR(w[3], c + (w0 - c) * std::exp(-n * h / 0.02), 1e-12 * c);
      // The accelerations at these speeds, with each rotor's own dw/dt.
      const Eigen::Vector4d w_dot(0.0, (c - w[1]) / 0.05, (c - w[2]) / 0.02, (c - w[3]) / 0.02);
      const Accelerations expected = byHand(p, sim.state(), w, w_dot);
      EXPECT_TRUE(closeRelative(sim.linearAcceleration(), expected.linear, 1e-9));
      EXPECT_TRUE(closeRelative(sim.angularAcceleration(), expected.angular, 1e-9));
    }
    {
      // Ideal motors; rotor 4 gets a lag of 0.03 s.
      const Parameters p = table1(0.0);
      Simulator sim = hovering(p, model);
      const double w0 = p.hoverRotorSpeed(), c = w0 - 30.0;
      RotorFaults f;
      f.time_constant[3] = 0.03;
      sim.setRotorFaults(f);
      sim.setCommand(Eigen::Vector4d::Constant(c));
      for (int k = 0; k < n; ++k)
        sim.step();
      const Eigen::Vector4d& w = sim.state().rotor_speeds;
      EXPECT_EQ(w.head<3>(), Eigen::Vector3d::Constant(c));
      EXPECT_NEAR(w[3], c + (w0 - c) * std::exp(-n * h / 0.03), 1e-12 * c);
    }
  }
}

TEST(RotorFaults, NoFaultAndClearedFaultsStepBitIdentically)
{
  for (const double tau : { 0.0, 0.02 })
  {
    const Parameters p = table1(tau);
    for (const DynamicsModel model : kModels)
    {
      for (const IntegratorType integrator : kIntegrators)
      {
        SCOPED_TRACE(name(model, integrator) + ", tau " + std::to_string(tau));
        Simulator never = hovering(p, model, integrator);
        Simulator given_none = hovering(p, model, integrator);
        given_none.setRotorFaults(RotorFaults());
        Simulator set_and_cleared = hovering(p, model, integrator);
        RotorFaults f = off(1);
        f.efficiency[3] = 0.5;
        set_and_cleared.setRotorFaults(f);
        set_and_cleared.setRotorFaults(RotorFaults());
        // Faults that change nothing (each rotor's time constant the vehicle's, eta 1)
        // take the faulted path: it gives the same doubles.
        Simulator neutral = hovering(p, model, integrator);
        RotorFaults same_tau;
        same_tau.time_constant = { { tau, tau, tau, tau } };
        neutral.setRotorFaults(same_tau);
        ASSERT_TRUE(neutral.rotorFaults().any());
        std::mt19937 rng(test::kSeed);
        std::uniform_real_distribution<double> u(-20.0, 20.0);
        const double hover = p.hoverRotorSpeed();
        for (int k = 0; k < 600; ++k)
        {
          if (k % 50 == 0)
          {
            const Eigen::Vector4d c(hover + u(rng), hover + u(rng), hover + u(rng), hover + u(rng));
            for (Simulator* s : { &never, &given_none, &set_and_cleared, &neutral })
              s->setCommand(c);
          }
          for (Simulator* s : { &never, &given_none, &set_and_cleared, &neutral })
            s->step();
          ASSERT_TRUE(same(given_none.state(), never.state())) << "step " << k;
          ASSERT_TRUE(same(set_and_cleared.state(), never.state())) << "step " << k;
          ASSERT_TRUE(same(neutral.state(), never.state())) << "step " << k;
        }
        EXPECT_EQ(never.linearAcceleration(), neutral.linearAcceleration());
        EXPECT_EQ(never.angularAcceleration(), neutral.angularAcceleration());

        // Cleared after faulted steps: back on the nominal path exactly (as a simulator
        // never given faults, started from the state the fault left).
        Simulator faulted = hovering(p, model, integrator);
        faulted.setRotorFaults(f);
        for (int k = 0; k < 30; ++k)
          faulted.step();
        faulted.setRotorFaults(RotorFaults());
        // setState() normalises the quaternion again (which may change its last bits):
        // both take the state through it.
        ASSERT_TRUE(faulted.setState(faulted.state()));
        Simulator fresh = hovering(p, model, integrator);
        ASSERT_TRUE(fresh.setState(faulted.state()));
        for (int k = 0; k < 300; ++k)
        {
          faulted.step();
          fresh.step();
          ASSERT_TRUE(same(faulted.state(), fresh.state())) << "step " << k;
        }
      }
    }
  }
}

TEST(RotorFaults, OffRotorOnTheGroundCannotLift)
{
  // resting() uses the faulted thrust: three rotors at 1.3 times the hover thrust each
  // cannot lift (3 x 1.3 / 4 < 1), all four can.
  const Parameters p = table1();
  SimulatorOptions options;
  Simulator sim(p, options);
  const double w = std::sqrt(1.3) * p.hoverRotorSpeed();
  sim.setCommand(Eigen::Vector4d::Constant(w));
  sim.setRotorFaults(off(0));
  EXPECT_TRUE(sim.resting());
  for (int k = 0; k < 100; ++k)
    sim.step();
  EXPECT_EQ(sim.state().position.z(), p.ground_height);
  sim.setRotorFaults(RotorFaults());
  EXPECT_FALSE(sim.resting());
  sim.step();
  EXPECT_GT(sim.state().position.z(), p.ground_height);
}

}  // namespace
}  // namespace quadcopter_sim
