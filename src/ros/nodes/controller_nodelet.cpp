// The reference controller as a nodelet: the same ControllerNode class as
// quadcopter_sim_controller.
#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "quadcopter_sim/ros/nodes/controller_node.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class ControllerNodelet : public nodelet::Nodelet
{
 private:
  void onInit() override
  {
    try
    {
      // Single-threaded handles: the controller's callbacks are not reentrant.
      node_ = std::make_unique<ControllerNode>(getNodeHandle(), getPrivateNodeHandle());
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("quadcopter_sim controller: %s", e.what());
      throw;
    }
  }

  std::unique_ptr<ControllerNode> node_;
};
}  // namespace ros_adapter
}  // namespace quadcopter_sim

PLUGINLIB_EXPORT_CLASS(quadcopter_sim::ros_adapter::ControllerNodelet, nodelet::Nodelet)
