// The output sink that publishes: message conversion and one publisher per stream
// and vehicle, with what ROS can batch batched: one /tf message per step carrying
// every vehicle's transform, one MarkerArray with every vehicle's airframe.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <ros/forwards.h>
#include <ros/ros.h>

#include "quadcopter_sim/ros/sinks/direct_publisher.h"
#include "quadcopter_sim/ros/engine/lateness.h"
#include "quadcopter_sim/ros/sinks/output_sink.h"
#include "quadcopter_sim/ros/sinks/threaded_sink.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
struct PublisherSinkOptions
{
  int queue_size = 1000;         ///< publisher queue length (deep, so fast runs lose nothing)
  bool odometry_sensor = false;  ///< advertise odometry_sensor/odom
  bool markers = false;          ///< advertise the MarkerArray
  /// The MarkerArray's topic on the shared handle ("markers" of the single node).
  std::string markers_topic = "markers";
  bool clock = false;  ///< advertise /clock (the engine is the time source)
  /// Fill and publish the messages on a thread of the sink's own (a ThreadedSink),
  /// not in write(): the physics thread only copies the samples. The lateness is
  /// then measured on that thread, when each message is handed to roscpp.
  bool publisher_thread = false;
};

class RosPublisherSink : public OutputSink
{
 public:
  /// Advertises each vehicle's topics on its handle in `vehicle_handles` (odom, imu,
  /// rotor_speeds, odometry_sensor/odom, the sensor suite's and faults, latched: a subscriber that connects late
  /// gets the current state at once), and /tf, /clock and the markers on `shared`.
  RosPublisherSink(const std::vector<ros::NodeHandle>& vehicle_handles, const ros::NodeHandle& shared,
                   std::vector<VehicleDescription> vehicles, const PublisherSinkOptions& options);

  void write(const StepOutput& outputs) override;
  /// With publisher_thread: waits until everything written has been published.
  void finish() override;

  /// Each message's publish() call against its deadline, since the start
  /// (wall-clock pacing; odom, imu, odometry_sensor, tf, rotor_speeds, /clock).
  LatenessHistogram lateness() const;

 private:
  struct Publishers
  {
    /// Per-vehicle topics (3 to 4 per vehicle): past roscpp's per-message lookup by name.
    DirectPublisher odom, imu, rotor_speeds, odometry_sensor;
    /// The sensor suite's, advertised for a vehicle that has the sensor.
    DirectPublisher gnss_fix, gnss_vel, baro, mag, range;
    /// The active faults (latched), at the start and at each change.
    ros::Publisher faults;
  };
  std::vector<VehicleDescription> vehicles_;
  std::vector<Publishers> publishers_;
  /// /tf and /clock are published at most once a step each, /clock at every step by
  /// default: past roscpp's lookup too.
  DirectPublisher tf_, clock_;
  /// The sensors' mounts, latched, published once with the first outputs.
  ros::Publisher tf_static_;
  bool tf_static_sent_ = false;
  ros::Publisher markers_;
  mutable std::mutex lateness_mutex_;
  LatenessHistogram lateness_;

  void publish(const StepOutput& outputs);
  /// What the publisher thread writes into: publish().
  class Direct : public OutputSink
  {
   public:
    explicit Direct(RosPublisherSink* sink) : sink_(sink) {}
    void write(const StepOutput& outputs) override { sink_->publish(outputs); }

   private:
    RosPublisherSink* sink_;
  };
  Direct direct_ { this };
  std::unique_ptr<ThreadedSink> thread_;  ///< last: it ends (drained) before the publishers go
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
