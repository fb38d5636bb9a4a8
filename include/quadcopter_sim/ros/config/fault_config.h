// The fault schedule of every front end (key `faults`, docs/faults.md): a list of
// {at, target, type, value, duration} read into ScheduledFaults by the core's one rule,
// makeFault(), each problem named by its entry's key (faults[2]/value).
#pragma once

#include <string>
#include <vector>

#include "quadcopter_sim/faults.h"
#include "quadcopter_sim/ros/config/parameter_table.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// The keys of an entry of `faults`.
constexpr const char* kFaultEntryKeys = "at, target, type, value, duration";

/// Reads the list `faults` of `read`'s tree into *faults (absent: none). An entry is a
/// map with `at` [s] (a number >= 0), `target` and `type` (strings), `value` (a number
/// or a list of numbers; absent = none) and `duration` [s] (absent = 0: until
/// cleared); makeFault() checks it against `limits`. Problems go to `read`, named
/// faults[i]/at, faults[i]/target, faults[i]/type, faults[i]/value,
/// faults[i]/duration (or faults[i] for an entry that is not a map or has an unknown
/// key); *faults holds the valid entries.
void readFaultSchedule(ParameterReader& read, const FaultLimits& limits, std::vector<ScheduledFault>* faults);

/// Which field of a fault makeFault()'s reason is about: "target" (unknown, or a
/// stream that is off), "type" (unknown, or not one the target takes), "duration", or
/// "value" (the rest).
std::string faultReasonField(const std::string& reason);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
