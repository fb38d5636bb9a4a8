// The wall-clock schedule of real-time pacing: when each physics step is due on a
// monotonic clock, at a real-time factor. ROS-free and clock-free: the clock is
// injected (a function returning seconds), so the schedule is unit-tested with a
// clock the test moves by hand, and the ROS layer injects std::chrono::steady_clock.
#pragma once

#include <cstdint>
#include <functional>

namespace quadcopter_sim
{
/// Absolute deadlines: step j is due at anchor + (j - anchor_step) * period, with
/// period = time_step / real_time_factor [s of the clock per step]. Because every
/// deadline is computed from the anchor, not from the previous one, the schedule does
/// not drift however long each step takes: after any time the simulated time is within
/// one step of factor x the clock time elapsed since the anchor.
///
/// The pacer's loop (one physics thread; see docs/time.md):
///
///     schedule.anchor(step);                          // at start
///     while (running) {
///       target = schedule.wakeTarget(step, output_schedule.nextOutputStep(step));
///       sleep until schedule.deadline(target);
///       const WallClockSchedule::Arrival a = schedule.arrive(target);
///       step the vehicles up to target; publish; lateness = clock - a.deadline
///     }
///
/// and an input arriving between two wake-ups first integrates the steps up to
/// min(lastPassedStep(step), nextOutputStep(step) - 1), then takes effect, so it changes
/// exactly the steps it would change if the thread woke for every step.
///
/// Re-anchoring (the deadline of the step given becomes the clock's time now, so no
/// step is owed for the time before):
///  - behind by more than catchUpLimit() steps on arrival (suspended, overloaded): the
///    lost time is given up instead of being run as a burst; counted in resets();
///  - the clock reads earlier than at the previous reading (a clock that jumped back,
///    which steady_clock never does): counted in clockJumps();
///  - a change of the real-time factor, and resuming after a pause: not counted.
///
/// Not thread-safe: the caller holds its lock, as for the vehicles it steps.
class WallClockSchedule
{
 public:
  /// Reads the clock: seconds on a monotonic time line (any origin).
  using ClockFunction = std::function<double()>;

  /// At least this many steps may be caught up after a late wake-up; faster than real
  /// time exactly this many (not flooding subscribers with a burst matters more there
  /// than the exact factor).
  static constexpr std::uint64_t kMinCatchUpSteps = 100;
  /// At real time or slower, up to this much clock time is caught up [s] ...
  static constexpr double kCatchUpTime = 0.02;
  /// ... but never more than this many steps in one burst.
  static constexpr std::uint64_t kMaxCatchUpSteps = 2000;
  /// A wake-up integrates at most this much clock time of steps [s] (and at most
  /// kMinCatchUpSteps, at least one), so pause and stop stay responsive when the outputs
  /// are slow.
  static constexpr double kMaxWakeTime = 0.01;

  /// `time_step` [s of simulated time per step] and `real_time_factor` (simulated
  /// seconds per clock second) finite and positive; `clock` not empty. Throws
  /// std::invalid_argument naming the bad argument. Not anchored until anchor().
  WallClockSchedule(double time_step, double real_time_factor, ClockFunction clock);

  /// The injected clock's time now [s].
  double now() const { return clock_(); }

  double timeStep() const { return time_step_; }
  double realTimeFactor() const { return factor_; }
  /// Clock time per step, time_step / real_time_factor [s].
  double period() const { return period_; }
  /// Behind by more than this many steps on arrival, the schedule re-anchors:
  /// kMinCatchUpSteps above real time, else min(kMaxCatchUpSteps,
  /// max(kMinCatchUpSteps, kCatchUpTime / period)).
  double catchUpLimit() const { return catch_up_limit_; }
  /// Most steps one wake-up integrates: clamp(floor(kMaxWakeTime / period), 1,
  /// kMinCatchUpSteps).
  std::uint64_t maxStepsPerWake() const { return max_steps_per_wake_; }

