#include "quadcopter_sim/ros/config/simulator_config.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <tuple>

#include "quadcopter_sim/rotation.h"
#include "quadcopter_sim/ros/config/fault_config.h"
#include "quadcopter_sim/ros/engine/engine.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using XmlRpc::XmlRpcValue;

std::vector<double> v3(const Eigen::Vector3d& v)
{
  return { v.x(), v.y(), v.z() };
}

/// The mounted sensors: key prefix and the mount in SensorSuiteConfig.
struct MountKey
{
  const char* prefix;
  SensorMount SensorSuiteConfig::*mount;
};
const std::vector<MountKey>& mountKeys()
{
  static const std::vector<MountKey> keys = { { "imu", &SensorSuiteConfig::imu_mount },
                                              { "odometry_sensor", &SensorSuiteConfig::odometry_mount },
                                              { "gnss", &SensorSuiteConfig::gnss_mount },
                                              { "baro", &SensorSuiteConfig::baro_mount },
                                              { "mag", &SensorSuiteConfig::mag_mount },
                                              { "range", &SensorSuiteConfig::range_mount } };
  return keys;
}

ParameterTable makeSimulatorTable()
{
  // The defaults are those of the structs (Parameters is Table 1 of the paper), so
  // the core, the loader and config/default.yaml (test_parameter_table) agree.
  const Parameters p;
  const SimulatorConfig c;
  const Range any = Range::finite();
  const Range positive = Range::positive();
  const Range non_negative = Range::nonNegative();
  std::vector<ParameterSpec> specs = {
    // Model (eqs. 6-11, 21).
    realParameter("gravity", "m/s^2", p.gravity, non_negative, "g"),
    realParameter("mass", "kg", p.mass, positive, "m"),
    realParameter("arm_length", "m", p.arm_length, positive, "l, rotor axis to centre of mass"),
    realParameter("thrust_coefficient", "N s^2/rad^2", p.thrust_coefficient, positive, "k, rotor thrust k w^2 (eq. 6)"),
    realParameter("torque_coefficient", "N m s^2/rad^2", p.torque_coefficient, non_negative,
                  "b, rotor drag torque b w^2 (eq. 6)"),
    realParameter("rotor_inertia", "kg m^2", p.rotor_inertia, non_negative, "I_M of the I_M dw/dt yaw torque (eq. 6)"),
    defaultFrom(realParameter("gyro_rotor_inertia", "kg m^2", p.gyro_rotor_inertia, non_negative,
                              "I_r of the gyroscopic term (eq. 11)"),
                "rotor_inertia"),
    realParameter("inertia/xx", "kg m^2", p.inertia.x(), positive, "I_xx, principal moment (eq. 5)"),
    realParameter("inertia/yy", "kg m^2", p.inertia.y(), positive, "I_yy"),
    realParameter("inertia/zz", "kg m^2", p.inertia.z(), positive, "I_zz"),
    realParameter("linear_drag/x", "kg/s", p.linear_drag.x(), non_negative, "A_x, air drag -A v / m (eq. 21)"),
    realParameter("linear_drag/y", "kg/s", p.linear_drag.y(), non_negative, "A_y"),
    realParameter("linear_drag/z", "kg/s", p.linear_drag.z(), non_negative, "A_z"),
    realParameter("motor_time_constant", "s", p.motor_time_constant, non_negative,
                  "first-order motor lag; 0 = ideal motors, as in the paper"),
    realParameter("max_rotor_speed", "rad/s", p.max_rotor_speed, positive,
                  "rotor commands are clamped to [0, max]; at least the hover speed"),
    stringParameter("model", "newton_euler", { "newton_euler", "euler_lagrange" },
                    "rotational dynamics: quaternion Newton-Euler (eqs. 9-11) or Euler-Lagrange (eqs. 13-20)"),
    stringParameter("integrator", "rk4", { "rk4", "euler" }, "fixed-step integrator"),
    booleanParameter("ground/enabled", p.ground_enabled, "a horizontal ground plane exists"),
    realParameter("ground/height", "m", p.ground_height, any, "its z in the world frame"),
    // Timing.
    realParameter("physics_rate", "Hz", c.physics_rate, Range::closed(10.0, 100000.0),
                  "physics steps per second of simulated time"),
    realParameter("odom_rate", "Hz", c.odom_rate, positive, "odom publication rate, <= physics_rate"),
    realParameter("imu_rate", "Hz", c.imu_rate, positive, "imu publication rate, <= physics_rate"),
    defaultFrom(realParameter("tf_rate", "Hz", c.tf_rate, positive, "world -> body tf rate, <= physics_rate"),
                "odom_rate"),
    defaultFrom(
        realParameter("rotor_speeds_rate", "Hz", c.rotor_speeds_rate, positive, "rotor_speeds rate, <= physics_rate"),
        "odom_rate"),
    realParameter("command_timeout", "s", c.command_timeout, non_negative,
                  "simulated time without a valid command before the command becomes zero; 0 = never"),
    // Frames.
    stringParameter("world_frame", c.world_frame, {}, "tf frame of the world (ENU); not empty, no leading /"),
    stringParameter("base_frame", c.base_frame, {}, "tf frame of the body (FLU); differs from world_frame"),
    // Initial state.
    vectorParameter("initial_position", "m", v3(c.initial_position), any,
                    "[x, y, z] in the world frame; not below ground/height"),
    vectorParameter("initial_rpy", "rad", v3(c.initial_rpy), any, "[roll, pitch, yaw], Z-Y-X (eq. 3)"),
    vectorParameter(
        "initial_rotor_speeds", "rad/s",
        { c.initial_rotor_speeds[0], c.initial_rotor_speeds[1], c.initial_rotor_speeds[2], c.initial_rotor_speeds[3] },
        non_negative, "rotor speeds and command at start, <= max_rotor_speed"),
    // Time (docs/time.md).
    booleanParameter("publish_clock", c.publish_clock, "the node is the time source and publishes /clock"),
    realParameter("clock_rate", "Hz", c.clock_rate, positive, "/clock messages per simulated second, <= physics_rate"),
    realParameter("clock_wall_rate", "Hz", c.clock_wall_rate, non_negative,
                  "> 0: faster than real time at most this many /clock per wall second, in lockstep one per period; "
                  "0 = at clock_rate"),
    realParameter("real_time_factor", "", c.real_time_factor, non_negative,
                  "simulated seconds per wall second; 0 = as fast as possible without losing messages"),
    realParameter("lossless_real_time_factor", "", c.lossless_real_time_factor, positive,
                  "the factor that real_time_factor 0 runs at (docs/benchmarks.md)"),
    booleanParameter("start_paused", c.start_paused, "start paused"),
    booleanParameter("lockstep", c.lockstep, "advance one lockstep_period per command"),
    realParameter("lockstep_period", "s", c.lockstep_period, positive,
                  "simulated time per command in lockstep; a whole number of physics steps"),
    integerParameter("output_queue_size", "messages", c.output_queue_size, Range::closed(1.0, 1e6),
                     "publisher queue length"),
    // Sensors and disturbances (docs/noise.md).
    integerParameter("seed", "", static_cast<double>(c.seed), Range::closed(0.0, 9007199254740992.0),
                     "seeds every random generator; same seed, same samples"),
    booleanParameter("noise_enabled", c.noise_enabled,
                     "sensor noise as configured at start (also a dynamic_reconfigure knob); false = every sensor "
                     "reads the truth"),
  };
  const ImuNoiseParameters imu;
  for (const char* sensor : { "gyroscope", "accelerometer" })
  {
    const bool gyro = std::string(sensor) == "gyroscope";
    const InertialSensorNoise& n = gyro ? imu.gyroscope : imu.accelerometer;
    const std::string base = std::string("imu/") + sensor + "/";
    specs.push_back(vectorParameter(base + "noise_density", gyro ? "rad/s/sqrt(Hz)" : "m/s^2/sqrt(Hz)",
                                    v3(n.noise_density), non_negative, "white noise density per axis"));
    specs.push_back(vectorParameter(base + "bias_random_walk", gyro ? "rad/s^2/sqrt(Hz)" : "m/s^3/sqrt(Hz)",
                                    v3(n.bias_random_walk), non_negative, "bias random walk per axis"));
    specs.push_back(vectorParameter(base + "turn_on_bias", gyro ? "rad/s" : "m/s^2", v3(n.turn_on_bias), any,
                                    "fixed turn-on bias per axis"));
    specs.push_back(vectorParameter(base + "turn_on_bias_stddev", gyro ? "rad/s" : "m/s^2", v3(n.turn_on_bias_stddev),
                                    non_negative, "random turn-on bias per axis, drawn at start and reset"));
    specs.push_back(
        vectorParameter(base + "scale_factor_error", "1", v3(n.scale_factor_error), any, "reads (1 + s) truth"));
  }
  const OdometryNoiseParameters odometry;
  const std::vector<ParameterSpec> more = {
    vectorParameter("imu/orientation_noise", "rad", v3(imu.orientation_noise), non_negative,
                    "orientation error about world x, y, z, std dev"),
    booleanParameter("odometry_sensor/enabled", c.odometry_sensor_enabled, "publish odometry_sensor/odom"),
    realParameter("odometry_sensor/rate", "Hz", c.odometry_sensor_rate, positive, "<= physics_rate"),
    vectorParameter("odometry_sensor/position_noise", "m", v3(odometry.position_noise), non_negative,
                    "world frame, std dev"),
    vectorParameter("odometry_sensor/attitude_noise", "rad", v3(odometry.attitude_noise), non_negative,
                    "about world x, y, z, std dev"),
    vectorParameter("odometry_sensor/linear_velocity_noise", "m/s", v3(odometry.linear_velocity_noise), non_negative,
                    "body frame, std dev"),
    vectorParameter("odometry_sensor/angular_velocity_noise", "rad/s", v3(odometry.angular_velocity_noise),
                    non_negative, "body frame, std dev"),
    // The sensor suite (docs/noise.md): where the world is, then each sensor.
    vectorParameter("geodetic_origin", "deg, deg, m",
                    { c.sensors.geodetic_origin.latitude_deg, c.sensors.geodetic_origin.longitude_deg,
                      c.sensors.geodetic_origin.altitude_m },
                    any, "[latitude, longitude, altitude above WGS-84] of the world frame's origin (ENU)"),
    booleanParameter("gnss/enabled", c.gnss.enabled, "publish gnss/fix (NavSatFix) and gnss/vel"),
    realParameter("gnss/rate", "Hz", c.gnss.rate, positive, "<= physics_rate"),
    realParameter("gnss/delay", "s", c.gnss.delay, non_negative,
                  "from measurement to publication; a whole number of physics steps"),
    realParameter("gnss/horizontal_noise", "m", c.sensors.gnss.horizontal_noise, non_negative,
                  "white position noise std dev, east and north"),
    realParameter("gnss/vertical_noise", "m", c.sensors.gnss.vertical_noise, non_negative, "white, up"),
    realParameter("gnss/horizontal_drift", "m", c.sensors.gnss.horizontal_drift, non_negative,
                  "Gauss-Markov error, stationary std dev, east and north"),
    realParameter("gnss/vertical_drift", "m", c.sensors.gnss.vertical_drift, non_negative, "Gauss-Markov, up"),
    realParameter("gnss/correlation_time", "s", c.sensors.gnss.correlation_time, positive,
                  "tau of the Gauss-Markov error"),
    realParameter("gnss/horizontal_velocity_noise", "m/s", c.sensors.gnss.horizontal_velocity_noise, non_negative,
                  "white velocity noise, east and north"),
    realParameter("gnss/vertical_velocity_noise", "m/s", c.sensors.gnss.vertical_velocity_noise, non_negative,
                  "white velocity noise, up"),
    booleanParameter("baro/enabled", c.baro.enabled, "publish baro/pressure (sensor_msgs/FluidPressure)"),
    realParameter("baro/rate", "Hz", c.baro.rate, positive, "<= physics_rate"),
    realParameter("baro/delay", "s", c.baro.delay, non_negative,
                  "from measurement to publication; a whole number of physics steps"),
    realParameter("baro/noise", "Pa", c.sensors.baro.noise, non_negative, "white noise std dev per sample"),
    realParameter("baro/bias_random_walk", "Pa/sqrt(s)", c.sensors.baro.bias_random_walk, non_negative,
                  "bias random walk density"),
    realParameter("baro/turn_on_bias", "Pa", c.sensors.baro.turn_on_bias, any, "bias at start and reset"),
    realParameter("baro/sea_level_pressure", "Pa", c.sensors.baro.sea_level_pressure, positive,
                  "p0 of the International Standard Atmosphere"),
    realParameter("baro/sea_level_temperature", "K", c.sensors.baro.sea_level_temperature, positive,
                  "T0 of the International Standard Atmosphere"),
    booleanParameter("mag/enabled", c.mag.enabled, "publish mag (sensor_msgs/MagneticField)"),
    realParameter("mag/rate", "Hz", c.mag.rate, positive, "<= physics_rate"),
    realParameter("mag/delay", "s", c.mag.delay, non_negative, "a whole number of physics steps"),
    realParameter("mag/declination", "rad", c.sensors.mag.declination, any,
                  "of the world field, east positive (default: WMM2025 at the default origin)"),
    realParameter("mag/inclination", "rad", c.sensors.mag.inclination, any, "of the world field, down positive"),
    realParameter("mag/intensity", "T", c.sensors.mag.intensity, non_negative, "of the world field"),
    vectorParameter("mag/noise", "T", v3(c.sensors.mag.noise), non_negative, "white noise std dev per sensor axis"),
    vectorParameter("mag/hard_iron", "T", v3(c.sensors.mag.hard_iron), any, "constant bias, sensor frame"),
    vectorParameter("mag/soft_iron", "1",
                    { c.sensors.mag.soft_iron(0, 0), c.sensors.mag.soft_iron(0, 1), c.sensors.mag.soft_iron(0, 2),
                      c.sensors.mag.soft_iron(1, 0), c.sensors.mag.soft_iron(1, 1), c.sensors.mag.soft_iron(1, 2),
                      c.sensors.mag.soft_iron(2, 0), c.sensors.mag.soft_iron(2, 1), c.sensors.mag.soft_iron(2, 2) },
                    any, "3x3 matrix S, row-major: reads S R^T B + hard_iron"),
    booleanParameter("range/enabled", c.range.enabled, "publish range (sensor_msgs/Range) to the ground plane"),
    realParameter("range/rate", "Hz", c.range.rate, positive, "<= physics_rate"),
    realParameter("range/delay", "s", c.range.delay, non_negative, "a whole number of physics steps"),
    realParameter("range/min_range", "m", c.sensors.range.min_range, non_negative, "closer reads -Inf (REP 117)"),
    realParameter("range/max_range", "m", c.sensors.range.max_range, positive, "farther or no return reads +Inf"),
    realParameter("range/field_of_view", "rad", c.sensors.range.field_of_view, positive, "of the cone, (0, pi)"),
    integerParameter("range/radiation_type", "", c.sensors.range.radiation_type, Range::closed(0.0, 1.0),
                     "0 ultrasound, 1 infrared (sensor_msgs/Range)"),
    realParameter("range/noise", "m", c.sensors.range.noise, non_negative, "white noise std dev"),
    vectorParameter("wind", "m/s", v3(c.wind), any, "constant wind in the world frame (eq. 21); also topic wind"),
    realParameter("wrench_duration", "s", c.wrench_duration, non_negative,
                  "how long an external_wrench acts; 0 = until the next one"),
    booleanParameter("markers/enabled", c.markers_enabled, "publish the airframe on markers (rviz)"),
    realParameter("markers/rate", "Hz", c.markers_rate, positive, "<= physics_rate"),
    // Plausibility (inputs beyond these are rejected; generous defaults).
    realParameter("limits/max_position", "m", c.limits.max_position, positive, "largest position norm"),
    realParameter("limits/max_velocity", "m/s", c.limits.max_velocity, positive, "largest speed"),
    realParameter("limits/max_body_rate", "rad/s", c.limits.max_body_rate, positive, "largest body rate norm"),
    realParameter("limits/max_wind", "m/s", c.limits.max_wind, positive, "largest wind speed"),
    realParameter("limits/max_external_force", "N", c.limits.max_external_force, positive,
                  "largest external force norm"),
    realParameter("limits/max_external_torque", "N m", c.limits.max_external_torque, positive,
                  "largest external torque norm"),
    // Faults to test against (docs/faults.md).
    listParameter("faults", "{at [s], target, type, value, duration [s]}",
                  "the fault schedule: each entry acts from the physics step of at for duration (0 = until "
                  "cleared); target rotor/1..4, imu, odometry_sensor, gnss, baro, mag, range; type and value as "
                  "~inject_fault"),
  };
  specs.insert(specs.end(), more.begin(), more.end());
  // Where each sensor sits in the body (docs/noise.md, mounting).
  for (const MountKey& m : mountKeys())
  {
    const SensorMount& mount = c.sensors.*(m.mount);
    const bool range = std::string(m.prefix) == "range";
    specs.push_back(stringParameter(std::string(m.prefix) + "/frame", range ? mount.frame : "", {},
                                    range ? "tf frame of its messages, on /tf_static from base_frame" :
                                            "tf frame of its messages; empty = base_frame (then at the centre of mass, "
                                            "body axes), else on /tf_static from base_frame"));
    specs.push_back(vectorParameter(std::string(m.prefix) + "/position", "m", v3(mount.position), any,
                                    "its origin in the base frame: the lever arm"));
    specs.push_back(vectorParameter(std::string(m.prefix) + "/rpy", "rad", v3(mount.rpy), any,
                                    range ? "its axes in the base frame, Z-Y-X; the ray is its +x (default down)" :
                                            "its axes in the base frame, Z-Y-X (eq. 3)"));
  }
  // diagnostic_period is read by diagnostic_updater in the same namespace, record/* by the
  // node (its own recording, README); the others
  // are written there by the dynamic_reconfigure server (cfg/SimulatorReconfigure.cfg).
  return ParameterTable(std::move(specs), { "diagnostic_period", "record", "paused", "wind_x", "wind_y", "wind_z",
                                            "markers_enabled" });
}

}  // namespace

