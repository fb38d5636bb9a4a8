// The single-vehicle simulator node: wiring of the engine's pieces for one vehicle
// with its topics in the node's namespace. The engine (engine.h) steps the core's
// Vehicle on its own thread, paced by one of the pacers (wall clock, external
// /clock, lockstep); the ROS publisher sink publishes, the bag sink records the
// node's own outputs (record/path), the services and the diagnostics are their own
// pieces. Constructed from (node handle, private node handle), so the node's main()
// and a nodelet wrap the same class.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include <geometry_msgs/Vector3Stamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>

#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/sinks/own_recording.h"
#include "quadcopter_sim/ros/config/parameter_table.h"
#include "quadcopter_sim/ros/config/simulator_config.h"
#include "quadcopter_sim/ros/config/simulator_reconfigure.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class EngineDiagnostics;
class Pacer;
class RosPublisherSink;
class VehicleServices;

/// Counters of what the node did, for diagnostics and tests.
struct NodeStatistics
{
  std::uint64_t steps = 0;
  std::uint64_t accepted_commands = 0;
  std::uint64_t clamped_commands = 0;
  std::uint64_t rejected_commands = 0;
  std::uint64_t command_timeouts = 0;
  std::uint64_t schedule_resets = 0;        ///< times the node fell behind and re-anchored
  std::uint64_t clock_jumps = 0;            ///< times an external /clock went backwards
  std::uint64_t rejected_disturbances = 0;  ///< wind or wrench messages refused
};

class SimulatorNode
{
 public:
  /// Reads the configuration from `private_nh` and advertises on `nh`.
  /// Throws ParameterError when the configuration is invalid: what() lists every bad
  /// key by its resolved name.
  SimulatorNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);
  ~SimulatorNode();

  SimulatorNode(const SimulatorNode&) = delete;
  SimulatorNode& operator=(const SimulatorNode&) = delete;

  /// Starts the physics thread. Callbacks are served by whoever spins the node
  /// handles' callback queue (the node's main() or the nodelet manager).
  void start();
  /// Stops the physics thread and closes the recording (also done by the destructor).
  void stop();

  const SimulatorConfig& config() const { return config_; }
  NodeStatistics statistics() const;

  // Run-time knobs (dynamic_reconfigure). Thread-safe: each goes through the engine's
  // input queue, takes effect at the step due at its call and returns once applied:
  // "" or the reason it refuses the value (nothing changed then).
  /// Wall-clock pacing only (0 = the lossless factor); re-anchors the schedule at the
  /// current step.
  std::string setRealTimeFactor(double factor);
  void setPaused(bool paused);
  /// World-frame wind [m/s], as the wind topic (checked against limits/max_wind).
  std::string setWind(const Eigen::Vector3d& wind);
  /// false: the IMU and odometry_sensor publish the truth with zero covariances; on
  /// again, the noise models go on where they stopped.
  std::string setNoiseEnabled(bool enabled);
  std::string setMarkersEnabled(bool enabled);

 private:
  void onCommand(const RotorSpeeds::ConstPtr& message);
  void onWind(const geometry_msgs::Vector3Stamped::ConstPtr& message);
  void onWrench(const geometry_msgs::WrenchStamped::ConstPtr& message);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  SimulatorConfig config_;
  RecordOptions record_;
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<Pacer> pacer_;
  std::unique_ptr<RosPublisherSink> publisher_;
  std::unique_ptr<OwnRecording> recording_;
  std::unique_ptr<VehicleServices> services_;
  std::unique_ptr<EngineDiagnostics> diagnostics_;
  ros::Subscriber command_sub_, wind_sub_, wrench_sub_;
  /// Run-time knobs (dynamic_reconfigure); last, so it goes first on destruction.
  std::unique_ptr<SimulatorReconfigure> reconfigure_;
  bool started_ = false;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
