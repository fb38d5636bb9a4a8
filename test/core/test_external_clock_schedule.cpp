// The external-clock schedule with readings the test makes up (an injected clock):
// the steps due for each reading, the catch-up bound and the skip beyond it, a clock
// that jumps back or forward or stands still, pause and resume, a restart, and a
// pacer loop that follows a jittery clock for a simulated minute without drifting.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "quadcopter_sim/external_clock_schedule.h"
#include "test_util.h"

namespace quadcopter_sim
{
namespace
{
using test::kSeed;

constexpr double kStep = 1e-3;     // 1 kHz physics [s]
constexpr double kOrigin = 1.7e9;  // a bag recorded on the wall clock [s]
constexpr double kMessage = 0.01;  // rosbag play publishes /clock at 100 Hz [s]
/// Readings are made up a small fraction of a step away from a step's boundary, so the
/// rounding to the nearest step is not at a tie.
constexpr double kOffStep = 0.1 * kStep;  // [s]

using Due = ExternalClockSchedule::Due;

/// A stand-in for the engine: the step count the pacer advances.
struct Follower
{
  ExternalClockSchedule schedule { kStep };
  std::uint64_t step = 0;
  bool paused = false;
  int begins = 0;

  Due read(double reading)
  {
    const Due due = schedule.onReading(reading, step, paused);
    EXPECT_GE(due.target, step);
    EXPECT_LE(due.target - step, schedule.maxCatchUpSteps());
    begins += due.begin ? 1 : 0;
    step = due.target;  // the engine integrates up to the target
    return due;
  }
};

TEST(ExternalClockSchedule, RejectsBadArguments)
{
  EXPECT_THROW(ExternalClockSchedule(0.0), std::invalid_argument);
  EXPECT_THROW(ExternalClockSchedule(-kStep), std::invalid_argument);
  EXPECT_THROW(ExternalClockSchedule(std::nan("")), std::invalid_argument);
  EXPECT_THROW(ExternalClockSchedule(std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(ExternalClockSchedule(kStep, 0), std::invalid_argument);
  EXPECT_NO_THROW(ExternalClockSchedule(kStep, 1));
  EXPECT_EQ(ExternalClockSchedule(kStep).maxCatchUpSteps(), ExternalClockSchedule::kMaxCatchUpSteps);
}

TEST(ExternalClockSchedule, TheFirstReadingAnchorsAndBeginsWithoutAStep)
{
  Follower f;
  EXPECT_FALSE(f.schedule.anchored());
  EXPECT_EQ(f.schedule.dueStep(kOrigin), 0u);  // nothing before the first reading
  const Due first = f.read(kOrigin);
  EXPECT_TRUE(first.anchored);
  EXPECT_TRUE(first.begin);  // the initial state, stamped with the first reading
  EXPECT_FALSE(first.clock_jump);
  EXPECT_FALSE(first.skipped);
  EXPECT_EQ(first.target, 0u);
  EXPECT_TRUE(f.schedule.anchored());
  EXPECT_TRUE(f.schedule.begun());
  EXPECT_EQ(f.schedule.anchorReading(), kOrigin);
  EXPECT_EQ(f.schedule.anchorStep(), 0u);
  // Begins once only.
  EXPECT_FALSE(f.read(kOrigin + kMessage).begin);
  EXPECT_EQ(f.begins, 1);
}

TEST(ExternalClockSchedule, StepsUpToTheReadingRoundedToTheNearestStep)
{
  Follower f;
  f.read(kOrigin);
  // Deadlines: step j is due once the clock is past R + (j - 1/2) dt.
  EXPECT_EQ(f.read(kOrigin + 0.5 * kStep - kOffStep).target, 0u);
  EXPECT_EQ(f.read(kOrigin + 0.5 * kStep + kOffStep).target, 1u);
  EXPECT_EQ(f.read(kOrigin + 10.5 * kStep - kOffStep).target, 10u);
  EXPECT_EQ(f.read(kOrigin + 10.5 * kStep + kOffStep).target, 11u);
  const Due due = f.read(kOrigin + 2 * kMessage + kOffStep);
  EXPECT_EQ(due.target, 20u);
  EXPECT_FALSE(due.anchored);  // following, not re-anchoring
  EXPECT_EQ(f.schedule.dueStep(kOrigin + 55 * kStep + kOffStep), 55u);
  EXPECT_EQ(f.schedule.clockJumps(), 0u);
  EXPECT_EQ(f.schedule.resets(), 0u);
}

TEST(ExternalClockSchedule, AClockThatStandsStillDuesNothingAndCountsNothing)
{
  Follower f;
  f.read(kOrigin);
  ASSERT_EQ(f.read(kOrigin + kMessage + kOffStep).target, 10u);
  for (int i = 0; i < 50; ++i)  // the pacer's timeouts read the same time again
  {
    const Due due = f.read(kOrigin + kMessage + kOffStep);
    EXPECT_EQ(due.target, 10u);
    EXPECT_FALSE(due.anchored || due.begin || due.clock_jump || due.skipped);
  }
  // Back by less than a step (a clock with jitter) is no jump either.
  const Due jitter = f.read(kOrigin + kMessage - 0.9 * kStep);
  EXPECT_FALSE(jitter.clock_jump);
  EXPECT_EQ(jitter.target, 10u);
  EXPECT_EQ(f.schedule.clockJumps(), 0u);
  EXPECT_EQ(f.schedule.resets(), 0u);
}

TEST(ExternalClockSchedule, CatchesUpAtMostTheBoundAndSkipsTheRest)
{
  const std::uint64_t bound = ExternalClockSchedule::kMaxCatchUpSteps;
  Follower f;
  f.read(kOrigin);
  // Exactly the bound ahead: all of it, no skip.
  Due due = f.read(kOrigin + static_cast<double>(bound) * kStep + kOffStep);
  EXPECT_EQ(due.target, bound);
  EXPECT_FALSE(due.skipped);
  // One more than the bound: the bound, then the rest is skipped.
  const double reading = kOrigin + static_cast<double>(2 * bound + 1) * kStep + kOffStep;
  due = f.read(reading);
  EXPECT_EQ(due.target, 2 * bound);
  EXPECT_TRUE(due.skipped);
  EXPECT_EQ(f.schedule.resets(), 1u);
  EXPECT_EQ(f.schedule.anchorReading(), reading);  // the reading is now the time of the target
  EXPECT_EQ(f.schedule.anchorStep(), 2 * bound);
  EXPECT_EQ(f.read(reading).target, 2 * bound);  // the skipped step is not owed
  // A jump forward by an hour: one bound of steps, not 3.6 million.
  const double later = reading + 3600.0;
  due = f.read(later);
  EXPECT_TRUE(due.skipped);
  EXPECT_EQ(due.target, 3 * bound);
  EXPECT_EQ(f.schedule.resets(), 2u);
  // ... and from there the clock is followed as before.
  EXPECT_EQ(f.read(later + kMessage + kOffStep).target, 3 * bound + 10);
  EXPECT_EQ(f.schedule.clockJumps(), 0u);
  // A smaller bound, e.g. for a clock published rarely.
  ExternalClockSchedule small(kStep, 5);
  small.onReading(0.0, 0, false);
  due = small.onReading(6 * kStep + kOffStep, 0, false);
  EXPECT_TRUE(due.skipped);
  EXPECT_EQ(due.target, 5u);
}

TEST(ExternalClockSchedule, AJumpBackReanchorsAndCountsAndTheTimeGoesOn)
{
  Follower f;
  f.read(100.0);
  for (int i = 1; i <= 100; ++i)  // one second at 100 Hz
    f.read(100.0 + i * kMessage + kOffStep);
  ASSERT_EQ(f.step, 1000u);
  // rosbag play --loop: back to the start of the bag.
  const Due back = f.read(50.0);
  EXPECT_TRUE(back.clock_jump);
  EXPECT_TRUE(back.anchored);
  EXPECT_FALSE(back.begin);  // the state and the simulated time go on; no new start
  EXPECT_EQ(back.target, 1000u);
  EXPECT_EQ(f.schedule.clockJumps(), 1u);
  EXPECT_EQ(f.schedule.anchorReading(), 50.0);
  EXPECT_EQ(f.schedule.anchorStep(), 1000u);
  // Followed from the new time on.
  EXPECT_EQ(f.read(50.0 + kMessage + kOffStep).target, 1010u);
  EXPECT_EQ(f.read(50.0 + 2 * kMessage + kOffStep).target, 1020u);
  // Back by just over a step counts as well.
  EXPECT_TRUE(f.read(50.0 + 2 * kMessage - 1.5 * kStep).clock_jump);
  EXPECT_EQ(f.schedule.clockJumps(), 2u);
  EXPECT_EQ(f.schedule.resets(), 0u);
}

TEST(ExternalClockSchedule, PausedReadingsDueNothingAndNothingIsCaughtUpAfterwards)
{
  Follower f;
  f.paused = true;  // start_paused
  Due due = f.read(kOrigin);
  EXPECT_TRUE(due.anchored);
  EXPECT_FALSE(due.begin);        // the initial state waits for the first reading while running
  for (int i = 1; i <= 200; ++i)  // two seconds of the clock go by
  {
    due = f.read(kOrigin + i * kMessage + kOffStep);
    EXPECT_EQ(due.target, 0u);
    EXPECT_TRUE(due.anchored);  // the pause follows the clock
  }
  f.paused = false;
  due = f.read(kOrigin + 200 * kMessage + kOffStep);
  EXPECT_TRUE(due.begin);
  EXPECT_EQ(due.target, 0u);
  EXPECT_EQ(f.read(kOrigin + 201 * kMessage + kOffStep).target, 10u);  // from here, not 2010
  // Paused again while running, and resumed.
  f.paused = true;
  EXPECT_EQ(f.read(kOrigin + 300 * kMessage + kOffStep).target, 10u);
  f.paused = false;
  EXPECT_EQ(f.read(kOrigin + 301 * kMessage + kOffStep).target, 20u);
  EXPECT_EQ(f.begins, 1);
  EXPECT_EQ(f.schedule.clockJumps(), 0u);  // neither a jump nor a reset
  EXPECT_EQ(f.schedule.resets(), 0u);
}

TEST(ExternalClockSchedule, APauseThatStopsTheStepsShortIsFollowedFromWhereTheyStopped)
{
  // The engine applies a queued pause between steps, so it can stop before the target.
  ExternalClockSchedule s(kStep);
  s.onReading(0.0, 0, false);
  ASSERT_EQ(s.onReading(kMessage + kOffStep, 0, false).target, 10u);
  const Due paused = s.onReading(kMessage + kOffStep, 4, true);  // stopped at step 4
  EXPECT_EQ(paused.target, 4u);
  EXPECT_TRUE(paused.anchored);
  EXPECT_FALSE(paused.clock_jump);
  EXPECT_EQ(s.anchorStep(), 4u);
  EXPECT_EQ(s.onReading(2 * kMessage + kOffStep, 4, false).target, 14u);
}

TEST(ExternalClockSchedule, ARestartAnchorsAndBeginsAgainAndKeepsTheCounters)
{
  Follower f;
  f.read(10.0);
  f.read(10.0 + kMessage + kOffStep);
  f.read(5.0);  // a jump, counted
  ASSERT_EQ(f.schedule.clockJumps(), 1u);
  f.schedule.restart();
  EXPECT_FALSE(f.schedule.anchored());
  EXPECT_FALSE(f.schedule.begun());
  const Due due = f.read(1.0);  // earlier than anything before: an anchor, not a jump
  EXPECT_TRUE(due.anchored);
  EXPECT_TRUE(due.begin);
  EXPECT_FALSE(due.clock_jump);
  EXPECT_EQ(due.target, 10u);
  EXPECT_EQ(f.schedule.clockJumps(), 1u);
  EXPECT_EQ(f.read(1.0 + kMessage + kOffStep).target, 20u);
}

TEST(ExternalClockSchedule, NonFiniteReadingsAreIgnored)
{
  Follower f;
  Due due = f.read(std::nan(""));
  EXPECT_FALSE(due.anchored || due.begin);
  EXPECT_FALSE(f.schedule.anchored());
  f.read(kOrigin);
  f.read(kOrigin + kMessage + kOffStep);
  for (const double bad :
       { std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity() })
  {
    due = f.read(bad);
    EXPECT_EQ(due.target, 10u);
    EXPECT_FALSE(due.anchored || due.clock_jump || due.skipped);
  }
  EXPECT_EQ(f.schedule.anchorReading(), kOrigin);
  // A finite but absurd reading is a jump forward: bounded.
  due = f.read(1e300);
  EXPECT_TRUE(due.skipped);
  EXPECT_EQ(due.target, 10u + ExternalClockSchedule::kMaxCatchUpSteps);
}

TEST(ExternalClockSchedule, FollowsAJitteryClockForAMinuteWithoutDrift)
{
  // /clock at 100 Hz with up to a third of a step of jitter on each reading, from a
  // bag recorded on the wall clock (a large origin): after every reading the
  // simulated time since the start is the clock's rounded to the nearest step.
  std::mt19937 random(kSeed);
  std::uniform_real_distribution<double> jitter(-kStep / 3.0, kStep / 3.0);
  Follower f;
  f.read(kOrigin);
  const int messages = 6000;
  for (int i = 1; i <= messages; ++i)
  {
    const double elapsed = i * kMessage + jitter(random);
    const Due due = f.read(kOrigin + elapsed);
    EXPECT_FALSE(due.anchored || due.clock_jump || due.skipped) << i;
    EXPECT_EQ(f.step, static_cast<std::uint64_t>(std::llround(elapsed / kStep))) << i;
  }
  EXPECT_EQ(f.step, 60000u);
  EXPECT_EQ(f.schedule.clockJumps(), 0u);
  EXPECT_EQ(f.schedule.resets(), 0u);
}

}  // namespace
}  // namespace quadcopter_sim
