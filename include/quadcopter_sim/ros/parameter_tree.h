// Reading a parameter tree (the XmlRpcValue of a namespace, as ros::NodeHandle::
// getParam("") returns it): shared by the simulator's and the controller's loaders.
#pragma once

#include <string>

#include <xmlrpcpp/XmlRpcValue.h>

namespace quadcopter_sim
{
namespace ros_layer
{
/// The value at `key` ("a/b" walks into maps), or nullptr when it is absent or a
/// step of the path is not a map.
inline const XmlRpc::XmlRpcValue* findParameter(const XmlRpc::XmlRpcValue& tree, const std::string& key)
{
  const XmlRpc::XmlRpcValue* node = &tree;
  std::string::size_type start = 0;
  while (true)
  {
    const std::string::size_type slash = key.find('/', start);
    const std::string part = key.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (node->getType() != XmlRpc::XmlRpcValue::TypeStruct || !node->hasMember(part))
      return nullptr;
    node = &(*node)[part];
    if (slash == std::string::npos)
      return node;
    start = slash + 1;
  }
}

/// A number of the tree (integers accepted, as YAML writes 1 for 1.0); false for any
/// other type.
inline bool parameterToNumber(const XmlRpc::XmlRpcValue& value, double* out)
{
  XmlRpc::XmlRpcValue copy(value);  // the typed conversions are not const
  if (copy.getType() == XmlRpc::XmlRpcValue::TypeInt)
    *out = static_cast<int>(copy);
  else if (copy.getType() == XmlRpc::XmlRpcValue::TypeDouble)
    *out = static_cast<double>(copy);
  else
    return false;
  return true;
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
