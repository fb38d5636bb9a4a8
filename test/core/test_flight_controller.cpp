// The cascade's levels against analytic expectations (rate loop, attitude loop,
// velocity loop), and the FlightController's level arbitration, timeouts, arming,
// landing and input checks, in closed loop with the core Simulator (no ROS).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/flight_controller.h"
#include "quadcopter_sim/rotation.h"
#include "quadcopter_sim/simulator.h"

namespace quadcopter_sim
{
namespace
{
/// The node runs the controller on each odometry message: 100 Hz by default.
constexpr double kControlPeriod = 0.01;  // [s]
/// The rate loop against the exact zero-order-hold solution [rad/s]: what remains
/// is the rotor gyroscopic term of eq. (11), compensated with the rotor speeds of
/// the previous command (a roll torque changes w_Gamma by a few rad/s per period).
constexpr double kRateLoopTolerance = 1e-4;
/// The roll attitude loop against the exact discretisation of its linear model [rad].
constexpr double kAttitudeLoopTolerance = 1e-6;
/// Residual cross-coupling of a combined roll and yaw rate step with nu x I nu
/// compensated (the ZOH lets nu change within a control period) [rad/s].
constexpr double kCouplingTolerance = 0.015;

Parameters airborne()
{
  Parameters p;
  p.ground_enabled = false;
  return p;
}

/// A simulator hovering at `position` (rotors at the hover speed).
Simulator hovering(const Parameters& p, const Eigen::Vector3d& position, double yaw = 0.0)
{
  Simulator sim(p);
  State start;
  start.position = position;
  start.orientation = quaternionFromEuler(Eigen::Vector3d(0, 0, yaw));
  start.rotor_speeds.setConstant(p.hoverRotorSpeed());
  EXPECT_TRUE(sim.setState(start));
  sim.setCommand(start.rotor_speeds);
  return sim;
}

/// Closed loop at kControlPeriod: command(sim) gives the rotor speeds, then the
/// simulator steps one control period, then observe(sim).
void fly(Simulator* sim, double duration, const std::function<Eigen::Vector4d(const Simulator&)>& command,
         const std::function<void(const Simulator&)>& observe)
{
  const int steps_per_control = static_cast<int>(std::lround(kControlPeriod / sim->options().time_step));
  const auto periods = static_cast<long>(std::lround(duration / kControlPeriod));
  for (long n = 0; n < periods; ++n)
  {
    sim->setCommand(command(*sim));
    for (int i = 0; i < steps_per_control; ++i)
      sim->step();
    observe(*sim);
  }
}

double yawOf(const State& s)
{
  return eulerFromQuaternion(s.orientation).z();
}

// ---------------------------------------------------------------------------
// The loops of the cascade.

TEST(RateLoop, ARollRateStepIsTheFirstOrderResponseOfTheRateGain)
{
  // With nu x I nu and the gyroscopic term cancelled, eq. (11) under the rate loop
  // is d(p)/dt = K (p_d - p_n) over each control period (zero-order hold), so
  // p_n = p_d (1 - (1 - K h)^n) exactly; the continuous limit is 1 - exp(-K t).
  const Parameters p = airborne();
  Simulator sim = hovering(p, Eigen::Vector3d(0, 0, 10));
  const ControllerGains gains;
  const Controller controller(p, gains);
  RateSetpoint target;
  target.body_rates = Eigen::Vector3d(1.0, 0.0, 0.0);
  target.thrust = p.mass * p.gravity;
  const double K = gains.rateLoopGain().x(), h = kControlPeriod;
  long n = 0;
  double worst = 0.0, t63 = -1.0;
  fly(&sim, 0.5, [&](const Simulator& s) { return controller.compute(s.state(), target).rotor_speeds; },
      [&](const Simulator& s)
      {
        ++n;
        const double expected = target.body_rates.x() * (1.0 - std::pow(1.0 - K * h, static_cast<double>(n)));
        worst = std::max(worst, std::abs(s.state().body_rates.x() - expected));
        worst = std::max(worst, std::abs(s.state().body_rates.y()) + std::abs(s.state().body_rates.z()));
        if (t63 < 0 && s.state().body_rates.x() >= 1.0 - std::exp(-1.0))
          t63 = s.time();
      });
  std::printf("rate loop: 63 %% of a 1 rad/s step after %.3f s (1/K = %.3f s), worst deviation %.2e rad/s\n", t63,
              1.0 / K, worst);
  EXPECT_LT(worst, kRateLoopTolerance);
}

TEST(RateLoop, CompensatingNuCrossINuDecouplesTheAxes)
{
  // Roll and yaw rate at once: without compensation the gyroscopic coupling of
  // eq. (11), (I_zz - I_xx) p r / I_yy, spins up the pitch rate.
  const Parameters p = airborne();
  const ControllerGains gains;
  const Controller controller(p, gains);
  RateSetpoint target;
  target.body_rates = Eigen::Vector3d(2.0, 0.0, 1.0);
  target.thrust = p.mass * p.gravity;
  double worst_with = 0.0, worst_without = 0.0;
  long n = 0;
  Simulator with = hovering(p, Eigen::Vector3d(0, 0, 10));
  fly(&with, 0.5, [&](const Simulator& s) { return controller.compute(s.state(), target).rotor_speeds; },
      [&](const Simulator& s)
      {
        ++n;
        worst_with = std::max(worst_with, std::abs(s.state().body_rates.y()));
      });
  Simulator without = hovering(p, Eigen::Vector3d(0, 0, 10));
  fly(&without, 0.5,
      [&](const Simulator& s)
      {
        const Eigen::Vector3d tau =
            p.inertia.cwiseProduct(gains.rateLoopGain().cwiseProduct(target.body_rates - s.state().body_rates));
        return controller.mix(target.thrust, tau).rotor_speeds;
      },
      [&](const Simulator& s) { worst_without = std::max(worst_without, std::abs(s.state().body_rates.y())); });
  std::printf("rate loop: pitch rate during a roll + yaw step %.4f rad/s compensated, %.4f rad/s without\n",
              worst_with, worst_without);
  EXPECT_LT(worst_with, kCouplingTolerance);
  EXPECT_GT(worst_without, 5.0 * kCouplingTolerance);  // the test can tell the difference
  // Each axis its own first-order response: 1 - (1 - K h)^n of the step.
  const Eigen::Vector3d K = gains.rateLoopGain();
  const auto response = [&](int axis)
  { return target.body_rates[axis] * (1.0 - std::pow(1.0 - K[axis] * kControlPeriod, static_cast<double>(n))); };
  EXPECT_NEAR(with.state().body_rates.x(), response(0), 1e-3);
  EXPECT_NEAR(with.state().body_rates.z(), response(2), 1e-3);
}

TEST(AttitudeLoop, ARollStepFollowsTheCriticallyDampedPair)
{
  // Single-axis roll: phi'' = u with u = K_r (K_a (phi_d - phi_n) - p_n) held over
  // each period, whose exact discretisation is phi += h p + h^2/2 u, p += h u. The
  // continuous pair is critically damped with omega = sqrt(K_r K_a) = 10 rad/s:
  // 2 % settling after 5.83 / omega.
  const Parameters p = airborne();
  Simulator sim = hovering(p, Eigen::Vector3d(0, 0, 10));
  const ControllerGains gains;
  const Controller controller(p, gains);
  AttitudeSetpoint target;
  const double step = 0.2;
  target.orientation = quaternionFromEuler(Eigen::Vector3d(step, 0, 0));
  target.thrust = p.mass * p.gravity;
  const double Kr = gains.rateLoopGain().x(), Ka = gains.attitudeLoopGain().x(), h = kControlPeriod;
  double phi = 0.0, rate = 0.0, worst = 0.0, peak = 0.0, settled = -1.0;
  fly(&sim, 1.5,
      [&](const Simulator& s)
      {
        const double u = Kr * (Ka * (step - phi) - rate);
        phi += h * rate + 0.5 * h * h * u;
        rate += h * u;
        return controller.compute(s.state(), target).rotor_speeds;
      },
      [&](const Simulator& s)
      {
        const double roll = eulerFromQuaternion(s.state().orientation).x();
        worst = std::max(worst, std::abs(roll - phi));
        peak = std::max(peak, roll);
        if (std::abs(roll - step) > 0.02 * step)
          settled = -1.0;
        else if (settled < 0.0)
          settled = s.time();
      });
  const double omega = std::sqrt(Kr * Ka);
  std::printf("attitude loop: 0.2 rad roll step settles (2 %%) after %.3f s (continuous: %.3f s), overshoot %.2f "
              "%%, worst deviation from the model %.2e rad\n",
              settled, 5.83 / omega, 100.0 * (peak - step) / step, worst);
  EXPECT_LT(worst, kAttitudeLoopTolerance);
  EXPECT_LT(peak, step * 1.05);                                   // critically damped: (almost) no overshoot
  EXPECT_NEAR(settled, 5.83 / omega, 4.0 * kControlPeriod + 0.1);  // the ZOH delays it by about h / 2 per loop
}

TEST(AttitudeLoop, TurnsTheShortWayForAnyAttitude)
{
  const Eigen::Quaterniond q = quaternionFromEuler(Eigen::Vector3d(0, 0, 3.0));
  const Eigen::Quaterniond q_d = quaternionFromEuler(Eigen::Vector3d(0, 0, -3.0));
  const Eigen::Vector3d v = rotationVector(q.conjugate() * q_d);
  EXPECT_NEAR(v.z(), 2.0 * M_PI - 6.0, 1e-12);  // +0.28 rad through pi, not -6 rad
  const Eigen::Vector3d w = rotationVector(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())));
  EXPECT_NEAR(w.x(), 0.3, 1e-12);
  const Eigen::Vector3d w_neg = rotationVector(Eigen::Quaterniond(-Eigen::Quaterniond(Eigen::AngleAxisd(
      0.3, Eigen::Vector3d::UnitX())).coeffs()));
  EXPECT_NEAR(w_neg.x(), 0.3, 1e-12);  // q and -q are one rotation
}

