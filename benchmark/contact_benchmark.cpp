// The swarm's contact search, per physics step: the core's uniform grid hash
// (ContactFinder) against the nanoflann k-d tree rebuilt every step
// (KdTreeContactFinder, the one the swarm uses), for 100 to 4000 vehicles of radius 0.3 m. Two layouts:
// "formation", the vehicles on a square grid of 1 m spacing with 0.3 m of random
// jitter (a few touch), and "cloud", uniformly random in a box with the same
// density in 3-D. docs/benchmarks.md has the figures and the choice.
//
// Run: quadcopter_sim_contact_benchmark [--benchmark_repetitions=5 ...]
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "quadcopter_sim/contacts.h"

namespace
{
using quadcopter_sim::ContactFinder;
using quadcopter_sim::ContactPair;
using quadcopter_sim::KdTreeContactFinder;

constexpr double kRadius = 0.3;
constexpr unsigned kSeed = 20261216u;

std::vector<Eigen::Vector3d> formation(std::size_t count)
{
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  const std::size_t side = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(count))));
  std::vector<Eigen::Vector3d> positions;
  for (std::size_t i = 0; i < count; ++i)
    positions.emplace_back(static_cast<double>(i % side) + jitter(rng), static_cast<double>(i / side) + jitter(rng),
                           2.0 + jitter(rng));
  return positions;
}

std::vector<Eigen::Vector3d> cloud(std::size_t count)
{
  std::mt19937 rng(kSeed);
  const double side = std::cbrt(static_cast<double>(count));  // one vehicle per m^3
  std::uniform_real_distribution<double> u(0.0, side);
  std::vector<Eigen::Vector3d> positions;
  for (std::size_t i = 0; i < count; ++i)
    positions.emplace_back(u(rng), u(rng), u(rng));
  return positions;
}

template <class Finder>
void run(benchmark::State& state, const std::vector<Eigen::Vector3d>& positions)
{
  Finder finder(kRadius);
  std::vector<ContactPair> pairs;
  for (auto _ : state)
  {
    finder.find(positions, &pairs);
    benchmark::DoNotOptimize(pairs.data());
  }
  state.counters["pairs"] = static_cast<double>(pairs.size());
  state.counters["ns_per_vehicle"] = benchmark::Counter(static_cast<double>(positions.size()),
                                                        benchmark::Counter::kIsIterationInvariantRate |
                                                            benchmark::Counter::kInvert);
}

void BM_GridFormation(benchmark::State& state)
{
  run<ContactFinder>(state, formation(static_cast<std::size_t>(state.range(0))));
}
void BM_KdTreeFormation(benchmark::State& state)
{
  run<KdTreeContactFinder>(state, formation(static_cast<std::size_t>(state.range(0))));
}
void BM_GridCloud(benchmark::State& state)
{
  run<ContactFinder>(state, cloud(static_cast<std::size_t>(state.range(0))));
}
void BM_KdTreeCloud(benchmark::State& state)
{
  run<KdTreeContactFinder>(state, cloud(static_cast<std::size_t>(state.range(0))));
}

#define SWARM_SIZES Arg(100)->Arg(400)->Arg(1000)->Arg(4000)->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_GridFormation)->SWARM_SIZES;
BENCHMARK(BM_KdTreeFormation)->SWARM_SIZES;
BENCHMARK(BM_GridCloud)->SWARM_SIZES;
BENCHMARK(BM_KdTreeCloud)->SWARM_SIZES;

}  // namespace

BENCHMARK_MAIN();
