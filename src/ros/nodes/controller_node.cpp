#include "quadcopter_sim/ros/nodes/controller_node.h"

#include <cmath>
#include <sstream>

#include <Eigen/Geometry>
#include <boost/make_shared.hpp>

#include "quadcopter_sim/ros/config/node_parameters.h"
#include "quadcopter_sim/ros/interface/conversions.h"
#include "quadcopter_sim/rotation.h"

namespace quadcopter_sim
{
namespace ros_layer
{
namespace
{
/// The private namespace's keys and those of the vehicle namespace they name
/// (vehicle_parameters).
ControllerConfig loadConfig(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
{
  std::string vehicle_ns;
  auto load = [&nh, &vehicle_ns](const XmlRpc::XmlRpcValue& tree, const std::string& ns, ControllerConfig* config)
  {
    vehicle_ns = resolveVehicleNamespace(vehicleParametersName(tree), nh.getNamespace(), ns);
    return loadControllerConfig(tree, ns, parameterTree(vehicle_ns), vehicle_ns, config);
  };
  const NamedLog log("controller");
  const ControllerConfig config =
      loadOrThrow<ControllerConfig>(private_nh, load, unknownControllerKeys, log, "quadcopter_sim controller: ");
  if (config.vehicle_defaulted.size() == controllerVehicleParameterTable().specs().size())
    log.warn("quadcopter_sim controller: no vehicle parameters under %s, so the controller assumes Table 1 of the "
             "paper (set vehicle_parameters to the simulator's private namespace)",
             vehicle_ns.c_str());
  log.info("quadcopter_sim controller: %s", describeControllerConfig(config, vehicle_ns).c_str());
  return config;
}
}  // namespace

ControllerNode::ControllerNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
  : nh_(nh)
  , private_nh_(private_nh)
  , config_(loadConfig(nh, private_nh))
  , flight_(config_.vehicle, config_.gains, config_.flight)
{
  command_pub_ = nh_.advertise<RotorSpeeds>("command/rotor_speeds", 10);
  odom_sub_ = nh_.subscribe("odom", 10, &ControllerNode::onOdometry, this, ros::TransportHints().tcpNoDelay());
  setpoint_sub_ = nh_.subscribe("setpoint", 10, &ControllerNode::onSetpoint, this);
  cmd_vel_sub_ = nh_.subscribe("cmd_vel", 10, &ControllerNode::onCmdVel, this);
  cmd_vel_stamped_sub_ = nh_.subscribe("cmd_vel_stamped", 10, &ControllerNode::onCmdVelStamped, this);
  attitude_sub_ = nh_.subscribe("attitude_target", 10, &ControllerNode::onAttitudeTarget, this,
                                ros::TransportHints().tcpNoDelay());
  rotor_speeds_sub_ = nh_.subscribe("cmd_rotor_speeds", 10, &ControllerNode::onRotorSpeeds, this,
                                    ros::TransportHints().tcpNoDelay());
  arm_srv_ = private_nh_.advertiseService("arm", &ControllerNode::onArm, this);
  disarm_srv_ = private_nh_.advertiseService("disarm", &ControllerNode::onDisarm, this);
  diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh_, private_nh_);
  diagnostics_->setHardwareID("quadcopter_sim");
  diagnostics_->add("controller", this, &ControllerNode::diagnose);
  // On the wall clock, like the simulator's: ROS time may stand still (paused, lockstep).
  diagnostics_timer_ =
      nh_.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) { diagnostics_->force_update(); });
  ROS_INFO("quadcopter_sim controller: %s; cmd_vel in the %s frame",
           config_.flight.arm_on_first_setpoint ? "arms on the first setpoint" : "waits for ~arm",
           config_.cmd_vel_frame == VelocityFrame::kBody ? "body (heading)" : "world");
  // Gains and limits at run time (dynamic_reconfigure); served on the same callback
  // queue as the odometry, so a change never lands in the middle of a control step.
  reconfigure_ = std::make_unique<ControllerReconfigure>(private_nh_, config_.gains, config_.vehicle.gravity,
                                                         [this](const ControllerGains& gains)
                                                         {
                                                           config_.gains = gains;
                                                           flight_.setGains(gains);
                                                         });
}

