// Lockstep: a period (a whole number of physics steps) advances when every vehicle
// that needs a command has its command for it. Commands are queued, so a burst of N
// commands of each vehicle advances exactly N periods; a command the vehicle would
// reject changes nothing and does not advance time. /clock is handed out at the end
// of each period (and at the start), and at clock_rate at the steps inside it unless
// `clock_per_period` (clock_wall_rate > 0): then once per period, however many steps
// the period has. A vehicle flown by an in-process controller (the swarm's) does not
// need one: its controller commands it at every control step inside the period, so
// the periods are paced by the vehicles commanded from outside alone
// (setNeedsCommand()). With no vehicle that needs a command nothing would pace the
// run; the swarm's loader refuses that configuration.
//
// A paused vehicle (Engine::setVehiclePausedOnPhysicsThread()) needs no command while it is held, so it
// holds no period back. Its commands are for periods of its own time: those queued or
// arriving while it is paused wait, and when it runs again every one of them moves by
// the periods it was paused (the first is the command of the period it resumes in).
// So a controller that answers each odometry message goes on as if the pause had not
// been. While every vehicle that needs a command is paused, the periods wait (nothing
// paces them, as without such vehicles).
#pragma once

#include <cstdint>
#include <vector>

#include "quadcopter_sim/ros/engine/pacer.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class LockstepPacer : public Pacer
{
 public:
  /// `period_steps` physics steps per command; `vehicles` vehicles each need one.
  /// `clock_per_period`: /clock only at the start and at the end of each period.
  LockstepPacer(std::uint64_t period_steps, std::size_t vehicles, bool clock_per_period = false);

  /// Which vehicles need a command for each period (true: commanded from outside);
  /// by default all. Before the engine starts; one entry per vehicle.
  void setNeedsCommand(const std::vector<bool>& needs_command);
  bool needsCommand(std::size_t vehicle) const { return needs_command_[vehicle]; }

  const char* description() const override { return "lockstep"; }
  void run(Engine& engine, const std::atomic<bool>& running) override;
  /// A period's command takes effect at the start of the first period its vehicle
  /// has no command for yet; anything else at once (before the next period).
  std::uint64_t stamp(const EngineInput& input, std::uint64_t open) override;
  bool wakeFor(const EngineInput& input) const override { return input.advances_period; }
  bool lockstep() const override { return true; }
  /// Drops the vehicle's queued periods (they were meant for the state before).
  void onReset(Engine& engine, std::size_t vehicle) override;
  /// Paused: the vehicle needs no command. Resumed: its waiting commands move by the
  /// periods it was paused.
  void onVehiclePause(Engine& engine, std::size_t vehicle, bool paused) override;

  std::uint64_t periodSteps() const { return period_steps_; }

  /// Under the queue's lock: true when every vehicle that needs a command has one
  /// for period `period`.
  bool ready(std::uint64_t period) const;

 private:
  const std::uint64_t period_steps_;
  const bool clock_per_period_;
  /// Per vehicle, the first period without a queued command (under the queue's lock).
  std::vector<std::uint64_t> next_period_;
  /// Per vehicle, true when it needs a command for each period.
  std::vector<bool> needs_command_;
  /// Per vehicle, true while it is paused (under the queue's lock).
  std::vector<bool> paused_;
  /// Per vehicle, the period it was paused at (or reset at while paused), where its own
  /// time stands still (under the queue's lock).
  std::vector<std::uint64_t> paused_at_;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
