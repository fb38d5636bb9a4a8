// The services of the engine's vehicles, answered the same way in every front end:
// reset, set_state, pause, unpause, inject_fault and clear_faults of a vehicle (the
// single node's ~reset, ...; the swarm's /<name>/sim/reset, ...), and the swarm's
// engine-wide ~pause, ~unpause and ~reset. Each request runs on the physics thread at the step due at its arrival (the
// engine's input queue); the response says what the vehicle made of it. An engine that
// does not answer within the timeout (stopped, or blocked) fails the call: set_state
// with success false and the reason, the others with a failed call and a logged error.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include <ros/ros.h>

#include <std_srvs/Trigger.h>

#include "quadcopter_sim/InjectFault.h"
#include "quadcopter_sim/SetState.h"
#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/interface/named_log.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// Seconds of wall time a service waits for the physics thread.
constexpr double kServiceTimeout = 5.0;

class VehicleServices
{
 public:
  /// Physics thread: what a front end resets of vehicle `vehicle` besides the Vehicle
  /// (the swarm: its in-process controller and its contacts); runs after the Vehicle's
  /// reset and before the pacer's.
  using ResetHook = std::function<void(Engine& engine, std::size_t vehicle)>;

  /// What pause and unpause of a vehicle's services hold.
  enum class PauseScope
  {
    kEngine,  ///< the whole engine: the clock stands still (the single node)
    kVehicle  ///< this vehicle alone: the others and the clock run on (the swarm)
  };

  /// The services of `engine`'s vehicles; `timeout` [s of wall time] for each answer.
  explicit VehicleServices(Engine* engine, ResetHook on_reset = ResetHook(), double timeout = kServiceTimeout);

  /// Advertises reset, set_state, pause, unpause, inject_fault and clear_faults of
  /// vehicle `vehicle` on `nh`.
  void advertise(ros::NodeHandle nh, std::size_t vehicle, PauseScope pause);
  /// Advertises pause and unpause of the engine and reset of every vehicle on `nh`;
  /// `log` takes the engine-wide messages (by default vehicle 0's log).
  void advertiseEngine(ros::NodeHandle nh, const NamedLog& log);

  // The answers; any thread but the physics thread.
  /// Sets vehicle `vehicle`'s state: success and "state set at simulated time <t> s", or
  /// the reason it was refused (nothing changed then), or the engine's timeout.
  void setState(std::size_t vehicle, const SetState::Request& request, SetState::Response& response) const;
  /// Starts a fault on vehicle `vehicle` (docs/faults.md): checked here, on the
  /// caller's thread, by makeFault() against the vehicle's fault limits (fixed at its
  /// construction), so a refused request never reaches the physics thread and changes
  /// nothing (accepted false, the reason); an accepted one is applied there at the step
  /// due at its arrival and acts from the next step ("rotor/2 efficiency 0.5 from
  /// simulated time 5.001 s"), or the engine's timeout.
  void injectFault(std::size_t vehicle, const InjectFault::Request& request, InjectFault::Response& response) const;
  /// Ends every active fault of vehicle `vehicle` (the schedule's later entries stay):
  /// success and "<n> faults cleared at simulated time <t> s", or the engine's timeout.
  void clearFaults(std::size_t vehicle, std_srvs::Trigger::Response& response) const;
  /// Vehicle `vehicle` back to its initial state; simulated time keeps running. False
  /// when the engine did not answer.
  bool reset(std::size_t vehicle) const;
  /// Every vehicle back to its initial state, at one step.
  bool resetAll() const;
  /// Pauses or resumes the engine (a repeated request changes nothing).
  bool pause(bool paused) const;
  /// Pauses or resumes vehicle `vehicle` alone (Engine::setVehiclePausedOnPhysicsThread()).
  bool pauseVehicle(std::size_t vehicle, bool paused) const;

 private:
  /// Physics thread: the Vehicle, the front end's hook, the pacer.
  void resetNow(Engine& engine, std::size_t vehicle) const;

  Engine* engine_;
  ResetHook on_reset_;
  double timeout_;
  NamedLog engine_log_;
  std::vector<ros::ServiceServer> servers_;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
