// A logger per vehicle: rosconsole's named loggers ("ros.quadcopter_sim.<name>") for a
// name known only at run time, so that the vehicles of one process can be told apart
// (and silenced one by one with rosconsole) without a hand-written prefix. rosconsole's
// ROS_*_NAMED macros keep one logger per call site, the first name they see, so they
// cannot do this for several vehicles.
#pragma once

#include <chrono>
#include <cstdarg>
#include <string>

#include <ros/console.h>

namespace quadcopter_sim
{
namespace ros_adapter
{
class NamedLog
{
 public:
  /// Logs to "ros.quadcopter_sim.<name>" (`name` with '/' turned into '.', empty = "sim").
  explicit NamedLog(const std::string& name = std::string());

  void debug(const char* format, ...) const ROSCONSOLE_PRINTF_ATTRIBUTE(2, 3);
  void info(const char* format, ...) const ROSCONSOLE_PRINTF_ATTRIBUTE(2, 3);
  void warn(const char* format, ...) const ROSCONSOLE_PRINTF_ATTRIBUTE(2, 3);
  void error(const char* format, ...) const ROSCONSOLE_PRINTF_ATTRIBUTE(2, 3);

  /// Kinds of message that are throttled per vehicle.
  enum Throttle
  {
    kRejectedCommand,
    kClampedCommand,
    kRejectedDisturbance,
    kSingularStep,
    kThrottleCount
  };
  /// True at most once per `period` seconds of wall time for `kind` (then log).
  bool allow(Throttle kind, double period) const;

  const std::string& name() const { return name_; }

 private:
  void print(ros::console::Level level, const char* format, va_list args) const;

  std::string name_;
  std::string logger_;  ///< the rosconsole logger's full name
  /// One per level, registered with rosconsole for the life of the process (it keeps
  /// their addresses to update them when a logger's level changes).
  ros::console::LogLocation* locations_ = nullptr;
  mutable std::chrono::steady_clock::time_point last_[kThrottleCount] {};
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
