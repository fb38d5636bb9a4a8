#include "quadcopter_sim/ros/interface/simulator_services.h"

#include <string>

#include "quadcopter_sim/ros/engine/pacer.h"

namespace quadcopter_sim
{
namespace ros_layer
{
SimulatorServices::SimulatorServices(ros::NodeHandle private_nh, Engine* engine, std::size_t vehicle, bool pause)
  : engine_(engine), vehicle_(vehicle)
{
  if (pause)
  {
    pause_ = private_nh.advertiseService("pause", &SimulatorServices::onPause, this);
    unpause_ = private_nh.advertiseService("unpause", &SimulatorServices::onUnpause, this);
  }
  reset_ = private_nh.advertiseService("reset", &SimulatorServices::onReset, this);
  set_state_ = private_nh.advertiseService("set_state", &SimulatorServices::onSetState, this);
}

bool SimulatorServices::onPause(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  try
  {
    engine_->setPaused(true);
    return true;
  }
  catch (const EngineTimeout& e)
  {
    engine_->log(vehicle_).error("pause: %s", e.what());
    return false;
  }
}

bool SimulatorServices::onUnpause(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  try
  {
    engine_->setPaused(false);
    return true;
  }
  catch (const EngineTimeout& e)
  {
    engine_->log(vehicle_).error("unpause: %s", e.what());
    return false;
  }
}

bool SimulatorServices::onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  const std::size_t i = vehicle_;
  try
  {
    engine_->call<bool>(
        [i](Engine& engine)
        {
          // Simulated time keeps running: a clock that jumped back would make every tf
          // buffer downstream drop its data (docs/time.md).
          engine.vehicle(i).reset();
          if (engine.pacer())
            engine.pacer()->onReset(engine, i);
          engine.log(i).info("reset to the initial state at simulated time %.6f s", engine.vehicle(i).time());
          return true;
        },
        5.0, i);
    return true;
  }
  catch (const EngineTimeout& e)
  {
    engine_->log(i).error("reset: %s", e.what());
    return false;
  }
}

bool SimulatorServices::onSetState(SetState::Request& request, SetState::Response& response)
{
  const auto& p = request.pose.position;
  const auto& o = request.pose.orientation;
  const auto& v = request.twist.linear;
  const auto& w = request.twist.angular;
  StateRequest state;
  state.position = Eigen::Vector3d(p.x, p.y, p.z);
  state.orientation = Eigen::Quaterniond(o.w, o.x, o.y, o.z);
  state.body_velocity = Eigen::Vector3d(v.x, v.y, v.z);  // the twist in the body frame, as in odom
  state.body_rates = Eigen::Vector3d(w.x, w.y, w.z);
  const auto& r = request.rotor_speeds;
  state.rotor_speeds = Eigen::Vector4d(r[0], r[1], r[2], r[3]);
  const std::size_t i = vehicle_;
  try
  {
    const auto answer = engine_->call<std::pair<InputResult, double>>(
        [i, state](Engine& engine)
        { return std::make_pair(engine.vehicle(i).setState(state), engine.vehicle(i).time()); },
        5.0, i);
    response.success = answer.first.applied();
    if (response.success)
      response.message = "state set at simulated time " + std::to_string(answer.second) + " s";
    else
    {
      response.message = answer.first.reason;
      engine_->log(i).warn("set_state %s", response.message.c_str());
    }
  }
  catch (const EngineTimeout& e)
  {
    response.success = false;
    response.message = e.what();
  }
  return true;
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
