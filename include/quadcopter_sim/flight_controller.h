// FlightController: the reference Controller with a state around it. The command
// level is the one of the last input accepted (position + yaw, velocity + yaw rate,
// attitude + thrust, body rates + thrust, or rotor speeds passed straight through);
// a level that stops receiving input for its timeout falls back to holding the
// position where it timed out, and after a second timeout to landing (descend at
// a set speed, then disarm). An arming state machine decides whether the rotors
// turn at all: disarmed means zero rotor speed commands.
//
// ROS-free. Time is passed in [s] with every call (any monotonic time base, e.g. the
// simulation time of the state); the class never reads a clock. When the time of an
// update goes back (a simulation reset), the timeouts and the landed timer restart.
//
// Every input is answered with accepted / clamped / rejected and a reason, and
// counted per level. As the Vehicle's answers (input_result.h), a rejection's reason
// starts with "rejected: " and a clamp's with "clamped: ". As the Vehicle does, every
// level refuses values that are finite but absurd: beyond the plausibility bounds of
// VehicleLimits (a position beyond max_position, a velocity beyond max_velocity, a
// body rate or a yaw rate beyond max_body_rate on any axis), with the bound in the
// reason. Within them, the controller's own limits (ControllerGains) clamp.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/input_result.h"
#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/state.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
/// What drives the rotors.
enum class CommandLevel
{
  kNone,         ///< no input yet, or disarmed
  kPosition,     ///< position + yaw
  kVelocity,     ///< velocity + yaw rate
  kAttitude,     ///< attitude + collective thrust
  kBodyRates,    ///< body rates + collective thrust
  kRotorSpeeds,  ///< rotor speeds, passed through
  kHold,         ///< holding the position where the last level timed out (or where it armed)
  kLand          ///< descending at landing_speed until landed, then disarming
};
constexpr int kCommandLevelCount = 8;
const char* toString(CommandLevel level);

/// The frame of a velocity command.
enum class VelocityFrame
{
  kWorld,  ///< world frame (ENU)
  kBody    ///< the body's heading frame: x forward along the current yaw, z up (yaw only, so a
           ///< forward command stays horizontal however the vehicle tilts)
};

/// A velocity + yaw-rate command.
struct VelocityCommand
{
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< [m/s] in `frame`
  double yaw_rate = 0.0;                               ///< d(psi)/dt [rad/s]
  VelocityFrame frame = VelocityFrame::kWorld;
};

/// Counts of the inputs of one level.
struct InputCounters
{
  std::uint64_t accepted = 0;
  std::uint64_t clamped = 0;
  std::uint64_t rejected = 0;
  std::string last_rejection;  ///< the reason of the latest rejection
};

/// Timeouts, arming and landing. Units in brackets; keys of config/controller.yaml
/// in the validation problems.
struct FlightControllerOptions
{
  bool arm_on_first_setpoint = true;  ///< the first input after start arms (once; later arming is requested)
  double position_timeout = 0.0;      ///< [s] without a position setpoint before holding; 0 = never
  double velocity_timeout = 0.5;      ///< [s] without a velocity command; 0 = never
  double attitude_timeout = 0.5;      ///< [s] without an attitude target; 0 = never
  double body_rate_timeout = 0.5;     ///< [s] without a body-rate target; 0 = never
  double rotor_speed_timeout = 0.5;   ///< [s] without rotor speeds; 0 = never
  double hold_timeout = 10.0;         ///< [s] of holding before landing; 0 = hold for ever
  double landing_speed = 0.5;         ///< descent speed of the landing [m/s], > 0
  double landed_thrust_ratio = 0.9;   ///< landed: commanded thrust below this fraction of m g, in (0, 1)
  double landed_speed = 0.1;          ///< landed: speed below this [m/s], > 0
  double landed_time = 2.0;           ///< landed for this long [s] before disarming by itself, > 0

  double timeout(CommandLevel level) const;
  std::vector<ParameterProblem> validate() const;
};

/// The result of one update.
struct FlightOutput
{
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();  ///< command [rad/s]; zero when disarmed
  /// False until the controller has been armed once: then the caller sends nothing
  /// and the simulator keeps its own initial command (initial_rotor_speeds).
  bool active = false;
  bool armed = false;
  CommandLevel level = CommandLevel::kNone;
  ControlOutput control;  ///< the loops' intermediate results (zero for rotor speeds and when disarmed)
};

class FlightController
{
 public:
  /// Throws std::invalid_argument listing every problem of the vehicle, the gains,
  /// the options or the limits. `limits`: the plausibility bounds of the inputs, those
  /// of the vehicle flown (its limits/max_position, max_velocity, max_body_rate; the
  /// other fields are not used).
  FlightController(const Parameters& vehicle, const ControllerGains& gains,
                   const FlightControllerOptions& options = FlightControllerOptions(),
                   const VehicleLimits& limits = VehicleLimits());

