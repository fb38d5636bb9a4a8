// What the controller node reads from the parameter server, and the loaders that
// check it. Pure functions of parameter trees (XmlRpcValue), unit-tested without a
// master. Two namespaces are read:
//  - the controller's private namespace: gains and limits (config/controller.yaml)
//    and `vehicle_parameters`, the namespace of the vehicle parameters;
//  - that vehicle namespace (by default `sim`, the simulator next to the controller):
//    gravity, mass, arm_length, thrust_coefficient, torque_coefficient, inertia/*,
//    max_rotor_speed, linear_drag/x|y|z (cancelled by the velocity loop) and
//    rotor_inertia / gyro_rotor_inertia (the gyroscopic term the rate loop cancels),
//    limits/max_position, max_velocity, max_body_rate (inputs beyond them are refused),
//    with the same keys, units, defaults and checks as config/default.yaml.
// Absent keys take the defaults of the parameter tables (parameter_table.h): the gains
// and options of config/controller.yaml and the vehicle of Table 1.
#pragma once

#include <string>
#include <vector>

#include <xmlrpcpp/XmlRpcValue.h>

#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/flight_controller.h"
#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/ros/config/simulator_config.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// The controller node's configuration.
struct ControllerConfig
{
  ControllerGains gains;
  /// Timeouts, arming and landing (optional keys timeouts/*, landing/*, arm_on_first_setpoint).
  FlightControllerOptions flight;
  /// The frame of `cmd_vel` (geometry_msgs/Twist has none): "body" (the heading
  /// frame, the default) or "world". Optional key cmd_vel_frame.
  VelocityFrame cmd_vel_frame = VelocityFrame::kBody;
  /// The vehicle as the controller believes it to be. Only the keys listed above are
  /// read; the other fields keep their defaults and are not used by the controller.
  Parameters vehicle;
  /// The vehicle's plausibility bounds (limits/max_position, max_velocity,
  /// max_body_rate from the vehicle namespace; the other fields keep their defaults and
  /// are not used): the controller refuses inputs beyond them.
  VehicleLimits limits;
  /// Where the vehicle keys are, as given: relative to the node's namespace, absolute
  /// ("/..."), or private ("~vehicle"). Optional; default "sim".
  std::string vehicle_parameters = "sim";
  /// The keys that took their defaults: private ones, and vehicle ones.
  std::vector<std::string> defaulted;
  std::vector<std::string> vehicle_defaulted;
};

/// The field of `gains` that a key of the controller's table sets (e.g.
/// "position/kp_xy"), or nullptr for a key that is not a gain.
double* gainField(ControllerGains* gains, const std::string& key);

/// The value of `vehicle_parameters` in the private tree, or "sim" when it is
/// absent or not a string (loadControllerConfig reports the latter).
std::string vehicleParametersName(const XmlRpc::XmlRpcValue& private_tree);

/// Reads and validates everything: the gains, the limits and `vehicle_parameters`
/// from `private_tree` (the parameter tree of the node's private namespace
/// `private_ns`), the vehicle keys from `vehicle_tree` (the tree of the namespace
/// `vehicle_ns`). The namespaces are used to give every problem its fully resolved
/// key. Returns every problem found; `config` is set only when there is none.
std::vector<ConfigProblem> loadControllerConfig(const XmlRpc::XmlRpcValue& private_tree, const std::string& private_ns,
                                                const XmlRpc::XmlRpcValue& vehicle_tree, const std::string& vehicle_ns,
                                                ControllerConfig* config);

/// The controller's start-up line: which keys took defaults, where the vehicle was
/// read, and its hover rotor speed.
std::string describeControllerConfig(const ControllerConfig& config, const std::string& vehicle_ns);

/// Keys in the private tree that the controller does not know (likely typos), resolved.
std::vector<std::string> unknownControllerKeys(const XmlRpc::XmlRpcValue& private_tree, const std::string& private_ns);

/// The namespace that `vehicle_parameters` names: "/a" as it is, "~a" inside
/// `private_ns`, "a" inside `node_ns`. No trailing slash.
std::string resolveVehicleNamespace(const std::string& name, const std::string& node_ns, const std::string& private_ns);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
