#include "quadcopter_sim/ros/engine/swarm_step_hook.h"

#include <string>
#include <utility>

namespace quadcopter_sim
{
namespace ros_adapter
{
SwarmStepHook::SwarmStepHook(SwarmCoupling* coupling, Engine* engine) : coupling_(coupling), engine_(engine)
{
  for (std::size_t i = 0; i < coupling_->size(); ++i)
    if (coupling_->hasController(i))
      controlled_.push_back(i);
  engine_->setStepHook(this);
}

void SwarmStepHook::postControllerInput(std::size_t vehicle, SwarmTopic topic, ControllerInput input)
{
  engine_->post([this, vehicle, topic, input = std::move(input)](Engine& engine)
                { runControllerInput(*coupling_, engine.log(vehicle), vehicle, topic, input); },
                false, vehicle);
}

void SwarmStepHook::postDisturbance(std::size_t vehicle, SwarmTopic topic, DisturbanceInput input)
{
  engine_->post(
      [this, vehicle, topic, input = std::move(input)](Engine& engine)
      {
        if (runDisturbance(engine.vehicle(vehicle), engine.log(vehicle), topic, input).applied())
          ++applied_disturbances_;
      },
      false, vehicle);
}

void SwarmStepHook::beforeStep(std::vector<Vehicle>& vehicles)
{
  coupling_->beforeStep(vehicles);
  for (const std::size_t i : controlled_)
    for (const std::string& event : coupling_->takeEvents(i))
      engine_->log(i).info("controller: %s", event.c_str());
}

void SwarmStepHook::afterStep(std::vector<Vehicle>& vehicles)
{
  coupling_->afterStep(vehicles);
  if (coupling_->contactCount() != contacts_)
  {
    contacts_ = coupling_->contactCount();
    if (on_contacts_)
      on_contacts_(contacts_);
  }
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
