// The reference controller: its mixer against eqs. (7)-(8), and the closed loop
// with the core Simulator (no ROS): take-off, hold, translation with a turn.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/dynamics.h"
#include "quadcopter_sim/rotation.h"
#include "quadcopter_sim/simulator.h"
#include "test_util.h"

namespace quadcopter_sim
{
namespace
{
using test::kSeed;

/// The requirements for the take-off: 1 m up within 5 s, then held within 2 cm.
constexpr double kHoldTolerance = 0.02;   // [m]
constexpr double kArrivalDeadline = 5.0;  // [s]
/// Relative round-off of the mixer's round trip (a few operations on numbers ~1e5).
constexpr double kMixerRoundOff = 1e-12;
/// The node runs the controller on each odometry message: 100 Hz by default.
constexpr double kControlPeriod = 0.01;  // [s]

/// Runs the closed loop: the controller every kControlPeriod (zero-order hold),
/// the simulator at its own step. Calls `observe(sim)` after every control period.
template <class Observe>
void fly(Simulator* sim, const Controller& controller, const Setpoint& setpoint, double duration, Observe observe)
{
  const int steps_per_control = static_cast<int>(std::lround(kControlPeriod / sim->options().time_step));
  const auto periods = static_cast<long>(std::lround(duration / kControlPeriod));
  for (long n = 0; n < periods; ++n)
  {
    sim->setCommand(controller.compute(sim->state(), setpoint).rotor_speeds);
    for (int i = 0; i < steps_per_control; ++i)
      sim->step();
    observe(*sim);
  }
}

double tilt(const State& s)
{
  return std::acos(std::clamp((s.orientation * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
}

TEST(Mixer, RoundTripIsExact)
{
  const Parameters p;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> thrust(2.0, 8.0), torque(-0.05, 0.05), yaw_torque(-0.01, 0.01);
  for (int i = 0; i < 1000; ++i)
  {
    const double T = thrust(rng);
    const Eigen::Vector3d tau(torque(rng), torque(rng), yaw_torque(rng));
    const Eigen::Vector4d w2 = mixSquared(p, T, tau);
    ASSERT_TRUE((w2.array() > 0.0).all()) << "the sample is meant to be feasible";
    double T_back = 0.0;
    Eigen::Vector3d tau_back;
    unmixSquared(p, w2, &T_back, &tau_back);
    EXPECT_NEAR(T_back, T, kMixerRoundOff * T);
    EXPECT_LT((tau_back - tau).norm(), kMixerRoundOff * w2.norm() * p.thrust_coefficient);
    // The simulator's own eqs. (6)-(8) give the same wrench from the speeds.
    const RotorWrench wrench = rotorWrench(p, w2.cwiseSqrt(), Eigen::Vector4d::Zero());
    EXPECT_NEAR(wrench.thrust, T, kMixerRoundOff * T);
    EXPECT_LT((wrench.torque - tau).norm(), kMixerRoundOff * w2.norm() * p.thrust_coefficient);
  }
}

TEST(Mixer, SignsFollowTheConventions)
{
  const Parameters p;
  const double T = p.mass * p.gravity;
  const Eigen::Vector4d roll = mixSquared(p, T, Eigen::Vector3d(0.01, 0, 0));
  EXPECT_GT(roll[3], roll[1]);  // positive roll: w4 > w2
  EXPECT_DOUBLE_EQ(roll[0], roll[2]);
  const Eigen::Vector4d pitch = mixSquared(p, T, Eigen::Vector3d(0, 0.01, 0));
  EXPECT_GT(pitch[2], pitch[0]);  // positive pitch (nose down): w3 > w1
  const Eigen::Vector4d yaw = mixSquared(p, T, Eigen::Vector3d(0, 0, 0.001));
  EXPECT_GT(yaw[1], yaw[0]);  // positive yaw: w2, w4 > w1, w3
  EXPECT_GT(yaw[3], yaw[2]);
}

TEST(Controller, AtTheSetpointItCommandsTheHoverSpeed)
{
  const Parameters p;
  const Controller controller(p, ControllerGains());
  State s;
  s.position = Eigen::Vector3d(1, 2, 3);
  s.orientation = quaternionFromEuler(Eigen::Vector3d(0, 0, 0.7));
  Setpoint sp;
  sp.position = s.position;
  sp.yaw = 0.7;
  const ControlOutput out = controller.compute(s, sp);
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(out.rotor_speeds[i], p.hoverRotorSpeed(), 1e-9 * p.hoverRotorSpeed());
  EXPECT_FALSE(out.saturated);
}

TEST(Controller, TakesOffToOneMetreWithinFiveSecondsAndHolds)
{
  Parameters p;  // Table 1, ground on, drag on
  Simulator sim(p);
  const Controller controller(p, ControllerGains());
  Setpoint sp;
  sp.position = Eigen::Vector3d(0, 0, 1);

  double t10 = -1, t90 = -1, arrival = -1, peak = 0, worst_hold = 0, worst_after_deadline = 0, worst_drift = 0;
  fly(&sim, controller, sp, 10.0,
      [&](const Simulator& s)
      {
        const double z = s.state().position.z(), t = s.time();
        if (t10 < 0 && z >= 0.1)
          t10 = t;
        if (t90 < 0 && z >= 0.9)
          t90 = t;
        peak = std::max(peak, z);
        const double error = (s.state().position - sp.position).norm();
        if (arrival < 0 && error < kHoldTolerance)
          arrival = t;
        if (arrival >= 0)
          worst_hold = std::max(worst_hold, error);
        if (t >= kArrivalDeadline)
          worst_after_deadline = std::max(worst_after_deadline, error);
        worst_drift = std::max(worst_drift, s.state().position.head<2>().norm());
      });
  std::printf(
      "take-off: rise time (10-90 %%) %.2f s, within 2 cm at %.2f s, overshoot %.2f mm, "
      "worst error from 5 s to 10 s %.3f mm\n",
      t90 - t10, arrival, 1e3 * std::max(0.0, peak - 1.0), 1e3 * worst_after_deadline);
  ASSERT_GE(arrival, 0.0) << "never came within 2 cm of the setpoint";
  EXPECT_LE(arrival, kArrivalDeadline);
  EXPECT_LT(worst_hold, kHoldTolerance);
  EXPECT_LT(worst_drift, 1e-9);                                  // a vertical setpoint gives a vertical flight
  EXPECT_LT((sim.state().position - sp.position).norm(), 1e-3);  // and it settles
}

TEST(Controller, TranslatesAndTurnsToASetpoint)
{
  Parameters p;
  p.ground_enabled = false;
  Simulator sim(p);
  State start;
  start.position = Eigen::Vector3d(0, 0, 1);
  start.rotor_speeds.setConstant(p.hoverRotorSpeed());
  ASSERT_TRUE(sim.setState(start));
  const ControllerGains gains;
  const Controller controller(p, gains);
  Setpoint sp;
  sp.position = Eigen::Vector3d(2, -1, 1.5);
  sp.yaw = 0.5 * M_PI;

  double max_tilt = 0;
  bool in_range = true;
  const Controller* c = &controller;
  fly(&sim, controller, sp, 8.0,
      [&](const Simulator& s)
      {
        max_tilt = std::max(max_tilt, tilt(s.state()));
        const Eigen::Vector4d w = s.command();
        in_range = in_range && (w.array() >= 0.0).all() && (w.array() <= c->vehicle().max_rotor_speed).all();
      });
  const Eigen::Vector3d rpy = eulerFromQuaternion(sim.state().orientation);
  EXPECT_LT((sim.state().position - sp.position).norm(), kHoldTolerance);
  EXPECT_NEAR(rpy.z(), sp.yaw, 1.0 * M_PI / 180.0);
  EXPECT_NEAR(rpy.x(), 0.0, 1e-3);
  EXPECT_NEAR(rpy.y(), 0.0, 1e-3);
  EXPECT_LT(max_tilt, gains.max_tilt + 0.05);  // the tilt limit holds (up to the attitude loop's lag)
  EXPECT_TRUE(in_range);
}

TEST(Controller, TurnsTheShortWayAcrossPi)
{
  Parameters p;
  p.ground_enabled = false;
  Simulator sim(p);
  State start;
  start.position = Eigen::Vector3d(0, 0, 1);
  start.orientation = quaternionFromEuler(Eigen::Vector3d(0, 0, -3.0));
  start.rotor_speeds.setConstant(p.hoverRotorSpeed());
  ASSERT_TRUE(sim.setState(start));
  const Controller controller(p, ControllerGains());
  Setpoint sp;
  sp.position = start.position;
  sp.yaw = 3.0;  // 0.28 rad away through +-pi, 6 rad the other way
  double min_abs_yaw = M_PI;
  fly(&sim, controller, sp, 4.0,
      [&](const Simulator& s)
      { min_abs_yaw = std::min(min_abs_yaw, std::abs(eulerFromQuaternion(s.state().orientation).z())); });
  EXPECT_GT(min_abs_yaw, 2.9);
  EXPECT_NEAR(wrapAngle(eulerFromQuaternion(sim.state().orientation).z() - sp.yaw), 0.0, 1e-3);
}

TEST(Controller, AQuarterTurnKeepsEveryRotorSpinningAndTheAltitude)
{
  // Yaw is limited to half the collective, so a 90 deg step cannot stop two rotors.
  Parameters p;
  p.ground_enabled = false;
  Simulator sim(p);
  State start;
  start.position = Eigen::Vector3d(0, 0, 1);
  start.rotor_speeds.setConstant(p.hoverRotorSpeed());
  ASSERT_TRUE(sim.setState(start));
  const Controller controller(p, ControllerGains());
  Setpoint sp;
  sp.position = start.position;
  sp.yaw = 0.5 * M_PI;
  double slowest = p.max_rotor_speed, worst_altitude = 0.0;
  fly(&sim, controller, sp, 4.0,
      [&](const Simulator& s)
      {
        slowest = std::min(slowest, s.command().minCoeff());
        worst_altitude = std::max(worst_altitude, std::abs(s.state().position.z() - 1.0));
      });
  EXPECT_GT(slowest, std::sqrt(0.5) * p.hoverRotorSpeed() - 1e-6);
  EXPECT_LT(worst_altitude, 1e-3);
  EXPECT_NEAR(eulerFromQuaternion(sim.state().orientation).z(), sp.yaw, 1e-3);
}

TEST(Controller, CommandsStayWithinTheRotorLimitsFarFromTheSetpoint)
{
  const Parameters p;
  const ControllerGains gains;
  const Controller controller(p, gains);
  State s;
  s.position = Eigen::Vector3d(0, 0, 1);
  Setpoint sp;
  sp.position = Eigen::Vector3d(100, -50, 80);
  const ControlOutput out = controller.compute(s, sp);
  EXPECT_TRUE((out.rotor_speeds.array() >= 0.0).all());
  EXPECT_TRUE((out.rotor_speeds.array() <= p.max_rotor_speed).all());
  EXPECT_LE(std::abs(out.desired_rpy.x()), gains.max_tilt + 1e-12);
  EXPECT_LE(std::abs(out.desired_rpy.y()), gains.max_tilt + 1e-12);
  EXPECT_NEAR(out.desired_acceleration.z(), gains.max_vertical_acceleration, 1e-12);
}

TEST(Controller, LimitVelocityKeepsTheDirectionOfAVelocityWhoseSquareOverflows)
{
  // (1e300)^2 is infinite: a plain norm would scale the velocity to zero. The limiter
  // keeps its direction at max_horizontal_speed, and |z| at max_vertical_speed.
  const ControllerGains gains;
  const Controller controller(Parameters(), gains);
  bool clamped = false;
  const Eigen::Vector3d huge = controller.limitVelocity(Eigen::Vector3d(1e300, -1e300, 2e300), &clamped);
  EXPECT_TRUE(clamped);
  ASSERT_TRUE(huge.allFinite());
  EXPECT_NEAR(huge.head<2>().norm(), gains.max_horizontal_speed, 1e-12);
  EXPECT_NEAR(huge.x(), gains.max_horizontal_speed / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(huge.y(), -gains.max_horizontal_speed / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(huge.z(), gains.max_vertical_speed);
  // One huge component: all of the limit along it.
  const Eigen::Vector3d along_y = controller.limitVelocity(Eigen::Vector3d(0.0, -1e300, 0.0));
  EXPECT_EQ(along_y.x(), 0.0);
  EXPECT_NEAR(along_y.y(), -gains.max_horizontal_speed, 1e-12);
  EXPECT_EQ(along_y.z(), 0.0);
}

TEST(Controller, LimitVelocityOfOrdinaryValuesIsThePlainNormsBitForBit)
{
  // Where the squares stay finite the limiter scales by v.norm(), exactly as before:
  // the recorded runs (lockstep against offline) depend on every bit.
  const ControllerGains gains;
  const Controller controller(Parameters(), gains);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> speed(-50.0, 50.0);
  for (int i = 0; i < 1000; ++i)
  {
    const Eigen::Vector3d v(speed(rng), speed(rng), speed(rng));
    Eigen::Vector3d expected = v;
    const double horizontal = v.head<2>().norm();
    if (horizontal > gains.max_horizontal_speed)
      expected.head<2>() *= gains.max_horizontal_speed / horizontal;
    expected.z() = std::clamp(expected.z(), -gains.max_vertical_speed, gains.max_vertical_speed);
    ASSERT_EQ(controller.limitVelocity(v), expected) << v.transpose();
  }
}

TEST(Controller, APositionErrorWhoseSquareOverflowsStillFliesTowardsTheSetpoint)
{
  // The position loop's output goes through the same limiter: a setpoint 1e300 m away
  // asks for the largest speed towards it, not for none.
  const ControllerGains gains;
  const Controller controller(Parameters(), gains);
  State s;
  Setpoint far;
  far.position = Eigen::Vector3d(1e300, 0.0, 0.0);
  const Eigen::Vector3d v = controller.velocityFromPosition(s, far);
  EXPECT_NEAR(v.x(), gains.max_horizontal_speed, 1e-12);
  EXPECT_EQ(v.y(), 0.0);
  EXPECT_EQ(v.z(), 0.0);
}

TEST(ControllerGains, ValidationNamesEveryBadKey)
{
  EXPECT_TRUE(ControllerGains().validate(9.81).empty());
  ControllerGains bad;
  bad.position_kp_xy = -1.0;
  bad.attitude_kd_yaw = std::nan("");
  bad.max_tilt = 2.0;
  bad.max_vertical_acceleration = 10.0;
  const std::vector<ParameterProblem> problems = bad.validate(9.81);
  ASSERT_EQ(problems.size(), 4u) << formatProblems(problems);
  EXPECT_EQ(problems[0].field, "position/kp_xy");
  EXPECT_EQ(problems[1].field, "attitude/kd_yaw");
  EXPECT_EQ(problems[2].field, "limits/max_tilt");
  EXPECT_EQ(problems[3].field, "limits/max_vertical_acceleration");
}

TEST(Controller, RejectsInvalidVehicleOrGains)
{
  Parameters p;
  p.mass = 0.0;
  EXPECT_THROW(Controller(p, ControllerGains()), std::invalid_argument);
  ControllerGains g;
  g.attitude_kp_rp = 0.0;
  EXPECT_THROW(Controller(Parameters(), g), std::invalid_argument);
}

TEST(WrapAngle, IntoMinusPiPi)
{
  EXPECT_DOUBLE_EQ(wrapAngle(M_PI), M_PI);
  EXPECT_DOUBLE_EQ(wrapAngle(-M_PI), M_PI);
  EXPECT_NEAR(wrapAngle(3 * M_PI / 2), -M_PI / 2, 1e-15);
  EXPECT_NEAR(wrapAngle(-7.0), -7.0 + 2 * M_PI, 1e-15);
  EXPECT_DOUBLE_EQ(wrapAngle(0.25), 0.25);
}

}  // namespace
}  // namespace quadcopter_sim
