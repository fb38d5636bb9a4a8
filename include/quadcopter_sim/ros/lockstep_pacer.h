// Lockstep: a period (a whole number of physics steps) advances when every vehicle
// has its command for it. Commands are queued, so a burst of N commands of each
// vehicle advances exactly N periods; a command the vehicle would reject changes
// nothing and does not advance time. /clock is handed out at the end of each period.
#pragma once

#include <cstdint>
#include <vector>

#include "quadcopter_sim/ros/pacer.h"

namespace quadcopter_sim
{
namespace ros_layer
{
class LockstepPacer : public Pacer
{
 public:
  /// `period_steps` physics steps per command; `vehicles` vehicles each need one.
  LockstepPacer(std::uint64_t period_steps, std::size_t vehicles);

  const char* description() const override { return "lockstep"; }
  void run(Engine& engine, const std::atomic<bool>& running) override;
  /// A period's command takes effect at the start of the first period its vehicle
  /// has no command for yet; anything else at once (before the next period).
  std::uint64_t stamp(const EngineInput& input, std::uint64_t open) override;
  bool wakeFor(const EngineInput& input) const override { return input.period; }
  bool lockstep() const override { return true; }
  /// Drops the vehicle's queued periods (they were meant for the state before).
  void onReset(Engine& engine, std::size_t vehicle) override;

  std::uint64_t periodSteps() const { return period_steps_; }

 private:
  /// Under the queue's lock: true when every vehicle has a command for period `period`.
  bool ready(std::uint64_t period) const;

  const std::uint64_t period_steps_;
  /// Per vehicle, the first period without a queued command (under the queue's lock).
  std::vector<std::uint64_t> next_period_;
};

}  // namespace ros_layer
}  // namespace quadcopter_sim
