// Forces and torques of eqs. (6)-(8), accelerations of eqs. (10), (11), (21).
#include <cmath>

#include <gtest/gtest.h>

#include "quadcopter_sim/dynamics.h"
#include "quadcopter_sim/newton_euler.h"
#include "quadcopter_sim/simulator.h"
#include "test_util.h"

namespace quadcopter_sim
{
namespace
{
using test::kRoundOff;

const Eigen::Vector4d kNoAcceleration = Eigen::Vector4d::Zero();

TEST(Dynamics, HoverHasNoAcceleration)
{
  Parameters p;
  p.ground_enabled = false;
  Simulator sim(p);
  State s;
  s.position.z() = 1.0;
  s.rotor_speeds.setConstant(p.hoverRotorSpeed());
  ASSERT_TRUE(sim.setState(s));
  ASSERT_EQ(sim.setCommand(Eigen::Vector4d::Constant(p.hoverRotorSpeed())), CommandStatus::kAccepted);
  EXPECT_LT(sim.linearAcceleration().norm(), kRoundOff);
  EXPECT_LT(sim.angularAcceleration().norm(), kRoundOff);
  EXPECT_LT((sim.specificForce() - Eigen::Vector3d(0, 0, p.gravity)).norm(), kRoundOff);
}

TEST(Dynamics, ThrustIsEquation7)
{
  const Parameters p;
  const Eigen::Vector4d w(100, 200, 300, 400);
  const RotorWrench wrench = rotorWrench(p, w, kNoAcceleration);
  EXPECT_NEAR(wrench.thrust, p.thrust_coefficient * (1e4 + 4e4 + 9e4 + 16e4), kRoundOff);
  EXPECT_DOUBLE_EQ(wrench.net_spin, 100 - 200 + 300 - 400);
}

TEST(Dynamics, EachRotorTorqueHasTheSignOfEquation8)
{
  const Parameters p;
  const double l = p.arm_length, k = p.thrust_coefficient, b = p.torque_coefficient;
  const double base = 500.0, more = 520.0;
  const double delta_f = more * more - base * base;  // difference of w^2
  // Rotor 4 (on +y) faster than rotor 2 (on -y): positive roll.
  RotorWrench w = rotorWrench(p, Eigen::Vector4d(base, base, base, more), kNoAcceleration);
  EXPECT_NEAR(w.torque.x(), l * k * delta_f, kRoundOff);
  EXPECT_GT(w.torque.x(), 0.0);
  EXPECT_NEAR(w.torque.y(), 0.0, kRoundOff);
  // Rotor 3 (on -x) faster than rotor 1 (on +x): positive pitch (nose down in FLU).
  w = rotorWrench(p, Eigen::Vector4d(base, base, more, base), kNoAcceleration);
  EXPECT_NEAR(w.torque.y(), l * k * delta_f, kRoundOff);
  EXPECT_GT(w.torque.y(), 0.0);
  EXPECT_NEAR(w.torque.x(), 0.0, kRoundOff);
  // Rotors 2 and 4 spin about -z; their reaction turns the body about +z.
  w = rotorWrench(p, Eigen::Vector4d(base, more, base, more), kNoAcceleration);
  EXPECT_NEAR(w.torque.z(), 2 * b * delta_f, kRoundOff);
  EXPECT_GT(w.torque.z(), 0.0);
  EXPECT_NEAR(w.torque.x(), 0.0, kRoundOff);
  EXPECT_NEAR(w.torque.y(), 0.0, kRoundOff);
  // Rotors 1 and 3 spin about +z: negative yaw.
  w = rotorWrench(p, Eigen::Vector4d(more, base, more, base), kNoAcceleration);
  EXPECT_NEAR(w.torque.z(), -2 * b * delta_f, kRoundOff);
  // Equal speeds: thrust only.
  w = rotorWrench(p, Eigen::Vector4d::Constant(base), kNoAcceleration);
  EXPECT_LT(w.torque.norm(), kRoundOff);
}

TEST(Dynamics, RotorAccelerationReactsOnYaw)
{
  // I_M dw/dt of eq. (6): speeding up rotors 2 and 4 (spinning about -z) pushes the body about +z.
  const Parameters p;
  const Eigen::Vector4d w = Eigen::Vector4d::Constant(400.0);
  const RotorWrench wrench = rotorWrench(p, w, Eigen::Vector4d(0.0, 1000.0, 0.0, 1000.0));
  EXPECT_NEAR(wrench.torque.z(), 2 * p.rotor_inertia * 1000.0, kRoundOff);
  const RotorWrench all = rotorWrench(p, w, Eigen::Vector4d::Constant(1000.0));
  EXPECT_NEAR(all.torque.z(), 0.0, kRoundOff);  // the reactions cancel
}

TEST(Dynamics, GyroscopicCouplingOfARollingBody)
{
  // eq. (11) for nu = (p, 0, 0) and no rotor torque: I_yy dq/dt = -I_r (nu x e_z)_y w_Gamma = I_r p w_Gamma.
  const Parameters prm;
  const double roll_rate = 2.0;
  RotorWrench wrench;
  wrench.net_spin = 150.0;
  const Eigen::Vector3d a =
      bodyAngularAcceleration(prm, Eigen::Vector3d(roll_rate, 0, 0), wrench, Eigen::Vector3d::Zero());
  EXPECT_NEAR(a.y(), prm.gyro_rotor_inertia * roll_rate * 150.0 / prm.inertia.y(), kRoundOff);
  EXPECT_GT(a.y(), 0.0);
  EXPECT_NEAR(a.x(), 0.0, kRoundOff);
  EXPECT_NEAR(a.z(), 0.0, kRoundOff);
  // Pitching body: dp/dt = -I_r q w_Gamma / I_xx.
  const Eigen::Vector3d b =
      bodyAngularAcceleration(prm, Eigen::Vector3d(0, roll_rate, 0), wrench, Eigen::Vector3d::Zero());
  EXPECT_NEAR(b.x(), -prm.gyro_rotor_inertia * roll_rate * 150.0 / prm.inertia.x(), kRoundOff);
  // No net spin, no coupling: a body of equal I_xx, I_yy rolling stays rolling.
  wrench.net_spin = 0.0;
  EXPECT_LT(bodyAngularAcceleration(prm, Eigen::Vector3d(roll_rate, 0, 0), wrench, Eigen::Vector3d::Zero()).norm(),
            kRoundOff);
}

TEST(Dynamics, EulerCouplingOfAnAsymmetricBody)
{
  // eq. (11) without rotors: I dnu/dt = -nu x (I nu); e.g. dp/dt = (I_yy - I_zz) q r / I_xx.
  const Parameters prm;
  const Eigen::Vector3d nu(0.5, -1.5, 2.5);
  const Eigen::Vector3d a = bodyAngularAcceleration(prm, nu, RotorWrench(), Eigen::Vector3d::Zero());
  const Eigen::Vector3d& I = prm.inertia;
  EXPECT_NEAR(a.x(), (I.y() - I.z()) * nu.y() * nu.z() / I.x(), kRoundOff);
  EXPECT_NEAR(a.y(), (I.z() - I.x()) * nu.z() * nu.x() / I.y(), kRoundOff);
  EXPECT_NEAR(a.z(), (I.x() - I.y()) * nu.x() * nu.y() / I.z(), kRoundOff);
}

TEST(Dynamics, DragActsOnAirRelativeVelocity)
{
  // eq. (21): -A v / m; with wind w the drag acts on v - w.
  const Parameters p;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d v(3.0, -2.0, 1.0);
  const Eigen::Vector3d a = linearAcceleration(p, up, v, 0.0, Disturbance());
  EXPECT_NEAR(a.x(), -p.linear_drag.x() * 3.0 / p.mass, kRoundOff);
  EXPECT_NEAR(a.y(), p.linear_drag.y() * 2.0 / p.mass, kRoundOff);
  EXPECT_NEAR(a.z(), -p.gravity - p.linear_drag.z() * 1.0 / p.mass, kRoundOff);
  Disturbance wind;
  wind.wind_velocity = v;
  const Eigen::Vector3d still = linearAcceleration(p, up, v, 0.0, wind);
  EXPECT_NEAR((still - Eigen::Vector3d(0, 0, -p.gravity)).norm(), 0.0, kRoundOff);
  Disturbance push;
  push.force_world = Eigen::Vector3d(0.468, 0, 0);
  EXPECT_NEAR(linearAcceleration(p, up, Eigen::Vector3d::Zero(), 0.0, push).x(), 1.0, kRoundOff);
}

TEST(Dynamics, ThrustPointsAlongTheBodyZAxis)
{
  // eq. (10): a tilted thrust accelerates sideways; roll +phi tilts body z towards -y.
  Parameters p;
  p.linear_drag.setZero();
  const double phi = 0.3;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()));
  const double thrust = 10.0;
  const Eigen::Vector3d a =
      linearAcceleration(p, q * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero(), thrust, Disturbance());
  EXPECT_NEAR(a.x(), 0.0, kRoundOff);
  EXPECT_NEAR(a.y(), -thrust * std::sin(phi) / p.mass, kRoundOff);
  EXPECT_NEAR(a.z(), thrust * std::cos(phi) / p.mass - p.gravity, kRoundOff);
}

