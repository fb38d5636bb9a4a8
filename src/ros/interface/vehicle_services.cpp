#include "quadcopter_sim/ros/interface/vehicle_services.h"

#include <string>
#include <utility>

#include <std_srvs/Empty.h>

#include "quadcopter_sim/ros/engine/pacer.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using EmptyRequest = std_srvs::Empty::Request;
using EmptyResponse = std_srvs::Empty::Response;

/// The service's request as the Vehicle takes it; the twist is in the body frame, as in
/// odom.
StateRequest stateRequest(const SetState::Request& request)
{
  const auto& p = request.pose.position;
  const auto& o = request.pose.orientation;
  const auto& v = request.twist.linear;
  const auto& w = request.twist.angular;
  const auto& r = request.rotor_speeds;
  StateRequest state;
  state.position = Eigen::Vector3d(p.x, p.y, p.z);
  state.orientation = Eigen::Quaterniond(o.w, o.x, o.y, o.z);
  state.body_velocity = Eigen::Vector3d(v.x, v.y, v.z);
  state.body_rates = Eigen::Vector3d(w.x, w.y, w.z);
  state.rotor_speeds = Eigen::Vector4d(r[0], r[1], r[2], r[3]);
  return state;
}
}  // namespace

VehicleServices::VehicleServices(Engine* engine, ResetHook on_reset, double timeout)
  : engine_(engine), on_reset_(std::move(on_reset)), timeout_(timeout), engine_log_(engine->log(0))
{
}

void VehicleServices::advertise(ros::NodeHandle nh, std::size_t vehicle, PauseScope pause)
{
  const bool engine_wide = pause == PauseScope::kEngine;
  servers_.push_back(nh.advertiseService<EmptyRequest, EmptyResponse>(
      "pause", [this, vehicle, engine_wide](EmptyRequest&, EmptyResponse&)
      { return engine_wide ? this->pause(true) : pauseVehicle(vehicle, true); }));
  servers_.push_back(nh.advertiseService<EmptyRequest, EmptyResponse>(
      "unpause", [this, vehicle, engine_wide](EmptyRequest&, EmptyResponse&)
      { return engine_wide ? this->pause(false) : pauseVehicle(vehicle, false); }));
  servers_.push_back(nh.advertiseService<EmptyRequest, EmptyResponse>(
      "reset", [this, vehicle](EmptyRequest&, EmptyResponse&) { return reset(vehicle); }));
  servers_.push_back(nh.advertiseService<SetState::Request, SetState::Response>(
      "set_state",
      [this, vehicle](SetState::Request& request, SetState::Response& response)
      {
        setState(vehicle, request, response);
        return true;
      }));
  servers_.push_back(nh.advertiseService<InjectFault::Request, InjectFault::Response>(
      "inject_fault",
      [this, vehicle](InjectFault::Request& request, InjectFault::Response& response)
      {
        injectFault(vehicle, request, response);
        return true;
      }));
  servers_.push_back(nh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "clear_faults",
      [this, vehicle](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response)
      {
        clearFaults(vehicle, response);
        return true;
      }));
}

void VehicleServices::advertiseEngine(ros::NodeHandle nh, const NamedLog& log)
{
  engine_log_ = log;
  servers_.push_back(nh.advertiseService<EmptyRequest, EmptyResponse>(
      "pause", [this](EmptyRequest&, EmptyResponse&) { return pause(true); }));
  servers_.push_back(nh.advertiseService<EmptyRequest, EmptyResponse>(
      "unpause", [this](EmptyRequest&, EmptyResponse&) { return pause(false); }));
  servers_.push_back(
      nh.advertiseService<EmptyRequest, EmptyResponse>("reset", [this](EmptyRequest&, EmptyResponse&) { return resetAll(); }));
}

void VehicleServices::setState(std::size_t vehicle, const SetState::Request& request,
                               SetState::Response& response) const
{
  const StateRequest state = stateRequest(request);
  try
  {
    const auto answer = engine_->call<std::pair<InputResult, double>>(
        [vehicle, state](Engine& engine)
        { return std::make_pair(engine.vehicle(vehicle).setState(state), engine.vehicle(vehicle).time()); },
        timeout_, vehicle);
    response.success = answer.first.applied();
    if (response.success)
      response.message = "state set at simulated time " + std::to_string(answer.second) + " s";
    else
    {
      response.message = answer.first.reason;
      engine_->log(vehicle).warn("set_state %s", response.message.c_str());
    }
  }
  catch (const EngineTimeout& e)
  {
    response.success = false;
    response.message = e.what();
  }
}

