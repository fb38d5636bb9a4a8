#include "quadcopter_sim/ros/config/node_parameters.h"

#include <ros/param.h>

namespace quadcopter_sim
{
namespace ros_adapter
{
XmlRpc::XmlRpcValue parameterTree(const std::string& ns)
{
  XmlRpc::XmlRpcValue tree;
  if (!ros::param::get(ns, tree))
    tree = XmlRpc::XmlRpcValue();  // nothing set: every key takes its default
  return tree;
}

void warnUnknownParameters(const std::vector<std::string>& keys, const NamedLog& log, const std::string& prefix)
{
  for (const std::string& key : keys)
    log.warn("%signoring unknown parameter %s (a typo?)", prefix.c_str(), key.c_str());
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
