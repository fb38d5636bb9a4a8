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
namespace ros_adapter
{
namespace
{
using XmlRpc::XmlRpcValue;

/// The largest fleet: the bound of grid/count, and of the indices and counts of select/.
constexpr double kMaxVehicles = 100000.0;

/// Keys of the swarm itself; everything else at the top is shared by the vehicles.
/// `controller` is a vehicle key (it can be overridden per vehicle).
const std::set<std::string>& swarmKeys()
{
  static const std::set<std::string> keys = { "vehicles", "grid", "overrides", "contacts", "select", "record" };
  return keys;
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

/// The swarm's keys of a vehicle's controller/ map; the others are the controller's.
const std::set<std::string>& swarmControllerKeys()
{
  static const std::set<std::string> keys = { "enabled", "rate" };
  return keys;
}

ParameterTable makeSwarmTable()
{
  const SwarmContactOptions contacts;
  const Range count = Range::closed(1.0, kMaxVehicles);
  const Range index = Range::closed(0.0, kMaxVehicles);
  std::vector<ParameterSpec> specs = {
    withoutDefault(integerParameter("grid/count", "", 0.0, count,
                                    "N vehicles <name_prefix>0 .. <name_prefix>N-1 on a grid (instead of vehicles)"),
                   "none: give vehicles or grid/count"),
    stringParameter("grid/name_prefix", "uav", {}, "the names' start: a letter, then letters, digits or _"),
    realParameter("grid/spacing", "m", 2.0, Range::positive(), "distance between neighbours on the grid"),
    integerParameter("grid/columns", "", 0.0, index, "vehicles per row (along x; rows along y); 0 = a square"),
    vectorParameter("grid/origin", "m", { 0.0, 0.0, 0.0 }, Range::finite(), "initial_position of the first vehicle"),
    booleanParameter("controller/enabled", false,
                     "an in-process controller per vehicle (config/controller.yaml's keys under controller/)"),
    defaultFrom(realParameter("controller/rate", "Hz", 100.0, Range::positive(),
                              "control steps per simulated second, a whole divisor of physics_rate"),
                "odom_rate"),
    booleanParameter("contacts/enabled", contacts.enabled, "vehicle-vehicle contacts"),
    realParameter("contacts/radius", "m", contacts.radius, Range::positive(), "every vehicle's sphere"),
    stringParameter("contacts/response", "none", {}, "none (count only), crash or push"),
    integerParameter("select/first", "", 0.0, index, "index of the first vehicle this process runs"),
    withoutDefault(integerParameter("select/count", "", 0.0, count, "how many from select/first"), "all the rest"),
    stringParameter("select/name_prefix", "", {}, "only the vehicles whose names start with this"),
  };
  // vehicles and overrides are read by their own rules below, record/* by
  // loadRecordOptions (the own recording, as the single node's).
  return ParameterTable(std::move(specs), { "vehicles", "overrides", "record/path", "record/topics" });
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

std::string invalidName(const std::string& name)
{
  return "\"" + name + "\" is not a valid name (a letter, then letters, digits or _)";
}

/// A copy of the map `tree` with (`keep`) or without (!`keep`) the given top-level keys.
XmlRpcValue selectKeys(const XmlRpcValue& tree, const std::set<std::string>& keys, bool keep)
{
  XmlRpcValue result;
  if (tree.getType() != XmlRpcValue::TypeStruct)
    return result;
  for (auto it = tree.begin(); it != tree.end(); ++it)
    if ((keys.count(it->first) != 0) == keep)
      result[it->first] = it->second;
  return result;
}

XmlRpcValue without(const XmlRpcValue& tree, const std::set<std::string>& keys)
{
  return selectKeys(tree, keys, false);
}

XmlRpcValue vector3Value(const Eigen::Vector3d& v)
{
  XmlRpcValue list;
  list.setSize(3);
  for (int i = 0; i < 3; ++i)
    list[i] = v[i];
  return list;
}

bool sameProblem(const ConfigProblem& a, const ConfigProblem& b)
{
  return a.key == b.key && a.reason == b.reason;
}

void append(std::vector<ConfigProblem>* problems, const std::vector<ConfigProblem>& more)
{
  problems->insert(problems->end(), more.begin(), more.end());
}

// ---------------------------------------------------------------------------
// One vehicle.

/// controller/rate: a whole number of physics steps per control step, like an
/// external controller answering every odometry message (by default odom_rate).
/// `physics_valid`: the vehicle's simulator keys have no problem.
void readControllerRate(ParameterReader& read, bool physics_valid, SwarmVehicleConfig* vehicle)
{
  vehicle->controller_rate = vehicle->simulator.odom_rate;
  if (!read.read("controller/rate", &vehicle->controller_rate) || !physics_valid)
    return;
  const double ratio = vehicle->simulator.physics_rate / vehicle->controller_rate;
  const double steps = std::round(ratio);
  if (steps < 1.0 || std::abs(ratio - steps) > 1e-9 * ratio)
    read.problem("controller/rate", "must divide physics_rate = " + formatNumber(vehicle->simulator.physics_rate) +
                                        " Hz into a whole number of steps (got " +
                                        formatNumber(vehicle->controller_rate) + " Hz)");
  else
    vehicle->controller_period_steps = static_cast<int>(steps);
}

/// The simulator and controller configuration of one vehicle tree; problems as the
/// loaders report them (resolved in `ns`).
std::vector<ConfigProblem> loadVehicle(const XmlRpcValue& tree, const std::string& ns, SwarmVehicleConfig* vehicle)
{
  std::vector<ConfigProblem> problems = loadSimulatorConfig(tree, ns, &vehicle->simulator);
  const XmlRpcValue* controller = findParameter(tree, "controller");
  if (controller == nullptr)
    return problems;
  const bool physics_valid = problems.empty();
  ParameterReader read(swarmParameterTable(), tree, ns, &problems);
  if (controller->getType() != XmlRpcValue::TypeStruct)
  {
    read.problem("controller", "must be a map (enabled, rate and the keys of config/controller.yaml)");
    return problems;
  }
  read.read("controller/enabled", &vehicle->controller_enabled);
  if (!vehicle->controller_enabled)
    return problems;
  readControllerRate(read, physics_valid, vehicle);
  ControllerConfig controller_config;
  const std::vector<ConfigProblem> controller_problems = loadControllerConfig(
      without(*controller, swarmControllerKeys()), withSlash(ns) + "controller", tree, ns, &controller_config);
  append(&problems, controller_problems);
  if (controller_problems.empty())
  {
    vehicle->gains = controller_config.gains;
    vehicle->flight = controller_config.flight;
    vehicle->cmd_vel_frame = controller_config.cmd_vel_frame;
  }
  return problems;
}

// ---------------------------------------------------------------------------
// The steps of loadSwarmConfig, in order.

/// The fleet's names, from the vehicles list or from the grid shorthand.
struct FleetNames
{
  std::vector<std::string> names;
  bool on_grid = false;  ///< from grid/count: the grid places the vehicles
};

/// vehicles: a non-empty list of distinct valid names (every bad one in one reason).
std::vector<std::string> readVehicleList(ParameterReader& read, const XmlRpcValue& list)
{
  bool ok = list.getType() == XmlRpcValue::TypeArray && list.size() > 0;
  for (int i = 0; ok && i < list.size(); ++i)
    ok = list[i].getType() == XmlRpcValue::TypeString;
  if (!ok)
  {
    read.problem("vehicles", "must be a non-empty list of vehicle names (strings)");
    return {};
  }
  std::vector<std::string> names;
  std::set<std::string> seen;
  std::string reasons;
  for (int i = 0; i < list.size(); ++i)
  {
    const std::string name = static_cast<std::string>(XmlRpcValue(list[i]));
    const std::string reason =
        !validName(name) ? invalidName(name) : !seen.insert(name).second ? "\"" + name + "\" is listed twice" : "";
    if (!reason.empty())
      reasons += (reasons.empty() ? "" : "; ") + reason;
    names.push_back(name);
  }
  if (!reasons.empty())
    read.problem("vehicles", reasons);
  return names;
}

FleetNames readNames(ParameterReader& read, const XmlRpcValue& tree)
{
  FleetNames fleet;
  const XmlRpcValue* list = findParameter(tree, "vehicles");
  const bool have_count = read.present("grid/count");
  if (list != nullptr && have_count)
    read.problem("grid/count", "give either vehicles (a list of names) or grid/count, not both");
  else if (list != nullptr)
    fleet.names = readVehicleList(read, *list);
  else if (!have_count)
    read.problem("vehicles", "is missing (a list of vehicle names, or grid/count; see config/swarm.yaml)");
  else
  {
    int count = 0;
    std::string prefix;
    if (!read.read("grid/count", &count) || !read.read("grid/name_prefix", &prefix))
      return fleet;
    if (!validName(prefix))
      read.problem("grid/name_prefix", invalidName(prefix));
    else
      for (int i = 0; i < count; ++i)
        fleet.names.push_back(prefix + std::to_string(i));
    fleet.on_grid = true;
  }
  return fleet;
}

/// Where grid/count places vehicle i: origin + spacing (i mod columns, i div columns, 0).
struct GridLayout
{
  double spacing = 0.0;  ///< [m]
  int columns = 0;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< [m]

  Eigen::Vector3d position(std::size_t i) const
  {
    const int column = static_cast<int>(i) % columns;
    const int row = static_cast<int>(i) / columns;
    return origin + spacing * Eigen::Vector3d(column, row, 0.0);
  }
};

GridLayout readGrid(ParameterReader& read, std::size_t count)
{
  GridLayout grid;
  read.read("grid/spacing", &grid.spacing);
  read.read("grid/columns", &grid.columns);
  read.read("grid/origin", &grid.origin);
  if (grid.columns <= 0)  // a square
    grid.columns = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count)) - 1e-9)));
  return grid;
}