const ParameterTable& simulatorParameterTable()
{
  static const ParameterTable table = makeSimulatorTable();
  return table;
}

namespace
{
/// The model (Table 1; eqs. 6-11, 21) and the core's own checks of it (e.g. the hover
/// speed, the inertia's triangle inequality), whose fields are named as the keys.
void readModel(ParameterReader& read, Parameters* p)
{
  read.read("gravity", &p->gravity);
  read.read("mass", &p->mass);
  read.read("arm_length", &p->arm_length);
  read.read("thrust_coefficient", &p->thrust_coefficient);
  read.read("torque_coefficient", &p->torque_coefficient);
  read.read("rotor_inertia", &p->rotor_inertia);
  p->gyro_rotor_inertia = p->rotor_inertia;  // I_r defaults to I_M
  read.read("gyro_rotor_inertia", &p->gyro_rotor_inertia);
  read.read("inertia/xx", &p->inertia.x());
  read.read("inertia/yy", &p->inertia.y());
  read.read("inertia/zz", &p->inertia.z());
  read.read("linear_drag/x", &p->linear_drag.x());
  read.read("linear_drag/y", &p->linear_drag.y());
  read.read("linear_drag/z", &p->linear_drag.z());
  read.read("motor_time_constant", &p->motor_time_constant);
  read.read("max_rotor_speed", &p->max_rotor_speed);
  read.read("ground/enabled", &p->ground_enabled);
  read.read("ground/height", &p->ground_height);
  for (const ParameterProblem& problem : p->validate())
    read.problem(problem.field, problem.reason);  // a key already reported is not reported twice
}

/// Reads the rate `key` into *rate; a rate above `physics_rate` is a problem (0: the
/// physics rate is not valid, and nothing is compared with it).
void readRateUpToPhysics(ParameterReader& read, const std::string& key, double physics_rate, double* rate)
{
  if (read.read(key, rate) && physics_rate > 0.0 && *rate > physics_rate)
    read.problem(key, "must not exceed physics_rate = " + formatNumber(physics_rate) + " Hz (got " +
                          formatNumber(*rate) + ")");
}

/// physics_rate and the rates of odom, imu, tf and rotor_speeds (none above the
/// physics rate; a bad physics rate is one problem, not one more for every rate
/// compared with it). Returns the physics rate to compare other rates with: 0 when
/// it is not valid.
double readRates(ParameterReader& read, SimulatorConfig* c)
{
  const double physics_rate = read.read("physics_rate", &c->physics_rate) ? c->physics_rate : 0.0;
  readRateUpToPhysics(read, "odom_rate", physics_rate, &c->odom_rate);
  readRateUpToPhysics(read, "imu_rate", physics_rate, &c->imu_rate);
  // tf and rotor_speeds default to odom_rate, already checked when they are absent.
  c->tf_rate = c->odom_rate;
  readRateUpToPhysics(read, "tf_rate", read.present("tf_rate") ? physics_rate : 0.0, &c->tf_rate);
  c->rotor_speeds_rate = c->odom_rate;
  readRateUpToPhysics(read, "rotor_speeds_rate", read.present("rotor_speeds_rate") ? physics_rate : 0.0,
                      &c->rotor_speeds_rate);
  c->options.time_step = 1.0 / c->physics_rate;
  return physics_rate;
}

/// The tf2 frame ids: not empty, without a leading slash or white space, distinct.
void readFrames(ParameterReader& read, SimulatorConfig* c)
{
  const bool have_world = read.read("world_frame", &c->world_frame);
  const bool have_base = read.read("base_frame", &c->base_frame);
  for (const auto& frame : { std::make_tuple("world_frame", &c->world_frame, have_world),
                             std::make_tuple("base_frame", &c->base_frame, have_base) })
  {
    const std::string& name = *std::get<1>(frame);
    if (!std::get<2>(frame))
      continue;
    if (name.empty())
      read.problem(std::get<0>(frame), "must not be empty");
    else if (name[0] == '/')
      read.problem(std::get<0>(frame), "must not start with '/' (tf2 frame ids have none; got \"" + name + "\")");
    else if (name.find_first_of(" \t\n") != std::string::npos)
      read.problem(std::get<0>(frame), "must not contain white space (got \"" + name + "\")");
  }
  if (have_world && have_base && !c->world_frame.empty() && c->world_frame == c->base_frame)
    read.problem("base_frame", "must differ from world_frame (both are \"" + c->world_frame + "\")");
}

/// The initial position (not below the ground), attitude and rotor speeds (at most
/// max_rotor_speed).
void readInitialState(ParameterReader& read, SimulatorConfig* c)
{
  const Parameters& p = c->params;
  const bool have_position = read.read("initial_position", &c->initial_position);
  read.read("initial_rpy", &c->initial_rpy);
  if (read.read("initial_rotor_speeds", &c->initial_rotor_speeds) && std::isfinite(p.max_rotor_speed) &&
      (c->initial_rotor_speeds.array() > p.max_rotor_speed).any())
    read.problem("initial_rotor_speeds",
                 "must not exceed max_rotor_speed = " + formatNumber(p.max_rotor_speed) + " rad/s");
  if (have_position && p.ground_enabled && std::isfinite(p.ground_height) && c->initial_position.z() < p.ground_height)
  {
    read.problem("initial_position", "z = " + formatNumber(c->initial_position.z()) + " m is below ground/height = " +
                                         formatNumber(p.ground_height) + " m (disable ground/enabled or start higher)");
  }
}

/// The command watchdog, the dynamics model and the integrator.
void readStepping(ParameterReader& read, SimulatorConfig* c)
{
  read.read("command_timeout", &c->command_timeout);
  std::string name;
  if (read.read("model", &name))
    parseDynamicsModel(name, &c->options.model);
  if (read.read("integrator", &name))
    parseIntegratorType(name, &c->options.integrator);
}

/// Time (docs/time.md): /clock, the real-time factor, pause, lockstep (a whole number
/// of physics steps per period) and the publishers' queue.
void readTime(ParameterReader& read, double physics_rate, SimulatorConfig* c)
{
  read.read("publish_clock", &c->publish_clock);
  readRateUpToPhysics(read, "clock_rate", physics_rate, &c->clock_rate);
  read.read("clock_wall_rate", &c->clock_wall_rate);
  read.read("real_time_factor", &c->real_time_factor);
  read.read("lossless_real_time_factor", &c->lossless_real_time_factor);
  read.read("start_paused", &c->start_paused);
  read.read("lockstep", &c->lockstep);
  if (read.read("lockstep_period", &c->lockstep_period) && physics_rate > 0.0)
  {
    const double steps = c->lockstep_period * physics_rate;
    if (std::abs(steps - std::round(steps)) > 1e-6 * std::max(1.0, steps) || std::round(steps) < 1.0)
      read.problem("lockstep_period", "must be a whole number of physics steps (1 / physics_rate = " +
                                          formatNumber(1.0 / physics_rate) + " s; got " +
                                          formatNumber(c->lockstep_period) + " s)");
    else
      c->lockstep_steps = static_cast<int>(std::lround(steps));
  }
  read.read("output_queue_size", &c->output_queue_size);
}

/// Sensors and disturbances (docs/noise.md): the seed, the IMU's and the odometry
/// sensor's noise (with the core's checks), wind and the wrench's duration.
void readSensors(ParameterReader& read, double physics_rate, SimulatorConfig* c)
{
  read.read("seed", &c->seed);
  read.read("noise_enabled", &c->noise_enabled);
  for (const char* sensor : { "gyroscope", "accelerometer" })
  {
    InertialSensorNoise& n = std::string(sensor) == "gyroscope" ? c->imu_noise.gyroscope : c->imu_noise.accelerometer;
    const std::string base = std::string("imu/") + sensor + "/";
    read.read(base + "noise_density", &n.noise_density);
    read.read(base + "bias_random_walk", &n.bias_random_walk);
    read.read(base + "turn_on_bias", &n.turn_on_bias);
    read.read(base + "turn_on_bias_stddev", &n.turn_on_bias_stddev);
    read.read(base + "scale_factor_error", &n.scale_factor_error);
  }
  read.read("imu/orientation_noise", &c->imu_noise.orientation_noise);
  for (const ParameterProblem& problem : c->imu_noise.validate())
    read.problem(problem.field, problem.reason);
  read.read("odometry_sensor/enabled", &c->odometry_sensor_enabled);
  readRateUpToPhysics(read, "odometry_sensor/rate", physics_rate, &c->odometry_sensor_rate);
  read.read("odometry_sensor/position_noise", &c->odometry_noise.position_noise);
  read.read("odometry_sensor/attitude_noise", &c->odometry_noise.attitude_noise);
  read.read("odometry_sensor/linear_velocity_noise", &c->odometry_noise.linear_velocity_noise);
  read.read("odometry_sensor/angular_velocity_noise", &c->odometry_noise.angular_velocity_noise);
  for (const ParameterProblem& problem : c->odometry_noise.validate())
    read.problem(problem.field, problem.reason);
  read.read("wind", &c->wind);
  read.read("wrench_duration", &c->wrench_duration);
}

/// One sensor stream's switch, rate (<= physics_rate) and delay (a whole number of
/// physics steps, OutputRates' rule).
void readSensorStream(ParameterReader& read, const std::string& name, double physics_rate, SensorStreamRate* s)
{
  read.read(name + "/enabled", &s->enabled);
  readRateUpToPhysics(read, name + "/rate", physics_rate, &s->rate);
  if (read.read(name + "/delay", &s->delay) && physics_rate > 0.0)
  {
    OutputRates rates;
    rates.physics_rate = physics_rate;
    rates.baro.delay = s->delay;
    for (const ParameterProblem& problem : rates.validate())
      if (problem.field == "baro/delay")
        read.problem(name + "/delay", problem.reason);
  }
}

/// The mounts of every sensor: an absent frame is the base frame, which a sensor away
/// from the centre of mass or turned may not use (its messages would claim the body's
/// axes).
void readMounts(ParameterReader& read, SimulatorConfig* c)
{
  for (const MountKey& m : mountKeys())
  {
    SensorMount& mount = c->sensors.*(m.mount);
    const std::string prefix = m.prefix;
    if (prefix != "range")
      mount.frame = c->base_frame;
    std::string frame;
    if (read.read(prefix + "/frame", &frame) && !frame.empty())
      mount.frame = frame;
    read.read(prefix + "/position", &mount.position);
    read.read(prefix + "/rpy", &mount.rpy);
    const bool moved = !mount.position.isZero(0.0) || !mount.rpy.isZero(0.0);
    if (moved && mount.frame == c->base_frame)
      read.problem(prefix + "/frame", "must name a frame of its own (not base_frame \"" + c->base_frame +
                                          "\") when " + prefix + "/position or " + prefix + "/rpy is set");
    if (mount.frame == c->world_frame && mount.frame != c->base_frame)
      read.problem(prefix + "/frame", "must differ from world_frame (\"" + c->world_frame + "\")");
  }
}

/// The GNSS receiver, barometer, magnetometer and rangefinder (docs/noise.md), with the
/// core's checks.
void readSensorSuite(ParameterReader& read, double physics_rate, SimulatorConfig* c)
{
  Eigen::Vector3d origin;
  if (read.read("geodetic_origin", &origin))
  {
    c->sensors.geodetic_origin.latitude_deg = origin.x();
    c->sensors.geodetic_origin.longitude_deg = origin.y();
    c->sensors.geodetic_origin.altitude_m = origin.z();
  }
  readSensorStream(read, "gnss", physics_rate, &c->gnss);
  GnssNoiseParameters& gnss = c->sensors.gnss;
  read.read("gnss/horizontal_noise", &gnss.horizontal_noise);
  read.read("gnss/vertical_noise", &gnss.vertical_noise);
  read.read("gnss/horizontal_drift", &gnss.horizontal_drift);
  read.read("gnss/vertical_drift", &gnss.vertical_drift);
  read.read("gnss/correlation_time", &gnss.correlation_time);
  read.read("gnss/horizontal_velocity_noise", &gnss.horizontal_velocity_noise);
  read.read("gnss/vertical_velocity_noise", &gnss.vertical_velocity_noise);
  readSensorStream(read, "mag", physics_rate, &c->mag);
  MagNoiseParameters& mag = c->sensors.mag;
  read.read("mag/declination", &mag.declination);
  read.read("mag/inclination", &mag.inclination);
  read.read("mag/intensity", &mag.intensity);
  read.read("mag/noise", &mag.noise);
  read.read("mag/hard_iron", &mag.hard_iron);
  Eigen::Matrix<double, 9, 1> soft_iron;
  if (read.read("mag/soft_iron", &soft_iron))
    for (int i = 0; i < 9; ++i)
      mag.soft_iron(i / 3, i % 3) = soft_iron[i];
  readSensorStream(read, "range", physics_rate, &c->range);
  RangeParameters& range = c->sensors.range;
  read.read("range/min_range", &range.min_range);
  read.read("range/max_range", &range.max_range);
  read.read("range/field_of_view", &range.field_of_view);
  read.read("range/radiation_type", &range.radiation_type);
  read.read("range/noise", &range.noise);
  readMounts(read, c);
  readSensorStream(read, "baro", physics_rate, &c->baro);
  BaroNoiseParameters& baro = c->sensors.baro;
  read.read("baro/noise", &baro.noise);
  read.read("baro/bias_random_walk", &baro.bias_random_walk);
  read.read("baro/turn_on_bias", &baro.turn_on_bias);
  read.read("baro/sea_level_pressure", &baro.sea_level_pressure);
  read.read("baro/sea_level_temperature", &baro.sea_level_temperature);
  for (const ParameterProblem& problem : c->sensors.validate())
  {
    // A mount in the base frame (its frame key absent or empty) has base_frame's
    // problem, which is already reported under that key.
    bool inherited = false;
    for (const MountKey& m : mountKeys())
      inherited = inherited || (problem.field == std::string(m.prefix) + "/frame" &&
                                (c->sensors.*(m.mount)).frame == c->base_frame);
    if (!inherited)
      read.problem(problem.field, problem.reason);
  }
}

/// The plausibility bounds (vehicle.h), and the configured wind and initial position
/// against them: the wind by the Vehicle's own rule.
void readLimits(ParameterReader& read, SimulatorConfig* c)
{
  read.read("limits/max_position", &c->limits.max_position);
  read.read("limits/max_velocity", &c->limits.max_velocity);
  read.read("limits/max_body_rate", &c->limits.max_body_rate);
  read.read("limits/max_wind", &c->limits.max_wind);
  read.read("limits/max_external_force", &c->limits.max_external_force);
  read.read("limits/max_external_torque", &c->limits.max_external_torque);
  const std::string wind = c->limits.windProblem(c->wind);
  if (!wind.empty())
    read.problem("wind", wind);
  if (c->initial_position.norm() > c->limits.max_position)
    read.problem("initial_position", "|initial_position| = " + formatNumber(c->initial_position.norm()) +
                                         " m exceeds limits/max_position = " + formatNumber(c->limits.max_position) +
                                         " m");
}
}  // namespace

