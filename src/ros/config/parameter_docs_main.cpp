// quadcopter_sim_parameter_docs: writes the parameter tables of docs/parameters.md from the
// parameter tables of the code (between the markers "<!-- simulator parameters
// begin -->" ... "end -->" and the same for the controller), so the documented
// defaults are the ones the nodes use. test_parameter_table checks the file.
//   quadcopter_sim_parameter_docs docs/parameters.md  rewrites the file
//   quadcopter_sim_parameter_docs --print simulator   prints one table (simulator,
//                                                     controller or swarm)
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "quadcopter_sim/ros/config/parameter_table.h"

namespace
{
using quadcopter_sim::ros_adapter::controllerParameterTable;
using quadcopter_sim::ros_adapter::ParameterTable;
using quadcopter_sim::ros_adapter::simulatorParameterTable;
using quadcopter_sim::ros_adapter::swarmParameterTable;

bool replaceBetween(std::string* text, const std::string& name, const std::string& content)
{
  const std::string begin = "<!-- " + name + " begin -->\n";
  const std::string end = "<!-- " + name + " end -->";
  const auto a = text->find(begin);
  const auto b = text->find(end);
  if (a == std::string::npos || b == std::string::npos || b < a)
  {
    std::cerr << "markers \"" << name << "\" not found\n";
    return false;
  }
  text->replace(a + begin.size(), b - a - begin.size(), content);
  return true;
}
}  // namespace

int main(int argc, char** argv)
{
  if (argc == 3 && std::string(argv[1]) == "--print")
  {
    const std::string which = argv[2];
    const ParameterTable* table = which == "simulator"    ? &simulatorParameterTable()
                                  : which == "controller" ? &controllerParameterTable()
                                  : which == "swarm"      ? &swarmParameterTable()
                                                          : nullptr;
    if (table == nullptr)
    {
      std::cerr << "--print simulator|controller|swarm\n";
      return 1;
    }
    std::cout << table->markdown();
    return 0;
  }
  if (argc != 2)
  {
    std::cerr << "usage: " << argv[0] << " docs/parameters.md | --print simulator|controller|swarm\n";
    return 1;
  }
  std::ifstream in(argv[1]);
  if (!in)
  {
    std::cerr << "cannot read " << argv[1] << "\n";
    return 1;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  if (!replaceBetween(&text, "simulator parameters", simulatorParameterTable().markdown()) ||
      !replaceBetween(&text, "controller parameters", controllerParameterTable().markdown()))
    return 1;
  std::ofstream out(argv[1]);
  out << text;
  return out ? 0 : 1;
}