/// overrides: a map per vehicle of the list, without keys of the whole swarm. Returns
/// the map, or nullptr when it is absent or not a map.
const XmlRpcValue* readOverrides(ParameterReader& read, const XmlRpcValue& tree, const std::vector<std::string>& names)
{
  const XmlRpcValue* overrides = findParameter(tree, "overrides");
  if (overrides == nullptr)
    return nullptr;
  if (overrides->getType() != XmlRpcValue::TypeStruct)
  {
    read.problem("overrides", "must be a map from vehicle names to maps of vehicle keys");
    return nullptr;
  }
  const std::set<std::string> known(names.begin(), names.end());
  for (auto it = overrides->begin(); it != overrides->end(); ++it)
  {
    const std::string key = "overrides/" + it->first;
    if (known.count(it->first) == 0)
      read.problem(key, "there is no vehicle called \"" + it->first + "\"");
    else if (it->second.getType() != XmlRpcValue::TypeStruct)
      read.problem(key, "must be a map of vehicle keys (those of config/default.yaml)");
    else
      for (auto own = it->second.begin(); own != it->second.end(); ++own)
        if (swarmWideKeys().count(own->first) != 0)
          read.problem(key + "/" + own->first, "vehicle " + it->first +
                                                   ": a key of the whole swarm (one loop, one clock); set it once, "
                                                   "not per vehicle");
  }
  return overrides;
}