TEST(VelocityLoop, TracksAForwardStepWithTheDragCancelled)
{
  // d(v)/dt = K_v (v_d - v) once the attitude has turned: a first-order response
  // with time constant 1/K_v behind the attitude pair's lag, and no steady error
  // (without the drag term the steady speed would be K_v / (K_v + A/m) = 88 %).
  // The lag (the pair at omega = 10 rad/s, K_v / omega = 0.4) makes the step overshoot
  // by about 12 % at the default gains; it is below 15 %.
  const Parameters p = airborne();
  Simulator sim = hovering(p, Eigen::Vector3d(0, 0, 5));
  const ControllerGains gains;
  const Controller controller(p, gains);
  VelocitySetpoint target;
  target.velocity = Eigen::Vector3d(1.0, 0.0, 0.0);
  double t95 = -1.0, peak = 0.0, worst_altitude = 0.0;
  fly(&sim, 4.0, [&](const Simulator& s) { return controller.compute(s.state(), target).rotor_speeds; },
      [&](const Simulator& s)
      {
        const double v = s.state().velocity.x();
        if (t95 < 0 && v >= 0.95)
          t95 = s.time();
        peak = std::max(peak, v);
        worst_altitude = std::max(worst_altitude, std::abs(s.state().position.z() - 5.0));
      });
  const double tau = 1.0 / gains.position_kd_xy;
  std::printf("velocity loop: 95 %% of 1 m/s after %.2f s (3 / K_v = %.2f s without the attitude lag), peak %.3f "
              "m/s, altitude within %.1f mm\n",
              t95, 3.0 * tau, peak, 1e3 * worst_altitude);
  ASSERT_GT(t95, 0.0);
  EXPECT_LT(t95, 3.0 * tau + 0.5);  // the attitude pair adds about 2 / omega = 0.2 s
  EXPECT_LT(peak, 1.15);
  EXPECT_NEAR(sim.state().velocity.x(), 1.0, 1e-3);
  EXPECT_NEAR(sim.state().velocity.y(), 0.0, 1e-6);
  EXPECT_LT(worst_altitude, 0.02);
}

