#include "quadcopter_sim/ros/interface/swarm_inputs.h"

#include <utility>

namespace quadcopter_sim
{
namespace ros_adapter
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

ControllerInput SwarmInputDecoder::input(std::size_t vehicle, const ControllerCommand& command) const
{
  const VehicleConfig& v = setups_[vehicle].vehicle;
  ControllerCommand checked = checkFrame(command, InputFrames { v.world_frame, v.base_frame });
  return [vehicle, checked = std::move(checked)](SwarmCoupling& c) { return applyCommand(c, vehicle, checked); };
}

ControllerInput SwarmInputDecoder::setpoint(std::size_t vehicle, const geometry_msgs::PoseStamped& message) const
{
  return input(vehicle, decodeSetpoint(message));
}

ControllerInput SwarmInputDecoder::setpoint(std::size_t vehicle, const Setpoint& setpoint) const
{
  return [vehicle, setpoint](SwarmCoupling& c) { return c.setPosition(vehicle, setpoint); };
}

ControllerInput SwarmInputDecoder::cmdVel(std::size_t vehicle, const geometry_msgs::Twist& message) const
{
  return input(vehicle, decodeCmdVel(message, config_.vehicles[vehicle].cmd_vel_frame));
}

ControllerInput SwarmInputDecoder::cmdVelStamped(std::size_t vehicle, const geometry_msgs::TwistStamped& message) const
{
  return input(vehicle, decodeCmdVelStamped(message, config_.vehicles[vehicle].cmd_vel_frame));
}

ControllerInput SwarmInputDecoder::attitudeTarget(std::size_t vehicle,
                                                  const quadcopter_sim::AttitudeTarget& message) const
{
  // The controller believes in the vehicle's own parameters (its maximum thrust too).
  return input(vehicle, decodeAttitudeTarget(message, maxThrust(config_.vehicles[vehicle].simulator.params)));
}

ControllerInput SwarmInputDecoder::cmdRotorSpeeds(std::size_t vehicle, const RotorSpeeds& message) const
{
  return input(vehicle, decodeCmdRotorSpeeds(message));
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
  return runDisturbance(vehicle, log, topic == SwarmTopic::kWind ? kWindLogName : kWrenchLogName, input);
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
