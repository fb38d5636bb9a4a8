// The progress line of the offline tools with a clock the test moves by hand and a
// "terminal" the test decides: nothing at all when the output is not a terminal, at
// most one line per interval when it is, the line rewritten in place and erased at the
// end, and the text (simulated time of the total, speed, time left).
#include <cstdint>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "quadcopter_sim/progress_line.h"

namespace quadcopter_sim
{
namespace
{
constexpr double kInterval = 0.25;  // [s] of wall time between lines

struct ManualClock
{
  double now = 1000.0;  // any origin [s]
  int reads = 0;
  ProgressLine::Clock function()
  {
    return [this]
    {
      ++reads;
      return now;
    };
  }
};

TEST(ProgressLine, WritesNothingWhenTheOutputIsNotATerminal)
{
  ManualClock clock;
  std::ostringstream out;
  ProgressLine progress(10.0, 10000, clock.function(), false, &out, kInterval);
  for (std::uint64_t step = 0; step <= 10000; step += 100)
  {
    clock.now += 1.0;
    EXPECT_FALSE(progress.update(step));
  }
  progress.finish();
  EXPECT_EQ(out.str(), "");
  EXPECT_EQ(progress.lines(), 0u);
  EXPECT_EQ(clock.reads, 0);  // not even the clock is read
}

TEST(ProgressLine, AtMostOneLinePerInterval)
{
  ManualClock clock;
  std::ostringstream out;
  ProgressLine progress(3600.0, 3600000, clock.function(), true, &out, kInterval);
  // A run shorter than the interval shows nothing.
  clock.now += 0.9 * kInterval;
  EXPECT_FALSE(progress.update(1000));
  EXPECT_EQ(out.str(), "");
  // 100 updates per second of wall time for 10 s: 4 lines per second.
  int written = 0;
  for (int i = 1; i <= 1000; ++i)
  {
    clock.now += 0.01;
    written += progress.update(static_cast<std::uint64_t>(i) * 1000) ? 1 : 0;
  }
  EXPECT_GE(written, 39);
  EXPECT_LE(written, 41);
  EXPECT_EQ(progress.lines(), static_cast<std::uint64_t>(written));
  // Every line starts at the start of the terminal's line: no newline, ever.
  const std::string text = out.str();
  EXPECT_EQ(text.find('\n'), std::string::npos);
  std::size_t returns = 0;
  for (const char c : text)
    returns += c == '\r' ? 1 : 0;
  EXPECT_EQ(returns, static_cast<std::size_t>(written));
}

TEST(ProgressLine, TheLineSaysTimeSpeedAndTimeLeft)
{
  ManualClock clock;
  std::ostringstream out;
  // One hour of simulated time in 3.6 M steps; 36 s simulated after 12 s of wall time:
  // 3x real time, 3000 steps/s, (3600 - 36) / 3 = 1188 s left.
  ProgressLine progress(3600.0, 3600000, clock.function(), true, &out, kInterval);
  clock.now += 12.0;
  ASSERT_TRUE(progress.update(36000));
  EXPECT_EQ(out.str(), "\r36.0 / 3600.0 s simulated (1.0 %), 3 k steps/s (3x real time), 19 min 48 s left");
}

TEST(ProgressLine, AShorterLineBlanksTheRestOfTheLongerOneAndFinishErasesIt)
{
  ManualClock clock;
  std::ostringstream out;
  ProgressLine progress(100.0, 100000, clock.function(), true, &out, kInterval);
  clock.now += 2000.0;
  ASSERT_TRUE(progress.update(1000));  // slow at first: hours left
  const std::string first = ProgressLine::format(1.0, 100.0, 1000, 2000.0);
  EXPECT_EQ(out.str(), "\r" + first);
  out.str("");
  clock.now += 1.0;
  ASSERT_TRUE(progress.update(100000));
  const std::string second = ProgressLine::format(100.0, 100.0, 100000, 2001.0);
  ASSERT_LT(second.size(), first.size());
  // The new line is padded with blanks to the old one's width.
  EXPECT_EQ(out.str(), "\r" + second + std::string(first.size() - second.size(), ' '));
  out.str("");
  progress.finish();
  EXPECT_EQ(out.str(), "\r" + std::string(first.size(), ' ') + "\r");
  out.str("");
  progress.finish();  // once is enough
  EXPECT_EQ(out.str(), "");
}

TEST(ProgressLine, FinishWithoutALineWritesNothing)
{
  ManualClock clock;
  std::ostringstream out;
  ProgressLine progress(1.0, 1000, clock.function(), true, &out, kInterval);
  clock.now += 0.1;
  EXPECT_FALSE(progress.update(1000));  // a short run
  progress.finish();
  EXPECT_EQ(out.str(), "");
}

TEST(ProgressLine, Format)
{
  // Nothing measured yet: no speed, no time left.
  EXPECT_EQ(ProgressLine::format(0.0, 60.0, 0, 0.0), "0.0 / 60.0 s simulated (0.0 %)");
  EXPECT_EQ(ProgressLine::format(30.0, 60.0, 30000, 0.5),
            "30.0 / 60.0 s simulated (50.0 %), 60 k steps/s (60x real time), 0.5 s left");
  EXPECT_EQ(ProgressLine::format(60.0, 60.0, 60000, 2.0),
            "60.0 / 60.0 s simulated (100.0 %), 30 k steps/s (30x real time), 0.0 s left");
  // Slower than real time.
  EXPECT_EQ(ProgressLine::format(1.0, 3600.0, 1000, 4.0),
            "1.0 / 3600.0 s simulated (0.0 %), 250 steps/s (0.25x real time), 3 h 59 min left");
}

TEST(ProgressLine, FormatDurationAndRate)
{
  EXPECT_EQ(ProgressLine::formatDuration(0.04), "0.0 s");
  EXPECT_EQ(ProgressLine::formatDuration(9.94), "9.9 s");
  EXPECT_EQ(ProgressLine::formatDuration(42.7), "42 s");
  EXPECT_EQ(ProgressLine::formatDuration(185.0), "3 min 05 s");
  EXPECT_EQ(ProgressLine::formatDuration(3725.0), "1 h 02 min");
  EXPECT_EQ(ProgressLine::formatRate(950.0), "950");
  EXPECT_EQ(ProgressLine::formatRate(2412.0), "2.41 k");
  EXPECT_EQ(ProgressLine::formatRate(1234567.0), "1.23 M");
  EXPECT_EQ(ProgressLine::formatRate(2.5e9), "2.5 G");
}

}  // namespace
}  // namespace quadcopter_sim
