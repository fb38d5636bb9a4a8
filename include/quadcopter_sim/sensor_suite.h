// The sensors of a real aircraft beside the IMU and the odometry sensor: the GNSS
// receiver, the barometer, the magnetometer and the rangefinder, each off unless
// enabled, at its own rate, mounted at its own pose in the body (the lever arm), with
// a delay line from measurement to publication in simulated time. Also the mounts of
// the IMU and the odometry sensor. ROS-free; the Vehicle owns one and samples it
// after the IMU and the odometry sensor, so every front end (node, swarm, offline
// tools, own recording) gets the same samples from the same seed.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadcopter_sim/baro_model.h"
#include "quadcopter_sim/geodetic.h"
#include "quadcopter_sim/gnss_model.h"
#include "quadcopter_sim/mag_model.h"
#include "quadcopter_sim/output_schedule.h"
#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/range_model.h"
#include "quadcopter_sim/sensor_mount.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
/// A rangefinder looking down: its ray (+x of its frame) along -z of the body.
SensorMount downLookingMount();

/// The noise and placement of every sensor (their switches, rates and delays are
/// OutputRates'). Every mount defaults to the centre of mass with the body's axes,
/// except the rangefinder's, which looks down.
struct SensorSuiteConfig
{
  /// The place of the world frame's origin (ENU): GNSS fixes and the barometer's
  /// altitude are on the WGS-84 ellipsoid around it (key geodetic_origin).
  GeodeticOrigin geodetic_origin;
  GnssNoiseParameters gnss;  ///< keys gnss/...
  BaroNoiseParameters baro;  ///< keys baro/...
  MagNoiseParameters mag;    ///< keys mag/...
  RangeParameters range;     ///< keys range/...
  SensorMount imu_mount;              ///< imu/frame, imu/position, imu/rpy
  SensorMount odometry_mount;         ///< odometry_sensor/...
  SensorMount gnss_mount;             ///< gnss/... (the antenna)
  SensorMount baro_mount;             ///< baro/...
  SensorMount mag_mount;              ///< mag/...
  SensorMount range_mount = downLookingMount();  ///< range/...

  /// Every problem, each naming its key.
  std::vector<ParameterProblem> validate() const;
};

/// A sample as published: the step and simulated time it measures (earlier than the
/// step it is published at when its stream is delayed), and its value.
template <class Reading>
struct Published
{
  bool has = false;        ///< a sample is published at this step
  std::uint64_t step = 0;  ///< the step it measures
  double time = 0.0;       ///< its simulated time [s]: the message's stamp
  Reading value;
};

/// A GNSS sample with the covariances of its fix and velocity (zero when noise-free).
struct GnssReading
{
  GnssSample sample;
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();  ///< ENU [m^2]
  Eigen::Matrix3d velocity_covariance = Eigen::Matrix3d::Zero();  ///< ENU [m^2/s^2]
};

/// A magnetometer sample in the sensor frame [T] with the covariance of its white noise.
struct MagReading
{
  Eigen::Vector3d field = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

/// A rangefinder sample (REP 117: -Inf too close, +Inf no return) and what
/// sensor_msgs/Range carries of the sensor.
struct RangeReading
{
  double range = 0.0;     ///< [m]
  double variance = 0.0;  ///< of its white noise [m^2]
  double min_range = 0.0, max_range = 0.0, field_of_view = 0.0;
  int radiation_type = 1;
};

/// The samples published at one step. Valid with the publication flags of the step's
/// DueOutputs (a sink reads a sample only when its stream is due).
struct SensorSamples
{
  Published<GnssReading> gnss;
  Published<BaroSample> baro;
  Published<MagReading> mag;
  Published<RangeReading> range;

  bool any() const { return gnss.has || baro.has || mag.has || range.has; }
  /// Nothing published (the values are left as they are).
  void clear() { gnss.has = baro.has = mag.has = range.has = false; }
};

/// A fixed-capacity queue of samples waiting for their publication step. Allocates at
/// construction only.
template <class Sample>
class DelayLine
{
 public:
  struct Entry
  {
    std::uint64_t step = 0;
    double time = 0.0;
    Sample sample;
  };

  /// Room for `capacity` samples (at least one).
  explicit DelayLine(std::size_t capacity = 1) : ring_(capacity == 0 ? 1 : capacity) {}

  /// Queues a sample measured at `step`; when full, the oldest is dropped.
  void push(std::uint64_t step, double time, const Sample& sample)
  {
    if (size_ == ring_.size())
      pop();
    Entry& e = ring_[(head_ + size_) % ring_.size()];
    e.step = step;
    e.time = time;
    e.sample = sample;
    ++size_;
  }
  /// The sample measured at `step`, taken out of the queue, with the samples measured
  /// before it dropped (they fell into a pause); nullptr when there is none. Valid
  /// until the next push().
  const Entry* take(std::uint64_t step)
  {
    while (size_ > 0 && ring_[head_].step < step)
      pop();
    if (size_ == 0 || ring_[head_].step != step)
      return nullptr;
    const Entry* e = &ring_[head_];
    pop();
    return e;
  }
  void clear() { head_ = size_ = 0; }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return ring_.size(); }