  /// Anchors the schedule: `step` is due now (or at `time` [s of the clock]).
  void anchor(std::uint64_t step);
  void anchor(std::uint64_t step, double time);
  /// Forgets the anchor (the pacer stopped); deadline() is then meaningless.
  void clear() { anchored_ = false; }
  bool anchored() const { return anchored_; }
  double anchorTime() const { return anchor_time_; }
  std::uint64_t anchorStep() const { return anchor_step_; }

  /// Changes the factor without a jump: re-anchors with `current_step` (the last step
  /// taken) due now, so the steps after it follow the new period. Throws
  /// std::invalid_argument for a factor that is not finite and positive (and changes
  /// nothing).
  void setRealTimeFactor(double real_time_factor, std::uint64_t current_step);
  /// Resuming after a pause: re-anchors with `current_step` due now, so nothing is
  /// caught up for the paused time. Not counted as a reset.
  void resume(std::uint64_t current_step) { anchor(current_step); }

  /// The deadline of `step`: anchor + (step - anchor_step) * period [s of the clock].
  /// Steps before the anchor step have deadlines before the anchor.
  double deadline(std::uint64_t step) const
  {
    return anchor_time_ + (static_cast<double>(step) - static_cast<double>(anchor_step_)) * period_;
  }

  /// The step to wake for after `current_step` (the last step taken): the next step
  /// with an output, `next_output_step` (OutputSchedule::nextOutputStep()), but at most
  /// maxStepsPerWake() steps ahead.
  std::uint64_t wakeTarget(std::uint64_t current_step, std::uint64_t next_output_step) const;

  /// The last step whose deadline has passed (deadline <= now), or `current_step` when
  /// none after it has. Reads the clock; changes nothing.
  std::uint64_t lastPassedStep(std::uint64_t current_step) const;

  /// The first step after `current_step` whose deadline is at or after `time` [s of the
  /// clock] (current_step + 1 when that one's is): where a stream throttled in clock
  /// time (ClockThrottle::nextTime()) is due again. Does not read the clock.
  std::uint64_t firstStepAtOrAfter(double time, std::uint64_t current_step) const;

  /// What arrive() found.
  struct Arrival
  {
    /// The deadline that `target` is held to: its scheduled deadline, or the time of
    /// arrival when the schedule was re-anchored [s of the clock]. Lateness of the
    /// outputs of `target` is measured from here.
    double deadline = 0.0;
    double now = 0.0;           ///< the clock at arrival [s]
    double behind_steps = 0.0;  ///< (now - scheduled deadline) / period; negative when early
    bool reset = false;         ///< re-anchored because behind by more than catchUpLimit()
    bool clock_jump = false;    ///< re-anchored because the clock went back
  };
  /// The pacer woke for `target`. Reads the clock once; when behind by more than
  /// catchUpLimit() steps, or when the clock reads earlier than at the previous
  /// arrival or anchoring, re-anchors with `target` due now (and counts it). Either
  /// way the pacer then steps up to `target` at once.
  Arrival arrive(std::uint64_t target);

  /// Re-anchorings for falling behind (the node's "schedule resets" diagnostic).
  std::uint64_t resets() const { return resets_; }
  /// Re-anchorings for a clock that went back.
  std::uint64_t clockJumps() const { return clock_jumps_; }

 private:
  void setFactor(double real_time_factor);

  double time_step_;
  double factor_ = 1.0;
  double period_ = 0.0;
  double catch_up_limit_ = static_cast<double>(kMinCatchUpSteps);
  std::uint64_t max_steps_per_wake_ = 1;
  ClockFunction clock_;
  bool anchored_ = false;
  double anchor_time_ = 0.0;
  std::uint64_t anchor_step_ = 0;
  double last_reading_ = 0.0;  ///< the clock at the last anchoring or arrival [s]
  std::uint64_t resets_ = 0;
  std::uint64_t clock_jumps_ = 0;
};

}  // namespace quadcopter_sim
