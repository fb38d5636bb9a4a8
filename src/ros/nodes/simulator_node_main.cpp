// quadcopter_sim_node: the simulator as a ROS node.
#include <ros/ros.h>

#include "quadcopter_sim/ros/nodes/simulator_node.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "quadcopter_sim");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try
  {
    quadcopter_sim::ros_adapter::SimulatorNode node(nh, private_nh);
    ros::AsyncSpinner spinner(1);  // callbacks on their own thread; physics on the node's thread
    spinner.start();
    node.start();
    ros::waitForShutdown();
    node.stop();
  }
  catch (const quadcopter_sim::ros_adapter::ParameterError& e)
  {
    ROS_FATAL("quadcopter_sim: %s", e.what());
    return 2;
  }
  return 0;
}
