#include "quadcopter_sim/ros/config/controller_config.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>


namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using XmlRpc::XmlRpcValue;

const XmlRpcValue* find(const XmlRpcValue& tree, const std::string& key)
{
  return findParameter(tree, key);
}

/// A gain's key, its field and its entry in the table.
struct GainKey
{
  const char* key;
  const char* unit;
  double ControllerGains::*field;
  const char* doc;
};

const GainKey kGainKeys[] = {
  { "position/kp_xy", "1/s^2", &ControllerGains::position_kp_xy, "horizontal position gain" },
  { "position/kd_xy", "1/s", &ControllerGains::position_kd_xy, "horizontal velocity gain" },
  { "position/kp_z", "1/s^2", &ControllerGains::position_kp_z, "vertical position gain" },
  { "position/kd_z", "1/s", &ControllerGains::position_kd_z, "vertical velocity gain" },
  { "attitude/kp_roll_pitch", "1/s^2", &ControllerGains::attitude_kp_rp, "roll and pitch angle gain" },
  { "attitude/kd_roll_pitch", "1/s", &ControllerGains::attitude_kd_rp, "roll and pitch rate gain" },
  { "attitude/kp_yaw", "1/s^2", &ControllerGains::attitude_kp_yaw, "yaw angle gain" },
  { "attitude/kd_yaw", "1/s", &ControllerGains::attitude_kd_yaw, "yaw rate gain" },
  { "limits/max_tilt", "rad", &ControllerGains::max_tilt, "largest commanded roll or pitch, and tilt of the thrust" },
  { "limits/max_vertical_acceleration", "m/s^2", &ControllerGains::max_vertical_acceleration,
    "limit of the desired vertical acceleration (either sign), below gravity" },
  { "limits/max_horizontal_speed", "m/s", &ControllerGains::max_horizontal_speed,
    "limit of the horizontal velocity setpoint (position loop, cmd_vel)" },
  { "limits/max_vertical_speed", "m/s", &ControllerGains::max_vertical_speed,
    "limit of the vertical velocity setpoint (either sign)" },
  { "limits/max_roll_pitch_rate", "rad/s", &ControllerGains::max_roll_pitch_rate,
    "limit of p and q of the body-rate setpoint" },
  { "limits/max_yaw_rate", "rad/s", &ControllerGains::max_yaw_rate,
    "limit of r of the body-rate setpoint and of the cmd_vel yaw rate" },
};

/// Timeouts and landing (FlightControllerOptions).
struct FlightKey
{
  const char* key;
  const char* unit;
  double FlightControllerOptions::*field;
  Range range;
  const char* doc;
};

const FlightKey kFlightKeys[] = {
  { "timeouts/position", "s", &FlightControllerOptions::position_timeout, Range::nonNegative(),
    "setpoint (PoseStamped) timeout; 0 = a setpoint holds until the next" },
  { "timeouts/velocity", "s", &FlightControllerOptions::velocity_timeout, Range::nonNegative(),
    "cmd_vel, cmd_vel_stamped timeout; 0 = never" },
  { "timeouts/attitude", "s", &FlightControllerOptions::attitude_timeout, Range::nonNegative(),
    "attitude_target (attitude) timeout; 0 = never" },
  { "timeouts/body_rates", "s", &FlightControllerOptions::body_rate_timeout, Range::nonNegative(),
    "attitude_target (body rates) timeout; 0 = never" },
  { "timeouts/rotor_speeds", "s", &FlightControllerOptions::rotor_speed_timeout, Range::nonNegative(),
    "cmd_rotor_speeds timeout; 0 = never" },
  { "timeouts/hold", "s", &FlightControllerOptions::hold_timeout, Range::nonNegative(),
    "holding before landing; 0 = hold for ever" },
  { "landing/speed", "m/s", &FlightControllerOptions::landing_speed, Range::positive(), "descent speed" },
  { "landing/landed_thrust_ratio", "1", &FlightControllerOptions::landed_thrust_ratio, Range::open(0.0, 1.0),
    "landed: commanded thrust below this fraction of m g" },
  { "landing/landed_speed", "m/s", &FlightControllerOptions::landed_speed, Range::positive(),
    "landed: speed below this" },
  { "landing/landed_time", "s", &FlightControllerOptions::landed_time, Range::positive(),
    "landed for this long before disarming by itself" },
};

