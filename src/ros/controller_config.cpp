#include "quadcopter_sim/ros/controller_config.h"

#include <cmath>
#include <set>
#include <sstream>

#include "quadcopter_sim/ros/parameter_tree.h"

namespace quadcopter_sim
{
namespace ros_layer
{
namespace
{
using XmlRpc::XmlRpcValue;

std::string withSlash(const std::string& ns)
{
  return ns.empty() || ns.back() != '/' ? ns + "/" : ns;
}

const XmlRpcValue* find(const XmlRpcValue& tree, const std::string& key)
{
  return findParameter(tree, key);
}

/// Reads the number at `key` into `out` (integers accepted); records a problem
/// (with the resolved key) when it is missing or not a number.
void readNumber(const XmlRpcValue& tree, const std::string& ns, const std::string& key, const char* unit,
                const char* where, double* out, std::vector<ConfigProblem>* problems)
{
  const XmlRpcValue* value = find(tree, key);
  if (value == nullptr)
  {
    problems->push_back(
        { withSlash(ns) + key, std::string("is missing (a number [") + unit + "]; see " + where + ")" });
    return;
  }
  if (!parameterToNumber(*value, out))
    problems->push_back({ withSlash(ns) + key, std::string("must be a number [") + unit + "]" });
}

struct GainKey
{
  const char* key;
  const char* unit;
  double ControllerGains::*field;
};

const GainKey kGainKeys[] = {
  { "position/kp_xy", "1/s^2", &ControllerGains::position_kp_xy },
  { "position/kd_xy", "1/s", &ControllerGains::position_kd_xy },
  { "position/kp_z", "1/s^2", &ControllerGains::position_kp_z },
  { "position/kd_z", "1/s", &ControllerGains::position_kd_z },
  { "attitude/kp_roll_pitch", "1/s^2", &ControllerGains::attitude_kp_rp },
  { "attitude/kd_roll_pitch", "1/s", &ControllerGains::attitude_kd_rp },
  { "attitude/kp_yaw", "1/s^2", &ControllerGains::attitude_kp_yaw },
  { "attitude/kd_yaw", "1/s", &ControllerGains::attitude_kd_yaw },
  { "limits/max_tilt", "rad", &ControllerGains::max_tilt },
  { "limits/max_vertical_acceleration", "m/s^2", &ControllerGains::max_vertical_acceleration },
};

/// Reads the number at `key` into `out` when it is there (the default stays otherwise).
void readOptionalNumber(const XmlRpcValue& tree, const std::string& ns, const std::string& key, const char* unit,
                        double* out, std::vector<ConfigProblem>* problems)
{
  const XmlRpcValue* value = find(tree, key);
  if (value != nullptr && !parameterToNumber(*value, out))
    problems->push_back({ withSlash(ns) + key, std::string("must be a number [") + unit + "]" });
}

/// Optional gains and limits (absent = the defaults of ControllerGains).
const GainKey kOptionalGainKeys[] = {
  { "limits/max_horizontal_speed", "m/s", &ControllerGains::max_horizontal_speed },
  { "limits/max_vertical_speed", "m/s", &ControllerGains::max_vertical_speed },
  { "limits/max_roll_pitch_rate", "rad/s", &ControllerGains::max_roll_pitch_rate },
  { "limits/max_yaw_rate", "rad/s", &ControllerGains::max_yaw_rate },
};

struct FlightKey
{
  const char* key;
  const char* unit;
  double FlightControllerOptions::*field;
};

/// Timeouts and landing, optional (absent = the defaults of FlightControllerOptions).
const FlightKey kFlightKeys[] = {
  { "timeouts/position", "s", &FlightControllerOptions::position_timeout },
  { "timeouts/velocity", "s", &FlightControllerOptions::velocity_timeout },
  { "timeouts/attitude", "s", &FlightControllerOptions::attitude_timeout },
  { "timeouts/body_rates", "s", &FlightControllerOptions::body_rate_timeout },
  { "timeouts/rotor_speeds", "s", &FlightControllerOptions::rotor_speed_timeout },
  { "timeouts/hold", "s", &FlightControllerOptions::hold_timeout },
  { "landing/speed", "m/s", &FlightControllerOptions::landing_speed },
  { "landing/landed_thrust_ratio", "1", &FlightControllerOptions::landed_thrust_ratio },
  { "landing/landed_speed", "m/s", &FlightControllerOptions::landed_speed },
  { "landing/landed_time", "s", &FlightControllerOptions::landed_time },
};

/// The vehicle keys the controller uses (the same keys as the simulator's).
const char* const kVehicleKeys[] = {
  "gravity",    "mass",       "arm_length", "thrust_coefficient", "torque_coefficient",
  "inertia/xx", "inertia/yy", "inertia/zz", "max_rotor_speed",
};

}  // namespace

std::string vehicleParametersName(const XmlRpc::XmlRpcValue& private_tree)
{
  const XmlRpcValue* value = find(private_tree, "vehicle_parameters");
  if (value == nullptr || value->getType() != XmlRpcValue::TypeString)
    return "sim";
  return static_cast<std::string>(XmlRpcValue(*value));
}

std::string resolveVehicleNamespace(const std::string& name, const std::string& node_ns, const std::string& private_ns)
{
  std::string resolved;
  if (!name.empty() && name[0] == '/')
    resolved = name;
  else if (!name.empty() && name[0] == '~')
    resolved = withSlash(private_ns) + name.substr(name.size() > 1 && name[1] == '/' ? 2 : 1);
  else
    resolved = withSlash(node_ns) + name;
  while (resolved.size() > 1 && resolved.back() == '/')
    resolved.pop_back();
  return resolved;
}

std::vector<ConfigProblem> loadControllerConfig(const XmlRpc::XmlRpcValue& private_tree, const std::string& private_ns,
                                                const XmlRpc::XmlRpcValue& vehicle_tree, const std::string& vehicle_ns,
                                                ControllerConfig* config)
{
  std::vector<ConfigProblem> problems;
  ControllerConfig c;

  // Private namespace: gains and limits, all required (config/controller.yaml).
  for (const GainKey& gain : kGainKeys)
    readNumber(private_tree, private_ns, gain.key, gain.unit, "config/controller.yaml", &(c.gains.*gain.field),
               &problems);
  for (const GainKey& gain : kOptionalGainKeys)
    readOptionalNumber(private_tree, private_ns, gain.key, gain.unit, &(c.gains.*gain.field), &problems);
  for (const FlightKey& key : kFlightKeys)
    readOptionalNumber(private_tree, private_ns, key.key, key.unit, &(c.flight.*key.field), &problems);
  if (const XmlRpcValue* arm = find(private_tree, "arm_on_first_setpoint"))
  {
    if (arm->getType() == XmlRpcValue::TypeBoolean)
      c.flight.arm_on_first_setpoint = static_cast<bool>(XmlRpcValue(*arm));
    else
      problems.push_back({ withSlash(private_ns) + "arm_on_first_setpoint", "must be true or false" });
  }
  if (const XmlRpcValue* frame = find(private_tree, "cmd_vel_frame"))
  {
    const std::string text =
        frame->getType() == XmlRpcValue::TypeString ? static_cast<std::string>(XmlRpcValue(*frame)) : "";
    if (text == "body")
      c.cmd_vel_frame = VelocityFrame::kBody;
    else if (text == "world")
      c.cmd_vel_frame = VelocityFrame::kWorld;
    else
      problems.push_back({ withSlash(private_ns) + "cmd_vel_frame", "must be \"body\" or \"world\"" });
  }
  const XmlRpcValue* name = find(private_tree, "vehicle_parameters");
  if (name != nullptr && name->getType() != XmlRpcValue::TypeString)
    problems.push_back({ withSlash(private_ns) + "vehicle_parameters", "must be a string (a namespace)" });
  else if (name != nullptr)
    c.vehicle_parameters = static_cast<std::string>(XmlRpcValue(*name));

  // Vehicle namespace: the keys of config/default.yaml that the controller needs.
  const std::size_t before_vehicle = problems.size();
  Parameters& v = c.vehicle;
  readNumber(vehicle_tree, vehicle_ns, "gravity", "m/s^2", "config/default.yaml", &v.gravity, &problems);
  readNumber(vehicle_tree, vehicle_ns, "mass", "kg", "config/default.yaml", &v.mass, &problems);
  readNumber(vehicle_tree, vehicle_ns, "arm_length", "m", "config/default.yaml", &v.arm_length, &problems);
  readNumber(vehicle_tree, vehicle_ns, "thrust_coefficient", "N s^2/rad^2", "config/default.yaml",
             &v.thrust_coefficient, &problems);
  readNumber(vehicle_tree, vehicle_ns, "torque_coefficient", "N m s^2/rad^2", "config/default.yaml",
             &v.torque_coefficient, &problems);
  readNumber(vehicle_tree, vehicle_ns, "inertia/xx", "kg m^2", "config/default.yaml", &v.inertia.x(), &problems);
  readNumber(vehicle_tree, vehicle_ns, "inertia/yy", "kg m^2", "config/default.yaml", &v.inertia.y(), &problems);
  readNumber(vehicle_tree, vehicle_ns, "inertia/zz", "kg m^2", "config/default.yaml", &v.inertia.z(), &problems);
  readNumber(vehicle_tree, vehicle_ns, "max_rotor_speed", "rad/s", "config/default.yaml", &v.max_rotor_speed,
             &problems);
  const bool vehicle_empty = problems.size() - before_vehicle == sizeof(kVehicleKeys) / sizeof(kVehicleKeys[0]);
  // Optional: the drag the velocity loop cancels and I_r of the gyroscopic term that
  // the rate loop cancels; absent = not compensated.
  v.linear_drag.setZero();
  readOptionalNumber(vehicle_tree, vehicle_ns, "linear_drag/x", "kg/s", &v.linear_drag.x(), &problems);
  readOptionalNumber(vehicle_tree, vehicle_ns, "linear_drag/y", "kg/s", &v.linear_drag.y(), &problems);
  readOptionalNumber(vehicle_tree, vehicle_ns, "linear_drag/z", "kg/s", &v.linear_drag.z(), &problems);
  v.rotor_inertia = 0.0;
  readOptionalNumber(vehicle_tree, vehicle_ns, "rotor_inertia", "kg m^2", &v.rotor_inertia, &problems);
  v.gyro_rotor_inertia = v.rotor_inertia;
  readOptionalNumber(vehicle_tree, vehicle_ns, "gyro_rotor_inertia", "kg m^2", &v.gyro_rotor_inertia, &problems);
  if (vehicle_empty)
  {
    // Nothing at all there: say where the controller looked and how to change it.
    problems.push_back({ withSlash(private_ns) + "vehicle_parameters",
                         "names " + vehicle_ns +
                             ", which holds no vehicle parameters (set it to the simulator's private namespace, "
                             "or to ~vehicle with the keys under the controller's own namespace)" });
  }

  // The core's own checks, on the values that were read. Its fields are named as the
  // keys; a key that already has a problem is not reported twice.
  std::set<std::string> reported;
  for (const ConfigProblem& problem : problems)
    reported.insert(problem.key);
  std::set<std::string> vehicle_keys(std::begin(kVehicleKeys), std::end(kVehicleKeys));
  vehicle_keys.insert({ "linear_drag/x", "linear_drag/y", "linear_drag/z", "rotor_inertia", "gyro_rotor_inertia" });
  for (const ParameterProblem& problem : v.validate())
  {
    const std::string key = withSlash(vehicle_ns) + problem.field;
    if (vehicle_keys.count(problem.field) != 0 && reported.count(key) == 0)
      problems.push_back({ key, problem.reason });
  }
  std::vector<ParameterProblem> private_problems = c.gains.validate(v.gravity);
  for (const ParameterProblem& problem : c.flight.validate())
    private_problems.push_back(problem);
  for (const ParameterProblem& problem : private_problems)
  {
    const std::string key = withSlash(private_ns) + problem.field;
    if (reported.count(key) == 0)
      problems.push_back({ key, problem.reason });
  }

  if (problems.empty())
    *config = c;
  return problems;
}

std::vector<std::string> unknownControllerKeys(const XmlRpc::XmlRpcValue& private_tree, const std::string& private_ns)
{
  std::set<std::string> known = { "vehicle_parameters", "arm_on_first_setpoint", "cmd_vel_frame" };
  for (const GainKey& gain : kGainKeys)
    known.insert(gain.key);
  for (const GainKey& gain : kOptionalGainKeys)
    known.insert(gain.key);
  for (const FlightKey& key : kFlightKeys)
    known.insert(key.key);
  // A private vehicle namespace ("~vehicle") lives in the private tree too.
  const std::string name = vehicleParametersName(private_tree);
  std::string private_vehicle;
  if (!name.empty() && name[0] == '~')
  {
    private_vehicle = resolveVehicleNamespace(name, "", "").substr(1);       // "~vehicle/a" -> "vehicle/a"
    private_vehicle = private_vehicle.substr(0, private_vehicle.find('/'));  // -> "vehicle"
  }

  std::vector<std::string> unknown;
  if (private_tree.getType() != XmlRpcValue::TypeStruct)
    return unknown;
  XmlRpcValue tree(private_tree);
  for (auto it = tree.begin(); it != tree.end(); ++it)
  {
    const std::string& top = it->first;
    if (known.count(top) != 0 || top == private_vehicle)
      continue;
    if (it->second.getType() == XmlRpcValue::TypeStruct && (top == "position" || top == "attitude" || top == "limits" ||
                                                          top == "timeouts" || top == "landing"))
    {
      for (auto sub = it->second.begin(); sub != it->second.end(); ++sub)
      {
        if (known.count(top + "/" + sub->first) == 0)
          unknown.push_back(withSlash(private_ns) + top + "/" + sub->first);
      }
      continue;
    }
    unknown.push_back(withSlash(private_ns) + top);
  }
  return unknown;
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