TEST(Dynamics, SpecificForce)
{
  const Parameters p;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  // Free fall reads zero.
  EXPECT_LT(specificForce(p, q, Eigen::Vector3d(0, 0, -p.gravity)).norm(), kRoundOff);
  // At rest: g along the world's up axis, seen in the body frame.
  const Eigen::Vector3d rest = specificForce(p, q, Eigen::Vector3d::Zero());
  EXPECT_LT((rest - q.conjugate() * Eigen::Vector3d(0, 0, p.gravity)).norm(), kRoundOff);
  EXPECT_NEAR(rest.norm(), p.gravity, kRoundOff);
}

TEST(Dynamics, NewtonEulerWrittenOutRk4IsRk4OnTheStateVector)
{
  // NewtonEulerModel::rk4Step() is RK4 written out without the position's stage values
  // (the position enters no force). It must be classical RK4 on x = pack() with
  // derivative(): compared here to round-off, with three different stage wrenches (as
  // with motor lag), wind, external force and torque, an unequal inertia, and resting.
  std::mt19937 rng(test::kSeed);
  Parameters p;
  p.inertia = Eigen::Vector3d(4.0e-3, 5.5e-3, 9.0e-3);
  const double h = 2e-3;
  for (int i = 0; i < 200; ++i)
  {
    Disturbance d;
    d.wind_velocity = test::randomVector(&rng, 5.0);
    d.force_world = test::randomVector(&rng, 1.0);
    d.torque_body = test::randomVector(&rng, 0.01);
    State s;
    s.position = test::randomVector(&rng, 10.0);
    s.velocity = test::randomVector(&rng, 5.0);
    s.orientation = test::randomQuaternion(&rng);
    s.body_rates = test::randomVector(&rng, 3.0);
    const bool resting = i % 10 == 0;
    if (resting)
    {
      s.velocity.setZero();
      s.body_rates.setZero();
    }
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    RotorWrench w[3];
    for (RotorWrench& wrench : w)
    {
      const Eigen::Vector4d speeds(600.0 + 100.0 * unit(rng), 600.0 + 100.0 * unit(rng), 600.0 + 100.0 * unit(rng),
                                   600.0 + 100.0 * unit(rng));
      const Eigen::Vector4d accelerations(1e3 * unit(rng), 1e3 * unit(rng), 1e3 * unit(rng), 1e3 * unit(rng));
      wrench = rotorWrench(p, speeds, accelerations);
    }
    const NewtonEulerModel model { p, d };
    using Vector = NewtonEulerModel::Vector;
    const Vector x0 = NewtonEulerModel::pack(s);
    const Vector k1 = model.derivative(x0, w[0], resting);
    const Vector k2 = model.derivative(x0 + (0.5 * h) * k1, w[1], resting);
    const Vector k3 = model.derivative(x0 + (0.5 * h) * k2, w[1], resting);
    const Vector k4 = model.derivative(x0 + h * k3, w[2], resting);
    const Vector expected = x0 + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);

    State next = s;
    model.rk4Step(s, h, model.forces(w[0]), model.forces(w[1]), model.forces(w[2]), resting, &next);
    const Vector got = NewtonEulerModel::pack(next);
    ASSERT_LT((got - expected).cwiseAbs().maxCoeff(), kRoundOff * (1.0 + expected.cwiseAbs().maxCoeff())) << i;
    if (resting)
    {
      EXPECT_EQ(next.velocity, Eigen::Vector3d::Zero());
      EXPECT_EQ(next.body_rates, Eigen::Vector3d::Zero());
      EXPECT_EQ(next.position, s.position);
    }
  }
}

TEST(Dynamics, NewtonEulerForcesWithCachedCoefficientsAreTheSame)
{
  // The simulator keeps NewtonEulerModel::Coefficients; forces() without them makes
  // them on the spot. The results must be identical.
  Parameters p;
  p.inertia = Eigen::Vector3d(4.0e-3, 5.5e-3, 9.0e-3);
  Disturbance d;
  d.wind_velocity = Eigen::Vector3d(1.0, -2.0, 0.5);
  d.force_world = Eigen::Vector3d(0.1, 0.2, -0.3);
  d.torque_body = Eigen::Vector3d(1e-3, -2e-3, 3e-3);
  const NewtonEulerModel::Coefficients coefficients(p);
  const NewtonEulerModel plain { p, d };
  const NewtonEulerModel cached { p, d, &coefficients };
  const RotorWrench w = rotorWrench(p, Eigen::Vector4d(600.0, 610.0, 590.0, 605.0), Eigen::Vector4d::Zero());
  const NewtonEulerModel::Vector x = NewtonEulerModel::pack(State());
  EXPECT_EQ(plain.derivative(x, w, false), cached.derivative(x, w, false));
}

}  // namespace
}  // namespace quadcopter_sim
