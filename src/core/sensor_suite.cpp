#include "quadcopter_sim/sensor_suite.h"

#include <cmath>
#include <stdexcept>

namespace quadcopter_sim
{
namespace
{
/// Samples a stream of `rate` can have waiting over `delay_steps` steps of
/// `physics_rate`: one per sample period within the delay, and one more.
std::size_t lineCapacity(std::uint64_t delay_steps, double rate, double physics_rate)
{
  if (delay_steps == 0)
    return 1;
  return static_cast<std::size_t>(std::ceil(static_cast<double>(delay_steps) * rate / physics_rate)) + 2;
}

const SensorSuiteConfig& validated(const SensorSuiteConfig& config)
{
  const std::vector<ParameterProblem> problems = config.validate();
  if (!problems.empty())
    throw std::invalid_argument("invalid sensor parameters:\n" + formatProblems(problems));
  return config;
}

/// At the centre of mass with the body's axes: the mount changes nothing.
bool atCentre(const SensorMount& mount)
{
  return mount.position.isZero(0.0) && mount.rpy.isZero(0.0);
}

/// A rate that a model accepts for a disabled stream whose rate validate() refused
/// elsewhere (the model is built but never asked).
double usable(double rate)
{
  return std::isfinite(rate) && rate > 0.0 ? rate : 1.0;
}
}  // namespace

SensorMount downLookingMount()
{
  SensorMount m;
  m.frame = "range_link";
  m.rpy = Eigen::Vector3d(0.0, 1.5707963267948966, 0.0);  // Ry(pi/2) turns +x to -z
  return m;
}

std::vector<ParameterProblem> SensorSuiteConfig::validate() const
{
  std::vector<ParameterProblem> problems = geodetic_origin.validate();
  auto append = [&problems](const std::vector<ParameterProblem>& more)
  { problems.insert(problems.end(), more.begin(), more.end()); };
  append(gnss.validate());
  append(baro.validate());
  append(mag.validate());
  append(range.validate());
  append(imu_mount.validate("imu"));
  append(odometry_mount.validate("odometry_sensor"));
  append(gnss_mount.validate("gnss"));
  append(baro_mount.validate("baro"));
  append(mag_mount.validate("mag"));
  append(range_mount.validate("range"));
  return problems;
}

SensorSuite::SensorSuite(const SensorSuiteConfig& config, const OutputRates& rates, std::uint64_t seed,
                         double ground_height)
  : config_(validated(config))
  , ground_height_(ground_height)
  , frame_(config.geodetic_origin)
  , imu_mounted_(!atCentre(config.imu_mount))
  , odometry_mounted_(!atCentre(config.odometry_mount))
  , imu_rotation_(config.imu_mount.rotation())
  , odometry_rotation_(config.odometry_mount.rotation())
  , mag_rotation_(config.mag_mount.rotation())
  , range_axis_(config.range_mount.rotation() * Eigen::Vector3d::UnitX())
  , gnss_delay_(rates.delaySteps(OutputStream::kGnss))
  , baro_delay_(rates.delaySteps(OutputStream::kBaro))
  , mag_delay_(rates.delaySteps(OutputStream::kMag))
  , range_delay_(rates.delaySteps(OutputStream::kRange))
  , gnss_model_(config.gnss, config.geodetic_origin, usable(rates.gnss.rate), seed)
  , baro_model_(config.baro, usable(rates.baro.rate), seed)
  , mag_model_(config.mag, seed)
  , range_model_(config.range, seed)
  , gnss_line_(lineCapacity(gnss_delay_, rates.gnss.rate, rates.physics_rate))
  , baro_line_(lineCapacity(baro_delay_, rates.baro.rate, rates.physics_rate))
  , mag_line_(lineCapacity(mag_delay_, rates.mag.rate, rates.physics_rate))
  , range_line_(lineCapacity(range_delay_, rates.range.rate, rates.physics_rate))
{
  // WGS-84's radii of curvature at the origin's latitude.
  constexpr double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2.0 - f);
  const double s = std::sin(config.geodetic_origin.latitude_deg * 3.14159265358979323846 / 180.0);
  const double w2 = 1.0 - e2 * s * s;
  const double n = a / std::sqrt(w2);
  const double m = a * (1.0 - e2) / (w2 * std::sqrt(w2));
  half_inverse_east_radius_ = 0.5 / (n + config.geodetic_origin.altitude_m);
  half_inverse_north_radius_ = 0.5 / (m + config.geodetic_origin.altitude_m);
}

double SensorSuite::altitude(const Eigen::Vector3d& p) const
{
  if (p.x() * p.x() + p.y() * p.y() > kSeriesRadius * kSeriesRadius)
    return frame_.toGeodetic(p).altitude_m;
  return config_.geodetic_origin.altitude_m + p.z() + p.x() * p.x() * half_inverse_east_radius_ +
         p.y() * p.y() * half_inverse_north_radius_;
}

void SensorSuite::reset(std::uint64_t seed)
{
  gnss_model_.reset(seed);
  baro_model_.reset(seed);
  mag_model_.reset(seed);
  range_model_.reset(seed);
  gnss_line_.clear();
  baro_line_.clear();
  mag_line_.clear();
  range_line_.clear();
}

template <class Reading, class Measure>
void SensorSuite::stream(bool measure, bool publish, std::uint64_t delay, DelayLine<Reading>* line,
                         std::uint64_t step, double time, const Measure& measurement, Published<Reading>* out)
{
  out->has = false;
  if (measure)
  {
    if (delay == 0)
    {
      out->value = measurement();
      out->step = step;
      out->time = time;
      out->has = publish;
    }
    else
    {
      line->push(step, time, measurement());
    }
  }
  if (publish && delay > 0 && step >= delay)
  {
    if (const typename DelayLine<Reading>::Entry* e = line->take(step - delay))
    {
      out->value = e->sample;
      out->step = e->step;
      out->time = e->time;
      out->has = true;
    }
  }
}

