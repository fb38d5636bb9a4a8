// The swarm as a nodelet: the same SwarmNode class as quadcopter_sim_swarm.
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "quadcopter_sim/ros/nodes/swarm_node.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class SwarmNodelet : public nodelet::Nodelet
{
 private:
  void onInit() override
  {
    try
    {
      // Callbacks on the manager's threads (they only queue, under the class's lock),
      // physics on the node's own thread.
      node_ = std::make_unique<SwarmNode>(getMTNodeHandle(), getMTPrivateNodeHandle());
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("quadcopter_sim swarm: %s", e.what());
      throw;
    }
    node_->start();
  }

  std::unique_ptr<SwarmNode> node_;
};
}  // namespace ros_adapter
}  // namespace quadcopter_sim

PLUGINLIB_EXPORT_CLASS(quadcopter_sim::ros_adapter::SwarmNodelet, nodelet::Nodelet)
