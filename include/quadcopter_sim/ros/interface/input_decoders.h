// One decoder per input message type, for every front end: the controller node, the
// simulator node, the swarm node and both offline tools hand each message of an
// input topic to the decoder of its type, so a message is checked, converted and
// refused with the same reason wherever it arrives.
//
//   setpoint              geometry_msgs/PoseStamped      decodeSetpoint()        position level
//   cmd_vel               geometry_msgs/Twist            decodeCmdVel()          velocity level
//   cmd_vel_stamped       geometry_msgs/TwistStamped     decodeCmdVelStamped()   velocity level
//   attitude_target       quadcopter_sim/AttitudeTarget  decodeAttitudeTarget()  attitude or body-rate level
//   cmd_rotor_speeds      quadcopter_sim/RotorSpeeds     decodeCmdRotorSpeeds()  rotor speeds through the controller
//   wind                  geometry_msgs/Vector3Stamped   decodeWind()            the vehicle's wind
//   external_wrench       geometry_msgs/WrenchStamped    decodeWrench()          a wrench on the vehicle
//   command/rotor_speeds  quadcopter_sim/RotorSpeeds     fromRotorSpeeds()       its own command (conversions.h)
//
// A controller message becomes a ControllerCommand: the level it addresses and its
// target, or the reason it is refused. Its frame is checked by checkFrame() against
// the frames the front end knows (the swarm's from its configuration when the message
// arrives; the controller node's from the odometry when the command is applied), and
// applyCommand() hands it to a FlightController or to a swarm vehicle's in-process
// controller, which checks the values (finite, within the limits) and counts the
// answer under the level. A disturbance message becomes a DisturbanceInput that the
// Vehicle checks and counts.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <Eigen/Core>

#include "quadcopter_sim/AttitudeTarget.h"
#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/flight_controller.h"
#include "quadcopter_sim/input_result.h"
#include "quadcopter_sim/ros/interface/named_log.h"
#include "quadcopter_sim/swarm.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// The frames a controller message may name: its vehicle's world frame (any message
/// with a header) and body frame (cmd_vel_stamped only). An empty frame id means the
/// world frame.
struct InputFrames
{
  std::string world;
  std::string body;
};

/// A message of one of the controller's topics, decoded.
struct ControllerCommand
{
  /// The level the message addresses; its refusal is counted under it.
  CommandLevel level = CommandLevel::kNone;
  /// Why the message is refused before the controller sees it (without the
  /// "rejected: " prefix, which the controller adds); empty when usable.
  std::string rejection;
  /// Which frames `frame_id` may name (checkFrame()).
  enum class FrameRule
  {
    kNone,        ///< no frame to check: cmd_vel, cmd_rotor_speeds
    kWorld,       ///< the world frame: setpoint, attitude_target
    kWorldOrBody  ///< the world or the body frame, which is the velocity's: cmd_vel_stamped
  };
  FrameRule frame_rule = FrameRule::kNone;
  std::string frame_id;  ///< header.frame_id

  Setpoint setpoint;                                       ///< kPosition
  VelocityCommand velocity;                                ///< kVelocity
  AttitudeSetpoint attitude;                               ///< kAttitude
  RateSetpoint rates;                                      ///< kBodyRates
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();  ///< kRotorSpeeds [rad/s]
};

/// setpoint: the position and the yaw of the pose (setpointFromPose()); refused
/// ("non-finite position or invalid orientation") when those are unusable.
ControllerCommand decodeSetpoint(const geometry_msgs::PoseStamped& message);
/// cmd_vel, in `frame` (the front end's cmd_vel_frame); refused ("non-finite velocity
/// or yaw rate") when a value it uses is not finite.
ControllerCommand decodeCmdVel(const geometry_msgs::Twist& message, VelocityFrame frame);
/// cmd_vel_stamped: as cmd_vel, in the frame of its header (world or body, see
/// checkFrame(); `frame` when the header names none).
ControllerCommand decodeCmdVelStamped(const geometry_msgs::TwistStamped& message, VelocityFrame frame);
/// attitude_target: the attitude level, or the body-rate level with IGNORE_ATTITUDE
/// (targetFromAttitudeMessage(); `max_thrust` [N] scales a normalised thrust).
ControllerCommand decodeAttitudeTarget(const quadcopter_sim::AttitudeTarget& message, double max_thrust);
/// cmd_rotor_speeds: rotor speeds through the controller (it checks them).
ControllerCommand decodeCmdRotorSpeeds(const RotorSpeeds& message);

/// The frame rule of the controller's messages, against `frames`: a setpoint or an
/// attitude target must name the world frame (or none); cmd_vel_stamped the world or
/// the body frame (or none), which sets the velocity's frame. A frame that breaks it
/// makes the command refused, with the frame in the reason; a command already refused
/// is returned as it is.
ControllerCommand checkFrame(ControllerCommand command, const InputFrames& frames);

/// Hands `command` (its frame checked) to `controller` at `time` [s]: the setter of
/// its level, or reject() with its reason. The controller counts the answer.
InputResult applyCommand(FlightController& controller, double time, const ControllerCommand& command);
/// The same for the in-process controller of vehicle `vehicle` of a swarm.
InputResult applyCommand(SwarmCoupling& coupling, std::size_t vehicle, const ControllerCommand& command);

/// A disturbance message decoded into what it does to a Vehicle: Vehicle::setWind()
/// or applyWrench(), which check the frame and the values and count a refusal. Values
/// only, so it can be run later on the physics thread.
using DisturbanceInput = std::function<InputResult(Vehicle&)>;
/// wind: the world-frame air velocity [m/s].
DisturbanceInput decodeWind(const geometry_msgs::Vector3Stamped& message);
/// external_wrench: force [N] and torque [N m] in the frame of the header.
DisturbanceInput decodeWrench(const geometry_msgs::WrenchStamped& message);

/// What the log calls a refused disturbance of each kind.
constexpr const char* kWindLogName = "wind message";
constexpr const char* kWrenchLogName = "external wrench";
/// Physics thread: runs `input` on `vehicle` and logs a refusal, throttled, as
/// "<log_name> <reason>"; returns the answer.
InputResult runDisturbance(Vehicle& vehicle, const NamedLog& log, const char* log_name, const DisturbanceInput& input);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