TEST(PositionLoop, IsThePdPairFactored)
{
  // Near the setpoint (no limit active) a = kd (kp/kd e - v) + (A/m) v = kp e - kd v + (A/m) v.
  const Parameters p;
  const ControllerGains gains;
  const Controller controller(p, gains);
  State s;
  s.position = Eigen::Vector3d(0.1, -0.2, 0.9);
  s.velocity = Eigen::Vector3d(0.05, 0.02, -0.1);
  Setpoint sp;
  sp.position = Eigen::Vector3d(0, 0, 1);
  const ControlOutput out = controller.compute(s, sp);
  const Eigen::Vector3d e = sp.position - s.position;
  const Eigen::Vector3d expected(gains.position_kp_xy * e.x() - gains.position_kd_xy * s.velocity.x(),
                                 gains.position_kp_xy * e.y() - gains.position_kd_xy * s.velocity.y(),
                                 gains.position_kp_z * e.z() - gains.position_kd_z * s.velocity.z());
  EXPECT_LT((out.desired_acceleration - expected - p.linear_drag.cwiseProduct(s.velocity) / p.mass).norm(), 1e-12);
}

TEST(ControllerGains, NewLimitsAreValidated)
{
  ControllerGains bad;
  bad.max_horizontal_speed = 0.0;
  bad.max_yaw_rate = std::nan("");
  const std::vector<ParameterProblem> problems = bad.validate(9.81);
  ASSERT_EQ(problems.size(), 2u) << formatProblems(problems);
  EXPECT_EQ(problems[0].field, "limits/max_horizontal_speed");
  EXPECT_EQ(problems[1].field, "limits/max_yaw_rate");
}

// ---------------------------------------------------------------------------
// FlightController.

/// A FlightController flying a Simulator: input callbacks at given times.
struct Flight
{
  Parameters params;
  Simulator sim;
  FlightController fc;
  FlightOutput last;

  explicit Flight(const Parameters& p, const FlightControllerOptions& options = FlightControllerOptions(),
                  const Eigen::Vector3d& start = Eigen::Vector3d(0, 0, 1), double yaw = 0.0)
    : params(p), sim(hovering(p, start, yaw)), fc(p, ControllerGains(), options)
  {
  }

  /// Runs for `duration`, calling `input(t)` before each control step.
  void run(double duration, const std::function<void(double)>& input = [](double) {},
           const std::function<void(const Simulator&, const FlightOutput&)>& observe =
               [](const Simulator&, const FlightOutput&) {})
  {
    fly(&sim, duration,
        [&](const Simulator& s)
        {
          input(s.time());
          last = fc.update(s.time(), s.state());
          return last.active ? last.rotor_speeds : s.command();  // inactive: nothing sent
        },
        [&](const Simulator& s) { observe(s, last); });
  }
};

