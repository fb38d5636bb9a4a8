// Sensor faults (faults.h, docs/noise.md "Sensor faults") on every stream a Vehicle
// publishes (imu, odometry_sensor, gnss, baro, mag, range), each against a twin
// vehicle of the same seed without faults and a third without noise (its samples are
// the truth): off publishes nothing and is counted, stuck repeats the first sample with
// new stamps, bias adds exactly the step per axis, noise_scale s gives s times the
// twin's error, delay d lags by exactly d (stamp included), intermittent p drops
// p +- 3 sigma of 1e4 samples from its own seed, garbage carries NaN / +Inf / -1e30
// while the state stays finite, and after the fault ends (its duration or
// clearFaults()) every sample equals the twin's bit for bit.
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/faults.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
namespace
{
const char* const kStreams[kSensorFaultTargetCount] = { "imu", "odometry_sensor", "gnss", "baro", "mag", "range" };

/// Every stream on and noisy; the GNSS with a delay of its own (so a fault meets the
/// suite's delay line); a slow climb at 5 m (the rangefinder in range).
VehicleConfig noisyConfig(bool climb = true)
{
  VehicleConfig c;
  c.options.time_step = 1e-3;
  c.seed = 20;
  c.initial_state.position.z() = 5.0;
  c.initial_state.rotor_speeds.setConstant(c.params.hoverRotorSpeed() * (climb ? 1.002 : 1.0));
  c.outputs.odometry_sensor_enabled = true;
  c.outputs.gnss = { true, 10.0, 0.1 };
  c.outputs.baro = { true, 50.0, 0.0 };
  c.outputs.mag = { true, 50.0, 0.0 };
  c.outputs.range = { true, 50.0, 0.0 };
  ImuNoiseParameters& imu = c.imu_noise;
  imu.gyroscope.noise_density.setConstant(1e-3);
  imu.gyroscope.bias_random_walk.setConstant(1e-4);
  imu.gyroscope.turn_on_bias = Eigen::Vector3d(0.01, -0.02, 0.005);
  imu.gyroscope.scale_factor_error.setConstant(0.01);
  imu.accelerometer.noise_density.setConstant(2e-2);
  imu.accelerometer.turn_on_bias = Eigen::Vector3d(0.1, 0.05, -0.2);
  imu.orientation_noise.setConstant(0.01);
  c.odometry_noise.position_noise.setConstant(0.01);
  c.odometry_noise.attitude_noise.setConstant(0.005);
  c.odometry_noise.linear_velocity_noise.setConstant(0.02);
  c.odometry_noise.angular_velocity_noise.setConstant(0.01);
  c.sensors.mag.noise.setConstant(3e-7);
  c.sensors.mag.hard_iron = Eigen::Vector3d(1e-6, -2e-6, 5e-7);
  c.sensors.range.noise = 0.02;
  return c;
}

/// One stream's publication at a step: whether there is one, its stamp (the step and
/// time it measures) and its measured fields, flattened.
struct Pub
{
  bool has = false;
  std::uint64_t step = 0;
  double time = 0.0;
  std::vector<double> v;
};

void append(std::vector<double>* v, const Eigen::Vector3d& x)
{
  v->insert(v->end(), { x.x(), x.y(), x.z() });
}
void append(std::vector<double>* v, const Eigen::Quaterniond& q)
{
  v->insert(v->end(), { q.x(), q.y(), q.z(), q.w() });
}

/// Fields: imu angular_velocity 0-2, linear_acceleration 3-5, orientation 6-9;
/// odometry_sensor position 0-2, orientation 3-6, linear_velocity 7-9,
/// angular_velocity 10-12; gnss latitude, longitude, altitude 0-2, position_enu 3-5,
/// velocity_enu 6-8; baro pressure 0; mag field 0-2; range 0.
Pub pub(const VehicleSample& s, int stream)
{
  Pub p;
  switch (stream)
  {
    case 0:
      p.has = s.has_imu;
      p.step = s.imuStep();
      p.time = s.imuTime();
      append(&p.v, s.imu.angular_velocity);
      append(&p.v, s.imu.linear_acceleration);
      append(&p.v, s.imu.orientation);
      break;
    case 1:
      p.has = s.has_odometry_sensor;
      p.step = s.odometrySensorStep();
      p.time = s.odometrySensorTime();
      append(&p.v, s.odometry_sensor.position);
      append(&p.v, s.odometry_sensor.orientation);
      append(&p.v, s.odometry_sensor.linear_velocity);
      append(&p.v, s.odometry_sensor.angular_velocity);
      break;
    case 2:
    {
      const Published<GnssReading>& g = s.sensors.gnss;
      p.has = g.has;
      p.step = g.step;
      p.time = g.time;
      p.v = { g.value.sample.fix.latitude_deg, g.value.sample.fix.longitude_deg, g.value.sample.fix.altitude_m };
      append(&p.v, g.value.sample.position_enu);
      append(&p.v, g.value.sample.velocity_enu);
      break;
    }
    case 3:
      p.has = s.sensors.baro.has;
      p.step = s.sensors.baro.step;
      p.time = s.sensors.baro.time;
      p.v = { s.sensors.baro.value.pressure };
      break;
    case 4:
      p.has = s.sensors.mag.has;
      p.step = s.sensors.mag.step;
      p.time = s.sensors.mag.time;
      append(&p.v, s.sensors.mag.value.field);
      break;
    default:
      p.has = s.sensors.range.has;
      p.step = s.sensors.range.step;
      p.time = s.sensors.range.time;
      p.v = { s.sensors.range.value.range };
      break;
  }
  return p;
}

/// The same publication bit for bit (or both none).
::testing::AssertionResult same(const Pub& a, const Pub& b)
{
  if (a.has != b.has)
    return ::testing::AssertionFailure() << "published " << a.has << " vs " << b.has;
  if (!a.has)
    return ::testing::AssertionSuccess();
  if (a.step != b.step || a.time != b.time)
    return ::testing::AssertionFailure() << "stamp " << a.step << " vs " << b.step;
  for (std::size_t i = 0; i < a.v.size(); ++i)
    if (!(a.v[i] == b.v[i]))
      return ::testing::AssertionFailure() << "field " << i << ": " << a.v[i] << " vs " << b.v[i];
  return ::testing::AssertionSuccess();
}

/// The faulted vehicle, its twin without faults and the noise-free third, sampled at
/// every step 0..steps; `act` runs on the faulted one after the sample of each step
/// (as a front end takes inputs after publishing).
struct Runs
{
  std::vector<VehicleSample> faulted, twin, truth;
  VehicleCounters counters;
};

Runs run(const VehicleConfig& c, std::uint64_t steps, const std::function<void(Vehicle&, std::uint64_t)>& act)
{
  VehicleConfig plain = c;  // the twin and the truth have no fault schedule
  plain.faults.clear();
  Vehicle f(c), t(plain);
  VehicleConfig quiet = plain;
  quiet.noise_enabled = false;
  Vehicle truth(quiet);
  Runs r;
  r.faulted.resize(steps + 1);
  r.twin.resize(steps + 1);
  r.truth.resize(steps + 1);
  for (std::uint64_t n = 0; n <= steps; ++n)
  {
    if (n > 0)
    {
      f.step();
      t.step();
      truth.step();
    }
    f.sampleDue(&r.faulted[n]);
    t.sampleDue(&r.twin[n]);
    truth.sampleDue(&r.truth[n]);
    // Nothing of a sensor fault feeds back into the state.
    EXPECT_TRUE(f.state().position.allFinite() && f.state().velocity.allFinite() &&
                f.state().orientation.coeffs().allFinite() && f.state().body_rates.allFinite());
    EXPECT_EQ(f.state().position, t.state().position) << n;
    act(f, n);
  }
  r.counters = f.counters();
  return r;
}

Fault make(const Vehicle& v, const std::string& target, const std::string& type, const std::vector<double>& value,
           double duration = 0.0)
{
  Fault f;
  const InputResult r = makeFault(target, type, value, duration, v.faultLimits(), &f);
  EXPECT_TRUE(r.applied()) << r.reason;
  return f;
}

constexpr std::uint64_t kStart = 300;  // injected after the sample of this step
constexpr std::uint64_t kEnd = 900;    // the last step it acts on
constexpr std::uint64_t kSteps = 1500;

/// Injects `type` on stream k at kStart; it ends after kEnd by its duration (odd k) or
/// by clearFaults() (even k).
std::function<void(Vehicle&, std::uint64_t)> injector(int k, const std::string& type, const std::vector<double>& value)
{
  return [=](Vehicle& v, std::uint64_t n)
  {
    const bool by_duration = k % 2 == 1;
    if (n == kStart)
    {
      ASSERT_TRUE(v.injectFault(make(v, kStreams[k], type, value, by_duration ? (kEnd - kStart) * 1e-3 : 0.0)).applied());
    }
    if (n == kEnd && !by_duration)
      v.clearFaults();
  };
}

bool inFault(std::uint64_t n) { return n > kStart && n <= kEnd; }

/// Outside the fault every publication is the twin's, bit for bit.
void expectTwinOutside(const Runs& r, int k)
{
  for (std::uint64_t n = 0; n <= kSteps; ++n)
    if (!inFault(n))
    {
      ASSERT_TRUE(same(pub(r.faulted[n], k), pub(r.twin[n], k))) << kStreams[k] << " step " << n;
    }
}

TEST(SensorFaults, WithoutFaultsTheSamplesAreTheTwinsAndStampedAtTheirStep)
{
  const Runs r = run(noisyConfig(), 400, [](Vehicle&, std::uint64_t) {});
  for (int k = 0; k < kSensorFaultTargetCount; ++k)
  {
    std::uint64_t published = 0;
    for (std::uint64_t n = 0; n <= 400; ++n)
    {
      ASSERT_TRUE(same(pub(r.faulted[n], k), pub(r.twin[n], k)));
      published += pub(r.faulted[n], k).has;
    }
    EXPECT_GT(published, 3u) << kStreams[k];
  }
  EXPECT_EQ(r.faulted[10].imuStep(), 10u);
  EXPECT_EQ(r.faulted[10].imuTime(), r.faulted[10].time);
  EXPECT_EQ(r.faulted[10].odometrySensorStep(), 10u);
}

TEST(SensorFaults, OffPublishesNothingAndIsCounted)
{
  for (int k = 0; k < kSensorFaultTargetCount; ++k)
  {
    const Runs r = run(noisyConfig(), kSteps, injector(k, "off", {}));
    std::uint64_t due = 0;
    for (std::uint64_t n = kStart + 1; n <= kEnd; ++n)
    {
      EXPECT_FALSE(pub(r.faulted[n], k).has) << kStreams[k] << " " << n;
      due += pub(r.twin[n], k).has;
    }
    EXPECT_GT(due, 0u);
    EXPECT_EQ(r.counters.fault_dropped_samples[k], due) << kStreams[k];
    for (int other = 0; other < kSensorFaultTargetCount; ++other)
      if (other != k)
      {
        EXPECT_EQ(r.counters.fault_dropped_samples[other], 0u);
      }
    expectTwinOutside(r, k);
  }
}

TEST(SensorFaults, StuckRepeatsTheFirstSampleOfTheFaultWithNewStamps)
{
  for (int k = 0; k < kSensorFaultTargetCount; ++k)
  {
    const Runs r = run(noisyConfig(), kSteps, injector(k, "stuck", {}));
    Pub first;
    bool taken = false;
    int repeated = 0;
    for (std::uint64_t n = kStart + 1; n <= kEnd; ++n)
    {
      const Pub got = pub(r.faulted[n], k), twin = pub(r.twin[n], k);
      ASSERT_EQ(got.has, twin.has);
      if (!got.has)
        continue;
      EXPECT_EQ(got.step, twin.step);  // the stamp of this publication
      EXPECT_EQ(got.time, twin.time);
      if (!taken)
      {
        ASSERT_TRUE(same(got, twin));  // the first sample of the fault as measured
        first = got;
        taken = true;
        continue;
      }
      EXPECT_EQ(got.v, first.v) << kStreams[k] << " " << n;
      EXPECT_NE(twin.v, first.v);  // the stream itself moved on
      ++repeated;
    }
    EXPECT_GT(repeated, 2) << kStreams[k];
    expectTwinOutside(r, k);
  }
}

TEST(SensorFaults, BiasAddsExactlyTheStepPerAxis)
{
  const std::vector<double> values[kSensorFaultTargetCount] = {
    { 0.5, -0.25, 1.0, 0.01, 0.02, -0.03 }, { 1.0, 2.0, -3.0, 0.1, -0.2, 0.3 }, { 5.0, -4.0, 3.0 }, { 120.0 },
    { 1e-6, -2e-6, 3e-6 },                  { -0.5 } };
  // The fields (pub()) each value is added to.
  const std::vector<int> fields[kSensorFaultTargetCount] = { { 3, 4, 5, 0, 1, 2 }, { 0, 1, 2, 7, 8, 9 }, { 3, 4, 5 },
                                                              { 0 },              { 0, 1, 2 },          { 0 } };
  for (int k = 0; k < kSensorFaultTargetCount; ++k)
  {
    const Runs r = run(noisyConfig(), kSteps, injector(k, "bias", values[k]));
    const LocalFrame frame(noisyConfig().sensors.geodetic_origin);
    int checked = 0;
    for (std::uint64_t n = kStart + 1; n <= kEnd; ++n)
    {
      const Pub got = pub(r.faulted[n], k), twin = pub(r.twin[n], k);
      ASSERT_EQ(got.has, twin.has);
      if (!got.has)
        continue;
      EXPECT_EQ(got.step, twin.step);
      EXPECT_EQ(got.time, twin.time);
      std::vector<double> expected = twin.v;
      for (std::size_t a = 0; a < fields[k].size(); ++a)
        expected[fields[k][a]] += values[k][a];
      if (k == 2)
      {
        // The fix is the geodetic point of the biased position.
        const GeodeticPoint fix = frame.toGeodetic(Eigen::Vector3d(expected[3], expected[4], expected[5]));
        expected[0] = fix.latitude_deg;
        expected[1] = fix.longitude_deg;
        expected[2] = fix.altitude_m;
      }
      EXPECT_EQ(got.v, expected) << kStreams[k] << " " << n;
      ++checked;
    }
    EXPECT_GT(checked, 2);
    expectTwinOutside(r, k);
  }
}

/// The rotation vector of a * b^-1.
Eigen::Vector3d rotationError(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b)
{
  const Eigen::AngleAxisd e(a * b.conjugate());
  return e.angle() * e.axis();
}

TEST(SensorFaults, NoiseScaleMultipliesTheTwinsErrorWithTheSameDraws)
{
  const double s = 3.0;
  // The fields that are values (not the fix, not an attitude).
  const std::vector<int> fields[kSensorFaultTargetCount] = { { 0, 1, 2, 3, 4, 5 }, { 0, 1, 2, 7, 8, 9, 10, 11, 12 },
                                                              { 3, 4, 5, 6, 7, 8 }, { 0 }, { 0, 1, 2 }, { 0 } };
  for (int k = 0; k < kSensorFaultTargetCount; ++k)
  {
    const Runs r = run(noisyConfig(), kSteps, injector(k, "noise_scale", { s }));
    int scaled = 0, unscaled = 0;
    for (std::uint64_t n = kStart + 1; n <= kEnd; ++n)
    {
      const Pub got = pub(r.faulted[n], k), twin = pub(r.twin[n], k), truth = pub(r.truth[n], k);
      ASSERT_EQ(got.has, twin.has);
      ASSERT_EQ(got.has, truth.has);
      if (!got.has)
        continue;
      ASSERT_EQ(got.step, twin.step);
      if (got.step <= kStart)
      {
        // Measured before the fault, published in it through the GNSS's own delay line:
        // no truth was recorded for it, so it is published as measured.
        EXPECT_EQ(k, 2);
        EXPECT_TRUE(same(got, twin));
        ++unscaled;
        continue;
      }
      for (int i : fields[k])
      {
        const double t = truth.v[i];
        const double error = got.v[i] - t, twin_error = twin.v[i] - t;
        EXPECT_NEAR(error, s * twin_error, 1e-12 * std::max(1.0, std::abs(t))) << kStreams[k] << " field " << i;
      }
      if (k == 0 || k == 1)
      {
        const int q = k == 0 ? 6 : 3;
        const auto quaternion = [q](const Pub& p) { return Eigen::Quaterniond(p.v[q + 3], p.v[q], p.v[q + 1], p.v[q + 2]); };
        const Eigen::Vector3d error = rotationError(quaternion(got), quaternion(truth));
        const Eigen::Vector3d twin_error = rotationError(quaternion(twin), quaternion(truth));
        EXPECT_GT(twin_error.norm(), 1e-4);
        EXPECT_LT((error - s * twin_error).norm(), 1e-12) << kStreams[k];
      }
      ++scaled;
    }
    EXPECT_GT(scaled, 2) << kStreams[k];
    EXPECT_EQ(unscaled > 0, k == 2);  // the GNSS's delay of 0.1 s: one sample
    expectTwinOutside(r, k);
  }
}

TEST(SensorFaults, NoiseScaleZeroPublishesTheTruthAndKeepsTheCovariances)
{
  const Runs r = run(noisyConfig(), kSteps, injector(4, "noise_scale", { 0.0 }));
  for (std::uint64_t n = kStart + 1; n <= kEnd; ++n)
  {
    const Pub got = pub(r.faulted[n], 4), truth = pub(r.truth[n], 4);
    if (!got.has)
      continue;
    for (int i = 0; i < 3; ++i)
    {
      EXPECT_NEAR(got.v[i], truth.v[i], 1e-18);
    }
    // The consumer is not told: the message's covariance is the model's.
    EXPECT_EQ(r.faulted[n].sensors.mag.value.covariance, r.twin[n].sensors.mag.value.covariance);
  }
}

TEST(SensorFaults, DelayLagsByExactlyDWithTheStampItHad)
{
  // Two periods of each stream.
  const double rate[kSensorFaultTargetCount] = { 200.0, 100.0, 10.0, 50.0, 50.0, 50.0 };
  for (int k = 0; k < kSensorFaultTargetCount; ++k)
  {
    const double d = 2.0 / rate[k];
    const auto lag = static_cast<std::uint64_t>(std::llround(d / 1e-3));
    const Runs r = run(noisyConfig(), kSteps, injector(k, "delay", { d }));
    int delayed = 0;
    for (std::uint64_t n = kStart + 1; n <= kEnd; ++n)
    {
      const Pub got = pub(r.faulted[n], k);
      if (n <= kStart + lag)
      {
        EXPECT_FALSE(got.has) << kStreams[k] << " " << n;  // the line fills
        continue;
      }
      // The twin's publication of t - d, stamp included.
      ASSERT_TRUE(same(got, pub(r.twin[n - lag], k))) << kStreams[k] << " step " << n;
      delayed += got.has;
    }
    EXPECT_GT(delayed, 2) << kStreams[k];
    EXPECT_EQ(r.counters.fault_dropped_samples[k], 0u);
    // After the end the samples still in the line are dropped: the twin's again.
    expectTwinOutside(r, k);
  }
}

TEST(SensorFaults, GarbageCarriesNaNInfOrAbsurdValuesWhileTheStateStaysFinite)
{
  const double expected[3] = { std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                               -1e30 };
  for (int g = 0; g < 3; ++g)
    for (int k = 0; k < kSensorFaultTargetCount; ++k)
    {
      const Runs r = run(noisyConfig(), kSteps, injector(k, "garbage", { static_cast<double>(g) }));
      int checked = 0;
      for (std::uint64_t n = kStart + 1; n <= kEnd; ++n)
      {
        const Pub got = pub(r.faulted[n], k), twin = pub(r.twin[n], k);
        ASSERT_EQ(got.has, twin.has);
        if (!got.has)
          continue;
        EXPECT_EQ(got.step, twin.step);
        for (double x : got.v)
        {
          if (g == 0)
          {
            EXPECT_TRUE(std::isnan(x)) << kStreams[k];
          }
          else
          {
            EXPECT_EQ(x, expected[g]) << kStreams[k];
          }
        }
        EXPECT_TRUE(r.faulted[n].state.position.allFinite());  // odom: the truth, finite
        EXPECT_EQ(r.faulted[n].state.position, r.twin[n].state.position);
        ++checked;
      }
      EXPECT_GT(checked, 2);
      expectTwinOutside(r, k);
    }
}

TEST(SensorFaults, IntermittentDropsPFromItsOwnSeedAndTheSameSeedDropsTheSame)
{
  // Every stream at 200 Hz: 1e4 samples in 50 s.
  VehicleConfig c = noisyConfig(false);
  c.outputs.odometry_sensor = 200.0;
  c.outputs.gnss = { true, 200.0, 0.0 };
  c.outputs.baro.rate = c.outputs.mag.rate = c.outputs.range.rate = 200.0;
  const double p = 0.3;
  const std::uint64_t steps = 50000;
  for (int k = 0; k < kSensorFaultTargetCount; ++k)
  {
    Vehicle a(c), b(c), twin(c);
    VehicleConfig other_seed = c;
    other_seed.seed = c.seed + 1;
    Vehicle other(other_seed);
    ASSERT_TRUE(a.injectFault(make(a, kStreams[k], "intermittent", { p })).applied());
    ASSERT_TRUE(b.injectFault(make(b, kStreams[k], "intermittent", { p })).applied());
    ASSERT_TRUE(other.injectFault(make(other, kStreams[k], "intermittent", { p })).applied());
    VehicleSample sa, sb, st, so;
    std::uint64_t samples = 0, dropped = 0, differ = 0;
    for (std::uint64_t n = 1; n <= steps; ++n)
    {
      a.step();
      b.step();
      twin.step();
      other.step();
      a.sampleDue(&sa);
      b.sampleDue(&sb);
      twin.sampleDue(&st);
      other.sampleDue(&so);
      const Pub pa = pub(sa, k), pt = pub(st, k);
      ASSERT_TRUE(same(pa, pub(sb, k)));  // the same seed drops the same samples
      if (!pt.has)
        continue;
      ++samples;
      if (pa.has)
      {
        ASSERT_TRUE(same(pa, pt));  // what is published is the twin's
      }
      else
      {
        ++dropped;
      }
      differ += pa.has != pub(so, k).has;
    }
    ASSERT_GE(samples, 10000u);
    const double n = static_cast<double>(samples);
    const double sigma = std::sqrt(n * p * (1.0 - p));
    EXPECT_NEAR(static_cast<double>(dropped), n * p, 3.0 * sigma) << kStreams[k];
    EXPECT_EQ(a.counters().fault_dropped_samples[k], dropped);
    EXPECT_GT(differ, samples / 10) << "another seed drops other samples";
  }
}

TEST(SensorFaults, IntermittentDrawsAreReseededByReset)
{
  VehicleConfig c = noisyConfig(false);
  std::vector<bool> first, second;
  Vehicle v(c);
  for (int round = 0; round < 2; ++round)
  {
    ASSERT_TRUE(v.injectFault(make(v, "imu", "intermittent", { 0.5 })).applied());
    VehicleSample s;
    for (int n = 0; n < 2000; ++n)
    {
      v.step();
      v.sampleDue(&s);
      if (v.schedule().due(v.stepCount()).imu)
        (round == 0 ? first : second).push_back(s.has_imu);
    }
    v.reset();
  }
  EXPECT_EQ(first, second);
}

TEST(SensorFaults, ScheduledFaultsCombineInTheirOrder)
{
  // noise_scale and bias on the barometer from the schedule: truth + s (sample - truth) + b;
  // then stuck repeats the first such sample.
  VehicleConfig c = noisyConfig();
  Vehicle probe(c);
  c.faults = { { 0.2, make(probe, "baro", "noise_scale", { 2.0 }, 0.4) },
               { 0.2, make(probe, "baro", "bias", { 50.0 }, 0.4) },
               { 0.4, make(probe, "baro", "stuck", {}, 0.2) } };
  const Runs r = run(c, 800, [](Vehicle&, std::uint64_t) {});
  double held = 0.0;
  bool stuck_seen = false;
  for (std::uint64_t n = 201; n <= 600; ++n)
  {
    const Published<BaroSample>& got = r.faulted[n].sensors.baro;
    if (!got.has)
      continue;
    const double t = r.truth[n].sensors.baro.value.pressure;
    const double expected = t + 2.0 * (r.twin[n].sensors.baro.value.pressure - t) + 50.0;
    if (n <= 400)
    {
      EXPECT_NEAR(got.value.pressure, expected, 1e-9) << n;
    }
    else if (!stuck_seen)
    {
      EXPECT_NEAR(got.value.pressure, expected, 1e-9) << n;
      held = got.value.pressure;
      stuck_seen = true;
    }
    else
    {
      EXPECT_EQ(got.value.pressure, held) << n;
    }
  }
  EXPECT_TRUE(stuck_seen);
  for (std::uint64_t n = 601; n <= 800; ++n)
  {
    ASSERT_TRUE(same(pub(r.faulted[n], 3), pub(r.twin[n], 3))) << n;
  }
}

}  // namespace
}  // namespace quadcopter_sim