SwarmContactOptions readContacts(ParameterReader& read)
{
  SwarmContactOptions contacts;
  read.read("contacts/enabled", &contacts.enabled);
  read.read("contacts/radius", &contacts.radius);
  std::string response;
  if (read.read("contacts/response", &response) && !parseContactResponse(response, &contacts.response))
    read.problem("contacts/response", "must be none, crash or push (got \"" + response + "\")");
  return contacts;
}

/// The vehicles this process owns (select/).
struct Selection
{
  int first = 0;
  int count = -1;  ///< -1: all from first
  std::string name_prefix;

  bool selects(std::size_t index, const std::string& name) const
  {
    const long i = static_cast<long>(index);
    return i >= first && (count < 0 || i < static_cast<long>(first) + count) &&
           name.compare(0, name_prefix.size(), name_prefix) == 0;
  }
};

Selection readSelection(ParameterReader& read)
{
  Selection selection;
  read.read("select/first", &selection.first);
  read.read("select/count", &selection.count);
  read.read("select/name_prefix", &selection.name_prefix);
  return selection;
}

/// Every vehicle of the fleet: the keys shared by the vehicles (their problems reported
/// once, not per vehicle), its place on the grid, its overrides (a problem of a value it
/// overrides is named by its overrides/<name>/ key), its seed. Every vehicle is
/// checked, also those another process owns: the fleet's configuration is one, and a
/// bad value is found wherever it is started. Returns those `selection` selects.
std::vector<SwarmVehicleConfig> loadVehicles(const XmlRpcValue& tree, const std::string& ns, const FleetNames& fleet,
                                             const GridLayout& grid, const XmlRpcValue* overrides,
                                             const Selection& selection, std::vector<ConfigProblem>* problems)
{
  XmlRpcValue shared = without(tree, swarmKeys());
  if (fleet.on_grid)  // the grid places every vehicle (an override still wins)
    shared["initial_position"] = vector3Value(grid.origin);
  SwarmVehicleConfig scratch;
  const std::vector<ConfigProblem> shared_problems = loadVehicle(shared, ns, &scratch);
  append(problems, shared_problems);

  std::vector<SwarmVehicleConfig> vehicles;
  for (std::size_t i = 0; i < fleet.names.size(); ++i)
  {
    const std::string& name = fleet.names[i];
    XmlRpcValue vehicle_tree = shared;
    if (fleet.on_grid)
      vehicle_tree["initial_position"] = vector3Value(grid.position(i));
    const XmlRpcValue* own = nullptr;
    if (overrides != nullptr && overrides->hasMember(name) && (*overrides)[name].getType() == XmlRpcValue::TypeStruct)
    {
      own = &(*overrides)[name];
      vehicle_tree = overlayParameters(vehicle_tree, *own);
    }
    SwarmVehicleConfig vehicle;
    vehicle.name = name;
    vehicle.index = i;
    for (const ConfigProblem& p : loadVehicle(vehicle_tree, ns, &vehicle))
    {
      const std::string relative = p.key.compare(0, ns.size(), ns) == 0 ? p.key.substr(ns.size()) : p.key;
      // A list's entry (faults[2]/value) is overridden with its whole list.
      if (own != nullptr && findParameter(*own, relative.substr(0, relative.find('['))) != nullptr)
        problems->push_back({ ns + "overrides/" + name + "/" + relative, "vehicle " + name + ": " + p.reason });
      else if (std::none_of(shared_problems.begin(), shared_problems.end(),
                            [&p](const ConfigProblem& q) { return sameProblem(p, q); }))
        problems->push_back({ p.key, "vehicle " + name + ": " + p.reason + " (with this vehicle's overrides)" });
    }
    // Each vehicle its own random sequences: the shared seed plus the vehicle's index in
    // the fleet (the same in every process of a fleet), unless the vehicle sets a seed of
    // its own. The same noise on every vehicle would be one error seen N times.
    if (own == nullptr || findParameter(*own, "seed") == nullptr)
      vehicle.simulator.seed = fleetSeed(vehicle.simulator.seed, i);
    if (selection.selects(i, name))
      vehicles.push_back(vehicle);
  }
  return vehicles;
}

