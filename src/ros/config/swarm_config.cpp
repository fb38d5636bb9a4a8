#include "quadcopter_sim/ros/config/swarm_config.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

#include "quadcopter_sim/ros/config/controller_config.h"
#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/config/parameter_table.h"

namespace quadcopter_sim
{
namespace ros_layer
{
namespace
{
using XmlRpc::XmlRpcValue;

/// Keys of the swarm itself; everything else at the top is shared by the vehicles.
/// `controller` is a vehicle key (it can be overridden per vehicle).
const std::set<std::string>& swarmKeys()
{
  static const std::set<std::string> keys = { "vehicles", "grid", "overrides", "contacts", "select", "record" };
  return keys;
}

const std::set<std::string>& swarmSubKeys()
{
  static const std::set<std::string> keys = {
    "grid/count",      "grid/spacing",      "grid/columns", "grid/origin",  "grid/name_prefix",   "contacts/enabled",
    "contacts/radius", "contacts/response", "select/first", "select/count", "select/name_prefix",
    "record/path",     "record/topics",
  };
  return keys;
}

/// A ROS graph name of one level: a letter, then letters, digits or underscores.
bool validName(const std::string& name)
{
  if (name.empty() || !std::isalpha(static_cast<unsigned char>(name[0])))
    return false;
  for (const char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_')
      return false;
  return true;
}

/// The optional keys of the swarm, with problems named by their resolved keys.
class Reader
{
 public:
  Reader(const XmlRpcValue& tree, const std::string& ns, std::vector<ConfigProblem>* problems)
    : tree_(tree), ns_(ns), problems_(problems)
  {
  }
  void problem(const std::string& key, const std::string& reason) { problems_->push_back({ ns_ + key, reason }); }
  const XmlRpcValue* find(const std::string& key) const { return findParameter(tree_, key); }

  bool number(const std::string& key, const char* unit, double* out)
  {
    const XmlRpcValue* value = find(key);
    if (value == nullptr)
      return false;
    if (!parameterToNumber(*value, out) || !std::isfinite(*out))
    {
      problem(key, std::string("must be a finite number [") + unit + "]");
      return false;
    }
    return true;
  }
  bool integer(const std::string& key, int* out)
  {
    const XmlRpcValue* value = find(key);
    if (value == nullptr)
      return false;
    if (value->getType() != XmlRpcValue::TypeInt)
    {
      problem(key, "must be an integer");
      return false;
    }
    *out = static_cast<int>(XmlRpcValue(*value));
    return true;
  }
  bool boolean(const std::string& key, bool* out)
  {
    const XmlRpcValue* value = find(key);
    if (value == nullptr)
      return false;
    if (value->getType() != XmlRpcValue::TypeBoolean)
    {
      problem(key, "must be true or false");
      return false;
    }
    *out = static_cast<bool>(XmlRpcValue(*value));
    return true;
  }
  bool text(const std::string& key, std::string* out)
  {
    const XmlRpcValue* value = find(key);
    if (value == nullptr)
      return false;
    if (value->getType() != XmlRpcValue::TypeString)
    {
      problem(key, "must be a string");
      return false;
    }
    *out = static_cast<std::string>(XmlRpcValue(*value));
    return true;
  }
  bool vector3(const std::string& key, const char* unit, Eigen::Vector3d* out)
  {
    const XmlRpcValue* value = find(key);
    if (value == nullptr)
      return false;
    bool ok = value->getType() == XmlRpcValue::TypeArray && value->size() == 3;
    Eigen::Vector3d v;
    for (int i = 0; ok && i < 3; ++i)
      ok = parameterToNumber((*value)[i], &v[i]) && std::isfinite(v[i]);
    if (!ok)
    {
      problem(key, std::string("must be a list of 3 finite numbers [") + unit + "]");
      return false;
    }
    *out = v;
    return true;
  }

 private:
  const XmlRpcValue& tree_;
  std::string ns_;
  std::vector<ConfigProblem>* problems_;
};

/// A copy of the map `tree` without the given top-level keys.
XmlRpcValue without(const XmlRpcValue& tree, const std::set<std::string>& keys)
{
  XmlRpcValue result;
  if (tree.getType() != XmlRpcValue::TypeStruct)
    return result;
  for (auto it = tree.begin(); it != tree.end(); ++it)
    if (keys.count(it->first) == 0)
      result[it->first] = it->second;
  return result;
}

XmlRpcValue vector3Value(const Eigen::Vector3d& v)
{
  XmlRpcValue list;
  list.setSize(3);
  for (int i = 0; i < 3; ++i)
    list[i] = v[i];
  return list;
}

/// Keys of time and of the shared outputs: one value for the whole swarm (one loop,
/// one clock, one MarkerArray), so not per vehicle.
const std::set<std::string>& swarmWideKeys()
{
  static const std::set<std::string> keys = {
    "physics_rate", "publish_clock", "clock_rate",      "clock_wall_rate", "real_time_factor",
    "lossless_real_time_factor", "start_paused", "lockstep", "lockstep_period", "markers", "output_queue_size",
    "record"  // the own recording: one bag for the whole swarm
  };
  return keys;
}

/// The controller's sub-tree as the controller's loader expects it (its own keys only).
const std::set<std::string>& swarmControllerKeys()
{
  static const std::set<std::string> keys = { "enabled", "rate" };
  return keys;
}

/// The simulator and controller configuration of one vehicle tree; problems as the
/// loaders report them (resolved in `ns`).
std::vector<ConfigProblem> loadVehicle(const XmlRpcValue& tree, const std::string& ns, SwarmVehicleConfig* vehicle)
{
  std::vector<ConfigProblem> problems = loadSimulatorConfig(tree, ns, &vehicle->simulator);
  const XmlRpcValue* controller = findParameter(tree, "controller");
  if (controller == nullptr)
    return problems;
  Reader read(tree, ns, &problems);
  if (controller->getType() != XmlRpcValue::TypeStruct)
  {
    read.problem("controller", "must be a map (enabled, rate and the keys of config/controller.yaml)");
    return problems;
  }
  read.boolean("controller/enabled", &vehicle->controller_enabled);
  if (!vehicle->controller_enabled)
    return problems;
  const bool have_physics = problems.empty();
  vehicle->controller_rate = vehicle->simulator.odom_rate;
  if (read.number("controller/rate", "Hz", &vehicle->controller_rate) && !(vehicle->controller_rate > 0.0))
    read.problem("controller/rate",
                 "must be a positive rate [Hz] (got " + formatNumber(vehicle->controller_rate) + ")");
  else if (have_physics)
  {
    // A whole number of physics steps per control step, like an external controller
    // answering every odometry message.
    const double ratio = vehicle->simulator.physics_rate / vehicle->controller_rate;
    const double steps = std::round(ratio);
    if (steps < 1.0 || std::abs(ratio - steps) > 1e-9 * ratio)
      read.problem("controller/rate", "must divide physics_rate = " + formatNumber(vehicle->simulator.physics_rate) +
                                          " Hz into a whole number of steps (got " +
                                          formatNumber(vehicle->controller_rate) + " Hz)");
    else
      vehicle->controller_period_steps = static_cast<int>(steps);
  }
  ControllerConfig controller_config;
  const std::vector<ConfigProblem> controller_problems = loadControllerConfig(
      without(*controller, swarmControllerKeys()), withSlash(ns) + "controller", tree, ns, &controller_config);
  problems.insert(problems.end(), controller_problems.begin(), controller_problems.end());
  if (controller_problems.empty())
  {
    vehicle->gains = controller_config.gains;
    vehicle->flight = controller_config.flight;
    vehicle->cmd_vel_frame = controller_config.cmd_vel_frame;
  }
  return problems;
}

bool sameProblem(const ConfigProblem& a, const ConfigProblem& b)
{
  return a.key == b.key && a.reason == b.reason;
}

}  // namespace

XmlRpcValue overlayParameters(const XmlRpcValue& base, const XmlRpcValue& top)
{
  if (base.getType() != XmlRpcValue::TypeStruct || top.getType() != XmlRpcValue::TypeStruct)
    return top;
  XmlRpcValue result(base);
  for (auto it = top.begin(); it != top.end(); ++it)
  {
    if (result.hasMember(it->first))
      result[it->first] = overlayParameters(result[it->first], it->second);
    else
      result[it->first] = it->second;
  }
  return result;
}

std::vector<ConfigProblem> loadSwarmConfig(const XmlRpcValue& tree, const std::string& ns_in, SwarmConfig* config)
{
  const std::string ns = withSlash(ns_in);
  std::vector<ConfigProblem> problems;
  Reader read(tree, ns, &problems);
  SwarmConfig c;

  // The names, from the list or from the grid shorthand.
  std::vector<std::string> names;
  const XmlRpcValue* list = read.find("vehicles");
  int count = 0;
  const bool have_count = read.integer("grid/count", &count);
  if (list != nullptr && read.find("grid/count") != nullptr)
    read.problem("grid/count", "give either vehicles (a list of names) or grid/count, not both");
  else if (list != nullptr)
  {
    bool ok = list->getType() == XmlRpcValue::TypeArray && list->size() > 0;
    for (int i = 0; ok && i < list->size(); ++i)
      ok = (*list)[i].getType() == XmlRpcValue::TypeString;
    if (!ok)
      read.problem("vehicles", "must be a non-empty list of vehicle names (strings)");
    else
    {
      std::set<std::string> seen;
      for (int i = 0; i < list->size(); ++i)
      {
        const std::string name = static_cast<std::string>(XmlRpcValue((*list)[i]));
        if (!validName(name))
          read.problem("vehicles", "\"" + name + "\" is not a valid name (a letter, then letters, digits or _)");
        else if (!seen.insert(name).second)
          read.problem("vehicles", "\"" + name + "\" is listed twice");
        names.push_back(name);
      }
    }
  }
  else if (have_count)
  {
    std::string prefix = "uav";
    read.text("grid/name_prefix", &prefix);
    if (count < 1 || count > 100000)
      read.problem("grid/count", "must be in [1, 100000] (got " + std::to_string(count) + ")");
    else if (!validName(prefix))
      read.problem("grid/name_prefix", "\"" + prefix + "\" is not a valid name (a letter, then letters, digits or _)");
    else
      for (int i = 0; i < count; ++i)
        names.push_back(prefix + std::to_string(i));
  }
  else if (read.find("grid/count") == nullptr)
    read.problem("vehicles", "is missing (a list of vehicle names, or grid/count; see config/swarm.yaml)");

  // The grid places the vehicles of grid/count; a list's vehicles start at their
  // initial_position (shared, or each one's override).
  const bool on_grid = have_count;
  double spacing = 2.0;
  int columns = 0;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  if (read.number("grid/spacing", "m", &spacing) && !(spacing > 0.0))
    read.problem("grid/spacing", "must be > 0 [m] (got " + formatNumber(spacing) + ")");
  if (read.integer("grid/columns", &columns) && columns < 0)
    read.problem("grid/columns", "must be >= 0 (0: a square grid)");
  read.vector3("grid/origin", "m", &origin);
  if (columns <= 0)
    columns = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(names.size())) - 1e-9)));

  // Overrides: a map per listed vehicle.
  const XmlRpcValue* overrides = read.find("overrides");
  if (overrides != nullptr)
  {
    if (overrides->getType() != XmlRpcValue::TypeStruct)
      read.problem("overrides", "must be a map from vehicle names to maps of vehicle keys");
    else
    {
      const std::set<std::string> known(names.begin(), names.end());
      for (auto it = overrides->begin(); it != overrides->end(); ++it)
      {
        if (known.count(it->first) == 0)
          read.problem("overrides/" + it->first, "there is no vehicle called \"" + it->first + "\"");
        else if (it->second.getType() != XmlRpcValue::TypeStruct)
          read.problem("overrides/" + it->first, "must be a map of vehicle keys (those of config/default.yaml)");
        else
          for (auto key = it->second.begin(); key != it->second.end(); ++key)
            if (swarmWideKeys().count(key->first) != 0)
              read.problem("overrides/" + it->first + "/" + key->first,
                           "vehicle " + it->first +
                               ": a key of the whole swarm (one loop, one clock); set it once, "
                               "not per vehicle");
      }
    }
  }

  // Contacts.
  c.contacts = SwarmContactOptions();
  read.boolean("contacts/enabled", &c.contacts.enabled);
  if (read.number("contacts/radius", "m", &c.contacts.radius) && !(c.contacts.radius > 0.0))
    read.problem("contacts/radius", "must be > 0 [m] (got " + formatNumber(c.contacts.radius) + ")");
  std::string response;
  if (read.text("contacts/response", &response) && !parseContactResponse(response, &c.contacts.response))
    read.problem("contacts/response", "must be none, crash or push (got \"" + response + "\")");

  // The vehicles this process owns.
  int first = 0;
  int select_count = -1;
  std::string select_prefix;
  if (read.integer("select/first", &first) && first < 0)
    read.problem("select/first", "must be >= 0");
  if (read.integer("select/count", &select_count) && select_count < 1)
    read.problem("select/count", "must be >= 1 (leave it out for all vehicles from select/first)");
  read.text("select/name_prefix", &select_prefix);

  // Every key shared by the vehicles, once: its problems are reported once, not per vehicle.
  XmlRpcValue shared = without(tree, swarmKeys());
  if (on_grid)  // the grid places every vehicle (an override still wins)
    shared["initial_position"] = vector3Value(origin);
  {
    SwarmVehicleConfig scratch;
    const std::vector<ConfigProblem> shared_problems = loadVehicle(shared, ns, &scratch);
    problems.insert(problems.end(), shared_problems.begin(), shared_problems.end());
  }
  const std::vector<ConfigProblem> shared_problems(problems);

  c.fleet_size = names.size();
  for (std::size_t i = 0; i < names.size(); ++i)
  {
    const std::string& name = names[i];
    const bool selected = static_cast<int>(i) >= first &&
                          (select_count < 0 || static_cast<int>(i) < first + select_count) &&
                          name.compare(0, select_prefix.size(), select_prefix) == 0;
    XmlRpcValue vehicle_tree = shared;
    if (on_grid)
    {
      const int column = static_cast<int>(i) % columns;
      const int row = static_cast<int>(i) / columns;
      vehicle_tree["initial_position"] = vector3Value(origin + spacing * Eigen::Vector3d(column, row, 0.0));
    }
    const XmlRpcValue* own = nullptr;
    if (overrides != nullptr && overrides->getType() == XmlRpcValue::TypeStruct && overrides->hasMember(name) &&
        (*overrides)[name].getType() == XmlRpcValue::TypeStruct)
    {
      own = &(*overrides)[name];
      vehicle_tree = overlayParameters(vehicle_tree, *own);
    }
    // Every vehicle is checked, also those another process owns: the fleet's
    // configuration is one, and a bad value is found wherever it is started.
    SwarmVehicleConfig vehicle;
    vehicle.name = name;
    vehicle.index = i;
    for (const ConfigProblem& p : loadVehicle(vehicle_tree, ns, &vehicle))
    {
      const std::string relative = p.key.compare(0, ns.size(), ns) == 0 ? p.key.substr(ns.size()) : p.key;
      if (own != nullptr && findParameter(*own, relative) != nullptr)
        problems.push_back({ ns + "overrides/" + name + "/" + relative, "vehicle " + name + ": " + p.reason });
      else if (std::none_of(shared_problems.begin(), shared_problems.end(),
                            [&p](const ConfigProblem& q) { return sameProblem(p, q); }))
        problems.push_back({ p.key, "vehicle " + name + ": " + p.reason + " (with this vehicle's overrides)" });
    }
    // Each vehicle its own random sequences: the shared seed plus the vehicle's index in
    // the fleet (the same in every process of a fleet), unless the vehicle sets a seed of
    // its own. The same noise on every vehicle would be one error seen N times.
    if (own == nullptr || findParameter(*own, "seed") == nullptr)
      vehicle.simulator.seed = fleetSeed(vehicle.simulator.seed, i);
    if (selected)
      c.vehicles.push_back(vehicle);
  }
  // The own recording: every vehicle of this process into one bag; odometry_sensor/odom
  // by default when a vehicle has that sensor.
  if (read.find("record") != nullptr && read.find("record")->getType() != XmlRpcValue::TypeStruct)
    read.problem("record", "must be a map (path, topics)");
  {
    bool odometry_sensor = false;
    for (const SwarmVehicleConfig& v : c.vehicles)
      odometry_sensor = odometry_sensor || v.simulator.odometry_sensor_enabled;
    const std::vector<ConfigProblem> record_problems = loadRecordOptions(tree, ns, odometry_sensor, &c.record);
    problems.insert(problems.end(), record_problems.begin(), record_problems.end());
  }
  if (problems.empty() && c.vehicles.empty())
    read.problem("select", "selects none of the " + std::to_string(names.size()) + " vehicles");

  // Lockstep advances a period when every vehicle flown by rotor commands from
  // outside has its command; a vehicle flown by its in-process controller has its
  // command source inside. With no vehicle commanded from outside nothing would pace
  // the run (docs/time.md, "Lockstep").
  if (problems.empty() && !c.vehicles.empty() && c.vehicles.front().simulator.lockstep &&
      std::all_of(c.vehicles.begin(), c.vehicles.end(),
                  [](const SwarmVehicleConfig& v) { return v.controller_enabled; }))
    read.problem("lockstep", "every vehicle of this process has an in-process controller, so no command paces "
                             "the periods: fly at least one vehicle by rotor commands from outside "
                             "(overrides/<name>/controller/enabled: false), or use real_time_factor or the "
                             "offline tool");

  // The simulator's and the controller's loaders both read the vehicle keys: one
  // report per bad value.
  std::vector<ConfigProblem> unique;
  for (const ConfigProblem& p : problems)
    if (std::none_of(unique.begin(), unique.end(), [&p](const ConfigProblem& q) { return sameProblem(p, q); }))
      unique.push_back(p);
  if (unique.empty())
    *config = c;
  return unique;
}

