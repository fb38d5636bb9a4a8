// The progress of a long run on a terminal: one line, rewritten in place, with the
// simulated time done of the total, the speed (steps per second and the real-time
// factor) and the time left, e.g.
//
//   12.0 / 3600.0 s simulated (0.3 %), 2.41 k steps/s (2.41x real time), 24 min 49 s left
//
// At most one line per `min_interval` seconds of wall time, and nothing at all when
// the output is not a terminal (a log file, a pipe, a test): whoever constructs it
// says whether it is one (isatty). The wall clock is injected, so the formatting and
// the rate limiting are unit-tested with a fake one.
//
// ROS-free; the clock is a function returning seconds (monotonic), never read here
// otherwise.
#pragma once

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>

namespace quadcopter_sim
{
class ProgressLine
{
 public:
  /// Wall time [s], monotonic (e.g. std::chrono::steady_clock in seconds).
  using Clock = std::function<double()>;

  /// A run of `total_time` seconds of simulated time in `total_steps` steps, shown on
  /// `out` when `terminal` is true. The clock is read here: the speed counts from now.
  ProgressLine(double total_time, std::uint64_t total_steps, Clock clock, bool terminal, std::ostream* out,
               double min_interval = 0.25);

  /// After `steps` of the total steps. Rewrites the line when the output is a terminal
  /// and at least min_interval has passed since the last line (or, for the first, since
  /// the start: a run shorter than that shows nothing). Returns true when it wrote.
  bool update(std::uint64_t steps);

  /// At the end: erases the line (when one was written), so that what follows (the
  /// summary) starts on an empty line. Idempotent.
  void finish();

  /// Lines written so far.
  std::uint64_t lines() const { return lines_; }

  /// The text of the line: `simulated` of `total` seconds, `elapsed` seconds of wall
  /// time since the start for `steps` steps (speed and time left from the mean speed
  /// since the start; none shown while nothing is measured yet).
  static std::string format(double simulated, double total, std::uint64_t steps, double elapsed);
  /// A duration for people: "0.4 s", "42 s", "3 min 05 s", "1 h 02 min".
  static std::string formatDuration(double seconds);
  /// A rate with a k/M/G prefix and three significant digits: "950", "2.41 k", "1.23 M".
  static std::string formatRate(double per_second);

 private:
  double total_time_;
  std::uint64_t total_steps_;
  Clock clock_;
  bool terminal_;
  std::ostream* out_;
  double min_interval_;
  double start_ = 0.0;
  double last_ = 0.0;
  std::size_t width_ = 0;  ///< characters of the line on the terminal now (0: none)
  std::uint64_t lines_ = 0;
};

}  // namespace quadcopter_sim