/// The vehicle keys the controller uses (the same keys as the simulator's): the drag
/// is cancelled by the velocity loop, I_r by the rate loop; inputs beyond the limits
/// are refused, as the vehicle refuses a set_state beyond them.
const char* const kVehicleKeys[] = {
  "gravity",       "mass",          "arm_length",    "thrust_coefficient", "torque_coefficient", "inertia/xx",
  "inertia/yy",    "inertia/zz",    "max_rotor_speed", "linear_drag/x",    "linear_drag/y",      "linear_drag/z",
  "rotor_inertia", "gyro_rotor_inertia",
  "limits/max_position", "limits/max_velocity", "limits/max_body_rate",
};

ParameterTable makeControllerTable()
{
  const ControllerGains defaults;
  std::vector<ParameterSpec> specs;
  std::vector<std::string> reconfigure_names;  // written to the namespace by the dynamic_reconfigure server
  for (const GainKey& gain : kGainKeys)
  {
    std::string name = gain.key;
    std::replace(name.begin(), name.end(), '/', '_');
    reconfigure_names.push_back(name);
    // The range of max_tilt is (0, pi/2); the vertical limit's upper bound (gravity)
    // depends on the vehicle and is checked by ControllerGains::validate().
    const Range range = std::string(gain.key) == "limits/max_tilt" ? Range::open(0.0, 0.5 * M_PI) : Range::positive();
    specs.push_back(realParameter(gain.key, gain.unit, defaults.*gain.field, range, gain.doc));
  }
  const FlightControllerOptions flight;
  for (const FlightKey& key : kFlightKeys)
    specs.push_back(realParameter(key.key, key.unit, flight.*key.field, key.range, key.doc));
  specs.push_back(booleanParameter("arm_on_first_setpoint", flight.arm_on_first_setpoint,
                                   "the first message of any level after start arms; later arming is by ~arm"));
  specs.push_back(stringParameter("cmd_vel_frame", "body", { "body", "world" },
                                  "frame of cmd_vel: the heading frame (body) or world"));
  specs.push_back(stringParameter("vehicle_parameters", ControllerConfig().vehicle_parameters, {},
                                  "namespace of the vehicle parameters (relative, /absolute or ~private)"));
  return ParameterTable(std::move(specs), reconfigure_names);
}

ParameterTable makeVehicleTable()
{
  std::vector<ParameterSpec> specs;
  for (const char* key : kVehicleKeys)
    specs.push_back(*simulatorParameterTable().find(key));
  return ParameterTable(std::move(specs));
}

}  // namespace

const ParameterTable& controllerParameterTable()
{
  static const ParameterTable table = makeControllerTable();
  return table;
}

const ParameterTable& controllerVehicleParameterTable()
{
  static const ParameterTable table = makeVehicleTable();
  return table;
}

double* gainField(ControllerGains* gains, const std::string& key)
{
  for (const GainKey& gain : kGainKeys)
    if (key == gain.key)
      return &(gains->*gain.field);
  return nullptr;
}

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

