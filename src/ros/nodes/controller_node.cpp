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
namespace ros_adapter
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
  , flight_(config_.vehicle, config_.gains, config_.flight, config_.limits)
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

void ControllerNode::submit(const char* topic, const ControllerCommand& command)
{
  // A message that cannot be used is refused at once. Any other is applied at the
  // latest odometry's time (or, before the first odometry, at its time), its frame
  // checked against the odometry's frames then.
  auto input = [this, command](double time)
  { return applyCommand(flight_, time, checkFrame(command, InputFrames { world_frame_, body_frame_ })); };
  if (!have_odometry_ && command.rejection.empty())
    return atTime(input);
  report(topic, input(odometry_time_));
}

void ControllerNode::onSetpoint(const geometry_msgs::PoseStamped::ConstPtr& message)
{
  submit("setpoint", decodeSetpoint(*message));
}

void ControllerNode::onCmdVel(const geometry_msgs::Twist::ConstPtr& message)
{
  submit("cmd_vel", decodeCmdVel(*message, config_.cmd_vel_frame));
}

void ControllerNode::onCmdVelStamped(const geometry_msgs::TwistStamped::ConstPtr& message)
{
  submit("cmd_vel_stamped", decodeCmdVelStamped(*message, config_.cmd_vel_frame));
}

void ControllerNode::onAttitudeTarget(const quadcopter_sim::AttitudeTarget::ConstPtr& message)
{
  submit("attitude_target", decodeAttitudeTarget(*message, maxThrust(config_.vehicle)));
}

void ControllerNode::onRotorSpeeds(const quadcopter_sim::RotorSpeeds::ConstPtr& message)
{
  submit("cmd_rotor_speeds", decodeCmdRotorSpeeds(*message));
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

}  // namespace ros_adapter
}  // namespace quadcopter_sim
