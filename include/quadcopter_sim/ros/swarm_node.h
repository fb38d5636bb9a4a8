// The swarm node: one process, one physics thread, N vehicles, on the same engine
// as the single node (engine.h: Vehicles, the input queue, a pacer, the ROS
// publisher sink). Each vehicle has the single node's topics and services under
// /<name>/ (odom, imu, rotor_speeds, command/rotor_speeds, sim/reset, sim/set_state;
// setpoint for its in-process controller), frames <name>/<base_frame>; one /tf
// message per tf period carries every vehicle, one MarkerArray (~markers) every
// airframe. What the swarm adds to the engine runs around each step (StepHook): the
// in-process controllers and the contacts (the core's SwarmCoupling).
//
// Constructed from (node handle, private node handle), so the node's main() and the
// nodelet wrap the same class. Callbacks only queue inputs.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <std_srvs/Empty.h>

#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/SetState.h"
#include "quadcopter_sim/ros/engine.h"
#include "quadcopter_sim/ros/own_recording.h"
#include "quadcopter_sim/ros/pacer.h"
#include "quadcopter_sim/ros/ros_publisher_sink.h"
#include "quadcopter_sim/ros/swarm_config.h"
#include "quadcopter_sim/swarm.h"

namespace quadcopter_sim
{
namespace ros_layer
{
/// Thrown by the constructor when the configuration is invalid; what() lists every
/// bad key by its resolved name, with the vehicle it belongs to.
class SwarmConfigError : public std::runtime_error
{
 public:
  using std::runtime_error::runtime_error;
};

class SwarmNode : private StepHook
{
 public:
  /// Reads the configuration from `private_nh` (loadSwarmConfig) and advertises each
  /// vehicle under `nh`/<name>. Throws SwarmConfigError when it is invalid.
  SwarmNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);
  ~SwarmNode() override;
  SwarmNode(const SwarmNode&) = delete;
  SwarmNode& operator=(const SwarmNode&) = delete;

  void start();
  void stop();

  const SwarmConfig& config() const { return config_; }

 private:
  // StepHook, on the physics thread.
  void beforeStep(std::vector<Vehicle>& vehicles) override;
  void afterStep(std::vector<Vehicle>& vehicles) override;

  void onCommand(std::size_t vehicle, const RotorSpeeds::ConstPtr& message);
  void onSetpoint(std::size_t vehicle, const geometry_msgs::PoseStamped::ConstPtr& message);
  bool onVehicleReset(std::size_t vehicle);
  bool onSetState(std::size_t vehicle, SetState::Request& request, SetState::Response& response);
  bool onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  SwarmConfig config_;
  const SimulatorConfig& timing_;  ///< the time keys (every vehicle has the same; the loader checks)
  std::vector<SwarmVehicleSetup> setups_;
  SwarmCoupling coupling_;  ///< physics thread only
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<RosPublisherSink> sink_;
  std::unique_ptr<OwnRecording> recording_;  ///< record/path: every vehicle's outputs into one bag
  std::unique_ptr<Pacer> pacer_;

  struct VehicleIo
  {
    ros::Subscriber command_sub, setpoint_sub;
    ros::ServiceServer reset_srv, set_state_srv;
  };
  std::vector<VehicleIo> io_;
  ros::Publisher contacts_pub_;
  ros::ServiceServer pause_srv_, unpause_srv_, reset_srv_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::WallTimer diagnostics_timer_;
  std::uint64_t published_contacts_ = 0;  ///< physics thread
  std::atomic<std::uint64_t> rejected_setpoints_ { 0 };
};

}  // namespace ros_layer
}  // namespace quadcopter_sim
