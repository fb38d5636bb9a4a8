// What a swarm adds to the engine (engine.h), for the swarm node and the swarm
// offline tool alike: the core's SwarmCoupling around every physics step (StepHook:
// the in-process controllers before the step, the contacts after), and the inputs of
// the controllers and the disturbances, queued through the engine and run on the
// physics thread at their step (swarm_inputs.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/interface/swarm_inputs.h"
#include "quadcopter_sim/swarm.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class SwarmStepHook : public StepHook
{
 public:
  /// Runs `coupling` (not owned; touched on the physics thread only) around the steps
  /// of `engine` (not owned; its step hook from now on, set before it starts).
  SwarmStepHook(SwarmCoupling* coupling, Engine* engine);
  SwarmStepHook(const SwarmStepHook&) = delete;
  SwarmStepHook& operator=(const SwarmStepHook&) = delete;

  /// Physics thread: `callback(total)` after each step that began a contact, with
  /// SwarmCoupling::contactCount() (set before the engine starts).
  void onContacts(std::function<void(std::uint64_t)> callback) { on_contacts_ = std::move(callback); }

  /// Any thread: queues `input` (decoded from a message of `topic`) for the in-process
  /// controller of `vehicle`; the physics thread runs it on the coupling at the step
  /// the pacer stamps (the controller's time is the vehicle's at that step) and logs
  /// its answer (runControllerInput()).
  void postControllerInput(std::size_t vehicle, SwarmTopic topic, ControllerInput input);
  /// Any thread: queues a disturbance (wind, external wrench) of `vehicle`, applied on
  /// the physics thread at the step the pacer stamps and counted when applied
  /// (runDisturbance()).
  void postDisturbance(std::size_t vehicle, SwarmTopic topic, DisturbanceInput input);
  /// Physics thread: the disturbances applied so far.
  std::uint64_t appliedDisturbances() const { return applied_disturbances_; }

  /// The controllers that are due command their vehicles; their state changes
  /// (timeouts, hold, land, landed) are logged under the vehicle.
  void beforeStep(std::vector<Vehicle>& vehicles) override;
  /// The contacts of the step; onContacts() when one began.
  void afterStep(std::vector<Vehicle>& vehicles) override;

 private:
  SwarmCoupling* coupling_;
  Engine* engine_;
  std::vector<std::size_t> controlled_;  ///< the vehicles with an in-process controller
  std::function<void(std::uint64_t)> on_contacts_;
  std::uint64_t contacts_ = 0;               ///< contacts begun, as last reported
  std::uint64_t applied_disturbances_ = 0;  ///< physics thread
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
