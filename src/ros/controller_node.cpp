#include "quadcopter_sim/ros/controller_node.h"

#include <cmath>

#include <Eigen/Geometry>
#include <boost/make_shared.hpp>

#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/ros/conversions.h"
#include "quadcopter_sim/rotation.h"

namespace quadcopter_sim
{
namespace ros_layer
{
namespace
{
ControllerConfig loadOrThrow(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
{
  XmlRpc::XmlRpcValue private_tree;
  if (!private_nh.getParam("", private_tree))
    private_tree = XmlRpc::XmlRpcValue();  // nothing set: every key takes its default
  const std::string vehicle_ns =
      resolveVehicleNamespace(vehicleParametersName(private_tree), nh.getNamespace(), private_nh.getNamespace());
  XmlRpc::XmlRpcValue vehicle_tree;
  if (!ros::param::get(vehicle_ns, vehicle_tree))
    vehicle_tree = XmlRpc::XmlRpcValue();
  ControllerConfig config;
  throwIfProblems(loadControllerConfig(private_tree, private_nh.getNamespace(), vehicle_tree, vehicle_ns, &config));
  for (const std::string& key : unknownControllerKeys(private_tree, private_nh.getNamespace()))
    ROS_WARN("quadcopter_sim controller: ignoring unknown parameter %s (a typo?)", key.c_str());
  if (config.vehicle_defaulted.size() == controllerVehicleParameterTable().specs().size())
    ROS_WARN("quadcopter_sim controller: no vehicle parameters under %s, so the controller assumes Table 1 of the "
             "paper (set vehicle_parameters to the simulator's private namespace)",
             vehicle_ns.c_str());
  ROS_INFO("quadcopter_sim controller: %s", describeControllerConfig(config, vehicle_ns).c_str());
  return config;
}

bool finite(const geometry_msgs::Point& p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}
}  // namespace

bool stateFromOdometry(const nav_msgs::Odometry& odometry, State* state)
{
  const geometry_msgs::Pose& pose = odometry.pose.pose;
  const geometry_msgs::Twist& twist = odometry.twist.twist;
  Eigen::Quaterniond q(pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z);
  const Eigen::Vector3d v_body(twist.linear.x, twist.linear.y, twist.linear.z);
  const Eigen::Vector3d nu(twist.angular.x, twist.angular.y, twist.angular.z);
  if (!finite(pose.position) || !q.coeffs().allFinite() || !v_body.allFinite() || !nu.allFinite() ||
      std::abs(q.norm() - 1.0) > 1e-3)
    return false;
  q.normalize();
  State s;
  s.position = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  s.orientation = q;
  s.velocity = q * v_body;  // the twist is in the body (child) frame: xi_dot = R V_B
  s.body_rates = nu;
  *state = s;
  return true;
}

bool setpointFromPose(const geometry_msgs::Pose& pose, Setpoint* setpoint)
{
  Eigen::Quaterniond q(pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z);
  if (!finite(pose.position) || !q.coeffs().allFinite() || q.norm() < 1e-6)
    return false;
  q.normalize();
  setpoint->position = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  setpoint->yaw = eulerFromQuaternion(q).z();
  return true;
}

ControllerNode::ControllerNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
  : nh_(nh), private_nh_(private_nh), config_(loadOrThrow(nh, private_nh)), controller_(config_.vehicle, config_.gains)
{
  command_pub_ = nh_.advertise<RotorSpeeds>("command/rotor_speeds", 10);
  odom_sub_ = nh_.subscribe("odom", 10, &ControllerNode::onOdometry, this, ros::TransportHints().tcpNoDelay());
  setpoint_sub_ = nh_.subscribe("setpoint", 10, &ControllerNode::onSetpoint, this);
  // Gains and limits at run time (dynamic_reconfigure); served on the same callback
  // queue as the odometry, so a change never lands in the middle of a control step.
  reconfigure_ = std::make_unique<ControllerReconfigure>(private_nh_, config_.gains, config_.vehicle.gravity,
                                                         [this](const ControllerGains& gains)
                                                         {
                                                           config_.gains = gains;
                                                           controller_ = Controller(config_.vehicle, gains);
                                                         });
}

void ControllerNode::onSetpoint(const geometry_msgs::PoseStamped::ConstPtr& message)
{
  Setpoint setpoint;
  if (!setpointFromPose(message->pose, &setpoint))
  {
    ROS_WARN_THROTTLE(1.0,
                      "quadcopter_sim controller: ignoring a setpoint with a non-finite position or an invalid "
                      "orientation");
    return;
  }
  if (!have_setpoint_)
  {
    ROS_INFO("quadcopter_sim controller: first setpoint (%.3f, %.3f, %.3f) m, yaw %.3f rad", setpoint.position.x(),
             setpoint.position.y(), setpoint.position.z(), setpoint.yaw);
  }
  setpoint_ = setpoint;
  setpoint_frame_ = message->header.frame_id;
  have_setpoint_ = true;
}

void ControllerNode::onOdometry(const nav_msgs::Odometry::ConstPtr& message)
{
  if (!have_setpoint_)
    return;  // nothing to do yet: the simulator keeps its initial command
  if (!setpoint_frame_.empty() && setpoint_frame_ != message->header.frame_id)
  {
    ROS_WARN_THROTTLE(1.0,
                      "quadcopter_sim controller: the setpoint is in frame \"%s\" but the odometry in \"%s\"; "
                      "send setpoints in the odometry's frame (no command sent)",
                      setpoint_frame_.c_str(), message->header.frame_id.c_str());
    return;
  }
  State state;
  if (!stateFromOdometry(*message, &state))
  {
    ROS_WARN_THROTTLE(1.0, "quadcopter_sim controller: ignoring odometry with non-finite values");
    return;
  }
  const ControlOutput output = controller_.compute(state, setpoint_);
  // Stamped with the time of the state it was computed from.
  // A shared pointer: a simulator nodelet in the same manager gets it without serialisation.
  command_pub_.publish(boost::make_shared<RotorSpeeds>(
      toRotorSpeeds(output.rotor_speeds, message->header.stamp, message->child_frame_id)));
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