void ControllerNode::logEvents()
{
  for (const std::string& event : flight_.takeEvents())
    ROS_INFO("quadcopter_sim controller: %s", event.c_str());
}

void ControllerNode::report(const char* topic, const InputResult& result)
{
  if (result.status == InputStatus::kRejected)
    ROS_WARN_THROTTLE(1.0, "quadcopter_sim controller: %s: %s", topic, result.reason.c_str());  // "rejected: ..."
  else if (result.status == InputStatus::kClamped)
    ROS_WARN_THROTTLE(1.0, "quadcopter_sim controller: %s: %s", topic, result.reason.c_str());
  logEvents();
}

void ControllerNode::atTime(const std::function<InputResult(double)>& input)
{
  pending_.push_back(input);
}

std::string ControllerNode::worldFrameProblem(const std::string& frame) const
{
  if (frame.empty() || !have_odometry_ || frame == world_frame_)
    return "";
  return "frame \"" + frame + "\" is not the odometry's world frame \"" + world_frame_ + "\"";
}

void ControllerNode::onSetpoint(const geometry_msgs::PoseStamped::ConstPtr& message)
{
  Setpoint setpoint;
  if (!setpointFromPose(message->pose, &setpoint))
  {
    report("setpoint", flight_.reject(CommandLevel::kPosition, "non-finite position or invalid orientation"));
    return;
  }
  const std::string frame = message->header.frame_id;
  auto input = [this, setpoint, frame](double time)
  {
    const std::string problem = worldFrameProblem(frame);
    return problem.empty() ? flight_.setPosition(time, setpoint) : flight_.reject(CommandLevel::kPosition, problem);
  };
  if (!have_odometry_)
    return atTime(input);
  report("setpoint", input(odometry_time_));
}

void ControllerNode::onCmdVel(const geometry_msgs::Twist::ConstPtr& message)
{
  VelocityCommand command;
  if (!velocityFromTwist(*message, config_.cmd_vel_frame, &command))
  {
    report("cmd_vel", flight_.reject(CommandLevel::kVelocity, "non-finite velocity or yaw rate"));
    return;
  }
  auto input = [this, command](double time) { return flight_.setVelocity(time, command); };
  if (!have_odometry_)
    return atTime(input);
  report("cmd_vel", input(odometry_time_));
}

void ControllerNode::onCmdVelStamped(const geometry_msgs::TwistStamped::ConstPtr& message)
{
  VelocityCommand command;
  if (!velocityFromTwist(message->twist, config_.cmd_vel_frame, &command))
  {
    report("cmd_vel_stamped", flight_.reject(CommandLevel::kVelocity, "non-finite velocity or yaw rate"));
    return;
  }
  const std::string frame = message->header.frame_id;
  auto input = [this, command, frame](double time)
  {
    VelocityCommand framed = command;
    if (frame == world_frame_)
      framed.frame = VelocityFrame::kWorld;
    else if (frame == body_frame_)
      framed.frame = VelocityFrame::kBody;
    else if (!frame.empty())
      return flight_.reject(CommandLevel::kVelocity, "unknown frame \"" + frame + "\" (use the odometry's \"" +
                                                         world_frame_ + "\" or \"" + body_frame_ + "\")");
    return flight_.setVelocity(time, framed);
  };
  if (!have_odometry_)
    return atTime(input);
  report("cmd_vel_stamped", input(odometry_time_));
}

void ControllerNode::onAttitudeTarget(const quadcopter_sim::AttitudeTarget::ConstPtr& message)
{
  bool rates_only = false;
  AttitudeSetpoint attitude;
  RateSetpoint rates;
  std::string reason;
  const double max_thrust = maxThrust(config_.vehicle);
  if (!targetFromAttitudeMessage(*message, max_thrust, &rates_only, &attitude, &rates, &reason))
  {
    const bool ignore_attitude = (message->type_mask & quadcopter_sim::AttitudeTarget::IGNORE_ATTITUDE) != 0;
    report("attitude_target",
           flight_.reject(ignore_attitude ? CommandLevel::kBodyRates : CommandLevel::kAttitude, reason));
    return;
  }
  const std::string frame = message->header.frame_id;
  auto input = [this, rates_only, attitude, rates, frame](double time)
  {
    const CommandLevel level = rates_only ? CommandLevel::kBodyRates : CommandLevel::kAttitude;
    const std::string problem = worldFrameProblem(frame);
    if (!problem.empty())
      return flight_.reject(level, problem);
    return rates_only ? flight_.setBodyRates(time, rates) : flight_.setAttitude(time, attitude);
  };
  if (!have_odometry_)
    return atTime(input);
  report("attitude_target", input(odometry_time_));
}

