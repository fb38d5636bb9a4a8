#include "quadcopter_sim/ros/engine/wall_clock_pacer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <ros/ros.h>

#include "quadcopter_sim/ros/interface/conversions.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
double WallClockPacer::now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::chrono::steady_clock::time_point WallClockPacer::toTimePoint(double seconds)
{
  return std::chrono::steady_clock::time_point(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds)));
}

WallClockPacer::WallClockPacer(double time_step, double real_time_factor, double lossless_factor, bool clock_source,
                               double clock_wall_rate)
  : lossless_factor_(lossless_factor)
  , clock_source_(clock_source)
  , clock_wall_rate_(ClockThrottle(clock_wall_rate).wallRate())
  , factor_(real_time_factor)
  , schedule_(time_step, real_time_factor > 0.0 ? real_time_factor : lossless_factor, &WallClockPacer::now)
{
}

void WallClockPacer::throttleClock(Engine& engine)
{
  // At real time and slower /clock follows the schedule alone, as the outputs do.
  engine.throttleClock(schedule_.realTimeFactor() > 1.0 ? clock_wall_rate_ : 0.0, &schedule_);
}

namespace
{
/// Ties the stamps to ROS time again: the step at simulated `time` gets the stamp
/// ros::Time::now(), unless that would move the stamps back. Stamps never go back: at
/// a factor above 1 they run ahead of ROS time, and re-tying them to it would jump
/// them back by all they gained (a tf listener drops a transform older than the one it
/// has; a bag's order breaks). Then they stay where they are, still ahead.
void retieStamps(Engine& engine, double time)
{
  const ros::Time tied = stampAt(ros::Time::now(), -time);
  if (tied > engine.origin())
    engine.setOrigin(tied);
}
}  // namespace

std::uint64_t WallClockPacer::stamp(const EngineInput& input, std::uint64_t open)
{
  (void)input;
  if (paused_ || !schedule_.anchored() || !engine_)
    return open;
  const std::uint64_t next_output = engine_->nextOutputStep(open);
  return std::max(open, std::min(schedule_.lastPassedStep(open), next_output - 1));
}

void WallClockPacer::onPause(Engine& engine, bool paused)
{
  // A throttled /clock may stand up to its gap behind the state: paused, it shows the
  // time the simulation stands at.
  if (paused && engine.clockThrottled())
    engine.publishClock();
  engine.queue().locked(
      [&]
      {
        paused_ = paused;
        if (!paused)
          schedule_.resume(engine.steps());  // no catching up on the paused time
      });
}

InputResult WallClockPacer::setRealTimeFactor(Engine& engine, double factor)
{
  if (!std::isfinite(factor) || factor < 0.0)
    return { InputStatus::kRejected,
             "rejected: real_time_factor must be finite and >= 0 (0 = as fast as possible without losing "
             "messages); got " +
                 std::to_string(factor) };
  const double effective = factor > 0.0 ? factor : lossless_factor_;
  engine.queue().locked([&] { schedule_.setRealTimeFactor(effective, engine.steps()); });
  throttleClock(engine);
  if (!clock_source_)
  {
    // Stamps follow ROS time: the current step's stamp becomes now (never earlier).
    retieStamps(engine, engine.time());
  }
  factor_ = factor;
  engine.log(0).info("real-time factor %g%s", factor, factor > 0.0 ? "" : " (as fast as possible without losing messages)");
  return {};
}

void WallClockPacer::run(Engine& engine, const std::atomic<bool>& running)
{
  engine.queue().locked(
      [&]
      {
        engine_ = &engine;
        paused_ = engine.paused();
      });
  // The engine as time source starts its clock at 0; otherwise stamps are the ROS
  // (wall) time at start plus the simulated time.
  engine.setOrigin(clock_source_ ? ros::Time(0, 0) : stampAt(ros::Time::now(), -engine.time()));
  engine.begin();
  engine.queue().locked([&] { schedule_.anchor(engine.steps()); });
  throttleClock(engine);  // the /clock of the start counts as the last one
  while (running)
  {
    if (engine.paused())
    {
      // Nothing is integrated and /clock stands still; inputs are still taken.
      engine.queue().waitUntil(std::chrono::steady_clock::now() + std::chrono::milliseconds(100));
      engine.applyDue();
      continue;
    }
    const std::uint64_t done = engine.steps();
    std::uint64_t target = 0;
    double deadline = 0.0;
    engine.queue().locked(
        [&]
        {
          target = schedule_.wakeTarget(done, engine.nextOutputStep(done));
          deadline = schedule_.deadline(target);
        });
    if (engine.queue().waitUntil(toTimePoint(deadline)))
    {
      // Woken before the deadline (a service, stop): integrate the steps whose
      // deadlines have passed, then the input stamped with one of them applies.
      const std::uint64_t passed = engine.queue().locked([&] { return schedule_.lastPassedStep(done); });
      if (passed < target)
      {
        engine.advance(passed);
        engine.applyDue();
        continue;
      }
    }
    const WallClockSchedule::Arrival arrival = engine.queue().locked([&] { return schedule_.arrive(target); });
    if (arrival.reset || arrival.clock_jump)
    {
      ++engine.counters().schedule_resets;
      if (!clock_source_)
      {
        // Stamps follow ROS time: the target's stamp becomes now (never earlier).
        retieStamps(engine, engine.time() + static_cast<double>(target - done) * engine.timeStep());
      }
      if (!warned_)
      {
        engine.log(0).warn(
            "fell %.0f physics steps behind schedule; skipping ahead instead of catching up (warned once; "
            "/diagnostics counts the schedule resets)",
            arrival.behind_steps);
        warned_ = true;
      }
    }
    const auto due = toTimePoint(arrival.deadline);
    engine.advance(target, &due);
    engine.applyDue();
  }
  engine.queue().locked(
      [&]
      {
        schedule_.clear();
        engine_ = nullptr;
      });
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
