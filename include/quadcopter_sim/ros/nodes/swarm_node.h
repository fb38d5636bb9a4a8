// The swarm node: one process, one physics thread, N vehicles, on the same engine
// as the single node (engine.h: Vehicles, the input queue, a pacer, the ROS
// publisher sink). Each vehicle has the single node's topics and services under
// /<name>/ (odom, imu, rotor_speeds, wind, external_wrench, command/rotor_speeds,
// sim/reset, sim/set_state), frames <name>/<base_frame>; one /tf message per tf
// period carries every vehicle, one MarkerArray (~markers) every airframe. A vehicle
// flown by its in-process controller has the controller node's topics instead of
// command/rotor_speeds: setpoint, cmd_vel, cmd_vel_stamped, attitude_target,
// cmd_rotor_speeds, and the services controller/arm and controller/disarm. What the
// swarm adds to the engine runs around each step (SwarmStepHook, shared with the
// swarm offline tool): the in-process controllers and the contacts (the core's
// SwarmCoupling).
//
// Constructed from (node handle, private node handle), so the node's main() and the
// nodelet wrap the same class. Callbacks only queue inputs.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include "quadcopter_sim/AttitudeTarget.h"
#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/sinks/own_recording.h"
#include "quadcopter_sim/ros/engine/pacer.h"
#include "quadcopter_sim/ros/engine/swarm_step_hook.h"
#include "quadcopter_sim/ros/sinks/ros_publisher_sink.h"
#include "quadcopter_sim/ros/config/swarm_config.h"
#include "quadcopter_sim/ros/interface/engine_diagnostics.h"
#include "quadcopter_sim/ros/interface/swarm_inputs.h"
#include "quadcopter_sim/ros/interface/vehicle_services.h"
#include "quadcopter_sim/swarm.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class SwarmNode
{
 public:
  /// Reads the configuration from `private_nh` (loadSwarmConfig) and advertises each
  /// vehicle under `nh`/<name>. Throws ParameterError when it is invalid: what() lists
  /// every bad key by its resolved name, with the vehicle it belongs to.
  SwarmNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);
  ~SwarmNode();
  SwarmNode(const SwarmNode&) = delete;
  SwarmNode& operator=(const SwarmNode&) = delete;

  void start();
  void stop();

  const SwarmConfig& config() const { return config_; }

 private:
  void onCommand(std::size_t vehicle, const RotorSpeeds::ConstPtr& message);
  void onWind(std::size_t vehicle, const geometry_msgs::Vector3Stamped::ConstPtr& message);
  void onWrench(std::size_t vehicle, const geometry_msgs::WrenchStamped::ConstPtr& message);
  // The in-process controller's inputs (the controller node's topics).
  void onSetpoint(std::size_t vehicle, const geometry_msgs::PoseStamped::ConstPtr& message);
  void onCmdVel(std::size_t vehicle, const geometry_msgs::Twist::ConstPtr& message);
  void onCmdVelStamped(std::size_t vehicle, const geometry_msgs::TwistStamped::ConstPtr& message);
  void onAttitudeTarget(std::size_t vehicle, const quadcopter_sim::AttitudeTarget::ConstPtr& message);
  void onControllerRotorSpeeds(std::size_t vehicle, const RotorSpeeds::ConstPtr& message);
  bool onArm(std::size_t vehicle, bool arm, std_srvs::Trigger::Response& response);
  /// Queues `input` (decoded from a message of `topic`) for the physics thread, which
  /// runs it on the coupling and logs its answer and the controller's state changes.
  void controllerInput(std::size_t vehicle, SwarmTopic topic, ControllerInput input);
  /// Queues a disturbance of `vehicle` for the physics thread.
  void disturbance(std::size_t vehicle, SwarmTopic topic, DisturbanceInput input);
  /// The swarm's status: the engine's and the fleet's values, the controllers' and the
  /// contacts'.
  void diagnose(EngineReport& report, diagnostic_updater::DiagnosticStatusWrapper& status);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  SwarmConfig config_;
  /// Vehicle 0's config, read for the swarm-wide keys (time, markers, output queue):
  /// every vehicle has the same values, the loader checks.
  const SimulatorConfig& swarm_wide_;
  std::vector<SwarmVehicleSetup> setups_;
  SwarmCoupling coupling_;  ///< physics thread only
  SwarmInputDecoder decoder_;  ///< messages into inputs (the swarm offline's too)
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<SwarmStepHook> hook_;  ///< coupling_ around every step; the inputs it takes
  std::unique_ptr<RosPublisherSink> sink_;
  std::unique_ptr<OwnRecording> recording_;  ///< record/path: every vehicle's outputs into one bag
  std::unique_ptr<Pacer> pacer_;

  struct VehicleIo
  {
    ros::Subscriber command_sub, wind_sub, wrench_sub;
    ros::Subscriber setpoint_sub, cmd_vel_sub, cmd_vel_stamped_sub, attitude_sub, rotor_speeds_sub;
    ros::ServiceServer arm_srv, disarm_srv;
  };
  std::vector<VehicleIo> io_;
  std::vector<bool> has_controller_;  ///< per vehicle, from the configuration
  ros::Publisher contacts_pub_;
  /// Each vehicle's /<name>/sim/{reset,set_state,pause,unpause} (pause: that vehicle
  /// alone), and ~pause, ~unpause and ~reset of the whole swarm.
  std::unique_ptr<VehicleServices> services_;
  std::unique_ptr<EngineDiagnostics> diagnostics_;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