namespace
{
/// The private namespace: gains, limits, timeouts, landing, arming, the cmd_vel frame
/// and vehicle_parameters (config/controller.yaml).
void readControllerKeys(ParameterReader& read, ControllerConfig* c)
{
  for (const GainKey& gain : kGainKeys)
    read.read(gain.key, &(c->gains.*gain.field));
  for (const FlightKey& key : kFlightKeys)
    read.read(key.key, &(c->flight.*key.field));
  read.read("arm_on_first_setpoint", &c->flight.arm_on_first_setpoint);
  std::string frame;
  if (read.read("cmd_vel_frame", &frame))
    c->cmd_vel_frame = frame == "world" ? VelocityFrame::kWorld : VelocityFrame::kBody;
  read.read("vehicle_parameters", &c->vehicle_parameters);
}

/// The vehicle namespace: the keys of config/default.yaml that the controller needs
/// (absent ones are Table 1, like the simulator's), and the core's checks of the
/// values read (fields named as the keys; the other fields keep the defaults of
/// Parameters and are not the controller's).
void readVehicleKeys(ParameterReader& read, Parameters* v)
{
  read.read("gravity", &v->gravity);
  read.read("mass", &v->mass);
  read.read("arm_length", &v->arm_length);
  read.read("thrust_coefficient", &v->thrust_coefficient);
  read.read("torque_coefficient", &v->torque_coefficient);
  read.read("inertia/xx", &v->inertia.x());
  read.read("inertia/yy", &v->inertia.y());
  read.read("inertia/zz", &v->inertia.z());
  read.read("max_rotor_speed", &v->max_rotor_speed);
  read.read("linear_drag/x", &v->linear_drag.x());
  read.read("linear_drag/y", &v->linear_drag.y());
  read.read("linear_drag/z", &v->linear_drag.z());
  read.read("rotor_inertia", &v->rotor_inertia);
  v->gyro_rotor_inertia = v->rotor_inertia;  // I_r defaults to I_M, as in the simulator
  read.read("gyro_rotor_inertia", &v->gyro_rotor_inertia);
  const std::set<std::string> vehicle_keys(std::begin(kVehicleKeys), std::end(kVehicleKeys));
  for (const ParameterProblem& problem : v->validate())
    if (vehicle_keys.count(problem.field) != 0)
      read.problem(problem.field, problem.reason);
}

/// The vehicle's plausibility bounds that the controller applies to its inputs (their
/// ranges are checked by the table, as the simulator's).
void readVehicleLimits(ParameterReader& read, VehicleLimits* limits)
{
  read.read("limits/max_position", &limits->max_position);
  read.read("limits/max_velocity", &limits->max_velocity);
  read.read("limits/max_body_rate", &limits->max_body_rate);
}
}  // namespace

std::vector<ConfigProblem> loadControllerConfig(const XmlRpc::XmlRpcValue& private_tree, const std::string& private_ns,
                                                const XmlRpc::XmlRpcValue& vehicle_tree, const std::string& vehicle_ns,
                                                ControllerConfig* config)
{
  std::vector<ConfigProblem> problems;
  ControllerConfig c;
  ParameterReader read(controllerParameterTable(), private_tree, private_ns, &problems);
  readControllerKeys(read, &c);
  ParameterReader vehicle(controllerVehicleParameterTable(), vehicle_tree, vehicle_ns, &problems);
  readVehicleKeys(vehicle, &c.vehicle);
  readVehicleLimits(vehicle, &c.limits);
  for (const ParameterProblem& problem : c.gains.validate(c.vehicle.gravity))
    read.problem(problem.field, problem.reason);
  for (const ParameterProblem& problem : c.flight.validate())
    read.problem(problem.field, problem.reason);
  c.defaulted = read.defaulted();
  c.vehicle_defaulted = vehicle.defaulted();
  if (problems.empty())
    *config = c;
  return problems;
}

std::vector<std::string> unknownControllerKeys(const XmlRpc::XmlRpcValue& private_tree, const std::string& private_ns)
{
  // A private vehicle namespace ("~vehicle") lives in the private tree too.
  const std::string name = vehicleParametersName(private_tree);
  std::vector<std::string> skip;
  if (!name.empty() && name[0] == '~')
  {
    std::string private_vehicle = resolveVehicleNamespace(name, "", "").substr(1);  // "~vehicle/a" -> "vehicle/a"
    skip.push_back(private_vehicle.substr(0, private_vehicle.find('/')));           // -> "vehicle"
  }
  return controllerParameterTable().unknownKeys(private_tree, private_ns, skip);
}

std::string describeControllerConfig(const ControllerConfig& config, const std::string& vehicle_ns)
{
  std::ostringstream out;
  out << "parameters: " << describeDefaulted(config.defaulted, controllerParameterTable().specs().size())
      << "; vehicle from " << vehicle_ns << ": "
      << describeDefaulted(config.vehicle_defaulted, controllerVehicleParameterTable().specs().size())
      << "; m = " << config.vehicle.mass << " kg, hover rotor speed sqrt(m g / (4 k)) = " << std::fixed
      << std::setprecision(1) << config.vehicle.hoverRotorSpeed() << " rad/s";
  return out.str();
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