void SensorSuite::sample(const DueOutputs& due, const State& truth, std::uint64_t step, double time, bool noisy,
                         SensorSamples* out)
{
  stream(due.measure_gnss, due.gnss, gnss_delay_, &gnss_line_, step, time,
         [&]
         {
           // The antenna at r: xi + R r, moving at xi_dot + R (nu x r).
           const Eigen::Vector3d p = pointPosition(truth, config_.gnss_mount.position);
           const Eigen::Vector3d v = pointVelocity(truth, config_.gnss_mount.position);
           GnssReading r;
           r.sample = noisy ? gnss_model_.measure(p, v) : gnss_model_.truth(p, v);
           if (noisy)
           {
             r.position_covariance = gnss_model_.positionCovariance();
             r.velocity_covariance = gnss_model_.velocityCovariance();
           }
           return r;
         },
         &out->gnss);
  stream(due.measure_baro, due.baro, baro_delay_, &baro_line_, step, time,
         [&]
         {
           const double h = altitude(pointPosition(truth, config_.baro_mount.position));
           return noisy ? baro_model_.measure(h) : baro_model_.truth(h);
         },
         &out->baro);
  stream(due.measure_mag, due.mag, mag_delay_, &mag_line_, step, time,
         [&]
         {
           const Eigen::Quaterniond sensor_to_world = truth.orientation * mag_rotation_;
           MagReading r;
           r.field = noisy ? mag_model_.measure(sensor_to_world) : mag_model_.truth(sensor_to_world);
           if (noisy)
             r.covariance = mag_model_.covariance();
           return r;
         },
         &out->mag);
  stream(due.measure_range, due.range, range_delay_, &range_line_, step, time,
         [&]
         {
           // trueRange() with the mount's rotation made once: the same operations, the same bits.
           const Eigen::Vector3d origin = pointPosition(truth, config_.range_mount.position);
           const double distance = rayDistanceToGround(origin, truth.orientation * range_axis_, ground_height_);
           RangeReading r;
           r.range = noisy ? range_model_.measure(distance) : range_model_.truth(distance);
           r.variance = noisy ? range_model_.variance() : 0.0;
           r.min_range = config_.range.min_range;
           r.max_range = config_.range.max_range;
           r.field_of_view = config_.range.field_of_view;
           r.radiation_type = config_.range.radiation_type;
           return r;
         },
         &out->range);
}

GnssReading SensorSuite::gnssTruth(const State& truth) const
{
  GnssReading r;
  r.sample = gnss_model_.truth(pointPosition(truth, config_.gnss_mount.position),
                               pointVelocity(truth, config_.gnss_mount.position));
  return r;
}

MagReading SensorSuite::magTruth(const State& truth) const
{
  MagReading r;
  r.field = mag_model_.truth(truth.orientation * mag_rotation_);
  return r;
}

RangeReading SensorSuite::rangeTruth(const State& truth) const
{
  RangeReading r;
  r.range = range_model_.truth(rayDistanceToGround(pointPosition(truth, config_.range_mount.position),
                                                   truth.orientation * range_axis_, ground_height_));
  r.min_range = config_.range.min_range;
  r.max_range = config_.range.max_range;
  r.field_of_view = config_.range.field_of_view;
  r.radiation_type = config_.range.radiation_type;
  return r;
}

std::size_t SensorSuite::delayLineCapacity(OutputStream stream) const
{
  switch (stream)
  {
    case OutputStream::kGnss:
      return gnss_line_.capacity();
    case OutputStream::kBaro:
      return baro_line_.capacity();
    case OutputStream::kMag:
      return mag_line_.capacity();
    case OutputStream::kRange:
      return range_line_.capacity();
    default:
      return 1;
  }
}

void SensorSuite::imuAtMount(const Eigen::Vector3d& nu, const Eigen::Vector3d& f, const Eigen::Vector3d& nu_dot,
                             const Eigen::Quaterniond& q, Eigen::Vector3d* rate, Eigen::Vector3d* specific_force,
                             Eigen::Quaterniond* orientation) const
{
  if (!imu_mounted_)
  {
    *rate = nu;
    *specific_force = f;
    *orientation = q;
    return;
  }
  // In the sensor's axes: R_s^T of the body-frame quantities at r.
  const Eigen::Quaterniond to_sensor = imu_rotation_.conjugate();
  *rate = to_sensor * nu;
  *specific_force = to_sensor * specificForceAtPoint(f, nu, nu_dot, config_.imu_mount.position);
  *orientation = (q * imu_rotation_).normalized();
}

void SensorSuite::odometryAtMount(const State& truth, Eigen::Vector3d* position, Eigen::Quaterniond* orientation,
                                  Eigen::Vector3d* linear_velocity, Eigen::Vector3d* angular_velocity) const
{
  if (!odometry_mounted_)
  {
    *position = truth.position;
    *orientation = truth.orientation;
    *linear_velocity = truth.bodyVelocity();
    *angular_velocity = truth.body_rates;
    return;
  }
  const Eigen::Vector3d& r = config_.odometry_mount.position;
  const Eigen::Quaterniond to_sensor = odometry_rotation_.conjugate();
  *position = pointPosition(truth, r);
  *orientation = (truth.orientation * odometry_rotation_).normalized();
  // The point's velocity R^T xi_dot + nu x r in the body frame, then in the sensor's axes.
  *linear_velocity = to_sensor * (truth.bodyVelocity() + truth.body_rates.cross(r));
  *angular_velocity = to_sensor * truth.body_rates;
}

}  // namespace quadcopter_sim
