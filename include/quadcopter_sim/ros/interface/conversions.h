// Small free functions from the core's types to ROS messages, following the
// conventions of docs/model.md. Unit-tested without a master.
#pragma once

#include <string>
#include <vector>

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/MagneticField.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/Range.h>
#include <sensor_msgs/Imu.h>
#include <Eigen/Core>

#include "quadcopter_sim/AttitudeTarget.h"
#include "quadcopter_sim/FaultState.h"
#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/faults.h"
#include "quadcopter_sim/flight_controller.h"
#include "quadcopter_sim/imu_model.h"
#include "quadcopter_sim/sensor_suite.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// Ground-truth odometry: pose of `child_frame` in `frame`; twist in the child
/// (body) frame: linear = R^T d(xi)/dt, angular = nu. Covariances zero (exact).
nav_msgs::Odometry toOdometry(const State& state, const ros::Time& stamp, const std::string& frame,
                              const std::string& child_frame);

/// IMU at the centre of mass in `frame` (the body frame): orientation of the body
/// in the world, angular_velocity = nu, linear_acceleration = the specific force
/// R^T (d^2 xi/dt^2 + g e_z) [m/s^2]. Covariances zero: noise-free.
sensor_msgs::Imu toImu(const State& state, const Eigen::Vector3d& specific_force, const ros::Time& stamp,
                       const std::string& frame);

/// IMU message from a sample of the noise model, with the model's covariances
/// (all zero for a noise-free model).
sensor_msgs::Imu toImu(const ImuSample& sample, const ImuModel& model, const ros::Time& stamp,
                       const std::string& frame);

/// Odometry of the optional noisy odometry sensor, with the model's covariances.
nav_msgs::Odometry toOdometry(const OdometrySample& sample, const OdometryNoiseModel& model, const ros::Time& stamp,
                              const std::string& frame, const std::string& child_frame);

/// Barometer sample: fluid_pressure [Pa] with the variance of its white noise (0 when
/// noise-free), in `frame`, stamped `stamp` (the time it measures).
sensor_msgs::FluidPressure toFluidPressure(const BaroSample& sample, const ros::Time& stamp, const std::string& frame);

/// GNSS fix: WGS-84 latitude and longitude [deg], ellipsoidal altitude [m]; status
/// STATUS_FIX with SERVICE_GPS; position_covariance the model's (ENU [m^2], row-major)
/// as COVARIANCE_TYPE_DIAGONAL_KNOWN (zero when noise-free).
sensor_msgs::NavSatFix toNavSatFix(const GnssReading& reading, const ros::Time& stamp, const std::string& frame);

/// GNSS velocity in the world frame (ENU) [m/s], frame_id `world_frame`; the angular
/// part is not measured: its covariance diagonal is -1 (REP 145 style "not provided").
geometry_msgs::TwistWithCovarianceStamped toGnssVelocity(const GnssReading& reading, const ros::Time& stamp,
                                                         const std::string& world_frame);

/// Magnetometer sample [T] in the sensor frame with its covariance.
sensor_msgs::MagneticField toMagneticField(const MagReading& reading, const ros::Time& stamp, const std::string& frame);

/// The transform of a sensor frame fixed in the base frame (its mount: `position` [m],
/// `rotation` sensor -> base), for /tf_static.
geometry_msgs::TransformStamped toMountTransform(const Eigen::Vector3d& position, const Eigen::Quaterniond& rotation,
                                                 const ros::Time& stamp, const std::string& base_frame,
                                                 const std::string& sensor_frame);

/// Rangefinder sample (REP 117: -Inf below min_range, +Inf no return).
sensor_msgs::Range toRange(const RangeReading& reading, const ros::Time& stamp, const std::string& frame);

/// world -> body transform with the pose of the state.
geometry_msgs::TransformStamped toTransform(const State& state, const ros::Time& stamp, const std::string& frame,
                                            const std::string& child_frame);

/// Rotor speeds [rad/s], index 0..3 = rotor 1..4.
RotorSpeeds toRotorSpeeds(const Eigen::Vector4d& speeds, const ros::Time& stamp, const std::string& frame);

/// The command carried by a message (not checked: the simulator checks it).
Eigen::Vector4d fromRotorSpeeds(const RotorSpeeds& message);

/// A ROS time `offset` + `seconds`, exact to the nanosecond (no float rounding of
/// large epoch times).
ros::Time stampAt(const ros::Time& offset, double seconds);

// --- command messages -> the core (the controller node and the swarm node) ------

/// The state carried by an odometry message of the conventions: pose in the world,
/// twist in the body frame (the velocity is rotated into the world frame here).
/// Rotor speeds are left zero. Returns false when a value is non-finite or the
/// quaternion is far from unit norm (it is normalised otherwise).
bool stateFromOdometry(const nav_msgs::Odometry& odometry, State* state);

/// The setpoint of a pose: its position and the yaw of its orientation (roll and
/// pitch are ignored: the controller chooses them). Returns false for a non-finite
/// position or a zero or non-finite quaternion.
bool setpointFromPose(const geometry_msgs::Pose& pose, Setpoint* setpoint);

/// The target of an AttitudeSetpoint message (attitude + thrust when IGNORE_ATTITUDE is
/// clear, body rates + thrust when it is set; see msg/AttitudeSetpoint.msg), the thrust
/// in newtons (`max_thrust` [N] scales a normalised one). Returns false with `reason`
/// for a non-finite field, IGNORE_THRUST, or an unknown thrust_mode; the range of the
/// thrust and the quaternion's norm are checked by the FlightController.
bool targetFromAttitudeMessage(const quadcopter_sim::AttitudeTarget& message, double max_thrust, bool* rates_only,
                               AttitudeSetpoint* attitude, RateSetpoint* rates, std::string* reason);

/// The velocity command of a Twist: linear [m/s] and angular.z as the yaw rate [rad/s]
/// (angular.x and .y are ignored). False for a non-finite field.
bool velocityFromTwist(const geometry_msgs::Twist& twist, VelocityFrame frame, VelocityCommand* command);

/// An active fault as msg/FaultEntry.msg: target and type by name (faults.h), its values,
/// since [s of simulated time] and duration [s] (0 = until cleared).
quadcopter_sim::FaultEntry toFaultMessage(const ActiveFault& fault);
/// The active set of a vehicle (topic `faults`), stamped with the first state it acted
/// on, in `frame` (the vehicle's base frame).
quadcopter_sim::FaultState toFaultState(const std::vector<ActiveFault>& faults, const ros::Time& stamp,
                                        const std::string& frame);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
