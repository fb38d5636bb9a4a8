// Where the engine's outputs go: one interface for the ROS publishers
// (ros_publisher_sink.h) and the package's bag writer (bag_sink.h). The engine
// collects, after each physics step with an output due, what every vehicle produced
// (ROS-free samples of the core) and hands it to each sink on the physics thread; the
// sink converts it to messages and publishes or writes them. So the node, the
// offline tool and the swarm produce the same messages by construction.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include <ros/time.h>

#include "quadcopter_sim/imu_model.h"
#include "quadcopter_sim/output_schedule.h"
#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/state.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// Who a vehicle is to the sinks: names and frames, fixed for the engine's life.
struct VehicleDescription
{
  /// The namespace of its topics, resolved and without a trailing slash: "/quadcopter"
  /// for the single node in /quadcopter, "/uav3" in a swarm, "" for the root.
  std::string ns;
  std::string world_frame = "world";
  std::string base_frame = "base_link";
  /// The marker namespace of its airframe (the node's namespace today).
  std::string marker_ns;
  /// The sensors of its suite that it publishes (<sensor>/enabled), and the frame id
  /// of each sensor's messages (the IMU's, the odometry sensor's child frame).
  bool gnss = false, baro = false, mag = false, range = false;
  std::string imu_frame = "base_link", odometry_sensor_frame = "base_link";
  std::string gnss_frame = "base_link", baro_frame = "base_link", mag_frame = "base_link", range_frame = "range_link";
  /// A sensor frame fixed in the base frame (its mount), published on /tf_static.
  struct SensorFrame
  {
    std::string frame;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();                ///< in the base frame [m]
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  ///< sensor -> base
  };
  /// The frames of its publishing sensors that are not the base frame.
  std::vector<SensorFrame> sensor_frames;
  Parameters params;  ///< for the airframe markers (arm length, max rotor speed)
};

/// What one vehicle produced at one step (valid for the duration of OutputSink::write).
struct VehicleOutput
{
  /// Which of its streams are due (odom, imu, tf, rotor_speeds, odometry_sensor,
  /// markers; the clock flag is StepOutput::clock).
  DueOutputs due;
  /// The true state, and the IMU and odometry sensor samples when due.
  VehicleSample sample;
  const ImuModel* imu_model = nullptr;                 ///< its covariances (due.imu)
  const OdometryNoiseModel* odometry_model = nullptr;  ///< its covariances (due.odometry_sensor)
  /// Its active faults changed (Vehicle::faultChanges() moved) since the last output,
  /// or this is the start: `faults` is the set now acting (topic `faults`). The change
  /// of a step's integration or of an input applied after it goes out with the next
  /// step's outputs, the first state the new set acted on.
  bool faults_changed = false;
  bool faults_initial = false;  ///< the set at the start (step 0), not a change
  std::vector<ActiveFault> faults;  ///< with faults_changed only (empty otherwise)
  bool any() const
  {
    return due.odom || due.imu || due.tf || due.rotor_speeds || due.odometry_sensor || due.markers || due.anySensor() ||
           faults_changed;
  }
};

/// Everything due after one physics step, for every vehicle.
struct StepOutput
{
  std::uint64_t step = 0;  ///< physics steps done; 0 = the initial state
  double time = 0.0;       ///< simulated time of the state [s]
  ros::Time stamp;         ///< the stamp of every message: origin + time
  /// The stamp of simulated time 0: a delayed sensor sample measured at time t is
  /// stamped stampAt(origin, t).
  ros::Time origin;
  bool clock = false;      ///< /clock is due (the engine is the time source)
  /// Per vehicle, in the engine's order (an entry whose any() is false has nothing).
  std::vector<VehicleOutput> vehicles;
  /// Wall-clock pacing: when the outputs were due (publication lateness is timed against it).
  bool has_deadline = false;
  std::chrono::steady_clock::time_point deadline;

  bool any() const
  {
    if (clock)
      return true;
    for (const VehicleOutput& v : vehicles)
      if (v.any())
        return true;
    return false;
  }
};

/// A destination of outputs. write() and finish() are called on the physics thread
/// only; a sink that does its work on another thread (the bag sink's writer) must
/// copy what it needs before write() returns.
class OutputSink
{
 public:
  virtual ~OutputSink() = default;
  /// The outputs of one step, in step order. Throws when the sink cannot take them
  /// (e.g. a bag write failed); the engine stops and rethrows.
  virtual void write(const StepOutput& outputs) = 0;
  /// Everything written so far is delivered (a bag: written to the file). Rethrows
  /// an error of a sink's own thread. Called once, at the end.
  virtual void finish() {}
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
