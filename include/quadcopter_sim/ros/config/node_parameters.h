// What every node does with its parameters at start, in one place: read the tree of its
// private namespace, hand it to its loader (loadSimulatorConfig, loadSwarmConfig,
// loadControllerConfig, ...), throw the one ParameterError naming every bad key, and warn
// of every key that nobody reads (a typo?).
#pragma once

#include <string>
#include <vector>

#include <ros/node_handle.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include "quadcopter_sim/ros/config/parameter_table.h"
#include "quadcopter_sim/ros/interface/named_log.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// The parameter tree of the namespace `ns` (resolved), or an empty tree when nothing
/// is set there: every key then takes its default.
XmlRpc::XmlRpcValue parameterTree(const std::string& ns);

/// Logs "<prefix>ignoring unknown parameter <key> (a typo?)" for each of `keys` on `log`.
void warnUnknownParameters(const std::vector<std::string>& keys, const NamedLog& log, const std::string& prefix);

/// A node's configuration from the parameter tree of `private_nh`'s namespace: `load(tree,
/// ns, &config)` returns every problem, and any problem throws ParameterError naming them
/// all; otherwise every key of `unknown(tree, ns)` is warned of on `log` (lines starting
/// with `prefix`).
template <class Config, class Load, class Unknown>
Config loadOrThrow(const ros::NodeHandle& private_nh, Load load, Unknown unknown, const NamedLog& log,
                   const std::string& prefix = std::string())
{
  const std::string& ns = private_nh.getNamespace();
  const XmlRpc::XmlRpcValue tree = parameterTree(ns);
  Config config;
  throwIfProblems(load(tree, ns, &config));
  warnUnknownParameters(unknown(tree, ns), log, prefix);
  return config;
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
