#include "quadcopter_sim/ros/interface/input_decoders.h"

#include <utility>

#include "quadcopter_sim/ros/interface/conversions.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
ControllerCommand makeCommand(CommandLevel level, ControllerCommand::FrameRule rule, const std::string& frame_id)
{
  ControllerCommand c;
  c.level = level;
  c.frame_rule = rule;
  c.frame_id = frame_id;
  return c;
}

/// Runs the setter of the command's level on `target` (a FlightController at a time,
/// or a swarm vehicle's controller), or its refusal.
template <class Target>
InputResult dispatch(const ControllerCommand& c, Target&& target)
{
  if (!c.rejection.empty())
    return target.reject(c.level, c.rejection);
  switch (c.level)
  {
    case CommandLevel::kPosition:
      return target.setPosition(c.setpoint);
    case CommandLevel::kVelocity:
      return target.setVelocity(c.velocity);
    case CommandLevel::kAttitude:
      return target.setAttitude(c.attitude);
    case CommandLevel::kBodyRates:
      return target.setBodyRates(c.rates);
    case CommandLevel::kRotorSpeeds:
      return target.setRotorSpeeds(c.rotor_speeds);
    default:
      return target.reject(c.level, "not a command level");
  }
}

struct AtTime
{
  FlightController& c;
  double time;
  InputResult reject(CommandLevel level, const std::string& reason) { return c.reject(level, reason); }
  InputResult setPosition(const Setpoint& s) { return c.setPosition(time, s); }
  InputResult setVelocity(const VelocityCommand& v) { return c.setVelocity(time, v); }
  InputResult setAttitude(const AttitudeSetpoint& a) { return c.setAttitude(time, a); }
  InputResult setBodyRates(const RateSetpoint& r) { return c.setBodyRates(time, r); }
  InputResult setRotorSpeeds(const Eigen::Vector4d& w) { return c.setRotorSpeeds(time, w); }
};

struct OfVehicle
{
  SwarmCoupling& c;
  std::size_t i;
  InputResult reject(CommandLevel level, const std::string& reason) { return c.reject(i, level, reason); }
  InputResult setPosition(const Setpoint& s) { return c.setPosition(i, s); }
  InputResult setVelocity(const VelocityCommand& v) { return c.setVelocity(i, v); }
  InputResult setAttitude(const AttitudeSetpoint& a) { return c.setAttitude(i, a); }
  InputResult setBodyRates(const RateSetpoint& r) { return c.setBodyRates(i, r); }
  InputResult setRotorSpeeds(const Eigen::Vector4d& w) { return c.setRotorSpeeds(i, w); }
};
}  // namespace

ControllerCommand decodeSetpoint(const geometry_msgs::PoseStamped& message)
{
  ControllerCommand c =
      makeCommand(CommandLevel::kPosition, ControllerCommand::FrameRule::kWorld, message.header.frame_id);
  if (!setpointFromPose(message.pose, &c.setpoint))
    c.rejection = "non-finite position or invalid orientation";
  return c;
}

ControllerCommand decodeCmdVel(const geometry_msgs::Twist& message, VelocityFrame frame)
{
  ControllerCommand c = makeCommand(CommandLevel::kVelocity, ControllerCommand::FrameRule::kNone, "");
  if (!velocityFromTwist(message, frame, &c.velocity))
    c.rejection = "non-finite velocity or yaw rate";
  return c;
}

ControllerCommand decodeCmdVelStamped(const geometry_msgs::TwistStamped& message, VelocityFrame frame)
{
  ControllerCommand c = decodeCmdVel(message.twist, frame);
  c.frame_rule = ControllerCommand::FrameRule::kWorldOrBody;
  c.frame_id = message.header.frame_id;
  return c;
}

ControllerCommand decodeAttitudeTarget(const quadcopter_sim::AttitudeTarget& message, double max_thrust)
{
  bool rates_only = (message.type_mask & quadcopter_sim::AttitudeTarget::IGNORE_ATTITUDE) != 0;
  ControllerCommand c = makeCommand(rates_only ? CommandLevel::kBodyRates : CommandLevel::kAttitude,
                                    ControllerCommand::FrameRule::kWorld, message.header.frame_id);
  targetFromAttitudeMessage(message, max_thrust, &rates_only, &c.attitude, &c.rates, &c.rejection);
  return c;
}

ControllerCommand decodeCmdRotorSpeeds(const RotorSpeeds& message)
{
  ControllerCommand c = makeCommand(CommandLevel::kRotorSpeeds, ControllerCommand::FrameRule::kNone, "");
  c.rotor_speeds = fromRotorSpeeds(message);  // checked (finite, >= 0, clamped) by the controller
  return c;
}

ControllerCommand checkFrame(ControllerCommand c, const InputFrames& frames)
{
  const std::string& frame = c.frame_id;
  if (!c.rejection.empty() || c.frame_rule == ControllerCommand::FrameRule::kNone || frame.empty())
    return c;
  if (c.frame_rule == ControllerCommand::FrameRule::kWorld)
  {
    if (frame != frames.world)
      c.rejection = "frame \"" + frame + "\" is not the world frame \"" + frames.world + "\"";
    return c;
  }
  if (frame == frames.world)
    c.velocity.frame = VelocityFrame::kWorld;
  else if (frame == frames.body)
    c.velocity.frame = VelocityFrame::kBody;
  else
    c.rejection = "unknown frame \"" + frame + "\" (use \"" + frames.world + "\" or \"" + frames.body + "\")";
  return c;
}

InputResult applyCommand(FlightController& controller, double time, const ControllerCommand& command)
{
  return dispatch(command, AtTime { controller, time });
}

InputResult applyCommand(SwarmCoupling& coupling, std::size_t vehicle, const ControllerCommand& command)
{
  return dispatch(command, OfVehicle { coupling, vehicle });
}

DisturbanceInput decodeWind(const geometry_msgs::Vector3Stamped& message)
{
  const Eigen::Vector3d wind(message.vector.x, message.vector.y, message.vector.z);
  return [wind, frame = message.header.frame_id](Vehicle& v) { return v.setWind(wind, frame); };
}

DisturbanceInput decodeWrench(const geometry_msgs::WrenchStamped& message)
{
  const auto& f = message.wrench.force;
  const auto& t = message.wrench.torque;
  const Eigen::Vector3d force(f.x, f.y, f.z), torque(t.x, t.y, t.z);
  return [force, torque, frame = message.header.frame_id](Vehicle& v) { return v.applyWrench(force, torque, frame); };
}

InputResult runDisturbance(Vehicle& vehicle, const NamedLog& log, const char* log_name, const DisturbanceInput& input)
{
  // Checked and counted by the Vehicle (rejected disturbances).
  const InputResult result = input(vehicle);
  if (!result.applied() && log.allow(NamedLog::kRejectedDisturbance, 1.0))
    log.warn("%s %s", log_name, result.reason.c_str());
  return result;
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
