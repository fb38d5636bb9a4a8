#include "quadcopter_sim/ros/simulator_config.h"

#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "quadcopter_sim/ros/parameter_tree.h"
#include "quadcopter_sim/rotation.h"

namespace quadcopter_sim
{
namespace ros_layer
{
namespace
{
using XmlRpc::XmlRpcValue;

const char* typeName(XmlRpcValue::Type type)
{
  switch (type)
  {
    case XmlRpcValue::TypeBoolean:
      return "a boolean";
    case XmlRpcValue::TypeInt:
      return "an integer";
    case XmlRpcValue::TypeDouble:
      return "a real number";
    case XmlRpcValue::TypeString:
      return "a string";
    case XmlRpcValue::TypeArray:
      return "a list";
    case XmlRpcValue::TypeStruct:
      return "a map";
    default:
      return "an unsupported value";
  }
}

std::string show(double value)
{
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

/// Reads the parameter tree of one private namespace, recording problems with
/// fully resolved key names.
class Reader
{
 public:
  Reader(const XmlRpcValue& tree, const std::string& ns, std::vector<ConfigProblem>* problems)
    : tree_(tree), ns_(ns.empty() || ns.back() != '/' ? ns + "/" : ns), problems_(problems)
  {
  }

  std::string resolve(const std::string& key) const { return ns_ + key; }

  void problem(const std::string& key, const std::string& reason) { problems_->push_back({ resolve(key), reason }); }

  /// The value at `key` ("a/b" walks into maps), or nullptr when it is absent.
  const XmlRpcValue* find(const std::string& key) const { return findParameter(tree_, key); }

  /// Reads a number (integers accepted). Missing and `required`: a problem.
  bool number(const std::string& key, const char* unit, double* out, bool required = true)
  {
    const XmlRpcValue* value = find(key);
    if (value == nullptr)
    {
      if (required)
        problem(key, std::string("is missing (a number [") + unit + "]; see config/default.yaml)");
      return false;
    }
    if (!toNumber(*value, out))
    {
      problem(key, std::string("must be a number [") + unit + "], got " + typeName(value->getType()));
      return false;
    }
    return true;
  }

  bool boolean(const std::string& key, bool* out)
  {
    const XmlRpcValue* value = find(key);
    if (value == nullptr)
    {
      problem(key, "is missing (true or false; see config/default.yaml)");
      return false;
    }
    if (value->getType() != XmlRpcValue::TypeBoolean)
    {
      problem(key, std::string("must be true or false, got ") + typeName(value->getType()));
      return false;
    }
    *out = static_cast<bool>(XmlRpcValue(*value));
    return true;
  }

  bool text(const std::string& key, std::string* out)
  {
    const XmlRpcValue* value = find(key);
    if (value == nullptr)
    {
      problem(key, "is missing (a string; see config/default.yaml)");
      return false;
    }
    if (value->getType() != XmlRpcValue::TypeString)
    {
      problem(key, std::string("must be a string, got ") + typeName(value->getType()));
      return false;
    }
    *out = static_cast<std::string>(XmlRpcValue(*value));
    return true;
  }

  /// Reads a list of exactly N finite numbers.
  template <int N>
  bool vector(const std::string& key, const char* unit, Eigen::Matrix<double, N, 1>* out, bool required = true)
  {
    const XmlRpcValue* value = find(key);
    const std::string expected = "a list of " + std::to_string(N) + " numbers [" + unit + "]";
    if (value == nullptr)
    {
      if (required)
        problem(key, "is missing (" + expected + "; see config/default.yaml)");
      return false;
    }
    if (value->getType() != XmlRpcValue::TypeArray)
    {
      problem(key, "must be " + expected + ", got " + typeName(value->getType()));
      return false;
    }
    if (value->size() != N)
    {
      problem(key, "must be " + expected + ", got a list of " + std::to_string(value->size()));
      return false;
    }
    Eigen::Matrix<double, N, 1> result;
    for (int i = 0; i < N; ++i)
    {
      if (!toNumber((*value)[i], &result[i]))
      {
        problem(key,
                "must be " + expected + ", element " + std::to_string(i) + " is " + typeName((*value)[i].getType()));
        return false;
      }
      if (!std::isfinite(result[i]))
      {
        problem(key, "must be " + expected + ", element " + std::to_string(i) + " is " + show(result[i]));
        return false;
      }
    }
    *out = result;
    return true;
  }

 private:
  static bool toNumber(const XmlRpcValue& value, double* out) { return parameterToNumber(value, out); }

  const XmlRpcValue& tree_;
  std::string ns_;
  std::vector<ConfigProblem>* problems_;
};

/// Keys the node reads, as "a/b" paths. Maps are walked into; anything else in
/// the namespace is reported as unknown.
const std::set<std::string>& knownKeys()
{
  // clang-format off
  static const std::set<std::string> keys = {
    // Model.
    "gravity", "mass", "arm_length", "thrust_coefficient", "torque_coefficient", "rotor_inertia",
    "gyro_rotor_inertia", "inertia/xx", "inertia/yy", "inertia/zz", "linear_drag/x", "linear_drag/y",
    "linear_drag/z", "motor_time_constant", "max_rotor_speed", "model", "integrator", "ground/enabled",
    "ground/height",
    // Node.
    "physics_rate", "odom_rate", "imu_rate", "tf_rate", "rotor_speeds_rate", "world_frame", "base_frame",
    "initial_position", "initial_rpy", "initial_rotor_speeds", "command_timeout", "output_queue_size",
    // Time.
    "publish_clock", "clock_rate", "real_time_factor", "lossless_real_time_factor", "start_paused", "lockstep",
    "lockstep_period",
    // Sensors and disturbances.
    "seed", "imu/gyroscope/noise_density", "imu/gyroscope/bias_random_walk", "imu/gyroscope/turn_on_bias",
    "imu/gyroscope/turn_on_bias_stddev", "imu/gyroscope/scale_factor_error", "imu/accelerometer/noise_density",
    "imu/accelerometer/bias_random_walk", "imu/accelerometer/turn_on_bias", "imu/accelerometer/turn_on_bias_stddev",
    "imu/accelerometer/scale_factor_error", "imu/orientation_noise", "odometry_sensor/enabled",
    "odometry_sensor/rate", "odometry_sensor/position_noise", "odometry_sensor/attitude_noise",
    "odometry_sensor/linear_velocity_noise", "odometry_sensor/angular_velocity_noise", "wind", "wrench_duration",
    "markers/enabled", "markers/rate",
    // Read by diagnostic_updater.
    "diagnostic_period",
  };
  // clang-format on
  return keys;
}

void collectKeys(const XmlRpcValue& node, const std::string& prefix, std::vector<std::string>* out)
{
  for (auto it = node.begin(); it != node.end(); ++it)
  {
    const std::string key = prefix.empty() ? it->first : prefix + "/" + it->first;
    if (knownKeys().count(key) != 0)
      continue;
    if (it->second.getType() == XmlRpcValue::TypeStruct)
    {
      bool is_prefix = false;
      for (const std::string& known : knownKeys())
        is_prefix = is_prefix || known.compare(0, key.size() + 1, key + "/") == 0;
      if (is_prefix)
      {
        collectKeys(it->second, key, out);
        continue;
      }
    }
    out->push_back(key);
  }
}

/// The ROS key of a field named by the core's validation (they are the same).
std::string keyOfCoreField(const std::string& field)
{
  return field;
}

}  // namespace

std::vector<ConfigProblem> loadSimulatorConfig(const XmlRpc::XmlRpcValue& tree, const std::string& ns, SimulatorConfig* config)
{
  std::vector<ConfigProblem> problems;
  Reader read(tree, ns, &problems);
  SimulatorConfig c;
  Parameters& p = c.params;

  read.number("gravity", "m/s^2", &p.gravity);
  read.number("mass", "kg", &p.mass);
  read.number("arm_length", "m", &p.arm_length);
  read.number("thrust_coefficient", "N s^2/rad^2", &p.thrust_coefficient);
  read.number("torque_coefficient", "N m s^2/rad^2", &p.torque_coefficient);
  const bool have_rotor_inertia = read.number("rotor_inertia", "kg m^2", &p.rotor_inertia);
  if (!read.number("gyro_rotor_inertia", "kg m^2", &p.gyro_rotor_inertia, false) && have_rotor_inertia &&
      read.find("gyro_rotor_inertia") == nullptr)
    p.gyro_rotor_inertia = p.rotor_inertia;  // I_r defaults to I_M
  read.number("inertia/xx", "kg m^2", &p.inertia.x());
  read.number("inertia/yy", "kg m^2", &p.inertia.y());
  read.number("inertia/zz", "kg m^2", &p.inertia.z());
  read.number("linear_drag/x", "kg/s", &p.linear_drag.x());
  read.number("linear_drag/y", "kg/s", &p.linear_drag.y());
  read.number("linear_drag/z", "kg/s", &p.linear_drag.z());
  read.number("motor_time_constant", "s", &p.motor_time_constant);
  read.number("max_rotor_speed", "rad/s", &p.max_rotor_speed);
  read.boolean("ground/enabled", &p.ground_enabled);
  read.number("ground/height", "m", &p.ground_height);

  // The core names its fields exactly as the keys; only report on values that were
  // read (a missing or mistyped key already has its problem).
  std::set<std::string> reported;
  for (const ConfigProblem& problem : problems)
    reported.insert(problem.key);
  for (const ParameterProblem& problem : p.validate())
  {
    const std::string key = keyOfCoreField(problem.field);
    if (reported.count(read.resolve(key)) == 0)
      read.problem(key, problem.reason);
  }

  // Rates: positive, finite, outputs not above the physics rate.
  const bool read_physics = read.number("physics_rate", "Hz", &c.physics_rate);
  // Only a valid physics rate bounds the other rates: a bad one is one error, not one per rate.
  const bool have_physics =
      read_physics && std::isfinite(c.physics_rate) && c.physics_rate >= 10.0 && c.physics_rate <= 100000.0;
  if (read_physics && !have_physics)
    read.problem("physics_rate", "must be in [10, 100000] Hz (got " + show(c.physics_rate) + ")");
  auto output_rate = [&](const char* key, double* rate, bool required)
  {
    if (!read.number(key, "Hz", rate, required))
      return false;
    if (!std::isfinite(*rate) || *rate <= 0.0)
      read.problem(key, "must be a positive rate [Hz] (got " + show(*rate) + ")");
    else if (have_physics && std::isfinite(c.physics_rate) && *rate > c.physics_rate)
      read.problem(key, "must not exceed physics_rate = " + show(c.physics_rate) + " Hz (got " + show(*rate) + ")");
    return true;
  };
  output_rate("odom_rate", &c.odom_rate, true);
  output_rate("imu_rate", &c.imu_rate, true);
  if (!output_rate("tf_rate", &c.tf_rate, false) && read.find("tf_rate") == nullptr)
    c.tf_rate = c.odom_rate;
  if (!output_rate("rotor_speeds_rate", &c.rotor_speeds_rate, false) && read.find("rotor_speeds_rate") == nullptr)
    c.rotor_speeds_rate = c.odom_rate;
  c.options.time_step = 1.0 / c.physics_rate;

  // Frames: tf2 frame ids, non-empty, without a leading slash, distinct.
  const bool have_world = read.text("world_frame", &c.world_frame);
  const bool have_base = read.text("base_frame", &c.base_frame);
  for (const auto& frame :
       { std::make_pair("world_frame", &c.world_frame), std::make_pair("base_frame", &c.base_frame) })
  {
    if (read.find(frame.first) == nullptr || read.find(frame.first)->getType() != XmlRpcValue::TypeString)
      continue;
    if (frame.second->empty())
      read.problem(frame.first, "must not be empty");
    else if ((*frame.second)[0] == '/')
      read.problem(frame.first, "must not start with '/' (tf2 frame ids have none; got \"" + *frame.second + "\")");
    else if (frame.second->find_first_of(" \t\n") != std::string::npos)
      read.problem(frame.first, "must not contain white space (got \"" + *frame.second + "\")");
  }
  if (have_world && have_base && !c.world_frame.empty() && c.world_frame == c.base_frame)
    read.problem("base_frame", "must differ from world_frame (both are \"" + c.world_frame + "\")");

  // Initial state.
  const bool have_position = read.vector<3>("initial_position", "m", &c.initial_position);
  read.vector<3>("initial_rpy", "rad", &c.initial_rpy);
  if (read.vector<4>("initial_rotor_speeds", "rad/s", &c.initial_rotor_speeds, false))
  {
    if ((c.initial_rotor_speeds.array() < 0.0).any())
      read.problem("initial_rotor_speeds", "must not be negative");
    else if (std::isfinite(p.max_rotor_speed) && (c.initial_rotor_speeds.array() > p.max_rotor_speed).any())
      read.problem("initial_rotor_speeds", "must not exceed max_rotor_speed = " + show(p.max_rotor_speed) + " rad/s");
  }
  if (have_position && p.ground_enabled && std::isfinite(p.ground_height) && c.initial_position.z() < p.ground_height)
  {
    read.problem("initial_position", "z = " + show(c.initial_position.z()) + " m is below ground/height = " +
                                         show(p.ground_height) + " m (disable ground/enabled or start higher)");
  }

  if (read.number("command_timeout", "s", &c.command_timeout) &&
      !(std::isfinite(c.command_timeout) && c.command_timeout >= 0.0))
    read.problem("command_timeout", "must be >= 0 [s] (0 = never; got " + show(c.command_timeout) + ")");

  std::string name;
  if (read.text("model", &name) && !parseDynamicsModel(name, &c.options.model))
    read.problem("model", "must be \"newton_euler\" or \"euler_lagrange\" (got \"" + name + "\")");
  if (read.text("integrator", &name) && !parseIntegratorType(name, &c.options.integrator))
    read.problem("integrator", "must be \"rk4\" or \"euler\" (got \"" + name + "\")");

  // Time.
  read.boolean("publish_clock", &c.publish_clock);
  if (read.number("clock_rate", "Hz", &c.clock_rate))
  {
    if (!std::isfinite(c.clock_rate) || c.clock_rate <= 0.0)
      read.problem("clock_rate", "must be a positive rate [Hz] (got " + show(c.clock_rate) + ")");
    else if (have_physics && std::isfinite(c.physics_rate) && c.clock_rate > c.physics_rate)
      read.problem("clock_rate",
                   "must not exceed physics_rate = " + show(c.physics_rate) + " Hz (got " + show(c.clock_rate) + ")");
  }
  if (read.number("real_time_factor", "", &c.real_time_factor) &&
      !(std::isfinite(c.real_time_factor) && c.real_time_factor >= 0.0))
    read.problem("real_time_factor",
                 "must be >= 0 (1 = real time, 0 = as fast as possible; got " + show(c.real_time_factor) + ")");
  if (read.number("lossless_real_time_factor", "", &c.lossless_real_time_factor) &&
      !(std::isfinite(c.lossless_real_time_factor) && c.lossless_real_time_factor > 0.0))
    read.problem("lossless_real_time_factor", "must be > 0 (got " + show(c.lossless_real_time_factor) + ")");
  read.boolean("start_paused", &c.start_paused);
  read.boolean("lockstep", &c.lockstep);
  if (read.number("lockstep_period", "s", &c.lockstep_period))
  {
    const double steps = c.lockstep_period * c.physics_rate;
    if (!std::isfinite(c.lockstep_period) || c.lockstep_period <= 0.0)
      read.problem("lockstep_period", "must be > 0 [s] (got " + show(c.lockstep_period) + ")");
    else if (have_physics && std::isfinite(steps) &&
             (std::abs(steps - std::round(steps)) > 1e-6 * std::max(1.0, steps) || std::round(steps) < 1.0))
      read.problem("lockstep_period", "must be a whole number of physics steps (1 / physics_rate = " +
                                          show(1.0 / c.physics_rate) + " s; got " + show(c.lockstep_period) + " s)");
    else if (std::isfinite(steps))
      c.lockstep_steps = static_cast<int>(std::lround(steps));
  }
  double queue = 0.0;
  if (read.number("output_queue_size", "messages", &queue, false))
  {
    if (!(std::isfinite(queue) && queue >= 1.0 && queue <= 1e6 && queue == std::floor(queue)))
      read.problem("output_queue_size", "must be a whole number in [1, 1000000] (got " + show(queue) + ")");
    else
      c.output_queue_size = static_cast<int>(queue);
  }

  // Sensors (optional: absent = noise-free) and disturbances.
  double seed = 0.0;
  if (read.number("seed", "", &seed, false) &&
      !(std::isfinite(seed) && seed >= 0.0 && seed == std::floor(seed) && seed <= 9007199254740992.0))
    read.problem("seed", "must be a whole number >= 0 (got " + show(seed) + ")");
  else
    c.seed = static_cast<std::uint64_t>(seed);
  for (const char* sensor : { "gyroscope", "accelerometer" })
  {
    InertialSensorNoise& n = std::string(sensor) == "gyroscope" ? c.imu_noise.gyroscope : c.imu_noise.accelerometer;
    const bool gyro = std::string(sensor) == "gyroscope";
    const std::string base = std::string("imu/") + sensor + "/";
    read.vector<3>(base + "noise_density", gyro ? "rad/s/sqrt(Hz)" : "m/s^2/sqrt(Hz)", &n.noise_density, false);
    read.vector<3>(base + "bias_random_walk", gyro ? "rad/s^2/sqrt(Hz)" : "m/s^3/sqrt(Hz)", &n.bias_random_walk, false);
    read.vector<3>(base + "turn_on_bias", gyro ? "rad/s" : "m/s^2", &n.turn_on_bias, false);
    read.vector<3>(base + "turn_on_bias_stddev", gyro ? "rad/s" : "m/s^2", &n.turn_on_bias_stddev, false);
    read.vector<3>(base + "scale_factor_error", "1", &n.scale_factor_error, false);
  }
  read.vector<3>("imu/orientation_noise", "rad", &c.imu_noise.orientation_noise, false);
  for (const ParameterProblem& problem : c.imu_noise.validate())
    read.problem(problem.field, problem.reason);
  {
    const XmlRpcValue* enabled = read.find("odometry_sensor/enabled");
    if (enabled != nullptr)
      read.boolean("odometry_sensor/enabled", &c.odometry_sensor_enabled);
  }
  if (read.number("odometry_sensor/rate", "Hz", &c.odometry_sensor_rate, false))
  {
    if (!std::isfinite(c.odometry_sensor_rate) || c.odometry_sensor_rate <= 0.0)
      read.problem("odometry_sensor/rate", "must be a positive rate [Hz] (got " + show(c.odometry_sensor_rate) + ")");
    else if (have_physics && std::isfinite(c.physics_rate) && c.odometry_sensor_rate > c.physics_rate)
      read.problem("odometry_sensor/rate", "must not exceed physics_rate = " + show(c.physics_rate) + " Hz");
  }
  read.vector<3>("odometry_sensor/position_noise", "m", &c.odometry_noise.position_noise, false);
  read.vector<3>("odometry_sensor/attitude_noise", "rad", &c.odometry_noise.attitude_noise, false);
  read.vector<3>("odometry_sensor/linear_velocity_noise", "m/s", &c.odometry_noise.linear_velocity_noise, false);
  read.vector<3>("odometry_sensor/angular_velocity_noise", "rad/s", &c.odometry_noise.angular_velocity_noise, false);
  for (const ParameterProblem& problem : c.odometry_noise.validate())
    read.problem(problem.field, problem.reason);
  read.vector<3>("wind", "m/s", &c.wind, false);
  if (read.number("wrench_duration", "s", &c.wrench_duration, false) &&
      !(std::isfinite(c.wrench_duration) && c.wrench_duration >= 0.0))
    read.problem("wrench_duration",
                 "must be >= 0 [s] (0 = until the next wrench; got " + show(c.wrench_duration) + ")");

  if (read.find("markers/enabled") != nullptr)
    read.boolean("markers/enabled", &c.markers_enabled);
  if (read.number("markers/rate", "Hz", &c.markers_rate, false) &&
      !(std::isfinite(c.markers_rate) && c.markers_rate > 0.0 && (!have_physics || c.markers_rate <= c.physics_rate)))
    read.problem("markers/rate",
                 "must be a positive rate [Hz], at most physics_rate (got " + show(c.markers_rate) + ")");

  if (problems.empty())
    *config = c;
  return problems;
}

State initialState(const SimulatorConfig& config)
{
  State state;
  state.position = config.initial_position;
  state.orientation = quaternionFromEuler(config.initial_rpy);
  state.rotor_speeds = config.initial_rotor_speeds;
  return state;
}

std::vector<std::string> unknownKeys(const XmlRpc::XmlRpcValue& tree, const std::string& ns)
{
  std::vector<std::string> keys;
  if (tree.getType() == XmlRpc::XmlRpcValue::TypeStruct)
    collectKeys(tree, "", &keys);
  const std::string prefix = ns.empty() || ns.back() != '/' ? ns + "/" : ns;
  for (std::string& key : keys)
    key = prefix + key;
  return keys;
}

std::string formatConfigProblems(const std::vector<ConfigProblem>& problems)
{
  std::string text;
  for (const ConfigProblem& problem : problems)
    text += "  " + problem.key + ": " + problem.reason + "\n";
  return text;
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