std::vector<std::string> unknownSwarmKeys(const XmlRpcValue& tree, const std::string& ns_in)
{
  const std::string ns = withSlash(ns_in);
  std::vector<std::string> keys;
  if (tree.getType() != XmlRpcValue::TypeStruct)
    return keys;
  auto vehicleUnknown = [&keys](const XmlRpcValue& vehicle, const std::string& vehicle_ns)
  {
    for (const std::string& key : unknownKeys(without(vehicle, { "controller" }), vehicle_ns))
      keys.push_back(key);
    const XmlRpcValue* controller = findParameter(vehicle, "controller");
    if (controller != nullptr && controller->getType() == XmlRpcValue::TypeStruct)
      for (const std::string& key :
           unknownControllerKeys(without(*controller, swarmControllerKeys()), vehicle_ns + "controller"))
        keys.push_back(key);
  };
  vehicleUnknown(without(tree, swarmKeys()), ns);
  for (const char* map : { "grid", "contacts", "select", "record" })
  {
    const XmlRpcValue* sub = findParameter(tree, map);
    if (sub == nullptr || sub->getType() != XmlRpcValue::TypeStruct)
      continue;
    for (auto it = sub->begin(); it != sub->end(); ++it)
      if (swarmSubKeys().count(std::string(map) + "/" + it->first) == 0)
        keys.push_back(ns + map + "/" + it->first);
  }
  const XmlRpcValue* overrides = findParameter(tree, "overrides");
  if (overrides != nullptr && overrides->getType() == XmlRpcValue::TypeStruct)
    for (auto it = overrides->begin(); it != overrides->end(); ++it)
      if (it->second.getType() == XmlRpcValue::TypeStruct)
        vehicleUnknown(it->second, ns + "overrides/" + it->first + "/");
  return keys;
}

