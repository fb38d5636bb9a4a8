// The ROS layer of the simulator: owns the core Simulator, the subscriber, the
// publishers, the services and the timing. Constructed from (node handle,
// private node handle), so the node's main() and a nodelet wrap the same class.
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

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/transform_broadcaster.h>

#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/SetState.h"
#include "quadcopter_sim/imu_model.h"
#include "quadcopter_sim/ros/lateness.h"
#include "quadcopter_sim/ros/simulator_config.h"
#include "quadcopter_sim/ros/simulator_reconfigure.h"
#include "quadcopter_sim/ros/output_schedule.h"
#include "quadcopter_sim/simulator.h"

namespace quadcopter_sim
{
namespace ros_layer
{
/// Thrown by the constructor when the configuration is invalid; what() lists
/// every bad key by its resolved name. The package's one parameter exception.
using ConfigError = ParameterError;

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
  /// Throws ConfigError when the configuration is invalid.
  SimulatorNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);
  ~SimulatorNode();

  SimulatorNode(const SimulatorNode&) = delete;
  SimulatorNode& operator=(const SimulatorNode&) = delete;

  /// Starts the physics thread. Callbacks are served by whoever spins the node
  /// handles' callback queue (the node's main() or the nodelet manager).
  void start();
  /// Stops the physics thread (also done by the destructor).
  void stop();

  const SimulatorConfig& config() const { return config_; }
  NodeStatistics statistics() const;

  // Run-time knobs (dynamic_reconfigure, simulator_reconfigure.h). Each returns "" or
  // the reason it refuses the value (nothing changed then).
  /// Wall-clock pacing only; re-anchors the schedule at the current step.
  std::string setRealTimeFactor(double factor);
  /// World-frame wind [m/s], as the wind topic.
  std::string setWind(const Eigen::Vector3d& wind);
  /// false: the IMU and odometry_sensor publish the truth (the noise models keep
  /// drawing, so turning noise back on continues their sequences).
  std::string setNoiseEnabled(bool enabled);
  std::string setMarkersEnabled(bool enabled);

 private:
  enum class Pacing
  {
    kWallClock,      ///< real time x real_time_factor on the monotonic clock (also the /clock source)
    kExternalClock,  ///< follow another node's /clock
    kLockstep        ///< one lockstep_period per command
  };

  void onCommand(const RotorSpeeds::ConstPtr& message);
  bool onPause(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  bool onUnpause(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  bool onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  bool onSetState(SetState::Request& request, SetState::Response& response);
  void onWind(const geometry_msgs::Vector3Stamped::ConstPtr& message);
  void onWrench(const geometry_msgs::WrenchStamped::ConstPtr& message);
  /// Sets the simulator's disturbance for the coming step (wind, the external wrench
  /// in its frame at the current attitude). Called under the lock.
  void updateDisturbance();

  void runWallClock();
  void runExternalClock();
  void runLockstep();
  /// What is published after a step: collected under the lock (the state of exactly
  /// that step), published outside it.
  struct Outputs
  {
    std::uint64_t step = 0;
    DueOutputs due;
    bool odometry_sensor = false;
    bool markers = false;
    bool clock = false;
    State state;
    ros::Time stamp;
    sensor_msgs::Imu imu;
    nav_msgs::Odometry noisy_odom;
    /// Wall-clock pacing: when the outputs were due; lateness is measured against it.
    bool has_deadline = false;
    std::chrono::steady_clock::time_point deadline;
    bool any() const { return due.any() || odometry_sensor || markers || clock; }
  };

  /// One physics step (command timeout, disturbance, the step, failure reports).
  /// Called under the lock.
  void stepLocked();
  /// One physics step and the outputs due after it.
  void stepAndPublish();
  /// Collects the outputs due at step `step`, which must be the current step (every
  /// output at step 0; /clock only when `with_clock`). Called under the lock.
  void collectOutputsLocked(std::uint64_t step, bool with_clock, Outputs* outputs);
  void publishOutputs(Outputs* outputs);
  /// Publishes the outputs due at the current step (every output at step 0).
  void publishDue(std::uint64_t step);
  void publishClock(bool force);
  /// True when some output (or /clock) is due after step `step`.
  bool isOutputStep(std::uint64_t step) const;
  /// Wall-clock pacing: the deadline of step `step`. Called under the lock.
  std::chrono::steady_clock::time_point deadlineLocked(std::uint64_t step) const;
  /// Wall-clock pacing: integrates the steps whose deadlines have passed, up to (not
  /// including) the next step with an output due, which the physics thread does. Called
  /// under the lock by every input before it takes effect, so that an input changes the
  /// same steps as if the thread had woken for every step.
  void catchUpLocked();
  void setPaused(bool paused);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);
  /// Applies a command under the lock; returns false when it was rejected.
  bool applyCommand(const Eigen::Vector4d& command);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  SimulatorConfig config_;
  Pacing pacing_;

  mutable std::mutex mutex_;  // guards everything below that the physics thread and callbacks share
  std::condition_variable wake_;
  Simulator simulator_;
  State initial_state_;
  NodeStatistics stats_;
  double last_command_time_ = 0.0;  ///< simulated time of the last valid command [s]
  bool timed_out_ = false;
  bool paused_ = false;
  std::deque<Eigen::Vector4d> lockstep_commands_;
  ImuModel imu_model_;
  OdometryNoiseModel odometry_model_;
  bool noise_enabled_ = true;
  ImuModel truth_imu_;                  ///< noise-free: what the IMU publishes with noise off
  OdometryNoiseModel truth_odometry_;   ///< noise-free
  Eigen::Vector3d wind_ = Eigen::Vector3d::Zero();
  struct ExternalWrench
  {
    bool active = false;
    bool in_body_frame = false;
    Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< [N]
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< [N m]
    double until = 0.0;                                ///< simulated time it ends [s]; ignored for duration 0
  } wrench_;
  std::uint64_t reported_numerical_failures_ = 0;
  std::uint64_t reported_singular_steps_ = 0;
  ros::Time time_origin_;  ///< ROS time at simulated time 0
  std::uint64_t last_clock_step_ = 0;
  bool clock_published_ = false;

  // Wall-clock pacing: the deadline of step j is schedule_anchor_ + (j -
  // schedule_anchor_step_) x step_period_. The physics thread sleeps until the next
  // step with an output due and integrates the steps before it then (catchUpLocked).
  bool schedule_active_ = false;
  std::chrono::steady_clock::time_point schedule_anchor_;
  std::uint64_t schedule_anchor_step_ = 0;
  double step_period_ = 0.0;  ///< wall time per physics step [s]
  LatenessHistogram publication_lateness_;  ///< each message's publication against its deadline

  ros::Subscriber command_sub_;
  ros::Publisher odom_pub_;
  ros::Publisher imu_pub_;
  ros::Publisher rotor_speeds_pub_;
  ros::Publisher clock_pub_;
  ros::Publisher odometry_sensor_pub_;
  ros::Publisher markers_pub_;
  ros::Subscriber wind_sub_, wrench_sub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::ServiceServer pause_srv_, unpause_srv_, reset_srv_, set_state_srv_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  std::unique_ptr<SimulatorReconfigure> reconfigure_;
  ros::WallTimer diagnostics_timer_;

  // For the achieved-rate figures of the diagnostics.
  std::chrono::steady_clock::time_point rate_window_start_;
  std::uint64_t rate_window_steps_ = 0;
  double rate_window_sim_time_ = 0.0;
  double achieved_factor_ = 0.0;

  std::atomic<bool> running_ { false };
  std::thread thread_;
};

}  // namespace ros_layer
}  // namespace quadcopter_sim