TEST(FlightController, IsInactiveUntilTheFirstInputArmsIt)
{
  Flight f(airborne());
  f.run(0.1);
  EXPECT_FALSE(f.last.active);
  EXPECT_FALSE(f.fc.armed());
  EXPECT_EQ(f.fc.level(), CommandLevel::kNone);
  Setpoint sp;
  sp.position = Eigen::Vector3d(0, 0, 1);
  const InputResult r = f.fc.setPosition(f.sim.time(), sp);
  EXPECT_EQ(r.status, InputStatus::kAccepted);
  EXPECT_TRUE(f.fc.armed());
  const std::vector<std::string> events = f.fc.takeEvents();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0], "armed by the first input (position)");
  f.run(1.0);
  EXPECT_TRUE(f.last.active && f.last.armed);
  EXPECT_EQ(f.last.level, CommandLevel::kPosition);
  EXPECT_LT((f.sim.state().position - sp.position).norm(), 1e-6);
}

TEST(FlightController, WithoutArmOnFirstSetpointInputsAreRejectedUntilArmed)
{
  FlightControllerOptions options;
  options.arm_on_first_setpoint = false;
  Flight f(airborne(), options);
  Setpoint sp;
  sp.position = Eigen::Vector3d(0, 0, 1);
  const InputResult r = f.fc.setPosition(0.0, sp);
  EXPECT_EQ(r.status, InputStatus::kRejected);
  EXPECT_EQ(r.reason, "rejected: disarmed: arm before sending commands (arm_on_first_setpoint is off)");
  EXPECT_EQ(f.fc.counters(CommandLevel::kPosition).rejected, 1u);
  EXPECT_EQ(f.fc.arm(0.0).status, InputStatus::kAccepted);
  f.run(1.0);
  EXPECT_EQ(f.last.level, CommandLevel::kHold);  // armed with nothing to follow: holds where it is
  EXPECT_LT((f.sim.state().position - Eigen::Vector3d(0, 0, 1)).norm(), 1e-6);
  EXPECT_EQ(f.fc.setPosition(f.sim.time(), sp).status, InputStatus::kAccepted);
  EXPECT_EQ(f.fc.arm(0.0).reason, "already armed");
}

TEST(FlightController, DisarmStopsTheRotorsAndLaterInputsNeedArming)
{
  Flight f(airborne());
  Setpoint sp;
  sp.position = Eigen::Vector3d(0, 0, 1);
  f.fc.setPosition(0.0, sp);
  f.run(0.2);
  EXPECT_GT(f.last.rotor_speeds.minCoeff(), 0.0);
  EXPECT_EQ(f.fc.disarm(f.sim.time()).status, InputStatus::kAccepted);
  f.run(0.2);
  EXPECT_TRUE(f.last.active);
  EXPECT_FALSE(f.last.armed);
  EXPECT_EQ(f.last.rotor_speeds, Eigen::Vector4d::Zero());
  EXPECT_LT(f.sim.state().velocity.z(), -1.0);  // falling
  const InputResult r = f.fc.setPosition(f.sim.time(), sp);
  EXPECT_EQ(r.status, InputStatus::kRejected);
  EXPECT_EQ(r.reason, "rejected: disarmed: arm again before sending commands");
}

TEST(FlightController, TheLastInputChoosesTheLevel)
{
  Flight f(airborne());
  Setpoint sp;
  sp.position = Eigen::Vector3d(0, 0, 1);
  f.fc.setPosition(0.0, sp);
  f.run(0.1);
  EXPECT_EQ(f.last.level, CommandLevel::kPosition);
  VelocityCommand v;
  v.velocity = Eigen::Vector3d(0.2, 0, 0);
  f.run(0.2, [&](double t) { f.fc.setVelocity(t, v); });
  EXPECT_EQ(f.last.level, CommandLevel::kVelocity);
  RateSetpoint rates;
  rates.thrust = f.params.mass * f.params.gravity;
  f.run(0.1, [&](double t) { f.fc.setBodyRates(t, rates); });
  EXPECT_EQ(f.last.level, CommandLevel::kBodyRates);
  f.run(0.1, [&](double t) { f.fc.setRotorSpeeds(t, Eigen::Vector4d::Constant(600.0)); });
  EXPECT_EQ(f.last.level, CommandLevel::kRotorSpeeds);
  EXPECT_EQ(f.sim.command(), Eigen::Vector4d::Constant(600.0));  // passed straight through
  f.run(0.1, [&](double t) { f.fc.setPosition(t, sp); });
  EXPECT_EQ(f.last.level, CommandLevel::kPosition);
}

