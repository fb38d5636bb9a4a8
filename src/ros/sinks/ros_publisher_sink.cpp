#include "quadcopter_sim/ros/sinks/ros_publisher_sink.h"

#include <utility>

#include <boost/make_shared.hpp>
#include <nav_msgs/Odometry.h>
#include <rosgraph_msgs/Clock.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/MagneticField.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/Range.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include "quadcopter_sim/FaultState.h"
#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/ros/interface/conversions.h"
#include "quadcopter_sim/ros/sinks/markers.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
RosPublisherSink::RosPublisherSink(const std::vector<ros::NodeHandle>& vehicle_handles, const ros::NodeHandle& shared,
                                   std::vector<VehicleDescription> vehicles, const PublisherSinkOptions& options)
  : vehicles_(std::move(vehicles))
{
  const int queue = options.queue_size;
  publishers_.reserve(vehicle_handles.size());
  for (std::size_t i = 0; i < vehicle_handles.size(); ++i)
  {
    ros::NodeHandle nh = vehicle_handles[i];
    const VehicleDescription* d = i < vehicles_.size() ? &vehicles_[i] : nullptr;
    Publishers p;
    p.odom = DirectPublisher(nh.advertise<nav_msgs::Odometry>("odom", queue, true));
    p.imu = DirectPublisher(nh.advertise<sensor_msgs::Imu>("imu", queue, true));
    p.rotor_speeds = DirectPublisher(nh.advertise<RotorSpeeds>("rotor_speeds", queue, true));
    if (options.odometry_sensor)
      p.odometry_sensor = DirectPublisher(nh.advertise<nav_msgs::Odometry>("odometry_sensor/odom", queue, true));
    if (d && d->gnss)
    {
      p.gnss_fix = DirectPublisher(nh.advertise<sensor_msgs::NavSatFix>("gnss/fix", queue, true));
      p.gnss_vel = DirectPublisher(nh.advertise<geometry_msgs::TwistWithCovarianceStamped>("gnss/vel", queue, true));
    }
    if (d && d->baro)
      p.baro = DirectPublisher(nh.advertise<sensor_msgs::FluidPressure>("baro/pressure", queue, true));
    if (d && d->mag)
      p.mag = DirectPublisher(nh.advertise<sensor_msgs::MagneticField>("mag", queue, true));
    if (d && d->range)
      p.range = DirectPublisher(nh.advertise<sensor_msgs::Range>("range", queue, true));
    p.faults = nh.advertise<FaultState>("faults", 10, true);
    publishers_.push_back(std::move(p));
  }
  ros::NodeHandle nh(shared);
  // What tf2_ros::TransformBroadcaster advertises, with the outputs' queue length.
  tf_ = DirectPublisher(nh.advertise<tf2_msgs::TFMessage>("/tf", queue));
  for (const VehicleDescription& d : vehicles_)
    if (!d.sensor_frames.empty() && !tf_static_)
      tf_static_ = nh.advertise<tf2_msgs::TFMessage>("/tf_static", 1, true);
  if (options.markers)
    markers_ = nh.advertise<visualization_msgs::MarkerArray>(options.markers_topic, 1);
  if (options.clock)
    clock_ = DirectPublisher(nh.advertise<rosgraph_msgs::Clock>("/clock", queue));
  if (options.publisher_thread)
    thread_ = std::make_unique<ThreadedSink>(&direct_);
}

LatenessHistogram RosPublisherSink::lateness() const
{
  std::lock_guard<std::mutex> lock(lateness_mutex_);
  return lateness_;
}

void RosPublisherSink::write(const StepOutput& out)
{
  if (thread_)
    thread_->write(out);
  else
    publish(out);
}

void RosPublisherSink::finish()
{
  if (thread_)
    thread_->drain();
}

