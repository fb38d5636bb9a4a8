// quadcopter_sim_swarm: N simulated quadcopters in one process (SwarmNode).
#include <ros/ros.h>

#include "quadcopter_sim/ros/nodes/swarm_node.h"

int main(int argc, char** argv)
{
  ros::init(argc, argv, "quadcopter_sim_swarm");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  try
  {
    quadcopter_sim::ros_adapter::SwarmNode node(nh, private_nh);
    ros::AsyncSpinner spinner(1);  // callbacks only queue inputs; physics on the node's thread
    spinner.start();
    node.start();
    ros::waitForShutdown();
    node.stop();
  }
  catch (const quadcopter_sim::ros_adapter::ParameterError& e)
  {
    ROS_FATAL("quadcopter_sim swarm: %s", e.what());
    return 2;
  }
  catch (const std::invalid_argument& e)
  {
    ROS_FATAL("quadcopter_sim swarm: %s", e.what());
    return 2;
  }
  return 0;
}
