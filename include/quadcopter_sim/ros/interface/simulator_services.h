// The services of one vehicle of the engine: ~pause, ~unpause (the whole engine),
// ~reset and ~set_state (the vehicle). Each request runs on the physics thread at the
// step due at its arrival (the engine's input queue), and the response says what
// the vehicle made of it.
#pragma once

#include <cstddef>

#include <ros/ros.h>
#include <std_srvs/Empty.h>

#include "quadcopter_sim/SetState.h"
#include "quadcopter_sim/ros/engine/engine.h"

namespace quadcopter_sim
{
namespace ros_layer
{
class SimulatorServices
{
 public:
  /// Advertises the services on `private_nh` for vehicle `vehicle` of `engine`;
  /// `pause` also advertises ~pause and ~unpause.
  SimulatorServices(ros::NodeHandle private_nh, Engine* engine, std::size_t vehicle, bool pause = true);

 private:
  bool onPause(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  bool onUnpause(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  bool onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  bool onSetState(SetState::Request& request, SetState::Response& response);

  Engine* engine_;
  std::size_t vehicle_;
  ros::ServiceServer pause_, unpause_, reset_, set_state_;
};

}  // namespace ros_layer
}  // namespace quadcopter_sim
