// The ROS layer of the reference controller: subscribes to the vehicle's odometry
// and a setpoint, runs the core Controller on every odometry message and publishes
// the rotor-speed command. Constructed from (node handle, private node handle), like
// the simulator node, so the node's main() and the nodelet (src/ros/controller_nodelet.cpp)
// wrap the same class.
#pragma once

#include <stdexcept>
#include <string>

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/ros/controller_config.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
namespace ros_layer
{
/// Thrown by the constructor when the configuration is invalid; what() lists every
/// bad key by its resolved name.
class ControllerConfigError : public std::runtime_error
{
 public:
  using std::runtime_error::runtime_error;
};

/// The state carried by an odometry message of the conventions: pose in the world,
/// twist in the body frame (the velocity is rotated into the world frame here).
/// Rotor speeds are left zero. Returns false when a value is non-finite or the
/// quaternion is far from unit norm (it is normalised otherwise).
bool stateFromOdometry(const nav_msgs::Odometry& odometry, State* state);

/// The setpoint of a pose: its position and the yaw of its orientation (roll and
/// pitch are ignored: the controller chooses them). Returns false for a non-finite
/// position or a zero or non-finite quaternion.
bool setpointFromPose(const geometry_msgs::Pose& pose, Setpoint* setpoint);

class ControllerNode
{
 public:
  /// Reads the configuration (private namespace and vehicle namespace), subscribes
  /// to `odom` and `setpoint`, advertises `command/rotor_speeds`, all in `nh`'s
  /// namespace. Throws ControllerConfigError when the configuration is invalid.
  ControllerNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);

  const ControllerConfig& config() const { return config_; }

 private:
  void onOdometry(const nav_msgs::Odometry::ConstPtr& message);
  void onSetpoint(const geometry_msgs::PoseStamped::ConstPtr& message);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  ControllerConfig config_;
  Controller controller_;

  bool have_setpoint_ = false;
  Setpoint setpoint_;
  std::string setpoint_frame_;  ///< frame_id of the setpoint; must be the odometry's frame (or empty)

  ros::Subscriber odom_sub_;
  ros::Subscriber setpoint_sub_;
  ros::Publisher command_pub_;
};

}  // namespace ros_layer
}  // namespace quadcopter_sim
