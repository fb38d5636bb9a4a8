#include "quadcopter_sim/external_clock_schedule.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "quadcopter_sim/parameters.h"

namespace quadcopter_sim
{
ExternalClockSchedule::ExternalClockSchedule(double time_step, std::uint64_t max_catch_up_steps)
  : time_step_(time_step), max_catch_up_steps_(max_catch_up_steps)
{
  if (!std::isfinite(time_step) || !(time_step > 0.0))
    throw std::invalid_argument("ExternalClockSchedule: time_step must be finite and > 0 s (got " +
                                formatNumber(time_step) + ")");
  if (max_catch_up_steps < 1)
    throw std::invalid_argument("ExternalClockSchedule: max_catch_up_steps must be at least 1");
}

std::uint64_t ExternalClockSchedule::dueStep(double reading) const
{
  if (!anchored_ || !std::isfinite(reading))
    return anchored_ ? anchor_step_ : 0;
  // Step j is due once reading >= R + (j - S - 1/2) * dt: the largest such j.
  const double ahead = std::floor((reading - anchor_reading_) / time_step_ + 0.5);
  if (ahead <= 0.0)
    return anchor_step_;
  const double due = static_cast<double>(anchor_step_) + ahead;
  if (due >= 1.8e19)  // beyond std::uint64_t (a reading of 1e300 s)
    return std::numeric_limits<std::uint64_t>::max();
  return anchor_step_ + static_cast<std::uint64_t>(ahead);
}

ExternalClockSchedule::Due ExternalClockSchedule::onReading(double reading, std::uint64_t current_step, bool paused)
{
  Due due;
  due.target = current_step;
  if (!std::isfinite(reading))
    return due;
  if (!anchored_)
  {
    anchor(reading, current_step);
    due.anchored = true;
  }
  else
  {
    // Behind the current step by more than one step: the clock went back.
    const double since_anchor = (reading - anchor_reading_) / time_step_;
    const double current = static_cast<double>(current_step) - static_cast<double>(anchor_step_);
    if (since_anchor < current - 1.0)
    {
      anchor(reading, current_step);
      due.anchored = true;
      due.clock_jump = true;
      ++clock_jumps_;
    }
  }
  if (paused)
  {
    // Follow the clock without stepping: nothing is owed for the paused time.
    anchor(reading, current_step);
    due.anchored = true;
    return due;
  }
  if (!begun_)
  {
    begun_ = true;
    due.begin = true;
  }
  const std::uint64_t step = dueStep(reading);
  if (step <= current_step)
    return due;
  if (step - current_step > max_catch_up_steps_)
  {
    due.target = current_step + max_catch_up_steps_;
    due.skipped = true;
    anchor(reading, due.target);
    ++resets_;
    return due;
  }
  due.target = step;
  return due;
}

}  // namespace quadcopter_sim
