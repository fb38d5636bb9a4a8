// Real time x a real-time factor on the monotonic clock, with the core's
// WallClockSchedule (absolute deadlines, catch-up bound, re-anchoring). The physics
// thread wakes only for the steps with an output due and integrates the steps before
// them then; an input is stamped with the step due at its arrival, so it changes
// exactly the steps it would change if the thread woke for every step. A service
// wakes the thread, which integrates the steps whose deadlines have passed and
// answers. Also the /clock source (the engine's clock option): then the stamps are
// the simulated time, otherwise ROS time at the start plus the simulated time; faster
// than real time /clock is throttled to clock_wall_rate messages per wall second, timed
// by the steps' deadlines (Engine::throttleClock()).
#pragma once

#include <chrono>
#include <cstdint>

#include "quadcopter_sim/ros/engine/pacer.h"
#include "quadcopter_sim/wall_clock_schedule.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class WallClockPacer : public Pacer
{
 public:
  /// `real_time_factor` 0 runs at `lossless_factor` ("as fast as possible without
  /// losing messages", docs/time.md). `clock_source`: stamps from simulated time 0.
  /// `clock_wall_rate` [Hz]: above a factor of 1, at most this many /clock messages
  /// per second of wall time (0 = no bound); throws std::invalid_argument when
  /// negative or not finite.
  WallClockPacer(double time_step, double real_time_factor, double lossless_factor, bool clock_source,
                 double clock_wall_rate = 0.0);

  const char* description() const override { return "paced by the wall clock"; }
  void run(Engine& engine, const std::atomic<bool>& running) override;
  /// The step due now, but never after the next step with an output due after
  /// `open` (the thread integrates that one itself, so an input that arrives when its
  /// deadline has just passed still acts on it, as it always has).
  std::uint64_t stamp(const EngineInput& input, std::uint64_t open) override;
  void onPause(Engine& engine, bool paused) override;
  InputResult setRealTimeFactor(Engine& engine, double factor) override;
  double realTimeFactor() const override { return factor_; }

  /// The steady clock in seconds, the schedule's clock.
  static double now();
  static std::chrono::steady_clock::time_point toTimePoint(double seconds);

 private:
  /// The engine's /clock throttle for the factor now (physics thread).
  void throttleClock(Engine& engine);

  Engine* engine_ = nullptr;  ///< while running
  const double lossless_factor_;
  const bool clock_source_;
  const double clock_wall_rate_;
  double factor_;  ///< the set factor (0 = lossless); physics thread
  // Under the engine queue's lock (the stamps read them).
  WallClockSchedule schedule_;
  bool paused_ = false;
  bool warned_ = false;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
