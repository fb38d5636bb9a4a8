// The external-clock schedule: which physics steps are due when the simulation
// follows another node's clock (/clock from a bag played with --clock, another
// simulator). ROS-free and clock-free: the pacer of the ROS layer passes each clock
// reading in as a double [s], with the step count of the engine, so the rules below
// are unit-tested with readings the test makes up (test/core/test_external_clock_schedule.cpp).
#pragma once

#include <cstdint>

namespace quadcopter_sim
{
/// The clock's readings are followed step by step from an anchor (a reading R and the
/// step S that was current then): step j is due once the reading reaches
/// R + (j - S - 1/2) * time_step, i.e. the simulated time since the anchor is the
/// clock's time since the anchor rounded to the nearest step. The pacer's loop (one
/// physics thread; docs/time.md):
///
///     on every reading (each /clock message, or a timeout with the same reading):
///       const ExternalClockSchedule::Due due = schedule.onReading(reading, step, paused);
///       if (due.anchored) stamps' origin = reading - simulated time of `step`;
///       if (due.begin)    hand out the initial state;
///       step the vehicles up to due.target;
///       if (due.skipped)  stamps' origin = reading - simulated time of due.target;
///
/// The rules:
///  - before the first reading nothing is due; the first reading anchors (not counted)
///    and, when not paused, begins: the initial state is stamped with it;
///  - the clock stands still: nothing is due, nothing is counted;
///  - the clock jumps back by more than one step behind the current step (rosbag play
///    --loop): re-anchored at the new reading, counted in clockJumps(); the simulated
///    time goes on from where it is (the state is not reset), so the stamps go back
///    with the clock;
///  - the clock runs ahead by more than maxCatchUpSteps() steps (a jump forward, a
///    clock published rarely): that many steps are taken, and the rest is skipped by
///    re-anchoring at the reading with the last of them; counted in resets() (the
///    node's "schedule resets"). No burst of thousands of steps;
///  - while paused nothing is due, and every reading re-anchors (not counted), so
///    that nothing is caught up for the paused time after resuming.
///
/// Not thread-safe: the caller holds its lock, as for the vehicles it steps.
class ExternalClockSchedule
{
 public:
  /// Steps taken for one reading at most: 0.1 s of simulated time at the default 1 kHz.
  static constexpr std::uint64_t kMaxCatchUpSteps = 100;

  /// `time_step` [s of simulated time per step] finite and positive,
  /// `max_catch_up_steps` at least 1. Throws std::invalid_argument naming the bad
  /// argument. Not anchored until the first reading.
  explicit ExternalClockSchedule(double time_step, std::uint64_t max_catch_up_steps = kMaxCatchUpSteps);

  double timeStep() const { return time_step_; }
  std::uint64_t maxCatchUpSteps() const { return max_catch_up_steps_; }

  /// What one reading asks for.
  struct Due
  {
    /// Integrate up to this step (the current step when nothing is due).
    std::uint64_t target = 0;
    /// Re-anchored before stepping (the first reading, a jump back, a paused reading):
    /// the reading is now the time of the current step.
    bool anchored = false;
    /// The first reading while not paused: the initial state is due before any step.
    bool begin = false;
    /// Re-anchored because the clock went back (counted in clockJumps()).
    bool clock_jump = false;
    /// More than maxCatchUpSteps() steps were due: `target` is that many steps ahead,
    /// and the schedule is anchored at the reading with `target` (counted in resets()).
    bool skipped = false;
  };
  /// A reading of the clock [s, any origin; non-finite readings are ignored: nothing
  /// due], with `current_step` the last step taken and `paused` the engine's pause.
  Due onReading(double reading, std::uint64_t current_step, bool paused);

  /// The step due at `reading` on the current anchor (the reading rounded to the
  /// nearest step; the anchor step for readings before it), ignoring the catch-up
  /// bound. 0 before the first reading.
  std::uint64_t dueStep(double reading) const;

  /// Forgets the anchor and the start (the pacer starts again): the next reading
  /// anchors and begins as the first did. The counters stay.
  void restart()
  {
    anchored_ = false;
    begun_ = false;
  }
  bool anchored() const { return anchored_; }
  /// True once the initial state was due (Due::begin was returned).
  bool begun() const { return begun_; }
  double anchorReading() const { return anchor_reading_; }
  std::uint64_t anchorStep() const { return anchor_step_; }

  /// Re-anchorings for a clock that went back.
  std::uint64_t clockJumps() const { return clock_jumps_; }
  /// Steps skipped past the catch-up bound (each time counted once).
  std::uint64_t resets() const { return resets_; }

 private:
  void anchor(double reading, std::uint64_t step)
  {
    anchored_ = true;
    anchor_reading_ = reading;
    anchor_step_ = step;
  }

  double time_step_;
  std::uint64_t max_catch_up_steps_;
  bool anchored_ = false;
  bool begun_ = false;
  double anchor_reading_ = 0.0;
  std::uint64_t anchor_step_ = 0;
  std::uint64_t clock_jumps_ = 0;
  std::uint64_t resets_ = 0;
};

}  // namespace quadcopter_sim
