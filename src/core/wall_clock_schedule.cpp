#include "quadcopter_sim/wall_clock_schedule.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace quadcopter_sim
{
namespace
{
void requirePositive(const char* name, double value)
{
  if (!std::isfinite(value) || value <= 0.0)
    throw std::invalid_argument(std::string("WallClockSchedule: ") + name + " must be finite and > 0 (got " +
                                std::to_string(value) + ")");
}
}  // namespace

WallClockSchedule::WallClockSchedule(double time_step, double real_time_factor, ClockFunction clock)
  : time_step_(time_step), clock_(std::move(clock))
{
  requirePositive("time_step", time_step);
  if (!clock_)
    throw std::invalid_argument("WallClockSchedule: no clock given");
  setFactor(real_time_factor);
}

void WallClockSchedule::setFactor(double real_time_factor)
{
  requirePositive("real_time_factor", real_time_factor);
  factor_ = real_time_factor;
  period_ = time_step_ / factor_;
  // Catch up after a hiccup of up to kCatchUpTime of clock time (at least
  // kMinCatchUpSteps, at most kMaxCatchUpSteps steps); beyond that, skip ahead. Faster
  // than real time the exact factor matters less than not flooding the subscribers
  // with a burst: then kMinCatchUpSteps.
  catch_up_limit_ = factor_ > 1.0 ? static_cast<double>(kMinCatchUpSteps)
                                  : std::min(static_cast<double>(kMaxCatchUpSteps),
                                             std::max(static_cast<double>(kMinCatchUpSteps), kCatchUpTime / period_));
  max_steps_per_wake_ = static_cast<std::uint64_t>(
      std::clamp(std::floor(kMaxWakeTime / period_), 1.0, static_cast<double>(kMinCatchUpSteps)));
}

void WallClockSchedule::anchor(std::uint64_t step)
{
  anchor(step, clock_());
}

void WallClockSchedule::anchor(std::uint64_t step, double time)
{
  anchored_ = true;
  anchor_step_ = step;
  anchor_time_ = time;
  last_reading_ = time;
}

void WallClockSchedule::setRealTimeFactor(double real_time_factor, std::uint64_t current_step)
{
  setFactor(real_time_factor);
  if (anchored_)
    anchor(current_step);
}

std::uint64_t WallClockSchedule::wakeTarget(std::uint64_t current_step, std::uint64_t next_output_step) const
{
  const std::uint64_t furthest = current_step + max_steps_per_wake_;
  return std::max(current_step + 1, std::min(next_output_step, furthest));
}

std::uint64_t WallClockSchedule::lastPassedStep(std::uint64_t current_step) const
{
  if (!anchored_)
    return current_step;
  const double now = clock_();
  if (deadline(current_step + 1) > now)
    return current_step;
  // Estimated from the period, then corrected by the exact test deadline(n) <= now.
  const double steps_since_anchor = std::floor((now - anchor_time_) / period_);
  const double estimate = static_cast<double>(anchor_step_) + steps_since_anchor;
  std::uint64_t n = estimate > static_cast<double>(current_step) ? static_cast<std::uint64_t>(estimate) : current_step;
  while (n > current_step && deadline(n) > now)
    --n;
  while (deadline(n + 1) <= now)
    ++n;
  return n;
}

std::uint64_t WallClockSchedule::firstStepAtOrAfter(double time, std::uint64_t current_step) const
{
  std::uint64_t n = current_step + 1;
  if (!(deadline(n) < time))
    return n;
  // Estimated from the period, then corrected by the exact test deadline(n) >= time.
  const double estimate = static_cast<double>(anchor_step_) + std::ceil((time - anchor_time_) / period_);
  if (estimate >= 1.8e19)
    return std::numeric_limits<std::uint64_t>::max();
  if (estimate > static_cast<double>(n))
    n = static_cast<std::uint64_t>(estimate);
  while (n > current_step + 1 && deadline(n - 1) >= time)
    --n;
  while (deadline(n) < time)
    ++n;
  return n;
}

WallClockSchedule::Arrival WallClockSchedule::arrive(std::uint64_t target)
{
  Arrival a;
  a.now = clock_();
  if (!anchored_)
    anchor(target, a.now);
  a.deadline = deadline(target);
  a.behind_steps = (a.now - a.deadline) / period_;
  if (a.now < last_reading_)
  {
    // The clock went back: the deadlines ahead would be far in the future.
    a.clock_jump = true;
    ++clock_jumps_;
  }
  else if (a.behind_steps > catch_up_limit_)
  {
    // Suspended or overloaded: give up the lost time rather than run a burst.
    a.reset = true;
    ++resets_;
  }
  if (a.clock_jump || a.reset)
  {
    anchor(target, a.now);
    a.deadline = a.now;
  }
  last_reading_ = a.now;
  return a;
}

}  // namespace quadcopter_sim
