// Integration tests of simulated time: /clock and the real-time factor, pause,
// reset, set_state, lockstep. Each .test file runs one group (--gtest_filter).
// Every wait has a wall-clock deadline.
#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Empty.h>

#include "quadcopter_sim/RotorSpeeds.h"
#include "ros_test_util.h"
#include "quadcopter_sim/SetState.h"

namespace
{
constexpr double kStartupDeadline = 20.0;  // [s] of wall time for the node to come up
/// Achieved real-time factors must be within this fraction of the set one. The
/// node keeps absolute deadlines, so the error is the start-up and measurement
/// granularity, not drift.
constexpr double kFactorTolerance = 0.05;

class TimeTest : public ::testing::Test
{
 protected:
  void SetUp() override
  {
    odom_sub_ = nh_.subscribe("odom", 10000, &TimeTest::onOdom, this);
    clock_sub_ = nh_.subscribe("/clock", 10000, &TimeTest::onClock, this);
    diagnostics_sub_ =
        nh_.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 100,
                                                        [this](const diagnostic_msgs::DiagnosticArray::ConstPtr& m)
                                                        {
                                                          for (const auto& status : m->status)
                                                            for (const auto& kv : status.values)
                                                              if (kv.key == "schedule resets")
                                                                schedule_resets_ = std::stod(kv.value);
                                                        });
    command_pub_ = nh_.advertise<quadcopter_sim::RotorSpeeds>("command/rotor_speeds", 100);
    ASSERT_TRUE(waitFor([&] { return !odom_.empty() && command_pub_.getNumSubscribers() > 0; }, kStartupDeadline))
        << "the simulator did not come up";
  }

  bool waitFor(const std::function<bool()>& done, double timeout)
  {
    return quadcopter_sim_test::waitFor(done, timeout, 0.0005);
  }

  void pauseFor(double seconds)
  {
    waitFor([] { return false; }, seconds);
  }

  void command(double w)
  {
    quadcopter_sim::RotorSpeeds message;
    message.angular_velocities = { { w, w, w, w } };
    command_pub_.publish(message);
  }

  bool call(const std::string& service)
  {
    std_srvs::Empty empty;
    return ros::service::waitForService("sim/" + service, ros::Duration(10.0)) &&
           ros::service::call("sim/" + service, empty);
  }

  /// Simulated seconds per wall second over `wall` seconds, from /clock, into
  /// `factor`; false when no /clock message arrived (then `factor` is untouched).
  bool measureFactor(double wall, double* factor)
  {
    if (!waitFor([&] { return !clock_.empty(); }, 5.0))
      return false;
    const ros::Time sim0 = clock_.back();
    const ros::WallTime wall0 = ros::WallTime::now();
    pauseFor(wall);
    *factor = (clock_.back() - sim0).toSec() / (ros::WallTime::now() - wall0).toSec();
    return true;
  }

  void onOdom(const nav_msgs::Odometry& m) { odom_.push_back(m); }
  void onClock(const rosgraph_msgs::Clock& m) { clock_.push_back(m.clock); }

  ros::NodeHandle nh_;
  ros::Subscriber odom_sub_, clock_sub_, diagnostics_sub_;
  double schedule_resets_ = -1.0;  ///< from /diagnostics
  ros::Publisher command_pub_;
  std::vector<nav_msgs::Odometry> odom_;
  std::vector<ros::Time> clock_;
};

double param(const std::string& key)
{
  double value = std::nan("");
  ros::param::get("sim/" + key, value);
  return value;
}

TEST_F(TimeTest, RealTimeFactorIsAchieved)
{
  const double factor = param("real_time_factor");
  ASSERT_GT(factor, 0.0);
  ASSERT_TRUE(waitFor([&] { return schedule_resets_ >= 0.0; }, 5.0)) << "no diagnostics";
  const double resets_before = schedule_resets_;
  double achieved = 0.0;
  ASSERT_TRUE(measureFactor(3.0, &achieved)) << "no /clock message within 5 s";
  pauseFor(1.0);  // the next diagnostics update
  // Pacing never runs ahead of the set factor.
  EXPECT_LT(achieved, factor * (1.0 + kFactorTolerance));
  // It reaches it unless the machine could not sustain it: then the node says so by
  // re-anchoring its schedule (counted in /diagnostics), which is checked instead.
  if (schedule_resets_ == resets_before)
  {
    EXPECT_GT(achieved, factor * (1.0 - kFactorTolerance));
  }
  else
  {
    RecordProperty("overloaded", "the machine fell behind; only the upper bound was checked");
    std::cerr << "note: the node fell behind schedule during the measurement (achieved " << achieved
              << "); lower bound not checked" << std::endl;
  }
  // /clock is monotonic and stamps match it.
  for (std::size_t i = 1; i < clock_.size(); ++i)
    ASSERT_GE(clock_[i], clock_[i - 1]);
  EXPECT_LE(odom_.back().header.stamp, clock_.back() + ros::Duration(0.01));
}