std::string swarmBaseFrame(const SwarmVehicleConfig& vehicle)
{
  return vehicle.name + "/" + vehicle.simulator.base_frame;
}

std::uint64_t fleetSeed(std::uint64_t shared_seed, std::size_t index)
{
  // The seed's range, [0, 2^53] (a double holds every whole number in it), wrapped.
  constexpr std::uint64_t kSeeds = (std::uint64_t{ 1 } << 53) + 1;
  return (shared_seed % kSeeds + static_cast<std::uint64_t>(index) % kSeeds) % kSeeds;
}

std::vector<SwarmVehicleSetup> toSwarmVehicleSetups(const SwarmConfig& config, bool offline)
{
  std::vector<SwarmVehicleSetup> setups;
  for (const SwarmVehicleConfig& v : config.vehicles)
    setups.push_back(toSwarmVehicleSetup(v, offline));
  return setups;
}

SwarmVehicleSetup toSwarmVehicleSetup(const SwarmVehicleConfig& vehicle, bool offline)
{
  SwarmVehicleSetup setup;
  setup.name = vehicle.name;
  // As the single node builds its vehicle, so that the two agree bit for bit.
  setup.vehicle = vehicleConfig(vehicle.simulator, vehicle.simulator.lockstep || offline);
  setup.vehicle.base_frame = swarmBaseFrame(vehicle);  // one tf tree: the vehicle's frame under its name
  setup.controller_enabled = vehicle.controller_enabled;
  setup.gains = vehicle.gains;
  setup.flight = vehicle.flight;
  setup.controller_period_steps = vehicle.controller_period_steps;
  return setup;
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
