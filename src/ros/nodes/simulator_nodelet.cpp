// The simulator as a nodelet: the same SimulatorNode class as quadcopter_sim_node.
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "quadcopter_sim/ros/nodes/simulator_node.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class SimulatorNodelet : public nodelet::Nodelet
{
 private:
  void onInit() override
  {
    try
    {
      // Callbacks on the manager's threads (multi-threaded handles; the class locks),
      // physics on the node's own thread.
      node_ = std::make_unique<SimulatorNode>(getMTNodeHandle(), getMTPrivateNodeHandle());
    }
    catch (const ParameterError& e)
    {
      NODELET_FATAL("quadcopter_sim: %s", e.what());
      throw;
    }
    node_->start();
  }

  std::unique_ptr<SimulatorNode> node_;
};
}  // namespace ros_adapter
}  // namespace quadcopter_sim

PLUGINLIB_EXPORT_CLASS(quadcopter_sim::ros_adapter::SimulatorNodelet, nodelet::Nodelet)