 private:
  void pop()
  {
    head_ = (head_ + 1) % ring_.size();
    --size_;
  }
  std::vector<Entry> ring_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

/// The suite of one vehicle.
class SensorSuite
{
 public:
  /// Throws std::invalid_argument, listing every problem, for an invalid configuration.
  /// `rates` gives each sensor's switch, rate and delay; `seed` seeds every model (each
  /// mixes in a constant of its own); the rangefinder sees the plane z =
  /// `ground_height` (whether or not the physics' ground contact is on).
  SensorSuite(const SensorSuiteConfig& config, const OutputRates& rates, std::uint64_t seed, double ground_height);

  /// Measures what `due` says is measured at `step` (time `time`) from the true state,
  /// queues it for its publication step, and fills `out` with what is published at
  /// `step` (the rest of `out` is marked absent). `noisy` false: the samples are the
  /// truth (no noise, no bias, no iron) and draw nothing. Call once per step with a
  /// sensor due, in step order (GNSS, barometer, magnetometer, rangefinder).
  void sample(const DueOutputs& due, const State& truth, std::uint64_t step, double time, bool noisy,
              SensorSamples* out);

  /// The noise-free readings of the true state, as sample() measures them with `noisy`
  /// false (the covariances zero): they draw nothing and advance nothing. The truth
  /// from which a noise_scale fault scales a sample's error (Vehicle::sample()).
  GnssReading gnssTruth(const State& truth) const;
  MagReading magTruth(const State& truth) const;
  RangeReading rangeTruth(const State& truth) const;
  /// The number of samples the delay line of a sensor stream (gnss, baro, mag, range)
  /// holds: a line of as many truths follows every sample from its measurement to its
  /// publication. 1 for the other streams.
  std::size_t delayLineCapacity(OutputStream stream) const;

  /// Re-seeds every model and empties the delay lines (what was measured before the
  /// reset is not published after it).
  void reset(std::uint64_t seed);

  /// The IMU at its mount from the truth at the centre of mass: body rates `nu`, the
  /// specific force `f` (body frame), the angular acceleration `nu_dot`, attitude `q`.
  /// Writes the sensor-frame rate and specific force and the sensor's attitude; with
  /// the mount at the centre of mass in the body's axes, the inputs unchanged.
  void imuAtMount(const Eigen::Vector3d& nu, const Eigen::Vector3d& f, const Eigen::Vector3d& nu_dot,
                  const Eigen::Quaterniond& q, Eigen::Vector3d* rate, Eigen::Vector3d* specific_force,
                  Eigen::Quaterniond* orientation) const;
  /// The odometry sensor's truth at its mount: position of its origin (world), its
  /// attitude, and its linear and angular velocity in its own frame.
  void odometryAtMount(const State& truth, Eigen::Vector3d* position, Eigen::Quaterniond* orientation,
                       Eigen::Vector3d* linear_velocity, Eigen::Vector3d* angular_velocity) const;
  bool imuMounted() const { return imu_mounted_; }            ///< away from the centre of mass or turned
  bool odometryMounted() const { return odometry_mounted_; }  ///< likewise

  const SensorSuiteConfig& config() const { return config_; }
  const LocalFrame& localFrame() const { return frame_; }

  /// The ellipsoidal altitude [m] of the world-frame point `p`: within
  /// kSeriesRadius of the origin horizontally, the second-order series
  ///   h = h0 + z + x^2 / (2 (N + h0)) + y^2 / (2 (M + h0))
  /// (N, M the prime-vertical and meridian radii of curvature of WGS-84 at the origin's
  /// latitude: Euler's formula for the normal sections, east and north being the
  /// principal directions), within 1e-3 m of GeographicLib's there (test_sensor_suite);
  /// farther out GeographicLib's LocalCartesian. The barometer's altitude: the series
  /// costs a few multiplications where the exact reverse conversion costs ~1000
  /// instructions (atan2, hypot, cbrt) per sample.
  double altitude(const Eigen::Vector3d& p) const;
  static constexpr double kSeriesRadius = 5000.0;  ///< [m]

 private:
  template <class Reading, class Measure>
  void stream(bool measure, bool publish, std::uint64_t delay, DelayLine<Reading>* line, std::uint64_t step,
              double time, const Measure& measurement, Published<Reading>* out);

  SensorSuiteConfig config_;
  double ground_height_;
  LocalFrame frame_;
  bool imu_mounted_, odometry_mounted_;
  Eigen::Quaterniond imu_rotation_, odometry_rotation_, mag_rotation_;
  Eigen::Vector3d range_axis_;  ///< the ray in the body frame, R_s e_x
  double half_inverse_east_radius_, half_inverse_north_radius_;  ///< 1 / (2 (N + h0)), 1 / (2 (M + h0))
  std::uint64_t gnss_delay_, baro_delay_, mag_delay_, range_delay_;
  GnssModel gnss_model_;
  BaroModel baro_model_;
  MagModel mag_model_;
  RangeModel range_model_;
  DelayLine<GnssReading> gnss_line_;
  DelayLine<BaroSample> baro_line_;
  DelayLine<MagReading> mag_line_;
  DelayLine<RangeReading> range_line_;
};

}  // namespace quadcopter_sim