TEST_F(TimeTest, PauseFreezesClockAndStateAndStillTakesCommands)
{
  // The configuration starts paused: nothing advances.
  ASSERT_TRUE(ros::param::has("sim/start_paused"));
  pauseFor(0.5);
  const std::size_t clocks = clock_.size(), odoms = odom_.size();
  pauseFor(0.5);
  EXPECT_EQ(clock_.size(), clocks) << "/clock advanced while paused";
  EXPECT_EQ(odom_.size(), odoms) << "the state advanced while paused";
  // A command sent while paused is taken and used by the first step after unpausing.
  command(700.0);
  pauseFor(0.2);
  ASSERT_TRUE(call("unpause"));
  ASSERT_TRUE(waitFor([&] { return odom_.size() > odoms + 5; }, 5.0));
  EXPECT_GT(odom_.back().twist.twist.linear.z, 0.0) << "the command given while paused was not used";
  // Pause again: the clock and the state stop.
  ASSERT_TRUE(call("pause"));
  pauseFor(0.2);
  ASSERT_FALSE(clock_.empty()) << "no /clock message";
  const ros::Time frozen = clock_.back();
  const auto z = odom_.back().pose.pose.position.z;
  pauseFor(0.5);
  EXPECT_EQ(clock_.back(), frozen);
  EXPECT_EQ(odom_.back().pose.pose.position.z, z);
  ASSERT_TRUE(call("unpause"));
  ASSERT_TRUE(waitFor([&] { return clock_.back() > frozen + ros::Duration(0.1); }, 5.0));
}

