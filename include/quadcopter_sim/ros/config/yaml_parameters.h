// Parameter files without a master: YAML -> the XmlRpcValue tree that rosparam
// would have produced, so the same loader (loadSimulatorConfig) checks them.
#pragma once

#include <string>
#include <vector>

#include <xmlrpcpp/XmlRpcValue.h>

namespace quadcopter_sim
{
namespace ros_adapter
{
/// Reads `files` in order, later files overriding earlier ones key by key (maps
/// are merged, as `rosparam load` does). Throws std::runtime_error naming the file
/// and the line of a YAML syntax error.
XmlRpc::XmlRpcValue loadYamlFiles(const std::vector<std::string>& files);

/// Parses one YAML document given as text (for tests).
XmlRpc::XmlRpcValue parseYaml(const std::string& text);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