TEST(FlightController, ATimedOutLevelHoldsWhereItTimedOutThenLandsAndDisarms)
{
  Parameters p;  // with the ground
  FlightControllerOptions options;
  options.hold_timeout = 2.0;
  Flight f(p, options, Eigen::Vector3d(0, 0, 1));
  VelocityCommand v;
  v.velocity = Eigen::Vector3d(0.5, 0, 0);
  f.fc.setVelocity(0.0, v);  // once: times out after velocity_timeout
  double hold_at = -1, land_at = -1, disarmed_at = -1;
  Eigen::Vector3d held = Eigen::Vector3d::Zero();
  double worst_hold = 0.0, hold_drift = -1.0;
  f.run(15.0, [](double) {},
        [&](const Simulator& s, const FlightOutput& out)
        {
          if (hold_at < 0 && out.level == CommandLevel::kHold)
          {
            hold_at = s.time();
            held = s.state().position;
          }
          if (hold_at >= 0 && land_at < 0 && s.time() > hold_at + 1.5)
            worst_hold = std::max(worst_hold, std::abs(s.state().position.z() - held.z()));
          if (land_at < 0 && out.level == CommandLevel::kLand)
          {
            land_at = s.time();
            hold_drift = (s.state().position - held).norm();  // back where it timed out
          }
          if (disarmed_at < 0 && land_at >= 0 && !out.armed)
            disarmed_at = s.time();
        });
  std::printf("timeouts: hold after %.2f s at x = %.3f m, land after %.2f s, disarmed after %.2f s at z = %.4f m\n",
              hold_at, held.x(), land_at, disarmed_at, f.sim.state().position.z());
  // Seen after the step of the update that switched: within a control period or two.
  EXPECT_NEAR(hold_at, options.velocity_timeout, 3.0 * kControlPeriod);
  EXPECT_NEAR(land_at - hold_at, options.hold_timeout, 3.0 * kControlPeriod);
  EXPECT_LT(worst_hold, 0.01);
  EXPECT_GE(hold_drift, 0.0);
  EXPECT_LT(hold_drift, 0.01);
  ASSERT_GT(disarmed_at, 0.0);
  // 1 m at landing_speed, then landed_time on the ground (and a little settling).
  EXPECT_LT(disarmed_at - land_at, 1.0 / options.landing_speed + options.landed_time + 1.0);
  EXPECT_FALSE(f.fc.armed());
  EXPECT_EQ(f.sim.command(), Eigen::Vector4d::Zero());
  EXPECT_NEAR(f.sim.state().position.z(), 0.0, 1e-6);
  bool said = false;
  for (const std::string& e : f.fc.takeEvents())
    said = said || e.find("disarmed by itself: landed") == 0;
  EXPECT_TRUE(said);
}

TEST(FlightController, AfterLandingOnAPositionSetpointItDisarmsByItself)
{
  Parameters p;
  Flight f(p, FlightControllerOptions(), Eigen::Vector3d(0, 0, 1));
  Setpoint sp;
  sp.position = Eigen::Vector3d(0, 0, -0.2);  // below the ground: pressed onto it with less than the weight
  double disarmed_at = -1;
  f.run(8.0, [&](double t) { f.fc.setPosition(t, sp); },
        [&](const Simulator& s, const FlightOutput& out)
        {
          if (disarmed_at < 0 && !out.armed)
            disarmed_at = s.time();
        });
  ASSERT_GT(disarmed_at, 0.0);
  EXPECT_NEAR(f.sim.state().position.z(), 0.0, 1e-6);
  EXPECT_EQ(f.sim.command(), Eigen::Vector4d::Zero());
  // A setpoint at ground level is a hover on the ground: thrust = weight, no disarm.
  Flight g(p, FlightControllerOptions(), Eigen::Vector3d(0, 0, 0));
  sp.position = Eigen::Vector3d(0, 0, 0);
  g.run(5.0, [&](double t) { g.fc.setPosition(t, sp); });
  EXPECT_TRUE(g.fc.armed());
}

TEST(FlightController, HoversInTheAirAreNotLandings)
{
  Flight f(airborne());
  Setpoint sp;
  sp.position = Eigen::Vector3d(0, 0, 1);
  f.run(5.0, [&](double t) { f.fc.setPosition(t, sp); });
  EXPECT_TRUE(f.fc.armed());
}

TEST(FlightController, VelocityInTheBodyFrameFollowsTheHeadingAndTheYawRateTurns)
{
  Parameters p = airborne();
  Flight f(p, FlightControllerOptions(), Eigen::Vector3d(0, 0, 1), 0.5 * M_PI);  // facing +y
  VelocityCommand v;
  v.velocity = Eigen::Vector3d(1.0, 0, 0);
  v.frame = VelocityFrame::kBody;
  f.run(3.0, [&](double t) { f.fc.setVelocity(t, v); });
  EXPECT_NEAR(f.sim.state().velocity.y(), 1.0, 1e-3);  // forward is +y
  EXPECT_NEAR(f.sim.state().velocity.x(), 0.0, 1e-3);
  EXPECT_NEAR(yawOf(f.sim.state()), 0.5 * M_PI, 1e-3);  // the heading is held
  v.velocity.setZero();
  v.yaw_rate = 0.5;
  const double yaw0 = yawOf(f.sim.state());
  f.run(2.0, [&](double t) { f.fc.setVelocity(t, v); });
  EXPECT_NEAR(f.sim.state().body_rates.z(), 0.5, 5e-3);
  // The held yaw ramps at the rate and the rate is fed forward, so the heading
  // follows the ramp once the pair's transient (omega = 4 rad/s) has decayed.
  EXPECT_NEAR(wrapAngle(yawOf(f.sim.state()) - yaw0), 2.0 * v.yaw_rate, 0.02);
}

