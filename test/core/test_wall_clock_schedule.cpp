// The wall-clock schedule with a clock the test moves by hand: absolute deadlines, the
// catch-up bound and the resets beyond it, re-anchoring on a factor change, on resume
// and on a clock that jumps back, and a pacer loop that does not drift.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "quadcopter_sim/output_schedule.h"
#include "quadcopter_sim/wall_clock_schedule.h"
#include "test_util.h"

namespace quadcopter_sim
{
namespace
{
using test::kSeed;

/// Deadlines are sums of a few products of doubles of order 1..1e3 s.
constexpr double kTimeTolerance = 1e-9;  // [s]
constexpr double kStep = 1e-3;           // 1 kHz physics [s]

/// A clock that stands still until the test moves it.
struct ManualClock
{
  double now = 100.0;  // any origin [s]
  WallClockSchedule::ClockFunction function()
  {
    return [this] { return now; };
  }
};

TEST(WallClockSchedule, RejectsBadArguments)
{
  ManualClock clock;
  EXPECT_THROW(WallClockSchedule(0.0, 1.0, clock.function()), std::invalid_argument);
  EXPECT_THROW(WallClockSchedule(kStep, 0.0, clock.function()), std::invalid_argument);
  EXPECT_THROW(WallClockSchedule(kStep, std::nan(""), clock.function()), std::invalid_argument);
  EXPECT_THROW(WallClockSchedule(kStep, 1.0, WallClockSchedule::ClockFunction()), std::invalid_argument);
  WallClockSchedule schedule(kStep, 2.0, clock.function());
  EXPECT_THROW(schedule.setRealTimeFactor(-1.0, 0), std::invalid_argument);
  EXPECT_EQ(schedule.realTimeFactor(), 2.0) << "a rejected factor changes nothing";
}

TEST(WallClockSchedule, PeriodAndBoundsFollowTheFactor)
{
  ManualClock clock;
  const WallClockSchedule real_time(kStep, 1.0, clock.function());
  EXPECT_DOUBLE_EQ(real_time.period(), 1e-3);
  EXPECT_EQ(real_time.catchUpLimit(), 100.0);   // 20 ms is 20 steps: at least 100
  EXPECT_EQ(real_time.maxStepsPerWake(), 10u);  // 10 ms of steps

  const WallClockSchedule fine(5e-6, 1.0, clock.function());  // 200 kHz physics
  EXPECT_EQ(fine.catchUpLimit(), 2000.0);                     // 20 ms would be 4000 steps: the burst cap
  EXPECT_EQ(fine.maxStepsPerWake(), 100u);

  const WallClockSchedule medium(1e-4, 1.0, clock.function());
  EXPECT_NEAR(medium.catchUpLimit(), 200.0, 1e-9);  // 20 ms of steps

  const WallClockSchedule fast(kStep, 50.0, clock.function());
  EXPECT_DOUBLE_EQ(fast.period(), 2e-5);
  EXPECT_EQ(fast.catchUpLimit(), 100.0) << "faster than real time: never more than 100 steps";
  EXPECT_EQ(fast.maxStepsPerWake(), 100u);

  const WallClockSchedule slow(kStep, 0.01, clock.function());
  EXPECT_EQ(slow.maxStepsPerWake(), 1u);
}

TEST(WallClockSchedule, DeadlinesAreAbsolute)
{
  ManualClock clock;
  WallClockSchedule schedule(kStep, 0.5, clock.function());
  EXPECT_FALSE(schedule.anchored());
  clock.now = 7.0;
  schedule.anchor(40);
  EXPECT_TRUE(schedule.anchored());
  EXPECT_EQ(schedule.anchorStep(), 40u);
  EXPECT_EQ(schedule.anchorTime(), 7.0);
  EXPECT_NEAR(schedule.deadline(40), 7.0, kTimeTolerance);
  EXPECT_NEAR(schedule.deadline(50), 7.0 + 10 * 2e-3, kTimeTolerance);
  EXPECT_NEAR(schedule.deadline(30), 7.0 - 10 * 2e-3, kTimeTolerance);
  // Late arrivals below the bound leave every deadline where it was: no drift. (The
  // lateness drops by less than a period from one step to the next: a monotonic clock.)
  for (std::uint64_t target = 41; target < 1000; ++target)
  {
    clock.now = schedule.deadline(target) + 0.45 * schedule.period() * (target % 3);
    const WallClockSchedule::Arrival a = schedule.arrive(target);
    ASSERT_FALSE(a.reset || a.clock_jump);
    ASSERT_NEAR(a.deadline, 7.0 + static_cast<double>(target - 40) * 2e-3, kTimeTolerance);
    ASSERT_NEAR(a.behind_steps, 0.45 * (target % 3), 1e-6);
  }
  EXPECT_EQ(schedule.anchorStep(), 40u);
}

TEST(WallClockSchedule, CatchesUpWithinTheBoundAndResetsBeyondIt)
{
  ManualClock clock;
  WallClockSchedule schedule(kStep, 1.0, clock.function());
  schedule.anchor(0);
  const double start = clock.now;
  // 99.5 steps late: caught up (the pacer steps at once to the target).
  clock.now = schedule.deadline(10) + 99.5 * kStep;
  WallClockSchedule::Arrival a = schedule.arrive(10);
  EXPECT_FALSE(a.reset);
  EXPECT_NEAR(a.deadline, start + 10 * kStep, kTimeTolerance);
  EXPECT_EQ(schedule.resets(), 0u);
  // 100.5 steps late: beyond the bound; the target is due now, the lost time given up.
  clock.now = schedule.deadline(20) + 100.5 * kStep;
  a = schedule.arrive(20);
  EXPECT_TRUE(a.reset);
  EXPECT_FALSE(a.clock_jump);
  EXPECT_NEAR(a.behind_steps, 100.5, 1e-6);
  EXPECT_EQ(a.deadline, clock.now);
  EXPECT_EQ(schedule.resets(), 1u);
  EXPECT_EQ(schedule.anchorStep(), 20u);
  EXPECT_NEAR(schedule.deadline(30), clock.now + 10 * kStep, kTimeTolerance);
}

TEST(WallClockSchedule, SuspensionIsOneReset)
{
  // The process stopped for 10 s (SIGSTOP, a laptop lid): one reset, not 10000 steps.
  ManualClock clock;
  WallClockSchedule schedule(kStep, 1.0, clock.function());
  schedule.anchor(0);
  clock.now += 10.0 + 0.5 * kStep;
  EXPECT_EQ(schedule.lastPassedStep(0), 10000u) << "before arrival the passed steps are counted as owed";
  const WallClockSchedule::Arrival a = schedule.arrive(1);
  EXPECT_TRUE(a.reset);
  EXPECT_EQ(schedule.resets(), 1u);
  EXPECT_EQ(schedule.lastPassedStep(1), 1u) << "after it nothing is owed";
}

TEST(WallClockSchedule, ClockJumpBackReanchors)
{
  ManualClock clock;
  WallClockSchedule schedule(kStep, 1.0, clock.function());
  schedule.anchor(0);
  clock.now = schedule.deadline(5);
  EXPECT_FALSE(schedule.arrive(5).clock_jump);
  clock.now -= 3600.0;  // an hour back
  const WallClockSchedule::Arrival a = schedule.arrive(6);
  EXPECT_TRUE(a.clock_jump);
  EXPECT_FALSE(a.reset);
  EXPECT_EQ(schedule.clockJumps(), 1u);
  EXPECT_EQ(schedule.resets(), 0u);
  EXPECT_EQ(a.deadline, clock.now);
  EXPECT_NEAR(schedule.deadline(7), clock.now + kStep, kTimeTolerance) << "the next step is one period away";
}

TEST(WallClockSchedule, FactorChangeContinuesWithoutAJump)
{
  ManualClock clock;
  WallClockSchedule schedule(kStep, 1.0, clock.function());
  schedule.anchor(0);
  clock.now = schedule.deadline(500);
  schedule.setRealTimeFactor(20.0, 500);
  EXPECT_EQ(schedule.realTimeFactor(), 20.0);
  EXPECT_DOUBLE_EQ(schedule.period(), 5e-5);
  EXPECT_EQ(schedule.anchorStep(), 500u);
  EXPECT_NEAR(schedule.deadline(501), clock.now + 5e-5, kTimeTolerance);
  EXPECT_NEAR(schedule.deadline(600), clock.now + 100 * 5e-5, kTimeTolerance);
  EXPECT_EQ(schedule.resets(), 0u) << "a factor change is not a reset";
  EXPECT_EQ(schedule.maxStepsPerWake(), 100u);
}

TEST(WallClockSchedule, ResumeOwesNothingForThePause)
{
  ManualClock clock;
  WallClockSchedule schedule(kStep, 1.0, clock.function());
  schedule.anchor(0);
  clock.now = schedule.deadline(200);
  clock.now += 5.0;  // paused for 5 s at step 200
  schedule.resume(200);
  EXPECT_EQ(schedule.lastPassedStep(200), 200u);
  EXPECT_NEAR(schedule.deadline(201), clock.now + kStep, kTimeTolerance);
  EXPECT_EQ(schedule.resets(), 0u);
}

TEST(WallClockSchedule, LastPassedStepIsExactAtTheDeadlines)
{
  ManualClock clock;
  WallClockSchedule schedule(kStep, 0.37, clock.function());
  clock.now = 1234.5;
  schedule.anchor(1000);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> later(0.0, 2.0);
  for (int trial = 0; trial < 2000; ++trial)
  {
    clock.now = 1234.5 + later(rng);
    std::uint64_t expected = 1000;
    while (schedule.deadline(expected + 1) <= clock.now)
      ++expected;
    ASSERT_EQ(schedule.lastPassedStep(1000), expected) << "at " << clock.now;
    // Exactly at a deadline, that step has passed; just before it, not.
    clock.now = schedule.deadline(1000 + static_cast<std::uint64_t>(trial) + 1);
    ASSERT_EQ(schedule.lastPassedStep(1000), 1000u + static_cast<std::uint64_t>(trial) + 1);
    clock.now = std::nextafter(clock.now, 0.0);
    ASSERT_EQ(schedule.lastPassedStep(1000), 1000u + static_cast<std::uint64_t>(trial));
  }
  EXPECT_EQ(schedule.lastPassedStep(5000), 5000u) << "never before the current step";
}

TEST(WallClockSchedule, FirstStepAtOrAfterATimeEqualsAScan)
{
  ManualClock clock;
  clock.now = 3.2e7;  // a year since boot
  WallClockSchedule schedule(kStep, 1000.0, clock.function());
  schedule.anchor(500);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> offset(-1e-3, 5e-3);
  for (int trial = 0; trial < 2000; ++trial)
  {
    const std::uint64_t current = 400 + static_cast<std::uint64_t>(trial);
    // Times between deadlines, and exactly at them.
    const double time = trial % 2 == 0 ? clock.now + offset(rng) : schedule.deadline(current + trial % 37);
    std::uint64_t n = current + 1;
    while (schedule.deadline(n) < time)
      ++n;
    ASSERT_EQ(schedule.firstStepAtOrAfter(time, current), n) << "trial " << trial;
  }
  EXPECT_EQ(schedule.firstStepAtOrAfter(-std::numeric_limits<double>::infinity(), 7), 8u);
  EXPECT_EQ(schedule.firstStepAtOrAfter(std::numeric_limits<double>::infinity(), 7),
            std::numeric_limits<std::uint64_t>::max());
}

TEST(WallClockSchedule, WakeTargetIsTheNextOutputWithinTheWakeBound)
{
  ManualClock clock;
  const WallClockSchedule schedule(kStep, 1.0, clock.function());
  EXPECT_EQ(schedule.wakeTarget(100, 105), 105u);
  EXPECT_EQ(schedule.wakeTarget(100, 500), 110u);  // at most 10 steps (10 ms)
  EXPECT_EQ(schedule.wakeTarget(100, 100), 101u);  // never the current step again
}

TEST(WallClockSchedule, PacerLoopTracksTheFactorWithoutDrift)
{
  // The node's loop at factor 3 with imu at 200 Hz and odom at 100 Hz, each wake-up
  // late by a random 0..30 steps of jitter: after 20000 steps the simulated time is
  // within one step of factor x elapsed clock time, with no reset.
  ManualClock clock;
  const double factor = 3.0;
  WallClockSchedule schedule(kStep, factor, clock.function());
  OutputRates rates;
  const OutputSchedule outputs(rates);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> jitter(0.0, 30.0);
  const double start = clock.now;
  schedule.anchor(0);
  std::uint64_t step = 0;
  int wakes = 0;
  while (step < 20000)
  {
    const std::uint64_t target = schedule.wakeTarget(step, outputs.nextOutputStep(step));
    ASSERT_TRUE(outputs.anyDue(target) || target - step == schedule.maxStepsPerWake());
    // Late by the jitter, never earlier than the clock already is (it is monotonic).
    clock.now = std::max(clock.now, schedule.deadline(target) + jitter(rng) * schedule.period());
    const WallClockSchedule::Arrival a = schedule.arrive(target);
    ASSERT_FALSE(a.reset);
    step = target;
    ++wakes;
  }
  const double simulated = static_cast<double>(step) * kStep;
  const double elapsed = clock.now - start;
  EXPECT_NEAR(simulated, factor * elapsed, 31 * kStep) << "behind by at most the last jitter";
  EXPECT_EQ(wakes, 20000 / 5) << "one wake-up per imu sample";
  EXPECT_EQ(schedule.resets(), 0u);
}

}  // namespace
}  // namespace quadcopter_sim
