// The simulator's configuration (read by the node, the offline tool and, per
// vehicle, the swarm), and the loader that checks it against the simulator's
// parameter table (parameter_table.h): an absent key takes its documented default, a
// present one is checked. The loader is a pure function of the parameter tree (an
// XmlRpcValue), so it is unit-tested without a master.
#pragma once

#include <string>
#include <vector>

#include <xmlrpcpp/XmlRpcValue.h>
#include <Eigen/Core>

#include "quadcopter_sim/imu_model.h"
#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/simulator.h"
#include "quadcopter_sim/state.h"
#include "quadcopter_sim/vehicle.h"
#include "quadcopter_sim/ros/config/parameter_table.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// The node's configuration: the core's parameters plus timing, frames and the
/// initial state. Units in brackets.
struct SimulatorConfig
{
  Parameters params;
  SimulatorOptions options;          ///< time_step = 1 / physics_rate, model, integrator
  double physics_rate = 1000.0;      ///< [Hz]
  double odom_rate = 100.0;          ///< [Hz]
  double imu_rate = 200.0;           ///< [Hz]
  double tf_rate = 100.0;            ///< [Hz]; = odom_rate when not set
  double rotor_speeds_rate = 100.0;  ///< [Hz]; = odom_rate when not set
  std::string world_frame = "world";
  std::string base_frame = "base_link";
  Eigen::Vector3d initial_position = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d initial_rpy = Eigen::Vector3d::Zero();       ///< (phi, theta, psi) [rad]
  /// Initial rotor speeds and initial command [rad/s].
  Eigen::Vector4d initial_rotor_speeds = Eigen::Vector4d::Zero();
  double command_timeout = 0.0;  ///< [s] of simulated time; 0 = never

  // Time (see docs/time.md).
  bool publish_clock = false;     ///< the node is the time source and publishes /clock
  double clock_rate = 1000.0;     ///< /clock publications per simulated second [Hz]
  /// /clock thinned (docs/time.md): faster than real time at most this many /clock
  /// publications per wall second [Hz], in lockstep one per period; 0 = /clock at
  /// clock_rate in every mode.
  double clock_wall_rate = 0.0;
  double real_time_factor = 1.0;  ///< simulated seconds per wall second; 0 = fast (see below)
  /// The factor that real_time_factor = 0 ("as fast as possible") runs at: the
  /// highest one measured at which a rosbag subscriber loses no message.
  double lossless_real_time_factor = 5.0;
  bool start_paused = false;
  bool lockstep = false;          ///< advance only when a command arrives
  double lockstep_period = 0.01;  ///< simulated time per command in lockstep [s]
  int lockstep_steps = 10;        ///< lockstep_period / time step (derived)
  int output_queue_size = 1000;   ///< publisher queue length (deep, so fast runs lose nothing)

  // Sensors and disturbances (see docs/noise.md). Absent keys mean noise-free.
  std::uint64_t seed = 0;                          ///< seeds every random generator of the node
  bool noise_enabled = true;                       ///< false: every sensor reads the truth from the start
  ImuNoiseParameters imu_noise;                    ///< imu/...
  OdometryNoiseParameters odometry_noise;          ///< odometry_sensor/...
  bool odometry_sensor_enabled = false;            ///< publish odometry_sensor/odom
  double odometry_sensor_rate = 100.0;             ///< [Hz]
  /// The switches, rates and delays of the sensor suite (gnss/, baro/, mag/, range/).
  SensorStreamRate gnss { false, 10.0, 0.0 };
  SensorStreamRate baro { false, 50.0, 0.0 };
  SensorStreamRate mag { false, 50.0, 0.0 };
  SensorStreamRate range { false, 50.0, 0.0 };
  SensorSuiteConfig sensors;  ///< their noise and placement
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();  ///< world-frame air velocity [m/s]
  double wrench_duration = 0.0;                    ///< how long an external wrench acts [s]; 0 = until the next one

  bool markers_enabled = false;  ///< publish the airframe as a MarkerArray on "markers" (rviz)
  double markers_rate = 20.0;    ///< [Hz]

  VehicleLimits limits;  ///< limits/... (the core's plausibility bounds, vehicle.h)

  /// The fault schedule (key `faults`, docs/faults.md; fault_config.h), each entry
  /// checked by makeFault().
  std::vector<ScheduledFault> faults;

  /// The keys that were absent and took their defaults (relative names, in table
  /// order), for the node's start-up line.
  std::vector<std::string> defaulted;
};

/// Reads and validates the configuration from `tree`, the parameter tree of the
/// node's private namespace `ns` (used only to resolve key names in messages). An
/// absent key takes the default of simulatorParameterTable() (Table 1 of the paper
/// for the model), so an empty tree is a valid configuration. Returns every problem
/// found (type, range, and the checks between keys and of the core); `config` is
/// set only when there is none.
std::vector<ConfigProblem> loadSimulatorConfig(const XmlRpc::XmlRpcValue& tree, const std::string& ns, SimulatorConfig* config);

/// The configured initial state: initial_position, initial_rpy (eq. 3) and
/// initial_rotor_speeds, at rest.
State initialState(const SimulatorConfig& config);

/// Keys in `tree` that the node does not know (likely typos), resolved, sorted.
std::vector<std::string> unknownKeys(const XmlRpc::XmlRpcValue& tree, const std::string& ns);

/// The node's start-up line: which keys took defaults and the hover rotor speed
/// sqrt(m g / (4 k)) (eq. 7 with T = m g).
std::string describeSimulatorConfig(const SimulatorConfig& config);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