TEST_F(TimeTest, ResetAndSetStateDoWhatTheySay)
{
  // Fly up for a while, then reset: back to the initial state, time keeps running.
  command(700.0);
  ASSERT_TRUE(waitFor([&] { return odom_.back().pose.pose.position.z > 0.5; }, 10.0));
  const ros::Time before_reset = odom_.back().header.stamp;
  ASSERT_TRUE(call("reset"));
  // Messages sent before the reset may still be on their way: wait for the reset state.
  ASSERT_TRUE(waitFor([&] { return odom_.back().pose.pose.position.z == 0.0; }, 5.0))
      << "z = " << odom_.back().pose.pose.position.z;
  const std::size_t n = odom_.size();
  ASSERT_TRUE(waitFor([&] { return odom_.size() > n + 2; }, 5.0));
  EXPECT_EQ(odom_.back().pose.pose.position.z, 0.0);  // initial state: on the ground, zero command
  EXPECT_EQ(odom_.back().twist.twist.linear.z, 0.0);
  EXPECT_GT(odom_.back().header.stamp, before_reset);

  // set_state: position, attitude, body-frame twist and rotor speeds.
  ros::service::waitForService("sim/set_state", ros::Duration(10.0));
  quadcopter_sim::SetState srv;
  srv.request.pose.position.x = 1.0;
  srv.request.pose.position.y = 2.0;
  srv.request.pose.position.z = 3.0;
  srv.request.pose.orientation.z = std::sin(M_PI / 4);  // yaw 90 deg
  srv.request.pose.orientation.w = std::cos(M_PI / 4);
  srv.request.twist.linear.x = 1.0;  // forward, along the nose = world +y
  srv.request.rotor_speeds = { { 0.0, 0.0, 0.0, 0.0 } };
  ASSERT_TRUE(ros::service::call("sim/set_state", srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  // The first state published after the set one (x = 1 exactly: no motion along
  // world x). Messages from before the call may still arrive first, so search for it.
  const std::size_t m = odom_.size();
  std::size_t k_set = 0;
  ASSERT_TRUE(waitFor(
      [&]
      {
        for (std::size_t k = m; k < odom_.size(); ++k)
          if (std::abs(odom_[k].pose.pose.position.x - 1.0) < 1e-9)
            return (k_set = k) > 0;
        return false;
      },
      5.0));
  const nav_msgs::Odometry set = odom_[k_set];  // one output period (10 ms) after the call
  EXPECT_NEAR(set.pose.pose.position.y, 2.0, 0.03);
  EXPECT_GT(set.pose.pose.position.y, 2.0);
  EXPECT_NEAR(set.pose.pose.position.z, 3.0, 0.01);
  EXPECT_NEAR(set.twist.twist.linear.x, 1.0, 0.01);  // drag: -A v / m = -0.53 m/s^2
  EXPECT_NEAR(set.twist.twist.linear.y, 0.0, 1e-6);

  // Invalid requests are rejected with a reason, and nothing changes.
  quadcopter_sim::SetState bad = srv;
  bad.request.pose.orientation.w = 2.0;
  ASSERT_TRUE(ros::service::call("sim/set_state", bad));
  EXPECT_FALSE(bad.response.success);
  EXPECT_NE(bad.response.message.find("unit norm"), std::string::npos) << bad.response.message;
  bad = srv;
  bad.request.twist.angular.y = std::nan("");
  ASSERT_TRUE(ros::service::call("sim/set_state", bad));
  EXPECT_FALSE(bad.response.success);
  EXPECT_NE(bad.response.message.find("finite"), std::string::npos);
  bad = srv;
  bad.request.pose.position.z = -1.0;
  ASSERT_TRUE(ros::service::call("sim/set_state", bad));
  EXPECT_FALSE(bad.response.success);
  const std::size_t k = odom_.size();
  ASSERT_TRUE(waitFor([&] { return odom_.size() > k; }, 5.0));
  EXPECT_GT(odom_.back().pose.pose.position.x, 0.5);  // still the state set above, falling from 3 m
  EXPECT_GT(odom_.back().pose.pose.position.z, 0.0);
}

TEST_F(TimeTest, LockstepAdvancesExactlyOncePerCommand)
{
  const double period = param("lockstep_period");
  ASSERT_EQ(odom_.size(), 1u) << "lockstep must publish only the initial state before the first command";
  pauseFor(0.3);
  ASSERT_EQ(odom_.size(), 1u) << "advanced without a command";
  const ros::Time t0 = odom_.back().header.stamp;
  EXPECT_EQ(t0, ros::Time(0, 0));
  for (int i = 1; i <= 50; ++i)
  {
    // A controller's loop: wait for the state, answer with a command.
    command(650.0);
    ASSERT_TRUE(waitFor([&] { return odom_.size() == static_cast<std::size_t>(i + 1); }, 5.0)) << i;
    EXPECT_EQ((odom_.back().header.stamp - t0).toNSec(), std::llround(i * period * 1e9)) << i;
  }
  // No command, no progress; a rejected command does not advance either.
  pauseFor(0.3);
  EXPECT_EQ(odom_.size(), 51u);
  command(std::nan(""));
  pauseFor(0.3);
  EXPECT_EQ(odom_.size(), 51u);
  // Ten commands at once advance exactly ten periods.
  for (int i = 0; i < 10; ++i)
    command(650.0);
  ASSERT_TRUE(waitFor([&] { return odom_.size() == 61u; }, 5.0));
  pauseFor(0.3);
  EXPECT_EQ(odom_.size(), 61u);
  EXPECT_EQ((odom_.back().header.stamp - t0).toNSec(), std::llround(60 * period * 1e9));
  // /clock follows the lockstep.
  ASSERT_FALSE(clock_.empty());
  EXPECT_EQ(clock_.back(), odom_.back().header.stamp);
}

TEST_F(TimeTest, LockstepClockOncePerPeriodWhenThinned)
{
  // time_lockstep_clock.test: lockstep with clock_wall_rate > 0, clock_rate 1000 and
  // periods of 10 steps: after the start, exactly one /clock per period, at its end.
  const double period = param("lockstep_period");
  ASSERT_GT(param("clock_wall_rate"), 0.0);
  ASSERT_GT(param("clock_rate") * period, 1.5) << "the periods must hold more than one /clock step";
  ASSERT_EQ(odom_.size(), 1u);
  const int periods = 30;
  for (int i = 1; i <= periods; ++i)
  {
    command(650.0);
    ASSERT_TRUE(waitFor([&] { return odom_.size() == static_cast<std::size_t>(i + 1); }, 5.0)) << i;
  }
  ASSERT_TRUE(waitFor([&] { return !clock_.empty() && clock_.back() == odom_.back().header.stamp; }, 5.0))
      << "no /clock at the end of the last period";
  pauseFor(0.3);  // what is still on its way
  std::vector<ros::Time> after_start;
  for (const ros::Time& t : clock_)
    if (t > ros::Time(0, 0))
      after_start.push_back(t);
  ASSERT_EQ(after_start.size(), static_cast<std::size_t>(periods)) << "not one /clock per period";
  for (int i = 0; i < periods; ++i)
    EXPECT_EQ(after_start[i].toNSec(), std::llround((i + 1) * period * 1e9)) << i;
}

TEST_F(TimeTest, WindAndWrenchActAsTheModelSays)
{
  // Lockstep from a hover with the ground off (disturbances.yaml): every period is
  // exactly 10 ms, so the closed forms of eqs. (10) and (21) can be checked.
  const double m = param("mass"), A = param("linear_drag/x"), T = m / A;
  const double hover = std::sqrt(m * param("gravity") / (4 * param("thrust_coefficient")));
  auto advance = [&](int periods)
  {
    for (int i = 0; i < periods; ++i)
    {
      const std::size_t n = odom_.size();
      command(hover);
      ASSERT_TRUE(waitFor([&] { return odom_.size() > n; }, 10.0));
    }
  };
  ros::Publisher wind = nh_.advertise<geometry_msgs::Vector3Stamped>("wind", 10);
  ros::Publisher wrench = nh_.advertise<geometry_msgs::WrenchStamped>("external_wrench", 10);
  ASSERT_TRUE(waitFor([&] { return wind.getNumSubscribers() > 0 && wrench.getNumSubscribers() > 0; }, 10.0));

  // A world-frame force F along x: v_x(t) = (F / A) (1 - e^(-t/T)).
  geometry_msgs::WrenchStamped push;
  push.header.frame_id = "world";
  push.wrench.force.x = 0.2;
  wrench.publish(push);
  pauseFor(0.2);  // delivered before the next command
  const double x0 = odom_.back().twist.twist.linear.x;
  ASSERT_EQ(x0, 0.0);
  advance(50);
  EXPECT_NEAR(odom_.back().twist.twist.linear.x, 0.2 / A * (1 - std::exp(-0.5 / T)), 1e-9);
  EXPECT_NEAR(odom_.back().twist.twist.linear.y, 0.0, 1e-12);
  // wrench_duration = 0.5 s: it has ended now, and drag slows the vehicle: v(t) = v0 e^(-t/T).
  const double v0 = odom_.back().twist.twist.linear.x;
  advance(20);
  EXPECT_NEAR(odom_.back().twist.twist.linear.x, v0 * std::exp(-0.2 / T), 1e-9);

  // A wrench in a frame the simulator does not know is rejected.
  push.header.frame_id = "elsewhere";
  wrench.publish(push);
  // Wind of 2 m/s along -y: the vehicle drifts towards it with time constant m / A.
  geometry_msgs::Vector3Stamped air;
  air.header.frame_id = "world";
  air.vector.y = -2.0;
  wind.publish(air);
  pauseFor(0.2);
  const double vx = odom_.back().twist.twist.linear.x, vy = odom_.back().twist.twist.linear.y;
  ASSERT_EQ(vy, 0.0);
  advance(100);
  EXPECT_NEAR(odom_.back().twist.twist.linear.y, -2.0 * (1 - std::exp(-1.0 / T)), 1e-9);
  EXPECT_NEAR(odom_.back().twist.twist.linear.x, vx * std::exp(-1.0 / T), 1e-9);  // the rejected wrench did nothing
}

TEST(ClockBound, FasterThanRealTimeClockStaysWithinItsWallRate)
{
  // time_clock_bound.test: the node as /clock source at real_time_factor 1000, started
  // paused. /clock is not timed here: every /clock after the start has a deadline on the
  // node's schedule between the unpause and the pause, 1 / clock_wall_rate apart (and
  // one more at the pause), so a count against that window of wall time is a bound.
  ros::NodeHandle nh;
  std::vector<ros::Time> clock;
  std::uint64_t steps = 0;
  bool paused = false;
  int steady_reports = 0;  ///< reports in a row, paused, with the step count of the one before
  const ros::Subscriber clock_sub = nh.subscribe<rosgraph_msgs::Clock>(
      "/clock", 100000, [&](const rosgraph_msgs::Clock::ConstPtr& m) { clock.push_back(m->clock); });
  const ros::Subscriber diagnostics_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100,
      [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m)
      {
        for (const auto& status : m->status)
        {
          bool has_steps = false;
          std::uint64_t report_steps = 0;
          for (const auto& kv : status.values)
          {
            if (kv.key == "physics steps")
            {
              report_steps = std::stoull(kv.value);
              has_steps = true;
            }
            else if (kv.key == "paused")
              paused = kv.value == "True" || kv.value == "true" || kv.value == "1";
          }
          if (!has_steps)
            continue;
          steady_reports = paused && report_steps == steps ? steady_reports + 1 : 0;
          steps = report_steps;
        }
      });
  const double factor = param("real_time_factor"), wall_rate = param("clock_wall_rate");
  const double clock_rate = param("clock_rate"), time_step = 1.0 / param("physics_rate");
  ASSERT_GT(wall_rate, 0.0);
  ASSERT_GT(factor * clock_rate, 10.0 * wall_rate) << "the bound must bite";
  // /clock is not latched: the one of step 0 is here only if this subscription was
  // connected in time.
  ASSERT_TRUE(quadcopter_sim_test::waitFor([&] { return paused; }, kStartupDeadline))
      << "no /diagnostics of the paused node";
  quadcopter_sim_test::spinFor(0.5);
  const std::size_t at_start = clock.size();
  ASSERT_LE(at_start, 1u) << "more than the /clock of step 0 while paused";

  std_srvs::Empty empty;
  ASSERT_TRUE(ros::service::waitForService("sim/unpause", ros::Duration(10.0)));
  const ros::WallTime start = ros::WallTime::now();
  ASSERT_TRUE(ros::service::call("sim/unpause", empty));
  quadcopter_sim_test::spinFor(3.0);
  ASSERT_TRUE(ros::service::call("sim/pause", empty));
  const ros::WallTime end = ros::WallTime::now();
  // Paused, the step count stands still: the same in two reports in a row.
  steady_reports = 0;
  ASSERT_TRUE(quadcopter_sim_test::waitFor([&] { return steady_reports >= 1; }, 10.0))
      << "the step count does not stand still while paused";
  quadcopter_sim_test::spinFor(0.5);  // what is still on its way

  const double window = (end - start).toSec();
  const std::size_t published = clock.size() - at_start;
  std::cerr << "note: " << published << " /clock messages in " << window << " s of wall time (bound " << wall_rate
            << " Hz), " << steps * time_step << " s simulated" << std::endl;
  EXPECT_LE(static_cast<double>(published), window * wall_rate * 1.01 + 3.0) << "more /clock than the bound";
  EXPECT_GE(published, 10u) << "the node hardly ran";
  ASSERT_FALSE(clock.empty());
  if (at_start == 1)
  {
    EXPECT_EQ(clock.front(), ros::Time(0, 0));
  }
  // Increasing, never further apart than the throttle allows (so none was lost): the
  // first step due on the simulated schedule once 1 / clock_wall_rate of the schedule's
  // wall time has passed, factor / clock_wall_rate of simulated time.
  const double widest = factor / wall_rate + 1.0 / clock_rate + 1e-6;
  EXPECT_LE(clock.front().toSec(), widest) << "the first /clock after the one of step 0";
  for (std::size_t i = 1; i < clock.size(); ++i)
  {
    ASSERT_GT(clock[i], clock[i - 1]) << i;
    ASSERT_LE((clock[i] - clock[i - 1]).toSec(), widest) << i;
  }
  // The /clock at the pause is the simulated time the node stands at.
  EXPECT_NEAR(clock.back().toSec(), static_cast<double>(steps) * time_step, 1e-6);
  EXPECT_GT(static_cast<double>(steps) * time_step, 10.0 * factor / wall_rate) << "too short a run to check";
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_time_control");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
