// The ROS layer of the reference controller: subscribes to the vehicle's odometry
// and to one topic per command level (setpoint, cmd_vel, cmd_vel_stamped,
// attitude_target, cmd_rotor_speeds), runs the core FlightController on every
// odometry message and publishes the rotor-speed command. Arming services ~arm and
// ~disarm; the state (armed, level, input age, counters) in /diagnostics. Constructed
// from (node handle, private node handle), like the simulator node; the nodelet
// (controller_nodelet.cpp) wraps the same class.
//
// Time: the core's time is the simulation time of the latest odometry (its stamp),
// so the timeouts are simulated seconds; an input that arrives before the first
// odometry is applied when it comes.
#pragma once

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include "quadcopter_sim/AttitudeTarget.h"
#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/flight_controller.h"
#include "quadcopter_sim/ros/config/controller_config.h"
#include "quadcopter_sim/ros/config/controller_reconfigure.h"
#include "quadcopter_sim/ros/interface/conversions.h"
#include "quadcopter_sim/ros/interface/input_decoders.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class ControllerNode
{
 public:
  /// Reads the configuration (private namespace and vehicle namespace), subscribes
  /// to `odom` and `setpoint`, advertises `command/rotor_speeds`, all in `nh`'s
  /// namespace. Throws ParameterError when the configuration is invalid: what() lists
  /// every bad key by its resolved name.
  ControllerNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);

  const ControllerConfig& config() const { return config_; }

 private:
  void onOdometry(const nav_msgs::Odometry::ConstPtr& message);
  void onSetpoint(const geometry_msgs::PoseStamped::ConstPtr& message);
  void onCmdVel(const geometry_msgs::Twist::ConstPtr& message);
  void onCmdVelStamped(const geometry_msgs::TwistStamped::ConstPtr& message);
  void onAttitudeTarget(const quadcopter_sim::AttitudeTarget::ConstPtr& message);
  void onRotorSpeeds(const quadcopter_sim::RotorSpeeds::ConstPtr& message);
  bool onArm(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  bool onDisarm(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  /// Runs `input(time)` now at the latest odometry time, or at the first odometry
  /// when there has been none yet.
  void atTime(const std::function<InputResult(double)>& input);
  /// Logs a rejection (throttled) and the controller's state changes.
  void report(const char* topic, const InputResult& result);
  void logEvents();
  /// A decoded message of `topic` (input_decoders.h): refused at once when unusable,
  /// else applied now or at the first odometry, its frame checked against the
  /// odometry's frames.
  void submit(const char* topic, const ControllerCommand& command);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  ControllerConfig config_;
  FlightController flight_;

  bool have_odometry_ = false;
  double odometry_time_ = 0.0;     ///< stamp of the latest odometry [s]
  std::string world_frame_;        ///< header.frame_id of the odometry
  std::string body_frame_;         ///< child_frame_id of the odometry
  Eigen::Vector4d last_command_ = Eigen::Vector4d::Zero();  ///< for the rate loop's gyroscopic term
  std::vector<std::function<InputResult(double)>> pending_;  ///< inputs before the first odometry
  std::uint64_t rejected_odometry_ = 0;

  ros::Subscriber odom_sub_;
  ros::Subscriber setpoint_sub_;
  ros::Subscriber cmd_vel_sub_;
  ros::Subscriber cmd_vel_stamped_sub_;
  ros::Subscriber attitude_sub_;
  ros::Subscriber rotor_speeds_sub_;
  ros::Publisher command_pub_;
  ros::ServiceServer arm_srv_;
  ros::ServiceServer disarm_srv_;
  std::unique_ptr<diagnostic_updater::Updater> diagnostics_;
  ros::WallTimer diagnostics_timer_;
  std::unique_ptr<ControllerReconfigure> reconfigure_;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
