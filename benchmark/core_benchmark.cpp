// Benchmarks of the ROS-free core: the cost of one physics step in each
// configuration, the allocations per step, and ratios between configurations
// measured in the same run. Targets (docs/benchmarks.md): Newton-Euler RK4 with
// ideal motors <= 100 ns, with motor lag and the IMU model at 200 Hz <= 150 ns,
// Euler-Lagrange RK4 <= 300 ns, zero heap allocations per step.
//
// Run: quadcopter_sim_core_benchmark [--benchmark_repetitions=5 ...]
// Exit status 1 when a step allocates (or a benchmark fails), 0 otherwise; a missed
// time target is reported (MISS) but does not fail, since wall times are noisy.
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "quadcopter_sim/imu_model.h"
#include "quadcopter_sim/output_schedule.h"
#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/simulator.h"
#include "quadcopter_sim/state.h"
#include "quadcopter_sim/vehicle.h"

// ---------------------------------------------------------------------------
// A counting global allocator: every operator new of this binary goes through it.
// GCC sees malloc behind operator new and free behind operator delete once they are
// inlined, and warns about a pairing that is correct here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace
{
std::atomic<std::uint64_t> g_allocations { 0 };
}  // namespace

void* operator new(std::size_t size)
{
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size))
    return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size)
{
  return operator new(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept
{
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept
{
  return operator new(size, tag);
}
void operator delete(void* p) noexcept
{
  std::free(p);
}
void operator delete[](void* p) noexcept
{
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept
{
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept
{
  std::free(p);
}

namespace
{
using quadcopter_sim::DynamicsModel;
using quadcopter_sim::ImuModel;
using quadcopter_sim::ImuNoiseParameters;
using quadcopter_sim::IntegratorType;
using quadcopter_sim::Parameters;
using quadcopter_sim::RotorFaults;
using quadcopter_sim::Simulator;
using quadcopter_sim::SimulatorOptions;
using quadcopter_sim::State;
using quadcopter_sim::Vehicle;
using quadcopter_sim::VehicleConfig;
using quadcopter_sim::VehicleSample;

/// Steps between two restarts of the flight, so that the attitude stays in the
/// ordinary range (no singular Euler-Lagrange steps) however long a benchmark runs.
constexpr std::uint64_t kRestartEvery = 1024;
/// Physics steps per IMU sample: 1 kHz physics, 200 Hz IMU.
constexpr std::uint64_t kStepsPerImuSample = 5;

bool g_allocation_failure = false;

struct Config
{
  DynamicsModel model = DynamicsModel::kNewtonEuler;
  IntegratorType integrator = IntegratorType::kRk4;
  double motor_time_constant = 0.0;
  bool imu = false;
  bool on_ground = false;
};

/// A flight away from the ground: moving, turning, rotors slightly unequal.
State flyingState(const Parameters& p)
{
  State s;
  s.position = Eigen::Vector3d(1.0, -2.0, 10.0);
  s.velocity = Eigen::Vector3d(1.0, 0.5, -0.2);
  s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()));
  s.body_rates = Eigen::Vector3d(0.3, -0.2, 0.1);
  s.rotor_speeds = Eigen::Vector4d::Constant(p.hoverRotorSpeed());
  return s;
}

/// The MEMS preset of config/imu_mems.yaml: every noise source on.
ImuNoiseParameters memsImu()
{
  ImuNoiseParameters n;
  n.gyroscope.noise_density.setConstant(8.727e-5);
  n.gyroscope.bias_random_walk.setConstant(1.0e-5);
  n.gyroscope.turn_on_bias_stddev.setConstant(0.1164);
  n.accelerometer.noise_density.setConstant(3.923e-3);
  n.accelerometer.bias_random_walk.setConstant(2.0e-4);
  n.accelerometer.turn_on_bias_stddev = Eigen::Vector3d(0.1634, 0.1634, 0.2615);
  n.orientation_noise = Eigen::Vector3d(0.0087, 0.0087, 0.035);
  return n;
}

void stepBenchmark(benchmark::State& bench, const Config& config)
{
  Parameters params;
  params.motor_time_constant = config.motor_time_constant;
  SimulatorOptions options;
  options.time_step = 1e-3;
  options.model = config.model;
  options.integrator = config.integrator;
  Simulator sim(params, options);
  const double hover = params.hoverRotorSpeed();
  State start = flyingState(params);
  Eigen::Vector4d command(hover + 2.0, hover - 1.0, hover + 1.5, hover - 0.5);
  if (config.on_ground)
  {
    start = State();
    command.setConstant(0.5 * hover);  // too little thrust to lift off: resting
  }
  ImuModel imu(memsImu(), 200.0, 1);
  sim.setState(start);
  sim.setCommand(command);

  std::uint64_t n = 0;
  double sink = 0.0;
  const std::uint64_t allocations_before = g_allocations.load();
  for (auto _ : bench)
  {
    sim.step();
    ++n;
    if (config.imu && n % kStepsPerImuSample == 0)
    {
      const State& s = sim.state();
      const quadcopter_sim::ImuSample sample = imu.measure(s.body_rates, sim.specificForce(), s.orientation);
      sink += sample.linear_acceleration.z();
    }
    if (n % kRestartEvery == 0)
      sim.setState(start);
    benchmark::DoNotOptimize(sim.state());
  }
  const std::uint64_t allocations = g_allocations.load() - allocations_before;
  benchmark::DoNotOptimize(sink);
  const double per_step = n > 0 ? static_cast<double>(allocations) / static_cast<double>(n) : 0.0;
  bench.counters["allocs_per_step"] = per_step;
  bench.counters["singular_steps"] = static_cast<double>(sim.singularSteps());
  if (allocations > 0)
  {
    g_allocation_failure = true;
    std::fprintf(stderr, "ALLOCATION FAILURE: %llu heap allocations in %llu physics steps\n",
                 static_cast<unsigned long long>(allocations), static_cast<unsigned long long>(n));
    bench.SkipWithError("the step allocates heap memory");
  }
}

void BM_NewtonEulerRk4Ideal(benchmark::State& s)
{
  stepBenchmark(s, Config {});
}
/// The like-for-like base of BM_VehicleStepSample: ideal motors, one MEMS IMU sample
/// every 5 steps, driven by hand.
void BM_NewtonEulerRk4IdealImu(benchmark::State& s)
{
  Config c;
  c.imu = true;
  stepBenchmark(s, c);
}
void BM_NewtonEulerRk4MotorLagImu(benchmark::State& s)
{
  Config c;
  c.motor_time_constant = 0.02;
  c.imu = true;
  stepBenchmark(s, c);
}
void BM_EulerLagrangeRk4Ideal(benchmark::State& s)
{
  Config c;
  c.model = DynamicsModel::kEulerLagrange;
  stepBenchmark(s, c);
}
void BM_EulerLagrangeRk4MotorLagImu(benchmark::State& s)
{
  Config c;
  c.model = DynamicsModel::kEulerLagrange;
  c.motor_time_constant = 0.02;
  c.imu = true;
  stepBenchmark(s, c);
}
void BM_NewtonEulerEulerIdeal(benchmark::State& s)
{
  Config c;
  c.integrator = IntegratorType::kEuler;
  stepBenchmark(s, c);
}
void BM_EulerLagrangeEulerIdeal(benchmark::State& s)
{
  Config c;
  c.model = DynamicsModel::kEulerLagrange;
  c.integrator = IntegratorType::kEuler;
  stepBenchmark(s, c);
}
void BM_NewtonEulerRk4Resting(benchmark::State& s)
{
  Config c;
  c.on_ground = true;
  stepBenchmark(s, c);
}

// ---------------------------------------------------------------------------
// The per-vehicle unit (include/quadcopter_sim/vehicle.h): the same flight as above
// through Vehicle::step(), which adds the watchdog, the disturbance and the bounds to
// Simulator::step(); with sampling, the outputs of the default rates (odom, tf,
// rotor_speeds 100 Hz, imu 200 Hz with the MEMS preset) through the output schedule.

/// Fails the benchmark when the loop allocated.
void checkAllocations(benchmark::State& bench, std::uint64_t before, std::uint64_t steps)
{
  const std::uint64_t allocations = g_allocations.load() - before;
  bench.counters["allocs_per_step"] = steps > 0 ? static_cast<double>(allocations) / static_cast<double>(steps) : 0.0;
  if (allocations > 0)
  {
    g_allocation_failure = true;
    std::fprintf(stderr, "ALLOCATION FAILURE: %llu heap allocations in %llu vehicle steps\n",
                 static_cast<unsigned long long>(allocations), static_cast<unsigned long long>(steps));
    bench.SkipWithError("the vehicle step allocates heap memory");
  }
}

/// `sensors`: the four sensors of the suite (GNSS 10 Hz, barometer, magnetometer and
/// rangefinder 50 Hz: the rates, noise and mounts of config/default.yaml, no delay)
/// switched on, as gnss/enabled, baro/enabled, mag/enabled, range/enabled do.
VehicleConfig flyingVehicle(bool mems_imu, bool sensors = false)
{
  VehicleConfig c;
  c.options.time_step = 1e-3;
  c.outputs.physics_rate = 1000.0;
  c.initial_state = flyingState(c.params);
  if (mems_imu)
    c.imu_noise = memsImu();
  if (sensors)
  {
    c.outputs.gnss.enabled = true;
    c.outputs.baro.enabled = true;
    c.outputs.mag.enabled = true;
    c.outputs.range.enabled = true;
  }
  return c;
}

quadcopter_sim::StateRequest requestOf(const State& s)
{
  quadcopter_sim::StateRequest r;
  r.position = s.position;
  r.orientation = s.orientation;
  r.body_velocity = s.bodyVelocity();
  r.body_rates = s.body_rates;
  r.rotor_speeds = s.rotor_speeds;
  return r;
}

void vehicleBenchmark(benchmark::State& bench, bool sample, bool sensors = false)
{
  const VehicleConfig config = flyingVehicle(sample, sensors);
  Vehicle vehicle(config);
  const double hover = config.params.hoverRotorSpeed();
  const Eigen::Vector4d command(hover + 2.0, hover - 1.0, hover + 1.5, hover - 0.5);
  const quadcopter_sim::StateRequest restart = requestOf(config.initial_state);
  vehicle.setCommand(command);
  VehicleSample out;
  std::uint64_t n = 0;
  // As the node's physics thread: the schedule is asked at the output steps only.
  std::uint64_t next_output = vehicle.schedule().nextOutputStep(vehicle.stepCount());
  const std::uint64_t allocations_before = g_allocations.load();
  for (auto _ : bench)
  {
    vehicle.step();
    ++n;
    if (sample && vehicle.stepCount() == next_output)
    {
      vehicle.sampleDue(&out);
      benchmark::DoNotOptimize(out);
      next_output = vehicle.schedule().nextOutputStep(next_output);
    }
    if (n % kRestartEvery == 0)
    {
      vehicle.setState(restart);  // accepted: no reason text, no allocation
      vehicle.setCommand(command);
    }
    benchmark::DoNotOptimize(vehicle.state());
  }
  checkAllocations(bench, allocations_before, n);
  bench.counters["singular_steps"] = static_cast<double>(vehicle.counters().singular_steps);
}

void BM_VehicleStep(benchmark::State& s)
{
  vehicleBenchmark(s, false);
}
void BM_VehicleStepSample(benchmark::State& s)
{
  vehicleBenchmark(s, true);
}
/// BM_VehicleStepSample with the four sensors of the suite on at their default rates.
void BM_VehicleStepSampleSensors(benchmark::State& s)
{
  vehicleBenchmark(s, true, true);
}

/// A swarm's inner loop: `range(0)` vehicles in a std::vector, each stepped and
/// sampled at the default rates; the time is per vehicle-step. `sensors`: the four
/// sensors of the suite on as well.
void fleetBenchmark(benchmark::State& bench, bool sensors)
{
  const auto count = static_cast<std::size_t>(bench.range(0));
  std::vector<Vehicle> fleet;
  fleet.reserve(count);
  std::vector<quadcopter_sim::StateRequest> restarts;
  for (std::size_t i = 0; i < count; ++i)
  {
    VehicleConfig config = flyingVehicle(true, sensors);
    config.seed = i;
    config.initial_state.position.x() += 2.0 * static_cast<double>(i);
    fleet.emplace_back(config);
    restarts.push_back(requestOf(config.initial_state));
  }
  const double hover = fleet[0].config().params.hoverRotorSpeed();
  const Eigen::Vector4d command(hover + 2.0, hover - 1.0, hover + 1.5, hover - 0.5);
  for (Vehicle& v : fleet)
    v.setCommand(command);
  const quadcopter_sim::OutputSchedule& schedule = fleet[0].schedule();  // shared rates
  VehicleSample out;
  std::uint64_t step = 0;
  const std::uint64_t allocations_before = g_allocations.load();
  for (auto _ : bench)
  {
    ++step;
    const quadcopter_sim::DueOutputs due = schedule.due(step);
    for (Vehicle& v : fleet)
    {
      v.step();
      if (due.any())
      {
        v.sample(due, &out);
        benchmark::DoNotOptimize(out);
      }
    }
    if (step % kRestartEvery == 0)
    {
      for (std::size_t i = 0; i < count; ++i)
      {
        fleet[i].setState(restarts[i]);
        fleet[i].setCommand(command);
      }
    }
  }
  checkAllocations(bench, allocations_before, step * count);
  bench.SetItemsProcessed(static_cast<std::int64_t>(step * count));
  bench.counters["ns_per_vehicle_step"] =
      benchmark::Counter(static_cast<double>(step * count), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_VehicleFleetStepSample(benchmark::State& bench)
{
  fleetBenchmark(bench, false);
}
/// BM_VehicleFleetStepSample with the four sensors of the suite on at their default
/// rates (GNSS 10 Hz, barometer, magnetometer, rangefinder 50 Hz).
void BM_VehicleFleetStepSampleSensors(benchmark::State& bench)
{
  fleetBenchmark(bench, true);
}

/// One IMU sample with every noise source on (the MEMS preset), alone.
void BM_ImuSampleMems(benchmark::State& bench)
{
  ImuModel imu(memsImu(), 200.0, 1);
  const Eigen::Vector3d rate(0.1, 0.2, 0.3), force(0.1, -0.2, 9.81);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const std::uint64_t allocations_before = g_allocations.load();
  for (auto _ : bench)
    benchmark::DoNotOptimize(imu.measure(rate, force, q));
  const std::uint64_t allocations = g_allocations.load() - allocations_before;
  bench.counters["allocs_per_step"] = static_cast<double>(allocations) / static_cast<double>(bench.iterations());
  if (allocations > 0)
  {
    g_allocation_failure = true;
    std::fprintf(stderr, "ALLOCATION FAILURE: %llu heap allocations in the IMU model\n",
                 static_cast<unsigned long long>(allocations));
    bench.SkipWithError("the IMU model allocates heap memory");
  }
}

BENCHMARK(BM_NewtonEulerRk4Ideal);
BENCHMARK(BM_NewtonEulerRk4IdealImu);
BENCHMARK(BM_NewtonEulerRk4MotorLagImu);
BENCHMARK(BM_EulerLagrangeRk4Ideal);
BENCHMARK(BM_EulerLagrangeRk4MotorLagImu);
BENCHMARK(BM_NewtonEulerEulerIdeal);
BENCHMARK(BM_EulerLagrangeEulerIdeal);
BENCHMARK(BM_NewtonEulerRk4Resting);
BENCHMARK(BM_ImuSampleMems);
BENCHMARK(BM_VehicleStep);
BENCHMARK(BM_VehicleStepSample);
BENCHMARK(BM_VehicleStepSampleSensors);
BENCHMARK(BM_VehicleFleetStepSample)->Arg(400)->Arg(1000);
BENCHMARK(BM_VehicleFleetStepSampleSensors)->Arg(400);

/// `--profile <ne|ne_imu|ne_lag_imu|el|ne_fault|ne_lag_imu_fault|el_fault|vehicle|vehicle_sample|vehicle_sensors>
/// <steps>`: only runs that
/// many steps of one configuration, without the benchmark library's timing loop, so
/// that an instruction count (valgrind --tool=callgrind) divided by the steps is
/// repeatable. vehicle, vehicle_sample and vehicle_sensors are BM_VehicleStep,
/// BM_VehicleStepSample and BM_VehicleStepSampleSensors (their bases: ne, ne_imu and
/// vehicle_sample).
int profile(const std::string& which, long steps)
{
  if (which == "vehicle" || which == "vehicle_sample" || which == "vehicle_sensors")
  {
    const bool sample = which != "vehicle";
    const VehicleConfig config = flyingVehicle(sample, which == "vehicle_sensors");
    Vehicle vehicle(config);
    const double hover = config.params.hoverRotorSpeed();
    const Eigen::Vector4d command(hover + 2.0, hover - 1.0, hover + 1.5, hover - 0.5);
    const quadcopter_sim::StateRequest restart = requestOf(config.initial_state);
    vehicle.setCommand(command);
    VehicleSample out;
    double sink = 0.0;
    std::uint64_t next_output = vehicle.schedule().nextOutputStep(vehicle.stepCount());
    for (long n = 1; n <= steps; ++n)
    {
      vehicle.step();
      if (sample && vehicle.stepCount() == next_output)
      {
        vehicle.sampleDue(&out);
        sink += out.has_imu ? out.imu.angular_velocity.x() : 0.0;
        next_output = vehicle.schedule().nextOutputStep(next_output);
      }
      if (n % static_cast<long>(kRestartEvery) == 0)
      {
        vehicle.setState(restart);
        vehicle.setCommand(command);
      }
    }
    std::printf("%ld steps of %s; z = %.17g (%g)\n", steps, which.c_str(), vehicle.state().position.z(), sink);
    return 0;
  }
  // ne_fault, ne_lag_imu_fault, el_fault: ne, ne_lag_imu and el with rotor 1 at
  // efficiency 0.9 (a rotor fault: the simulator's faulted path).
  const bool fault = which == "ne_fault" || which == "ne_lag_imu_fault" || which == "el_fault";
  const std::string base = fault ? which.substr(0, which.size() - 6) : which;
  Config c;
  if (base == "ne_lag_imu")
  {
    c.motor_time_constant = 0.02;
    c.imu = true;
  }
  else if (base == "ne_imu")
  {
    c.imu = true;
  }
  else if (base == "el")
  {
    c.model = DynamicsModel::kEulerLagrange;
  }
  else if (base != "ne")
  {
    std::fprintf(stderr,
                 "--profile: ne, ne_imu, ne_lag_imu, el, ne_fault, ne_lag_imu_fault, el_fault, vehicle, "
                 "vehicle_sample or vehicle_sensors\n");
    return 2;
  }
  Parameters params;
  params.motor_time_constant = c.motor_time_constant;
  SimulatorOptions options;
  options.model = c.model;
  Simulator sim(params, options);
  const double hover = params.hoverRotorSpeed();
  const State start = flyingState(params);
  sim.setState(start);
  sim.setCommand(Eigen::Vector4d(hover + 2.0, hover - 1.0, hover + 1.5, hover - 0.5));
  if (fault)
  {
    RotorFaults faults;
    faults.efficiency[0] = 0.9;
    sim.setRotorFaults(faults);
  }
  ImuModel imu(memsImu(), 200.0, 1);
  double sink = 0.0;
  for (long n = 1; n <= steps; ++n)
  {
    sim.step();
    if (c.imu && n % static_cast<long>(kStepsPerImuSample) == 0)
      sink += imu.measure(sim.state().body_rates, sim.specificForce(), sim.state().orientation).angular_velocity.x();
    if (n % static_cast<long>(kRestartEvery) == 0)
      sim.setState(start);
  }
  std::printf("%ld steps of %s; z = %.17g (%g)\n", steps, which.c_str(), sim.state().position.z(), sink);
  return 0;
}

/// Prints as the console reporter does and keeps each benchmark's time per
/// iteration (the median when repeated, the mean of a single run otherwise).
class CollectingReporter : public benchmark::ConsoleReporter
{
 public:
  CollectingReporter() : ConsoleReporter(OO_Tabular) {}  // no colours: the output goes into logs

  void ReportRuns(const std::vector<Run>& runs) override
  {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs)
    {
      if (run.error_occurred)
        continue;
      // The function's name, and "/<arg>" for a benchmark with an argument.
      const std::string name =
          run.run_name.args.empty() ? run.run_name.function_name : run.run_name.function_name + "/" + run.run_name.args;
      const double ns = run.GetAdjustedRealTime();  // in the run's time unit, ns by default
      if (run.run_type == Run::RT_Aggregate)
      {
        if (run.aggregate_name == "median")
          medians_[name] = ns;
      }
      else
      {
        singles_[name].push_back(ns);
      }
    }
  }

  /// The median time of `name` [ns]; 0 when it did not run.
  double time(const std::string& name) const
  {
    const auto m = medians_.find(name);
    if (m != medians_.end())
      return m->second;
    const auto s = singles_.find(name);
    if (s == singles_.end() || s->second.empty())
      return 0.0;
    double sum = 0.0;
    for (double v : s->second)
      sum += v;
    return sum / static_cast<double>(s->second.size());
  }

 private:
  std::map<std::string, double> medians_;
  std::map<std::string, std::vector<double>> singles_;
};
}  // namespace

int main(int argc, char** argv)
{
  if (argc == 4 && std::string(argv[1]) == "--profile")
    return profile(argv[2], std::atol(argv[3]));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  CollectingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  std::printf("\nTargets (time per physics step, median of the repetitions):\n");
  struct Target
  {
    const char* name;
    double limit_ns;
  };
  const Target targets[] = { { "BM_NewtonEulerRk4Ideal", 100.0 },
                             { "BM_NewtonEulerRk4MotorLagImu", 150.0 },
                             { "BM_EulerLagrangeRk4Ideal", 300.0 } };
  for (const Target& t : targets)
  {
    const double ns = reporter.time(t.name);
    if (ns > 0.0)
      std::printf("  %-32s %8.1f ns  target <= %5.0f ns  %s\n", t.name, ns, t.limit_ns,
                  ns <= t.limit_ns ? "MET" : "MISS");
  }
  std::printf("Ratios (same run):\n");
  struct Ratio
  {
    const char* label;
    const char* numerator;
    const char* denominator;
  };
  const Ratio ratios[] = {
    { "RK4 / Euler, Newton-Euler", "BM_NewtonEulerRk4Ideal", "BM_NewtonEulerEulerIdeal" },
    { "RK4 / Euler, Euler-Lagrange", "BM_EulerLagrangeRk4Ideal", "BM_EulerLagrangeEulerIdeal" },
    { "Euler angles / quaternion, RK4", "BM_EulerLagrangeRk4Ideal", "BM_NewtonEulerRk4Ideal" },
    { "Euler angles / quaternion, Euler", "BM_EulerLagrangeEulerIdeal", "BM_NewtonEulerEulerIdeal" },
    { "motor lag + IMU / ideal, Newton-Euler", "BM_NewtonEulerRk4MotorLagImu", "BM_NewtonEulerRk4Ideal" },
    { "resting / flying, Newton-Euler RK4", "BM_NewtonEulerRk4Resting", "BM_NewtonEulerRk4Ideal" },
    { "Vehicle step / Simulator step", "BM_VehicleStep", "BM_NewtonEulerRk4Ideal" },
    { "Vehicle step + sampling / Simulator + IMU by hand", "BM_VehicleStepSample", "BM_NewtonEulerRk4IdealImu" },
    { "Vehicle step + sampling, sensors on / off", "BM_VehicleStepSampleSensors", "BM_VehicleStepSample" },
    { "400-vehicle fleet, sensors on / off", "BM_VehicleFleetStepSampleSensors/400", "BM_VehicleFleetStepSample/400" },
  };
  for (const Ratio& r : ratios)
  {
    const double a = reporter.time(r.numerator), b = reporter.time(r.denominator);
    if (a > 0.0 && b > 0.0)
      std::printf("  %-50s %6.2f\n", r.label, a / b);
  }
  std::printf("Fleets (time per vehicle-step, median of the repetitions):\n");
  const std::pair<const char*, double> fleets[] = { { "BM_VehicleFleetStepSample/400", 400.0 },
                                                    { "BM_VehicleFleetStepSampleSensors/400", 400.0 },
                                                    { "BM_VehicleFleetStepSample/1000", 1000.0 } };
  for (const auto& f : fleets)
  {
    const double ns = reporter.time(f.first);
    if (ns > 0.0)
      std::printf("  %-40s %8.1f ns\n", f.first, ns / f.second);
  }
  std::printf("Sizes: Vehicle %zu B, SensorSuite %zu B, VehicleSample %zu B, SensorSamples %zu B\n", sizeof(Vehicle),
              sizeof(quadcopter_sim::SensorSuite), sizeof(VehicleSample), sizeof(quadcopter_sim::SensorSamples));
  if (g_allocation_failure)
  {
    std::printf("FAILED: a physics step allocated heap memory (see above)\n");
    return 1;
  }
  std::printf("Heap allocations per step: 0 in every benchmark\n");
  return 0;
}
