// When the engine steps: the physics thread's loop. Three pacers, one per time mode
// (docs/time.md): the wall clock x a real-time factor (also the /clock source), an
// external /clock, and lockstep (a period advances when every vehicle has its command
// for it). The offline tool steps the engine itself (its pacer only stamps inputs).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class Pacer
{
 public:
  virtual ~Pacer() = default;

  /// How the engine is paced, for the start-up line ("paced by the wall clock", ...).
  virtual const char* description() const = 0;

  /// The physics thread: steps `engine` until `running` turns false (then returns
  /// soon: every wait is bounded and woken by Engine::stop()).
  virtual void run(Engine& engine, const std::atomic<bool>& running) = 0;

  /// Under the queue's lock, on the thread that pushes: the step at which `input`,
  /// arriving now, takes effect (`open`: the first step not yet committed; a smaller
  /// answer is raised to it). By default as soon as possible.
  virtual std::uint64_t stamp(const EngineInput& input, std::uint64_t open)
  {
    (void)input;
    return open;
  }
  /// True when the physics thread must be woken for `input` (e.g. a lockstep command).
  virtual bool wakeFor(const EngineInput& input) const
  {
    (void)input;
    return false;
  }
  /// True when the pacer queues commands as lockstep periods.
  virtual bool lockstep() const { return false; }

  // Physics thread, from the inputs that the engine applies:
  /// The engine paused or resumed.
  virtual void onPause(Engine& engine, bool paused)
  {
    (void)engine;
    (void)paused;
  }
  /// One vehicle paused or resumed (Engine::setVehiclePausedOnPhysicsThread()).
  virtual void onVehiclePause(Engine& engine, std::size_t vehicle, bool paused)
  {
    (void)engine;
    (void)vehicle;
    (void)paused;
  }
  /// A vehicle was reset.
  virtual void onReset(Engine& engine, std::size_t vehicle)
  {
    (void)engine;
    (void)vehicle;
  }
  /// A new real-time factor (0 = the lossless factor); refused except on the wall clock.
  virtual InputResult setRealTimeFactor(Engine& engine, double factor)
  {
    (void)engine;
    (void)factor;
    return { InputStatus::kRejected, "rejected: the real-time factor applies to wall-clock pacing only" };
  }
  /// The factor the engine runs at (0 when not paced by the wall clock).
  virtual double realTimeFactor() const { return 0.0; }
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
