#include "quadcopter_sim/ros/engine/lockstep_pacer.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>

namespace quadcopter_sim
{
namespace ros_adapter
{
LockstepPacer::LockstepPacer(std::uint64_t period_steps, std::size_t vehicles, bool clock_per_period)
  : period_steps_(std::max<std::uint64_t>(1, period_steps))
  , clock_per_period_(clock_per_period)
  , next_period_(vehicles, 0)
  , needs_command_(vehicles, true)
  , paused_(vehicles, false)
  , paused_at_(vehicles, 0)
{
}

void LockstepPacer::setNeedsCommand(const std::vector<bool>& needs_command)
{
  if (needs_command.size() != next_period_.size())
    throw std::invalid_argument("lockstep: one needs-a-command entry per vehicle (got " +
                                std::to_string(needs_command.size()) + " for " +
                                std::to_string(next_period_.size()) + " vehicles)");
  needs_command_ = needs_command;
}

std::uint64_t LockstepPacer::stamp(const EngineInput& input, std::uint64_t open)
{
  if (input.kind != EngineInput::Kind::kCommand || !input.advances_period || input.vehicle >= next_period_.size() ||
      !needs_command_[input.vehicle])
    return open;
  // `open` is the start of the period that runs next (the physics thread commits
  // whole periods).
  std::uint64_t& next = next_period_[input.vehicle];
  // Paused: the periods of its own time, which stands still at the period it was paused
  // at (the command waits; onVehiclePause() moves it when the vehicle runs again).
  const std::uint64_t first =
      paused_[input.vehicle] ? paused_at_[input.vehicle] : (open + period_steps_ - 1) / period_steps_;
  next = std::max(next, first);
  return (next++) * period_steps_;
}

bool LockstepPacer::ready(std::uint64_t period) const
{
  bool needed = false;   // some vehicle needs commands
  bool running = false;  // of those, one is not paused
  for (std::size_t i = 0; i < next_period_.size(); ++i)
  {
    if (!needs_command_[i])
      continue;
    needed = true;
    if (paused_[i])
      continue;
    running = true;
    if (next_period_[i] <= period)
      return false;
  }
  return running || !needed;
}

void LockstepPacer::onVehiclePause(Engine& engine, std::size_t vehicle, bool paused)
{
  if (vehicle >= next_period_.size())
    return;
  const std::uint64_t period = engine.steps() / period_steps_;
  if (paused)
  {
    engine.queue().locked(
        [&]
        {
          paused_[vehicle] = true;
          paused_at_[vehicle] = period;
        });
    return;
  }
  const auto own = [vehicle](const Engine::Queue::Entry& e)
  { return e.input.kind == EngineInput::Kind::kCommand && e.input.advances_period && e.input.vehicle == vehicle; };
  std::vector<Engine::Queue::Entry> held = engine.takeHeldCommands(vehicle);
  engine.queue().restampIf(own, std::move(held),
                           [&](std::vector<Engine::Queue::Entry>& waiting)
                           {
                             paused_[vehicle] = false;
                             if (!needs_command_[vehicle])
                               return;  // not a period's command: at once, in order
                             // Its commands are for the periods of its own time up to next
                             // (stamp() counted them from the period it was paused at), one
                             // each, in their order; they move by the periods it was paused.
                             const std::uint64_t from = paused_at_[vehicle];
                             const std::uint64_t shift = period - std::min(period, from);
                             std::uint64_t& next = next_period_[vehicle];
                             next = std::max(next, from);
                             std::uint64_t own_period = next - std::min<std::uint64_t>(next, waiting.size());
                             for (Engine::Queue::Entry& e : waiting)
                               e.step = (own_period++ + shift) * period_steps_;
                             next += shift;
                           });
}

void LockstepPacer::onReset(Engine& engine, std::size_t vehicle)
{
  if (vehicle >= next_period_.size())
    return;
  const std::uint64_t period = engine.steps() / period_steps_;
  std::vector<Engine::Queue::Entry> dropped;
  engine.queue().removeIf(
      [vehicle](const Engine::Queue::Entry& e)
      { return e.input.kind == EngineInput::Kind::kCommand && e.input.advances_period && e.input.vehicle == vehicle; },
      &dropped);
  (void)engine.takeHeldCommands(vehicle);  // those of a paused vehicle, as the queued ones
  engine.queue().locked(
      [&]
      {
        next_period_[vehicle] = period;
        paused_at_[vehicle] = period;  // paused: its own time starts again from here
      });
}

void LockstepPacer::run(Engine& engine, const std::atomic<bool>& running)
{
  engine.setOrigin(ros::Time(0, 0));  // deterministic stamps: the simulated time itself
  if (clock_per_period_)
    engine.clockPerPeriod();
  engine.begin();
  while (running)
  {
    const std::uint64_t period = engine.steps() / period_steps_;
    const bool go = !engine.paused() && engine.queue().locked([&] { return ready(period); });
    if (!go)
    {
      engine.queue().waitUntil(std::chrono::steady_clock::now() + std::chrono::milliseconds(100));
      engine.applyDue();
      continue;
    }
    engine.advance((period + 1) * period_steps_);
    if (engine.steps() == (period + 1) * period_steps_)
    {
      ++engine.counters().lockstep_periods;
      engine.publishClock();
    }
    engine.applyDue();
  }
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
