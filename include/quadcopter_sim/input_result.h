// The answer of the core to every input (a vehicle's command, wind, wrench or state
// request; a flight controller's setpoint of any level): accepted, clamped or
// rejected, with a reason, tf2-style, so that front ends can show it and tests can
// check it. ROS-free.
#pragma once

#include <string>

namespace quadcopter_sim
{
/// What the core did with an input.
enum class InputStatus
{
  kAccepted,  ///< taken as given
  kClamped,   ///< taken, limited to what the receiver can do (the reason says how)
  kRejected   ///< refused; nothing changed except the rejection counter
};
/// "accepted", "clamped", "rejected".
const char* toString(InputStatus status);

/// The answer to an input: the reason says what was wrong, with the offending value
/// and the bound or key it broke; empty when accepted as given.
struct InputResult
{
  InputStatus status = InputStatus::kAccepted;
  std::string reason;

  /// True unless rejected: the input took effect.
  bool applied() const { return status != InputStatus::kRejected; }
};

}  // namespace quadcopter_sim