void RosPublisherSink::publish(const StepOutput& out)
{
  if (tf_static_ && !tf_static_sent_)
  {
    // Every vehicle's sensor mounts, once, latched (what tf2_ros::StaticTransformBroadcaster does).
    tf2_msgs::TFMessage mounts;
    for (const VehicleDescription& d : vehicles_)
      for (const VehicleDescription::SensorFrame& f : d.sensor_frames)
        mounts.transforms.push_back(toMountTransform(f.position, f.rotation, out.stamp, d.base_frame, f.frame));
    tf_static_.publish(mounts);
    tf_static_sent_ = true;
  }
  // Lateness of each publication against its deadline (wall-clock pacing only).
  constexpr std::size_t kMarks = 64;
  double marks[kMarks];
  std::size_t marked = 0;
  const auto mark = [&]
  {
    if (out.has_deadline && marked < kMarks)
      marks[marked++] = std::chrono::duration<double>(std::chrono::steady_clock::now() - out.deadline).count();
  };
  const auto flushMarks = [&]
  {
    if (marked == 0)
      return;
    std::lock_guard<std::mutex> lock(lateness_mutex_);
    for (std::size_t i = 0; i < marked; ++i)
      lateness_.add(marks[i]);
    marked = 0;
  };
  const std::size_t n = std::min(out.vehicles.size(), publishers_.size());
  // Published as shared pointers: subscribers in the same process (nodelets) get the
  // message itself, without serialisation.
  boost::shared_ptr<visualization_msgs::MarkerArray> markers;
  boost::shared_ptr<tf2_msgs::TFMessage> tf;
  bool tf_due = false;
  const bool tf_wanted = tf_.wanted();  // /tf of every vehicle in one message, built when wanted
  for (std::size_t i = 0; i < n; ++i)
  {
    const VehicleOutput& v = out.vehicles[i];
    const VehicleDescription& d = vehicles_[i];
    const Publishers& p = publishers_[i];
    if (v.due.odom)
    {
      mark();
      p.odom.publishLazily([&]
                           { return boost::make_shared<nav_msgs::Odometry>(
                                 toOdometry(v.sample.state, out.stamp, d.world_frame, d.base_frame)); });
    }
    // has_imu / has_odometry_sensor false: a fault held the sample back (off,
    // intermittent, delay); a delayed sample keeps the stamp of its measurement.
    if (v.due.imu && v.sample.has_imu)
    {
      mark();
      const ros::Time stamp = v.sample.imuStep() == v.sample.step ? out.stamp : stampAt(out.origin, v.sample.imuTime());
      p.imu.publishLazily([&]
                          { return boost::make_shared<sensor_msgs::Imu>(toImu(v.sample.imu, *v.imu_model, stamp, d.imu_frame)); });
    }
    if (v.due.odometry_sensor && v.sample.has_odometry_sensor && p.odometry_sensor)
    {
      mark();
      const ros::Time stamp = v.sample.odometrySensorStep() == v.sample.step
                                  ? out.stamp
                                  : stampAt(out.origin, v.sample.odometrySensorTime());
      p.odometry_sensor.publishLazily(
          [&]
          {
            return boost::make_shared<nav_msgs::Odometry>(
                toOdometry(v.sample.odometry_sensor, *v.odometry_model, stamp, d.world_frame, d.odometry_sensor_frame));
          });
    }
    const SensorSamples& sensors = v.sample.sensors;
    if (v.due.gnss && sensors.gnss.has && p.gnss_fix)
    {
      mark();
      const ros::Time stamp = stampAt(out.origin, sensors.gnss.time);
      p.gnss_fix.publishLazily(
          [&] { return boost::make_shared<sensor_msgs::NavSatFix>(toNavSatFix(sensors.gnss.value, stamp, d.gnss_frame)); });
      p.gnss_vel.publishLazily(
          [&]
          {
            return boost::make_shared<geometry_msgs::TwistWithCovarianceStamped>(
                toGnssVelocity(sensors.gnss.value, stamp, d.world_frame));
          });
    }
    if (v.due.baro && sensors.baro.has && p.baro)
    {
      mark();
      p.baro.publishLazily(
          [&]
          {
            return boost::make_shared<sensor_msgs::FluidPressure>(
                toFluidPressure(sensors.baro.value, stampAt(out.origin, sensors.baro.time), d.baro_frame));
          });
    }
    if (v.due.mag && sensors.mag.has && p.mag)
    {
      mark();
      p.mag.publishLazily(
          [&]
          {
            return boost::make_shared<sensor_msgs::MagneticField>(
                toMagneticField(sensors.mag.value, stampAt(out.origin, sensors.mag.time), d.mag_frame));
          });
    }
    if (v.due.range && sensors.range.has && p.range)
    {
      mark();
      p.range.publishLazily(
          [&]
          {
            return boost::make_shared<sensor_msgs::Range>(
                toRange(sensors.range.value, stampAt(out.origin, sensors.range.time), d.range_frame));
          });
    }
    if (v.due.markers && markers_)
    {
      visualization_msgs::MarkerArray airframe =
          airframeMarkers(v.sample.state, d.params, d.world_frame, out.stamp, d.marker_ns, v.sample.faulty_rotors);
      if (!markers)
        markers = boost::make_shared<visualization_msgs::MarkerArray>(std::move(airframe));
      else
        for (auto& marker : airframe.markers)
          markers->markers.push_back(std::move(marker));
    }
    if (v.due.tf && tf_wanted)
    {
      if (!tf)
      {
        tf = boost::make_shared<tf2_msgs::TFMessage>();
        tf->transforms.reserve(n);
      }
      tf->transforms.push_back(toTransform(v.sample.state, out.stamp, d.world_frame, d.base_frame));
    }
    tf_due = tf_due || v.due.tf;
    if (v.faults_changed)
      p.faults.publish(boost::make_shared<FaultState>(toFaultState(v.faults, out.stamp, d.base_frame)));
    if (marked + 8 > kMarks)
      flushMarks();
  }
  if (markers)
    markers_.publish(markers);
  if (tf)
  {
    mark();
    tf_.publish(tf);
  }
  else if (tf_due && tf_)
  {
    mark();
    tf_.skip();
  }
  for (std::size_t i = 0; i < n; ++i)
  {
    const VehicleOutput& v = out.vehicles[i];
    if (v.due.rotor_speeds)
    {
      mark();
      publishers_[i].rotor_speeds.publishLazily(
          [&]
          {
            return boost::make_shared<RotorSpeeds>(
                toRotorSpeeds(v.sample.state.rotor_speeds, out.stamp, vehicles_[i].base_frame));
          });
    }
    if (marked + 2 > kMarks)
      flushMarks();
  }
  if (out.clock && clock_)
  {
    mark();
    auto clock = boost::make_shared<rosgraph_msgs::Clock>();
    clock->clock = out.stamp;
    clock_.publish(clock);
  }
  flushMarks();
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
