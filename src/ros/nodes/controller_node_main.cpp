// quadcopter_sim_controller: the reference controller as a ROS node.
#include <ros/ros.h>

#include "quadcopter_sim/ros/nodes/controller_node.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "controller");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try
  {
    quadcopter_sim::ros_adapter::ControllerNode node(nh, private_nh);
    ros::spin();
  }
  catch (const std::exception& e)  // ParameterError when the configuration is invalid
  {
    ROS_FATAL("quadcopter_sim controller: %s", e.what());
    return 2;
  }
  return 0;
}
