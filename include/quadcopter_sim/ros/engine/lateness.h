// How late the node publishes against its ideal schedule: a fixed-size histogram
// (no allocation after construction), so the node can keep it for the whole run
// and report percentiles in its diagnostics.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace quadcopter_sim
{
namespace ros_adapter
{
/// Counts latenesses in 1 us bins from 0 to kBins - 1 us; later ones go to an
/// overflow bin, and the exact maximum is kept. Early (negative) values count as 0.
class LatenessHistogram
{
 public:
  static constexpr int kBins = 10000;  ///< 1 us bins: 0 .. 9.999 ms

  void add(double seconds)
  {
    const double us = std::max(0.0, seconds * 1e6);
    max_us_ = std::max(max_us_, us);
    ++count_;
    if (us >= kBins)
      ++overflow_;
    else
      ++bins_[static_cast<std::size_t>(us)];
  }

  std::uint64_t count() const { return count_; }
  double maxMicroseconds() const { return max_us_; }

  /// The smallest bin's upper edge below which at least `fraction` of the samples
  /// lie [us]: an upper bound of the percentile with 1 us resolution. In the
  /// overflow range it returns the maximum. 0 when there is no sample.
  double percentileMicroseconds(double fraction) const
  {
    if (count_ == 0)
      return 0.0;
    const auto needed = static_cast<std::uint64_t>(std::ceil(fraction * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (int i = 0; i < kBins; ++i)
    {
      seen += bins_[static_cast<std::size_t>(i)];
      if (seen >= needed && seen > 0)
        return std::min(static_cast<double>(i + 1), max_us_);
    }
    return max_us_;
  }

 private:
  std::array<std::uint32_t, kBins> bins_ {};
  std::uint64_t count_ = 0;
  std::uint64_t overflow_ = 0;
  double max_us_ = 0.0;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
