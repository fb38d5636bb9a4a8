#include "quadcopter_sim/ros/interface/swarm_inputs.h"

#include <utility>

#include <Eigen/Core>

#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/ros/interface/conversions.h"

namespace quadcopter_sim
{
namespace ros_layer
{
const std::array<SwarmTopic, kSwarmTopicCount>& allSwarmTopics()
{
  static const std::array<SwarmTopic, kSwarmTopicCount> topics = {
    SwarmTopic::kCommand,        SwarmTopic::kSetpoint,       SwarmTopic::kCmdVel, SwarmTopic::kCmdVelStamped,
    SwarmTopic::kAttitudeTarget, SwarmTopic::kCmdRotorSpeeds, SwarmTopic::kWind,   SwarmTopic::kExternalWrench
  };
  return topics;
}

const char* topicName(SwarmTopic topic)
{
  switch (topic)
  {
    case SwarmTopic::kCommand:
      return "command/rotor_speeds";
    case SwarmTopic::kSetpoint:
      return "setpoint";
    case SwarmTopic::kCmdVel:
      return "cmd_vel";
    case SwarmTopic::kCmdVelStamped:
      return "cmd_vel_stamped";
    case SwarmTopic::kAttitudeTarget:
      return "attitude_target";
    case SwarmTopic::kCmdRotorSpeeds:
      return "cmd_rotor_speeds";
    case SwarmTopic::kWind:
      return "wind";
    case SwarmTopic::kExternalWrench:
      return "external_wrench";
  }
  return "?";
}

const char* topicType(SwarmTopic topic)
{
  switch (topic)
  {
    case SwarmTopic::kCommand:
    case SwarmTopic::kCmdRotorSpeeds:
      return "quadcopter_sim/RotorSpeeds";
    case SwarmTopic::kSetpoint:
      return "geometry_msgs/PoseStamped";
    case SwarmTopic::kCmdVel:
      return "geometry_msgs/Twist";
    case SwarmTopic::kCmdVelStamped:
      return "geometry_msgs/TwistStamped";
    case SwarmTopic::kAttitudeTarget:
      return "quadcopter_sim/AttitudeTarget";
    case SwarmTopic::kWind:
      return "geometry_msgs/Vector3Stamped";
    case SwarmTopic::kExternalWrench:
      return "geometry_msgs/WrenchStamped";
  }
  return "?";
}

bool isControllerTopic(SwarmTopic topic)
{
  return topic != SwarmTopic::kCommand && topic != SwarmTopic::kWind && topic != SwarmTopic::kExternalWrench;
}

bool takesTopic(bool controlled, SwarmTopic topic)
{
  if (topic == SwarmTopic::kWind || topic == SwarmTopic::kExternalWrench)
    return true;
  return controlled == isControllerTopic(topic);
}

SwarmInputDecoder::SwarmInputDecoder(const SwarmConfig& config, const std::vector<SwarmVehicleSetup>& setups)
  : config_(config), setups_(setups)
{
}

std::string SwarmInputDecoder::worldFrameProblem(std::size_t vehicle, const std::string& frame) const
{
  const std::string& world = setups_[vehicle].vehicle.world_frame;
  if (frame.empty() || frame == world)
    return "";
  return "frame \"" + frame + "\" is not the world frame \"" + world + "\"";
}

ControllerInput SwarmInputDecoder::setpoint(std::size_t vehicle, const geometry_msgs::PoseStamped& message) const
{
  Setpoint setpoint;
  const bool ok = setpointFromPose(message.pose, &setpoint);
  const std::string problem = worldFrameProblem(vehicle, message.header.frame_id);
  return [vehicle, ok, setpoint, problem](SwarmCoupling& c)
  {
    if (!ok)
      return c.reject(vehicle, CommandLevel::kPosition, "non-finite position or invalid orientation");
    if (!problem.empty())
      return c.reject(vehicle, CommandLevel::kPosition, problem);
    return c.setPosition(vehicle, setpoint);
  };
}

ControllerInput SwarmInputDecoder::setpoint(std::size_t vehicle, const Setpoint& setpoint) const
{
  return [vehicle, setpoint](SwarmCoupling& c) { return c.setPosition(vehicle, setpoint); };
}

ControllerInput SwarmInputDecoder::cmdVel(std::size_t vehicle, const geometry_msgs::Twist& message) const
{
  VelocityCommand command;
  const bool ok = velocityFromTwist(message, config_.vehicles[vehicle].cmd_vel_frame, &command);
  return [vehicle, ok, command](SwarmCoupling& c)
  {
    return ok ? c.setVelocity(vehicle, command)
              : c.reject(vehicle, CommandLevel::kVelocity, "non-finite velocity or yaw rate");
  };
}

ControllerInput SwarmInputDecoder::cmdVelStamped(std::size_t vehicle, const geometry_msgs::TwistStamped& message) const
{
  VelocityCommand command;
  const bool ok = velocityFromTwist(message.twist, config_.vehicles[vehicle].cmd_vel_frame, &command);
  // The frame of the header: the vehicle's world frame or its body (heading) frame.
  const std::string& frame = message.header.frame_id;
  const std::string& world = setups_[vehicle].vehicle.world_frame;
  const std::string& body = setups_[vehicle].vehicle.base_frame;
  std::string problem;
  if (frame == world)
    command.frame = VelocityFrame::kWorld;
  else if (frame == body)
    command.frame = VelocityFrame::kBody;
  else if (!frame.empty())
    problem = "unknown frame \"" + frame + "\" (use \"" + world + "\" or \"" + body + "\")";
  return [vehicle, ok, command, problem](SwarmCoupling& c)
  {
    if (!ok)
      return c.reject(vehicle, CommandLevel::kVelocity, "non-finite velocity or yaw rate");
    if (!problem.empty())
      return c.reject(vehicle, CommandLevel::kVelocity, problem);
    return c.setVelocity(vehicle, command);
  };
}

ControllerInput SwarmInputDecoder::attitudeTarget(std::size_t vehicle,
                                                  const quadcopter_sim::AttitudeTarget& message) const
{
  bool rates_only = (message.type_mask & quadcopter_sim::AttitudeTarget::IGNORE_ATTITUDE) != 0;
  AttitudeSetpoint attitude;
  RateSetpoint rates;
  std::string reason;
  // The controller believes in the vehicle's own parameters (its maximum thrust too).
  const bool ok = targetFromAttitudeMessage(message, maxThrust(config_.vehicles[vehicle].simulator.params), &rates_only,
                                            &attitude, &rates, &reason);
  if (ok)
    reason = worldFrameProblem(vehicle, message.header.frame_id);
  return [vehicle, rates_only, attitude, rates, reason](SwarmCoupling& c)
  {
    const CommandLevel level = rates_only ? CommandLevel::kBodyRates : CommandLevel::kAttitude;
    if (!reason.empty())
      return c.reject(vehicle, level, reason);
    return rates_only ? c.setBodyRates(vehicle, rates) : c.setAttitude(vehicle, attitude);
  };
}

ControllerInput SwarmInputDecoder::cmdRotorSpeeds(std::size_t vehicle, const RotorSpeeds& message) const
{
  // Checked (finite, in range) and counted by the controller.
  const Eigen::Vector4d w = fromRotorSpeeds(message);
  return [vehicle, w](SwarmCoupling& c) { return c.setRotorSpeeds(vehicle, w); };
}

DisturbanceInput SwarmInputDecoder::wind(const geometry_msgs::Vector3Stamped& message)
{
  const Eigen::Vector3d wind(message.vector.x, message.vector.y, message.vector.z);
  const std::string frame = message.header.frame_id;
  return [wind, frame](Vehicle& v) { return v.setWind(wind, frame); };
}

DisturbanceInput SwarmInputDecoder::wrench(const geometry_msgs::WrenchStamped& message)
{
  const auto& f = message.wrench.force;
  const auto& t = message.wrench.torque;
  const Eigen::Vector3d force(f.x, f.y, f.z), torque(t.x, t.y, t.z);
  const std::string frame = message.header.frame_id;
  return [force, torque, frame](Vehicle& v) { return v.applyWrench(force, torque, frame); };
}

void reportControllerInput(SwarmCoupling& coupling, const NamedLog& log, std::size_t vehicle, const char* topic,
                           const InputResult& result)
{
  if (result.status != InputStatus::kAccepted && log.allow(NamedLog::kRejectedCommand, 1.0))
    log.warn("controller: %s a message on %s: %s", toString(result.status), topic, result.reason.c_str());
  for (const std::string& event : coupling.takeEvents(vehicle))
    log.info("controller: %s", event.c_str());
}

InputResult runControllerInput(SwarmCoupling& coupling, const NamedLog& log, std::size_t vehicle, SwarmTopic topic,
                               const ControllerInput& input)
{
  const InputResult result = input(coupling);
  reportControllerInput(coupling, log, vehicle, topicName(topic), result);
  return result;
}

InputResult runDisturbance(Vehicle& vehicle, const NamedLog& log, SwarmTopic topic, const DisturbanceInput& input)
{
  // Checked and counted by the Vehicle (rejected disturbances).
  const InputResult result = input(vehicle);
  if (!result.applied() && log.allow(NamedLog::kRejectedDisturbance, 1.0))
    log.warn("%s %s", topic == SwarmTopic::kWind ? "wind message" : "external wrench", result.reason.c_str());
  return result;
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
