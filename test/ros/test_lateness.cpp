// The publication-lateness histogram of the node's diagnostics.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "quadcopter_sim/ros/engine/lateness.h"

using quadcopter_sim::ros_adapter::LatenessHistogram;

TEST(LatenessHistogram, EmptyReportsZero)
{
  const LatenessHistogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.percentileMicroseconds(0.99), 0.0);
  EXPECT_EQ(h.maxMicroseconds(), 0.0);
}

TEST(LatenessHistogram, PercentilesAreUpperBoundsWithinOneMicrosecond)
{
  // 1000 samples 0.5, 1.5, ..., 999.5 us in a seeded random order: the p-th
  // percentile lies within 1 us of 1000 p us whatever the order.
  std::vector<double> samples;
  for (int i = 0; i < 1000; ++i)
    samples.push_back((i + 0.5) * 1e-6);
  std::mt19937 rng(7);
  std::shuffle(samples.begin(), samples.end(), rng);
  LatenessHistogram h;
  for (double s : samples)
    h.add(s);
  EXPECT_EQ(h.count(), 1000u);
  for (double p : { 0.01, 0.5, 0.9, 0.99, 1.0 })
  {
    const double value = h.percentileMicroseconds(p);
    EXPECT_GT(value, 1000.0 * p - 1.0) << p;
    EXPECT_LE(value, 1000.0 * p + 1.0) << p;
  }
  EXPECT_NEAR(h.maxMicroseconds(), 999.5, 1e-6);
}

TEST(LatenessHistogram, EarlyCountsAsZeroAndOverflowKeepsTheMaximum)
{
  LatenessHistogram h;
  h.add(-5e-6);  // early: 0
  for (int i = 0; i < 98; ++i)
    h.add(10.5e-6);
  h.add(0.25);  // 250 ms: beyond the bins
  EXPECT_EQ(h.count(), 100u);
  EXPECT_DOUBLE_EQ(h.percentileMicroseconds(0.01), 1.0);  // the early one, in the first bin
  EXPECT_DOUBLE_EQ(h.percentileMicroseconds(0.5), 11.0);
  EXPECT_DOUBLE_EQ(h.percentileMicroseconds(0.99), 11.0);
  EXPECT_DOUBLE_EQ(h.percentileMicroseconds(1.0), 250000.0);
  EXPECT_DOUBLE_EQ(h.maxMicroseconds(), 250000.0);
}
