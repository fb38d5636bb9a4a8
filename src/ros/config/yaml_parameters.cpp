#include "quadcopter_sim/ros/config/yaml_parameters.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using XmlRpc::XmlRpcValue;

/// A YAML scalar as rosparam types it: bool, int, double (including .nan, .inf),
/// otherwise string.
XmlRpcValue scalar(const YAML::Node& node)
{
  const std::string& text = node.Scalar();
  if (node.Tag() == "!" || node.Tag() == "tag:yaml.org,2002:str")
    return XmlRpcValue(text);  // quoted: always a string
  bool b = false;
  if (YAML::convert<bool>::decode(node, b) && text != "y" && text != "n" && text != "Y" && text != "N")
    return XmlRpcValue(b);
  try
  {
    std::size_t used = 0;
    const long long i = std::stoll(text, &used, 10);
    if (used == text.size() && i >= std::numeric_limits<int>::min() && i <= std::numeric_limits<int>::max())
      return XmlRpcValue(static_cast<int>(i));
  }
  catch (const std::exception&)
  {
  }
  double d = 0.0;
  if (YAML::convert<double>::decode(node, d))
    return XmlRpcValue(d);
  return XmlRpcValue(text);
}

XmlRpcValue convert(const YAML::Node& node)
{
  switch (node.Type())
  {
    case YAML::NodeType::Map:
    {
      XmlRpcValue map;
      map.begin();  // make it a (possibly empty) struct
      for (const auto& item : node)
        map[item.first.as<std::string>()] = convert(item.second);
      return map;
    }
    case YAML::NodeType::Sequence:
    {
      XmlRpcValue list;
      list.setSize(static_cast<int>(node.size()));
      for (std::size_t i = 0; i < node.size(); ++i)
        list[static_cast<int>(i)] = convert(node[i]);
      return list;
    }
    case YAML::NodeType::Scalar:
      return scalar(node);
    default:
      return XmlRpcValue();
  }
}

void merge(XmlRpcValue* into, const XmlRpcValue& from)
{
  if (from.getType() != XmlRpcValue::TypeStruct || into->getType() != XmlRpcValue::TypeStruct)
  {
    *into = from;
    return;
  }
  for (auto it = from.begin(); it != from.end(); ++it)
  {
    if (into->hasMember(it->first))
      merge(&(*into)[it->first], it->second);
    else
      (*into)[it->first] = it->second;
  }
}
}  // namespace

XmlRpc::XmlRpcValue parseYaml(const std::string& text)
{
  XmlRpcValue tree = convert(YAML::Load(text));
  if (tree.getType() != XmlRpcValue::TypeStruct)
    throw std::runtime_error("the YAML document is not a map of parameters");
  return tree;
}

XmlRpc::XmlRpcValue loadYamlFiles(const std::vector<std::string>& files)
{
  XmlRpcValue tree;
  tree.begin();
  for (const std::string& file : files)
  {
    YAML::Node node;
    try
    {
      node = YAML::LoadFile(file);
    }
    catch (const YAML::Exception& e)
    {
      throw std::runtime_error(file + ": " + e.what());
    }
    if (node.IsNull())
      continue;  // an empty file sets nothing
    if (!node.IsMap())
      throw std::runtime_error(file + ": not a map of parameters");
    merge(&tree, convert(node));
  }
  return tree;
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
