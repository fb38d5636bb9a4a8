// The input topics of a swarm vehicle and what a message on each does: one place for
// the swarm node (its callbacks) and the swarm offline (the messages of a bag), so
// both check and convert a message the same way (the decoders of input_decoders.h,
// which the single node and the controller node use too), apply it at the same
// point (on the physics thread, between two steps) and count and log a refusal the
// same way (the controller's counters per command level, the vehicle's rejected
// disturbances).
//
// A message is decoded where it arrives (a callback, the bag reader) into a
// self-contained input (values only, no references), which the physics thread runs
// at its step: on the SwarmCoupling for the in-process controller's topics, on the
// Vehicle for the disturbances.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <geometry_msgs/WrenchStamped.h>

#include "quadcopter_sim/AttitudeTarget.h"
#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/input_result.h"
#include "quadcopter_sim/ros/interface/input_decoders.h"
#include "quadcopter_sim/ros/interface/named_log.h"
#include "quadcopter_sim/ros/config/swarm_config.h"
#include "quadcopter_sim/swarm.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// The input topics of a vehicle of the swarm, under its namespace /<ns>/<name>/.
enum class SwarmTopic
{
  kCommand,         ///< command/rotor_speeds: the vehicle's own rotor command (no in-process controller)
  kSetpoint,        ///< setpoint: the controller's position level
  kCmdVel,          ///< cmd_vel: velocity level, in the frame controller/cmd_vel_frame
  kCmdVelStamped,   ///< cmd_vel_stamped: velocity level, in the frame of the header
  kAttitudeTarget,  ///< attitude_target: attitude or body-rate level (type_mask)
  kCmdRotorSpeeds,  ///< cmd_rotor_speeds: rotor speeds through the controller
  kWind,            ///< wind: this vehicle's wind
  kExternalWrench   ///< external_wrench: a wrench on this vehicle
};
constexpr std::size_t kSwarmTopicCount = 8;
const std::array<SwarmTopic, kSwarmTopicCount>& allSwarmTopics();

/// The topic's name relative to the vehicle's namespace ("command/rotor_speeds", ...).
const char* topicName(SwarmTopic topic);
/// The message type's name ("geometry_msgs/PoseStamped", ...).
const char* topicType(SwarmTopic topic);
/// True when a vehicle with (`controlled`) or without an in-process controller takes
/// `topic`: the controller's five topics, or command/rotor_speeds; wind and
/// external_wrench always.
bool takesTopic(bool controlled, SwarmTopic topic);
/// True for the controller's five topics.
bool isControllerTopic(SwarmTopic topic);

/// An input of the in-process controller, run on the physics thread at its step.
/// (A disturbance of one vehicle is a DisturbanceInput, input_decoders.h.)
using ControllerInput = std::function<InputResult(SwarmCoupling&)>;

/// Decodes the messages of the controller topics of the vehicles of a swarm into
/// inputs (input_decoders.h, the frames checked against the vehicle's; wind and
/// external_wrench need no vehicle: decodeWind(), decodeWrench()). A message that is
/// wrong (non-finite, a bad orientation, an unknown frame, ...) still gives an input:
/// one that the coupling rejects and counts under its level, with the reason.
class SwarmInputDecoder
{
 public:
  /// `config` and `setups` (toSwarmVehicleSetups(config, ...)) in the same order; both
  /// must outlive the decoder (the inputs it returns need neither).
  SwarmInputDecoder(const SwarmConfig& config, const std::vector<SwarmVehicleSetup>& setups);

  ControllerInput setpoint(std::size_t vehicle, const geometry_msgs::PoseStamped& message) const;
  ControllerInput setpoint(std::size_t vehicle, const Setpoint& setpoint) const;
  ControllerInput cmdVel(std::size_t vehicle, const geometry_msgs::Twist& message) const;
  ControllerInput cmdVelStamped(std::size_t vehicle, const geometry_msgs::TwistStamped& message) const;
  ControllerInput attitudeTarget(std::size_t vehicle, const quadcopter_sim::AttitudeTarget& message) const;
  ControllerInput cmdRotorSpeeds(std::size_t vehicle, const RotorSpeeds& message) const;

 private:
  /// The input of `command` (decoded from a message of vehicle `vehicle`), its frame
  /// checked against the vehicle's frames.
  ControllerInput input(std::size_t vehicle, const ControllerCommand& command) const;

  const SwarmConfig& config_;
  const std::vector<SwarmVehicleSetup>& setups_;
};

/// Physics thread: logs the answer to an input of `topic` of vehicle `vehicle` (a
/// rejection or a clamp, throttled) and the controller's state changes since.
void reportControllerInput(SwarmCoupling& coupling, const NamedLog& log, std::size_t vehicle, const char* topic,
                           const InputResult& result);
/// Physics thread: runs `input` on the coupling and reports it; returns the answer.
InputResult runControllerInput(SwarmCoupling& coupling, const NamedLog& log, std::size_t vehicle, SwarmTopic topic,
                               const ControllerInput& input);
/// Physics thread: runs `input` on `vehicle` (the Vehicle counts a refusal) and logs a
/// refusal, throttled; returns the answer.
InputResult runDisturbance(Vehicle& vehicle, const NamedLog& log, SwarmTopic topic, const DisturbanceInput& input);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