TEST(FlightController, TimeGoingBackRestartsTheTimeouts)
{
  const Parameters p = airborne();
  FlightController fc(p, ControllerGains());
  State s;
  s.position = Eigen::Vector3d(0, 0, 1);
  VelocityCommand v;
  fc.setVelocity(100.0, v);
  EXPECT_EQ(fc.update(100.2, s).level, CommandLevel::kVelocity);
  // A reset to t = 0: the input is 0 s old on the new time line, not -100 s.
  EXPECT_EQ(fc.update(0.0, s).level, CommandLevel::kVelocity);
  EXPECT_EQ(fc.update(0.4, s).level, CommandLevel::kVelocity);
  EXPECT_EQ(fc.update(0.6, s).level, CommandLevel::kHold);  // and it times out as usual
}

TEST(FlightController, BadInputsAreRejectedWithAReasonAndCounted)
{
  const Parameters p = airborne();
  FlightController fc(p, ControllerGains());
  Setpoint sp;
  sp.position.x() = std::nan("");
  EXPECT_EQ(fc.setPosition(0.0, sp).reason, "rejected: non-finite position or yaw");
  EXPECT_FALSE(fc.armed());  // a rejected input does not arm
  AttitudeSetpoint a;
  a.orientation = Eigen::Quaterniond(2.0, 0.0, 0.0, 0.0);
  a.thrust = 1.0;
  EXPECT_EQ(fc.setAttitude(0.0, a).reason, "rejected: bad quaternion: norm 2 is not 1 (within 0.001)");
  a.orientation = Eigen::Quaterniond::Identity();
  a.thrust = -1.0;
  const double max_thrust = maxThrust(p);
  EXPECT_EQ(fc.setAttitude(0.0, a).reason, "rejected: thrust -1 N out of range [0, 11.92] N");
  EXPECT_NEAR(max_thrust, 11.92, 1e-9);
  RateSetpoint r;
  r.thrust = max_thrust * 1.01;
  EXPECT_EQ(fc.setBodyRates(0.0, r).status, InputStatus::kRejected);
  r.thrust = 5.0;
  r.body_rates.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(fc.setBodyRates(0.0, r).reason, "rejected: non-finite body rates");
  EXPECT_EQ(fc.setRotorSpeeds(0.0, Eigen::Vector4d(1, -1, 1, 1)).reason,
            "rejected: rotor speeds must be finite and >= 0 rad/s");
  VelocityCommand v;
  v.yaw_rate = std::nan("");
  EXPECT_EQ(fc.setVelocity(0.0, v).reason, "rejected: non-finite velocity or yaw rate");
  EXPECT_EQ(fc.setVelocity(std::nan(""), VelocityCommand()).reason, "rejected: non-finite time");
  EXPECT_EQ(fc.rejectedInputs(), 8u);
  EXPECT_EQ(fc.counters(CommandLevel::kAttitude).rejected, 2u);
  EXPECT_EQ(fc.counters(CommandLevel::kAttitude).last_rejection, "rejected: thrust -1 N out of range [0, 11.92] N");
  EXPECT_FALSE(fc.armed());
  EXPECT_EQ(fc.level(), CommandLevel::kNone);
  // Too fast: taken, limited, and said so.
  v = VelocityCommand();
  v.velocity = Eigen::Vector3d(30.0, 40.0, 0.0);
  const InputResult clamped = fc.setVelocity(0.0, v);
  EXPECT_EQ(clamped.status, InputStatus::kClamped);
  EXPECT_EQ(clamped.reason,
            "clamped: velocity limited to 5 m/s horizontally, 3 m/s vertically and 5 rad/s of yaw rate");
  EXPECT_EQ(fc.counters(CommandLevel::kVelocity).clamped, 1u);
  EXPECT_EQ(fc.reject(CommandLevel::kVelocity, "unknown frame \"map\"").status, InputStatus::kRejected);
  EXPECT_EQ(fc.counters(CommandLevel::kVelocity).last_rejection, "rejected: unknown frame \"map\"");
}