  /// Rejected when non-finite, when |position| > max_position or |velocity| (the
  /// feedforward) > max_velocity.
  InputResult setPosition(double time, const Setpoint& setpoint);
  /// Rejected when non-finite, when |velocity| > max_velocity or |yaw rate| >
  /// max_body_rate; clamped to max_horizontal_speed, max_vertical_speed and
  /// max_yaw_rate.
  InputResult setVelocity(double time, const VelocityCommand& command);
  /// The thrust must be in [0, maxThrust], the quaternion of unit norm (within 1e-3;
  /// it is normalised), each body rate (the feedforward) at most max_body_rate.
  InputResult setAttitude(double time, const AttitudeSetpoint& target);
  /// Rejected when non-finite, when the thrust is out of [0, maxThrust] or a body rate
  /// (any axis) > max_body_rate; clamped to max_roll_pitch_rate and max_yaw_rate.
  InputResult setBodyRates(double time, const RateSetpoint& target);
  /// Rejected when non-finite or negative; clamped to max_rotor_speed (any finite
  /// speed above it, as the Vehicle clamps its own command).
  InputResult setRotorSpeeds(double time, const Eigen::Vector4d& rotor_speeds);
  /// Counts an input that the caller rejected before it got here (e.g. an unknown
  /// frame of a message) under `level`; the answer's reason is "rejected: " + `reason`.
  InputResult reject(CommandLevel level, const std::string& reason);

  /// Arms: the rotors are driven by the last input (hold where it is when there is
  /// none yet). Accepted also when already armed.
  InputResult arm(double time);
  /// Disarms at once: zero rotor speeds, whatever the vehicle is doing.
  InputResult disarm(double time);

  /// One control step at `time` [s] from the measured state.
  FlightOutput update(double time, const State& state);

  bool armed() const { return armed_; }
  CommandLevel level() const { return level_; }
  /// Seconds since the last input taken, at `time`; negative when there was none.
  double inputAge(double time) const { return have_input_ ? time - last_input_time_ : -1.0; }
  const InputCounters& counters(CommandLevel level) const { return counters_[static_cast<int>(level)]; }
  /// Sum of the rejections of every level.
  std::uint64_t rejectedInputs() const;
  /// The state changes since the last call (armed, disarmed and why, level changes
  /// and why), oldest first, for logging.
  std::vector<std::string> takeEvents();

  const Controller& controller() const { return controller_; }
  const FlightControllerOptions& options() const { return options_; }
  const VehicleLimits& limits() const { return limits_; }
  /// New gains and limits from now on (run-time tuning); the level, arming and
  /// setpoints stay. Throws std::invalid_argument, changing nothing, when invalid.
  void setGains(const ControllerGains& gains) { controller_ = Controller(controller_.vehicle(), gains); }

 private:
  InputResult take(double time, CommandLevel level, InputResult result);
  InputResult refuse(CommandLevel level, const std::string& reason);
  /// Takes an input of `level` when armed, or arms on the first input; false when disarmed.
  bool admit(double time, CommandLevel level, InputResult* result);
  void switchTo(CommandLevel level, const std::string& why);
  void event(const std::string& text);

  Controller controller_;
  FlightControllerOptions options_;
  VehicleLimits limits_;

  bool armed_ = false;
  bool ever_armed_ = false;
  CommandLevel level_ = CommandLevel::kNone;
  CommandLevel input_level_ = CommandLevel::kNone;  ///< the level of the latest input
  bool have_input_ = false;
  double last_input_time_ = 0.0;

  Setpoint position_;
  VelocityCommand velocity_;
  AttitudeSetpoint attitude_;
  RateSetpoint rates_;
  Eigen::Vector4d rotor_speeds_ = Eigen::Vector4d::Zero();

  bool velocity_yaw_valid_ = false;  ///< velocity_yaw_ has been set from the state
  double velocity_yaw_ = 0.0;        ///< the yaw the velocity level holds, integrated from the yaw rate
  bool hold_valid_ = false;          ///< hold_ has been set from the state
  Setpoint hold_;
  double hold_since_ = 0.0;
  bool land_valid_ = false;
  Setpoint land_;
  bool have_update_time_ = false;
  double last_update_time_ = 0.0;
  double landed_since_ = -1.0;  ///< when the landed conditions began; negative when they do not hold

  std::array<InputCounters, kCommandLevelCount> counters_;
  std::vector<std::string> events_;
};

}  // namespace quadcopter_sim
