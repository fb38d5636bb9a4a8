#include "quadcopter_sim/progress_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace quadcopter_sim
{
ProgressLine::ProgressLine(double total_time, std::uint64_t total_steps, Clock clock, bool terminal,
                           std::ostream* out, double min_interval)
  : total_time_(total_time)
  , total_steps_(total_steps)
  , clock_(std::move(clock))
  , terminal_(terminal && out != nullptr)
  , out_(out)
  , min_interval_(min_interval)
{
  if (terminal_)
    start_ = last_ = clock_();
}

bool ProgressLine::update(std::uint64_t steps)
{
  if (!terminal_)
    return false;  // not even the clock is read
  const double now = clock_();
  if (now - last_ < min_interval_)
    return false;
  last_ = now;
  const double fraction =
      total_steps_ > 0 ? static_cast<double>(std::min(steps, total_steps_)) / static_cast<double>(total_steps_) : 1.0;
  const std::string line = format(fraction * total_time_, total_time_, steps, now - start_);
  // Back to the start of the line; blanks over what is left of a longer line before.
  *out_ << '\r' << line;
  if (line.size() < width_)
    *out_ << std::string(width_ - line.size(), ' ');
  out_->flush();
  width_ = std::max(width_, line.size());
  ++lines_;
  return true;
}

void ProgressLine::finish()
{
  if (width_ == 0)
    return;
  *out_ << '\r' << std::string(width_, ' ') << '\r';
  out_->flush();
  width_ = 0;
}

std::string ProgressLine::format(double simulated, double total, std::uint64_t steps, double elapsed)
{
  char head[96];
  std::snprintf(head, sizeof head, "%.1f / %.1f s simulated (%.1f %%)", simulated, total,
                total > 0.0 ? 100.0 * simulated / total : 100.0);
  std::string line = head;
  if (!(elapsed > 0.0) || steps == 0)
    return line;  // no speed measured yet
  const double factor = simulated / elapsed;
  char speed[64];
  std::snprintf(speed, sizeof speed, " (%.3gx real time)", factor);
  line += ", " + formatRate(static_cast<double>(steps) / elapsed) + " steps/s" + speed;
  if (factor > 0.0)
    line += ", " + formatDuration(std::max(0.0, total - simulated) / factor) + " left";
  return line;
}

std::string ProgressLine::formatDuration(double seconds)
{
  char text[48];
  if (!std::isfinite(seconds))
    return "?";
  if (seconds < 10.0)
    std::snprintf(text, sizeof text, "%.1f s", seconds);
  else if (seconds < 60.0)
    std::snprintf(text, sizeof text, "%.0f s", std::floor(seconds));
  else if (seconds < 3600.0)
  {
    const auto s = static_cast<long long>(seconds);
    std::snprintf(text, sizeof text, "%lld min %02lld s", s / 60, s % 60);
  }
  else
  {
    const auto m = static_cast<long long>(seconds / 60.0);
    std::snprintf(text, sizeof text, "%lld h %02lld min", m / 60, m % 60);
  }
  return text;
}

std::string ProgressLine::formatRate(double per_second)
{
  static const char* const kPrefixes[] = { "", " k", " M", " G" };
  int prefix = 0;
  while (prefix < 3 && std::abs(per_second) >= 999.5)
  {
    per_second /= 1000.0;
    ++prefix;
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.3g%s", per_second, kPrefixes[prefix]);
  return text;
}

}  // namespace quadcopter_sim