TEST(FlightController, EveryReasonStartsWithItsStatusAsTheVehiclesDo)
{
  // input_result.h: a refusal says "rejected: ...", a limit "clamped: ...", as the
  // Vehicle's answers, so that front ends show one style for both.
  const Parameters p = airborne();
  FlightController fc(p, ControllerGains());
  std::vector<InputResult> answers;
  RateSetpoint r;
  r.thrust = 5.0;
  r.body_rates = Eigen::Vector3d(1e3, -1e3, 1e3);
  answers.push_back(fc.setBodyRates(0.0, r));  // arms (arm_on_first_setpoint), clamped
  answers.push_back(fc.setRotorSpeeds(0.0, Eigen::Vector4d::Constant(2.0 * p.max_rotor_speed)));
  VelocityCommand v;
  v.velocity = Eigen::Vector3d(0.0, 0.0, -100.0);
  answers.push_back(fc.setVelocity(0.0, v));
  Setpoint sp;
  sp.yaw = std::numeric_limits<double>::infinity();
  answers.push_back(fc.setPosition(0.0, sp));
  answers.push_back(fc.reject(CommandLevel::kAttitude, "unknown frame \"map\""));
  answers.push_back(fc.arm(std::nan("")));
  const std::vector<InputStatus> expected = { InputStatus::kClamped,  InputStatus::kClamped,  InputStatus::kClamped,
                                              InputStatus::kRejected, InputStatus::kRejected, InputStatus::kRejected };
  ASSERT_EQ(answers.size(), expected.size());
  for (std::size_t i = 0; i < answers.size(); ++i)
  {
    EXPECT_EQ(answers[i].status, expected[i]) << i;
    const std::string prefix = std::string(toString(expected[i])) + ": ";
    EXPECT_EQ(answers[i].reason.compare(0, prefix.size(), prefix), 0) << i << ": " << answers[i].reason;
    EXPECT_GT(answers[i].reason.size(), prefix.size()) << i;  // and says why
  }
  EXPECT_EQ(answers[0].reason.find("clamped: body rates limited to "), 0u) << answers[0].reason;
  EXPECT_EQ(
      answers[1].reason, "clamped: rotor speeds limited to " +
                             [&]
                             {
                               std::ostringstream out;
                               out.precision(6);  // the FlightController's numbers: 6 significant digits
                               out << p.max_rotor_speed;
                               return out.str();
                             }() +
                             " rad/s");
  // An accepted input has no reason; a repeated arm says what happened but is no refusal.
  EXPECT_TRUE(fc.setRotorSpeeds(0.0, Eigen::Vector4d::Zero()).reason.empty());
  const InputResult again = fc.arm(0.0);
  EXPECT_EQ(again.status, InputStatus::kAccepted);
  EXPECT_EQ(again.reason, "already armed");
}

TEST(FlightController, EveryLevelRefusesFiniteButAbsurdValuesAsTheVehicleDoes)
{
  // Flying to a setpoint; then at each level a finite value beyond the limits of
  // VehicleLimits (those of the vehicle flown): rejected with the Vehicle's reason,
  // counted under its level, and the vehicle keeps its target.
  Flight f(airborne());
  Setpoint sp;
  sp.position = Eigen::Vector3d(1.0, -0.5, 1.5);
  sp.yaw = 0.3;
  ASSERT_EQ(f.fc.setPosition(0.0, sp).status, InputStatus::kAccepted);
  f.run(6.0);
  ASSERT_LT((f.sim.state().position - sp.position).norm(), 1e-3);

  const double t = f.sim.time();
  Setpoint far = sp;
  far.position.x() = 1e300;
  EXPECT_EQ(f.fc.setPosition(t, far).reason, "rejected: |position| = 1e+300 m exceeds limits/max_position = 100000 m");
  far = sp;
  far.position = Eigen::Vector3d(6e4, 8e4, 1.0);  // |p| just above 100 km
  EXPECT_EQ(f.fc.setPosition(t, far).status, InputStatus::kRejected);
  Setpoint rushing = sp;
  rushing.velocity.z() = -1e300;
  EXPECT_EQ(f.fc.setPosition(t, rushing).reason,
            "rejected: |velocity| = 1e+300 m/s exceeds limits/max_velocity = 1000 m/s");
  VelocityCommand v;
  v.velocity = Eigen::Vector3d(1e300, 1e300, 0.0);
  EXPECT_EQ(f.fc.setVelocity(t, v).reason,
            "rejected: |velocity| = 1.414213562e+300 m/s exceeds limits/max_velocity = 1000 m/s");
  v = VelocityCommand();
  v.yaw_rate = 1e300;
  EXPECT_EQ(f.fc.setVelocity(t, v).reason,
            "rejected: |yaw rate| = 1e+300 rad/s exceeds limits/max_body_rate = 1000 rad/s");
  AttitudeSetpoint a;
  a.thrust = 5.0;
  a.body_rates.z() = -1e300;
  EXPECT_EQ(f.fc.setAttitude(t, a).reason,
            "rejected: |body rate| = 1e+300 rad/s exceeds limits/max_body_rate = 1000 rad/s");
  RateSetpoint r;
  r.thrust = 5.0;
  r.body_rates.x() = 1e300;
  EXPECT_EQ(f.fc.setBodyRates(t, r).reason,
            "rejected: |body rate| = 1e+300 rad/s exceeds limits/max_body_rate = 1000 rad/s");
  r.body_rates.x() = 1000.5;
  EXPECT_EQ(f.fc.setBodyRates(t, r).status, InputStatus::kRejected);

  EXPECT_EQ(f.fc.counters(CommandLevel::kPosition).rejected, 3u);
  EXPECT_EQ(f.fc.counters(CommandLevel::kVelocity).rejected, 2u);
  EXPECT_EQ(f.fc.counters(CommandLevel::kAttitude).rejected, 1u);
  EXPECT_EQ(f.fc.counters(CommandLevel::kBodyRates).rejected, 2u);
  EXPECT_EQ(f.fc.counters(CommandLevel::kPosition).accepted, 1u);
  EXPECT_EQ(f.fc.level(), CommandLevel::kPosition);
  f.run(2.0);
  EXPECT_EQ(f.last.level, CommandLevel::kPosition);
  EXPECT_LT((f.sim.state().position - sp.position).norm(), 1e-3);  // the target it had
  EXPECT_TRUE(f.sim.state().velocity.allFinite());
}