void VehicleServices::injectFault(std::size_t vehicle, const InjectFault::Request& request,
                                  InjectFault::Response& response) const
{
  // The one rule, on this thread: the limits are the vehicle's, fixed at its
  // construction (Vehicle::checkFault() reads nothing else).
  Fault fault;
  const InputResult made = makeFault(request.target, request.type, request.value, request.duration,
                                     engine_->vehicle(vehicle).faultLimits(), &fault);
  if (!made.applied())
  {
    response.accepted = false;
    response.message = made.reason;
    engine_->log(vehicle).warn("inject_fault %s", response.message.c_str());
    return;
  }
  try
  {
    const auto answer = engine_->call<std::pair<InputResult, double>>(
        [vehicle, fault](Engine& engine)
        {
          Vehicle& v = engine.vehicle(vehicle);
          return std::make_pair(v.injectFault(fault), v.time());
        },
        timeout_, vehicle);
    response.accepted = answer.first.applied();
    response.message = response.accepted ?
                           describe(fault) + " from simulated time " + std::to_string(answer.second) + " s" :
                           answer.first.reason;
  }
  catch (const EngineTimeout& e)
  {
    response.accepted = false;
    response.message = e.what();
  }
}

void VehicleServices::clearFaults(std::size_t vehicle, std_srvs::Trigger::Response& response) const
{
  try
  {
    const auto answer = engine_->call<std::pair<std::size_t, double>>(
        [vehicle](Engine& engine)
        {
          Vehicle& v = engine.vehicle(vehicle);
          const std::size_t active = v.activeFaults().size();
          v.clearFaults();
          return std::make_pair(active, v.time());
        },
        timeout_, vehicle);
    response.success = true;
    response.message = std::to_string(answer.first) + " faults cleared at simulated time " +
                       std::to_string(answer.second) + " s";
  }
  catch (const EngineTimeout& e)
  {
    response.success = false;
    response.message = e.what();
  }
}

void VehicleServices::resetNow(Engine& engine, std::size_t vehicle) const
{
  // Simulated time keeps running: a clock that jumped back would make every tf buffer
  // downstream drop its data (docs/time.md).
  engine.vehicle(vehicle).reset();
  if (on_reset_)
    on_reset_(engine, vehicle);
  if (engine.pacer())
    engine.pacer()->onReset(engine, vehicle);
}

bool VehicleServices::reset(std::size_t vehicle) const
{
  try
  {
    engine_->call<bool>(
        [this, vehicle](Engine& engine)
        {
          resetNow(engine, vehicle);
          engine.log(vehicle).info("reset to the initial state at simulated time %.6f s",
                                   engine.vehicle(vehicle).time());
          return true;
        },
        timeout_, vehicle);
    return true;
  }
  catch (const EngineTimeout& e)
  {
    engine_->log(vehicle).error("reset: %s", e.what());
    return false;
  }
}

bool VehicleServices::resetAll() const
{
  try
  {
    engine_->call<bool>(
        [this](Engine& engine)
        {
          for (std::size_t i = 0; i < engine.size(); ++i)
            resetNow(engine, i);
          engine_log_.info("every vehicle reset to its initial state at simulated time %.6f s", engine.time());
          return true;
        },
        timeout_);
    return true;
  }
  catch (const EngineTimeout& e)
  {
    engine_log_.error("reset: %s", e.what());
    return false;
  }
}

bool VehicleServices::pause(bool paused) const
{
  try
  {
    engine_->setPaused(paused, timeout_);
    return true;
  }
  catch (const EngineTimeout& e)
  {
    engine_log_.error("%s: %s", paused ? "pause" : "unpause", e.what());
    return false;
  }
}

bool VehicleServices::pauseVehicle(std::size_t vehicle, bool paused) const
{
  try
  {
    engine_->setVehiclePaused(vehicle, paused, timeout_);
    return true;
  }
  catch (const EngineTimeout& e)
  {
    engine_->log(vehicle).error("%s: %s", paused ? "pause" : "unpause", e.what());
    return false;
  }
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