void ControllerNode::onRotorSpeeds(const quadcopter_sim::RotorSpeeds::ConstPtr& message)
{
  const Eigen::Vector4d w(message->angular_velocities[0], message->angular_velocities[1],
                          message->angular_velocities[2], message->angular_velocities[3]);
  auto input = [this, w](double time) { return flight_.setRotorSpeeds(time, w); };
  if (!have_odometry_)
    return atTime(input);
  report("cmd_rotor_speeds", input(odometry_time_));
}

bool ControllerNode::onArm(std_srvs::Trigger::Request& /*request*/, std_srvs::Trigger::Response& response)
{
  const InputResult result = flight_.arm(odometry_time_);
  response.success = result.applied();
  response.message = result.reason.empty() ? "armed" : result.reason;
  logEvents();
  return true;
}

bool ControllerNode::onDisarm(std_srvs::Trigger::Request& /*request*/, std_srvs::Trigger::Response& response)
{
  const InputResult result = flight_.disarm(odometry_time_);
  response.success = result.applied();
  response.message = result.reason.empty() ? "disarmed" : result.reason;
  logEvents();
  return true;
}

void ControllerNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  const bool armed = flight_.armed();
  const CommandLevel level = flight_.level();
  const double age = flight_.inputAge(odometry_time_);
  if (!armed)
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "disarmed");
  else if (level == CommandLevel::kHold || level == CommandLevel::kLand)
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, std::string("armed, ") + toString(level) +
                                                                 " (no input within its timeout)");
  else
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, std::string("armed, ") + toString(level));
  status.add("armed", armed);
  status.add("level", toString(level));
  status.addf("last input age [s]", "%.3f", age);
  status.add("arm on first setpoint", config_.flight.arm_on_first_setpoint);
  for (int i = 1; i < kCommandLevelCount; ++i)
  {
    const auto l = static_cast<CommandLevel>(i);
    if (l == CommandLevel::kHold || l == CommandLevel::kLand)
      continue;
    const InputCounters& c = flight_.counters(l);
    const std::string name = toString(l);
    status.add(name + " accepted", c.accepted);
    status.add(name + " clamped", c.clamped);
    status.add(name + " rejected", c.rejected);
    if (!c.last_rejection.empty())
      status.add(name + " last rejection", c.last_rejection);
  }
  status.add("rejected inputs", flight_.rejectedInputs());
  status.add("rejected odometry", rejected_odometry_);
}

void ControllerNode::onOdometry(const nav_msgs::Odometry::ConstPtr& message)
{
  State state;
  if (!stateFromOdometry(*message, &state))
  {
    ++rejected_odometry_;
    ROS_WARN_THROTTLE(1.0, "quadcopter_sim controller: ignoring odometry with non-finite values");
    return;
  }
  const double time = message->header.stamp.toSec();
  odometry_time_ = time;
  world_frame_ = message->header.frame_id;
  body_frame_ = message->child_frame_id;
  if (!have_odometry_)
  {
    have_odometry_ = true;
    for (const auto& input : pending_)
      report("an input before the first odometry", input(time));
    pending_.clear();
  }
  // Ideal motors: the rotors turn at the last command (for the gyroscopic term).
  state.rotor_speeds = last_command_;
  const FlightOutput output = flight_.update(time, state);
  logEvents();
  if (!output.active)
    return;  // never armed: the simulator keeps its initial command
  last_command_ = output.rotor_speeds;
  // Stamped with the time of the state it was computed from.
  // A shared pointer: a simulator nodelet in the same manager gets it without serialisation.
  command_pub_.publish(boost::make_shared<RotorSpeeds>(
      toRotorSpeeds(output.rotor_speeds, message->header.stamp, message->child_frame_id)));
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