TEST(FlightController, WithinTheLimitsTheControllersOwnLimitsClamp)
{
  // Beyond the speed and rate limits of the gains but within the plausibility bounds:
  // taken, clamped, as before. A setpoint at 100 km (|p| = max_position) is taken.
  FlightController fc(airborne(), ControllerGains());
  VelocityCommand v;
  v.velocity = Eigen::Vector3d(600.0, 0.0, -800.0);  // |v| = 1000 m/s = max_velocity
  v.yaw_rate = -1000.0;
  EXPECT_EQ(fc.setVelocity(0.0, v).status, InputStatus::kClamped);
  RateSetpoint r;
  r.thrust = 5.0;
  r.body_rates = Eigen::Vector3d(1000.0, -1000.0, 1000.0);  // each axis at max_body_rate
  EXPECT_EQ(fc.setBodyRates(0.0, r).status, InputStatus::kClamped);
  Setpoint sp;
  sp.position = Eigen::Vector3d(6e4, 8e4, 0.0);
  EXPECT_EQ(fc.setPosition(0.0, sp).status, InputStatus::kAccepted);
  EXPECT_EQ(fc.rejectedInputs(), 0u);
}

TEST(FlightController, RotorSpeedsAboveTheMaximumAreClampedAsTheVehicleClampsThem)
{
  // The Vehicle takes any finite rotor speed command, clamped to max_rotor_speed; so
  // does the controller's rotor-speed level, and its output stays finite.
  Flight f(airborne());
  const Eigen::Vector4d absurd(1e300, 0.5 * f.params.max_rotor_speed, 1e300, 0.0);
  const InputResult r = f.fc.setRotorSpeeds(0.0, absurd);
  EXPECT_EQ(r.status, InputStatus::kClamped);
  f.run(0.02);
  EXPECT_EQ(f.last.level, CommandLevel::kRotorSpeeds);
  EXPECT_EQ(f.last.rotor_speeds, absurd.cwiseMin(f.params.max_rotor_speed));
  EXPECT_TRUE(std::isfinite(f.last.control.thrust));
  EXPECT_TRUE(f.last.control.torque.allFinite());
}

TEST(FlightController, TheBoundsAreTheVehiclesLimits)
{
  VehicleLimits limits;
  limits.max_position = 10.0;
  limits.max_velocity = 20.0;
  limits.max_body_rate = 30.0;
  FlightController fc(airborne(), ControllerGains(), FlightControllerOptions(), limits);
  Setpoint sp;
  sp.position = Eigen::Vector3d(0.0, 0.0, 10.5);
  EXPECT_EQ(fc.setPosition(0.0, sp).reason, "rejected: |position| = 10.5 m exceeds limits/max_position = 10 m");
  EXPECT_FALSE(fc.armed());  // a rejected input does not arm
  VelocityCommand v;
  v.velocity.x() = 21.0;
  EXPECT_EQ(fc.setVelocity(0.0, v).reason, "rejected: |velocity| = 21 m/s exceeds limits/max_velocity = 20 m/s");
  RateSetpoint r;
  r.thrust = 5.0;
  r.body_rates.z() = 31.0;
  EXPECT_EQ(fc.setBodyRates(0.0, r).reason, "rejected: |body rate| = 31 rad/s exceeds limits/max_body_rate = 30 rad/s");
  EXPECT_EQ(fc.limits().max_position, 10.0);
  limits.max_velocity = -1.0;
  EXPECT_THROW(FlightController(airborne(), ControllerGains(), FlightControllerOptions(), limits),
               std::invalid_argument);
}

TEST(FlightControllerOptions, ValidationNamesEveryBadKey)
{
  EXPECT_TRUE(FlightControllerOptions().validate().empty());
  FlightControllerOptions bad;
  bad.velocity_timeout = -1.0;
  bad.landing_speed = 0.0;
  bad.landed_thrust_ratio = 1.5;
  const std::vector<ParameterProblem> problems = bad.validate();
  ASSERT_EQ(problems.size(), 3u) << formatProblems(problems);
  EXPECT_EQ(problems[0].field, "timeouts/velocity");
  EXPECT_EQ(problems[1].field, "landing/speed");
  EXPECT_EQ(problems[2].field, "landing/landed_thrust_ratio");
  EXPECT_THROW(FlightController(Parameters(), ControllerGains(), bad), std::invalid_argument);
}

}  // namespace
}  // namespace quadcopter_sim