/// The own recording: every vehicle of this process into one bag; odometry_sensor/odom
/// by default when a vehicle has that sensor.
void readRecord(ParameterReader& read, const XmlRpcValue& tree, const std::string& ns, SwarmConfig* c,
                std::vector<ConfigProblem>* problems)
{
  const XmlRpcValue* record = findParameter(tree, "record");
  if (record != nullptr && record->getType() != XmlRpcValue::TypeStruct)
    read.problem("record", "must be a map (path, topics)");
  const bool odometry_sensor = std::any_of(c->vehicles.begin(), c->vehicles.end(), [](const SwarmVehicleConfig& v)
                                           { return v.simulator.odometry_sensor_enabled; });
  append(problems, loadRecordOptions(tree, ns, odometry_sensor, &c->record));
}

/// The rules of the fleet as a whole, once everything else is valid: this process runs
/// at least one vehicle, and in lockstep at least one vehicle is flown by rotor commands
/// from outside. A vehicle flown by its in-process controller has its command source
/// inside, so with none commanded from outside nothing would pace the periods
/// (docs/time.md, "Lockstep").
void checkFleet(ParameterReader& read, const SwarmConfig& c, const std::vector<ConfigProblem>& problems)
{
  if (!problems.empty())
    return;
  if (c.vehicles.empty())
    read.problem("select", "selects none of the " + std::to_string(c.fleet_size) + " vehicles");
  else if (c.vehicles.front().simulator.lockstep &&
           std::all_of(c.vehicles.begin(), c.vehicles.end(),
                       [](const SwarmVehicleConfig& v) { return v.controller_enabled; }))
    read.problem("lockstep", "every vehicle of this process has an in-process controller, so no command paces "
                             "the periods: fly at least one vehicle by rotor commands from outside "
                             "(overrides/<name>/controller/enabled: false), or use real_time_factor or the "
                             "offline tool");
}

/// The problems without repeats: the simulator's and the controller's loaders both
/// read the vehicle keys, one report per bad value.
std::vector<ConfigProblem> withoutRepeats(const std::vector<ConfigProblem>& problems)
{
  std::vector<ConfigProblem> unique;
  for (const ConfigProblem& p : problems)
    if (std::none_of(unique.begin(), unique.end(), [&p](const ConfigProblem& q) { return sameProblem(p, q); }))
      unique.push_back(p);
  return unique;
}

}  // namespace

const ParameterTable& swarmParameterTable()
{
  static const ParameterTable table = makeSwarmTable();
  return table;
}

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
  ParameterReader read(swarmParameterTable(), tree, ns, &problems);
  SwarmConfig c;
  const FleetNames fleet = readNames(read, tree);
  const GridLayout grid = readGrid(read, fleet.names.size());
  const XmlRpcValue* overrides = readOverrides(read, tree, fleet.names);
  c.contacts = readContacts(read);
  const Selection selection = readSelection(read);
  c.fleet_size = fleet.names.size();
  c.vehicles = loadVehicles(tree, ns, fleet, grid, overrides, selection, &problems);
  readRecord(read, tree, ns, &c, &problems);
  checkFleet(read, c, problems);
  const std::vector<ConfigProblem> unique = withoutRepeats(problems);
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
  for (const std::string& key : swarmParameterTable().unknownKeys(selectKeys(tree, swarmKeys(), true), ns))
    keys.push_back(key);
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

}  // namespace ros_adapter
}  // namespace quadcopter_sim