std::vector<ConfigProblem> loadSimulatorConfig(const XmlRpc::XmlRpcValue& tree, const std::string& ns,
                                               SimulatorConfig* config)
{
  std::vector<ConfigProblem> problems;
  ParameterReader read(simulatorParameterTable(), tree, ns, &problems);
  SimulatorConfig c;
  readModel(read, &c.params);
  const double physics_rate = readRates(read, &c);  // 0: not valid
  readFrames(read, &c);
  readInitialState(read, &c);
  readStepping(read, &c);
  readTime(read, physics_rate, &c);
  readSensors(read, physics_rate, &c);
  readSensorSuite(read, physics_rate, &c);
  read.read("markers/enabled", &c.markers_enabled);
  readRateUpToPhysics(read, "markers/rate", physics_rate, &c.markers_rate);
  readLimits(read, &c);
  // Last: a fault is checked against the rates, the streams and max_rotor_speed, as the
  // vehicle built from this configuration checks it.
  readFaultSchedule(read, faultLimits(vehicleConfig(c, false)), &c.faults);
  c.defaulted = read.defaulted();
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
  return simulatorParameterTable().unknownKeys(tree, ns);
}

std::string describeSimulatorConfig(const SimulatorConfig& config)
{
  std::ostringstream out;
  out.precision(4);
  out << "parameters: " << describeDefaulted(config.defaulted, simulatorParameterTable().specs().size())
      << "; m = " << config.params.mass << " kg, hover rotor speed sqrt(m g / (4 k)) = " << std::fixed
      << std::setprecision(1) << config.params.hoverRotorSpeed() << " rad/s";
  return out.str();
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
