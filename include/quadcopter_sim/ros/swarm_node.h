// The swarm node: one process, one physics thread, N vehicles (the core's Swarm).
// Each vehicle has the single node's topics and services under /<name>/
// (odom, imu, rotor_speeds, command/rotor_speeds, sim/reset, sim/set_state, and
// setpoint for its in-process controller), frames <name>/<base_frame>. What ROS can
// batch is batched: one /tf message per tf period carrying every vehicle, one
// MarkerArray for every airframe. Constructed from (node handle, private node
// handle), so the node's main() and the nodelet wrap the same class.
//
// Callbacks only queue inputs; the physics thread drains the queue before each
// step, so no physics runs on a callback thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Empty.h>

#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/SetState.h"
#include "quadcopter_sim/imu_model.h"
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

/// Counters of the swarm node, for diagnostics and tests.
struct SwarmStatistics
{
  std::uint64_t steps = 0;
  std::uint64_t accepted_inputs = 0;
  std::uint64_t rejected_inputs = 0;  ///< commands, setpoints and set_state requests refused
  std::uint64_t schedule_resets = 0;
  std::uint64_t contacts = 0;
  std::uint64_t crashes = 0;
};

class SwarmNode
{
 public:
  /// Reads the configuration from `private_nh` (loadSwarmConfig) and advertises each
  /// vehicle under `nh`/<name>. Throws SwarmConfigError when it is invalid.
  SwarmNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);
  ~SwarmNode();
  SwarmNode(const SwarmNode&) = delete;
  SwarmNode& operator=(const SwarmNode&) = delete;

  void start();
  void stop();

  const SwarmConfig& config() const { return config_; }
  SwarmStatistics statistics() const;

 private:
  enum class Pacing
  {
    kWallClock,      ///< real time x real_time_factor (also the /clock source)
    kExternalClock,  ///< follow another node's /clock
    kLockstep        ///< one lockstep_period when every externally commanded vehicle has its command
  };

  /// One input from a callback, applied by the physics thread before the step `step`.
  struct Input
  {
    enum class Kind
    {
      kCommand,
      kSetpoint
    } kind = Kind::kCommand;
    std::size_t vehicle = 0;
    std::uint64_t step = 0;
    Eigen::Vector4d command = Eigen::Vector4d::Zero();
    Setpoint setpoint;
  };

  struct VehicleIo
  {
    std::string base_frame;  ///< <name>/<base_frame>
    ros::Publisher odom_pub, imu_pub, rotor_speeds_pub;
    ros::Subscriber command_sub, setpoint_sub;
    ros::ServiceServer reset_srv, set_state_srv;
    std::unique_ptr<ImuModel> imu_model;
    std::deque<Eigen::Vector4d> lockstep_commands;
    std::string setpoint_frame_warned;
  };

  void onCommand(std::size_t vehicle, const RotorSpeeds::ConstPtr& message);
  void onSetpoint(std::size_t vehicle, const geometry_msgs::PoseStamped::ConstPtr& message);
  bool onVehicleReset(std::size_t vehicle, std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  bool onSetState(std::size_t vehicle, SetState::Request& request, SetState::Response& response);
  bool onPause(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  bool onUnpause(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  bool onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  void onClock(const rosgraph_msgs::Clock::ConstPtr& message);

  void runWallClock();
  void runExternalClock();
  void runLockstep();
  /// The step that an input arriving now takes effect at. Called under the lock.
  std::uint64_t inputStepLocked() const;
  /// Applies the queued inputs due at or before the coming step, then steps every
  /// vehicle once. Called under the lock.
  void stepLocked();
  /// Publishes every output due after step `step` (the current one; all at step 0).
  /// Called under the lock (the messages are built from one consistent state).
  void publishDueLocked(std::uint64_t step, bool with_clock);
  bool isOutputStep(std::uint64_t step) const;
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  SwarmConfig config_;
  const SimulatorConfig& timing_;  ///< the shared time keys (those of the first vehicle)
  Pacing pacing_;

  mutable std::mutex mutex_;  // guards everything the physics thread and callbacks share
  std::condition_variable wake_;
  Swarm swarm_;
  std::vector<VehicleIo> io_;
  std::vector<Input> inputs_;  ///< queued by callbacks, drained by the physics thread
  SwarmStatistics stats_;
  bool paused_ = false;
  ros::Time time_origin_;  ///< ROS time at simulated time 0
  std::uint64_t last_clock_step_ = 0;
  bool clock_published_ = false;
  std::size_t external_vehicles_ = 0;  ///< vehicles without an in-process controller

  // Wall-clock pacing: deadline of step j = anchor_ + (j - anchor_step_) x step_period_.
  std::chrono::steady_clock::time_point anchor_;
  std::uint64_t anchor_step_ = 0;
  double step_period_ = 0.0;
  bool schedule_active_ = false;

  // External clock: the latest /clock, and a wake-up when it moves.
  ros::Subscriber clock_sub_;
  ros::Time external_time_;

  ros::Publisher tf_pub_;
  ros::Publisher markers_pub_;
  ros::Publisher clock_pub_;
  ros::Publisher contacts_pub_;
  ros::ServiceServer pause_srv_, unpause_srv_, reset_srv_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::WallTimer diagnostics_timer_;
  std::chrono::steady_clock::time_point rate_window_start_;
  std::uint64_t rate_window_steps_ = 0;
  double achieved_rate_ = 0.0;  ///< physics steps per wall second over the last window

  std::atomic<bool> running_ { false };
  std::thread thread_;
};

}  // namespace ros_layer
}  // namespace quadcopter_sim
