#include "quadcopter_sim/ros/interface/conversions.h"

#include <cmath>
#include <sstream>

#include <tf2_eigen/tf2_eigen.h>

#include "quadcopter_sim/rotation.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
bool finite(const geometry_msgs::Point& p)
{
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}
}  // namespace

nav_msgs::Odometry toOdometry(const State& state, const ros::Time& stamp, const std::string& frame,
                              const std::string& child_frame)
{
  nav_msgs::Odometry odom;
  odom.header.stamp = stamp;
  odom.header.frame_id = frame;
  odom.child_frame_id = child_frame;
  odom.pose.pose.position = tf2::toMsg(state.position);
  odom.pose.pose.orientation = tf2::toMsg(state.orientation);
  tf2::toMsg(state.bodyVelocity(), odom.twist.twist.linear);  // twist in the child frame
  tf2::toMsg(state.body_rates, odom.twist.twist.angular);
  return odom;  // covariances stay zero: ground truth
}

sensor_msgs::Imu toImu(const State& state, const Eigen::Vector3d& specific_force, const ros::Time& stamp,
                       const std::string& frame)
{
  sensor_msgs::Imu imu;
  imu.header.stamp = stamp;
  imu.header.frame_id = frame;
  imu.orientation = tf2::toMsg(state.orientation);
  tf2::toMsg(state.body_rates, imu.angular_velocity);
  tf2::toMsg(specific_force, imu.linear_acceleration);
  return imu;  // covariances stay zero: the model is noise-free
}

namespace
{
template <int N, class Array>
void copyCovariance(const Eigen::Matrix<double, N, N>& covariance, Array* out)
{
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c)
      (*out)[r * N + c] = covariance(r, c);  // row-major, as the messages define
}
}  // namespace

sensor_msgs::Imu toImu(const ImuSample& sample, const ImuModel& model, const ros::Time& stamp, const std::string& frame)
{
  sensor_msgs::Imu imu;
  imu.header.stamp = stamp;
  imu.header.frame_id = frame;
  imu.orientation = tf2::toMsg(sample.orientation);
  tf2::toMsg(sample.angular_velocity, imu.angular_velocity);
  tf2::toMsg(sample.linear_acceleration, imu.linear_acceleration);
  copyCovariance<3>(model.orientationCovariance(), &imu.orientation_covariance);
  copyCovariance<3>(model.angularVelocityCovariance(), &imu.angular_velocity_covariance);
  copyCovariance<3>(model.linearAccelerationCovariance(), &imu.linear_acceleration_covariance);
  return imu;
}

nav_msgs::Odometry toOdometry(const OdometrySample& sample, const OdometryNoiseModel& model, const ros::Time& stamp,
                              const std::string& frame, const std::string& child_frame)
{
  nav_msgs::Odometry odom;
  odom.header.stamp = stamp;
  odom.header.frame_id = frame;
  odom.child_frame_id = child_frame;
  odom.pose.pose.position = tf2::toMsg(sample.position);
  odom.pose.pose.orientation = tf2::toMsg(sample.orientation);
  tf2::toMsg(sample.linear_velocity, odom.twist.twist.linear);
  tf2::toMsg(sample.angular_velocity, odom.twist.twist.angular);
  copyCovariance<6>(model.poseCovariance(), &odom.pose.covariance);
  copyCovariance<6>(model.twistCovariance(), &odom.twist.covariance);
  return odom;
}

geometry_msgs::TransformStamped toTransform(const State& state, const ros::Time& stamp, const std::string& frame,
                                            const std::string& child_frame)
{
  geometry_msgs::TransformStamped transform;
  transform.header.stamp = stamp;
  transform.header.frame_id = frame;
  transform.child_frame_id = child_frame;
  tf2::toMsg(state.position, transform.transform.translation);
  transform.transform.rotation = tf2::toMsg(state.orientation);
  return transform;
}

RotorSpeeds toRotorSpeeds(const Eigen::Vector4d& speeds, const ros::Time& stamp, const std::string& frame)
{
  RotorSpeeds message;
  message.header.stamp = stamp;
  message.header.frame_id = frame;
  for (int i = 0; i < 4; ++i)
    message.angular_velocities[i] = speeds[i];
  return message;
}

Eigen::Vector4d fromRotorSpeeds(const RotorSpeeds& message)
{
  return Eigen::Vector4d(message.angular_velocities[0], message.angular_velocities[1], message.angular_velocities[2],
                         message.angular_velocities[3]);
}

sensor_msgs::FluidPressure toFluidPressure(const BaroSample& sample, const ros::Time& stamp, const std::string& frame)
{
  sensor_msgs::FluidPressure m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.fluid_pressure = sample.pressure;
  m.variance = sample.variance;
  return m;
}

sensor_msgs::NavSatFix toNavSatFix(const GnssReading& reading, const ros::Time& stamp, const std::string& frame)
{
  sensor_msgs::NavSatFix m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
  m.status.service = sensor_msgs::NavSatStatus::SERVICE_GPS;
  m.latitude = reading.sample.fix.latitude_deg;
  m.longitude = reading.sample.fix.longitude_deg;
  m.altitude = reading.sample.fix.altitude_m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m.position_covariance[3 * r + c] = reading.position_covariance(r, c);
  m.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
  return m;
}

geometry_msgs::TwistWithCovarianceStamped toGnssVelocity(const GnssReading& reading, const ros::Time& stamp,
                                                         const std::string& world_frame)
{
  geometry_msgs::TwistWithCovarianceStamped m;
  m.header.stamp = stamp;
  m.header.frame_id = world_frame;
  m.twist.twist.linear.x = reading.sample.velocity_enu.x();
  m.twist.twist.linear.y = reading.sample.velocity_enu.y();
  m.twist.twist.linear.z = reading.sample.velocity_enu.z();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m.twist.covariance[6 * r + c] = reading.velocity_covariance(r, c);
  for (int i = 3; i < 6; ++i)
    m.twist.covariance[6 * i + i] = -1.0;  // no angular velocity
  return m;
}

sensor_msgs::MagneticField toMagneticField(const MagReading& reading, const ros::Time& stamp, const std::string& frame)
{
  sensor_msgs::MagneticField m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.magnetic_field.x = reading.field.x();
  m.magnetic_field.y = reading.field.y();
  m.magnetic_field.z = reading.field.z();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      m.magnetic_field_covariance[3 * r + c] = reading.covariance(r, c);
  return m;
}

geometry_msgs::TransformStamped toMountTransform(const Eigen::Vector3d& position, const Eigen::Quaterniond& rotation,
                                                 const ros::Time& stamp, const std::string& base_frame,
                                                 const std::string& sensor_frame)
{
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = base_frame;
  t.child_frame_id = sensor_frame;
  t.transform.translation.x = position.x();
  t.transform.translation.y = position.y();
  t.transform.translation.z = position.z();
  t.transform.rotation.x = rotation.x();
  t.transform.rotation.y = rotation.y();
  t.transform.rotation.z = rotation.z();
  t.transform.rotation.w = rotation.w();
  return t;
}

sensor_msgs::Range toRange(const RangeReading& reading, const ros::Time& stamp, const std::string& frame)
{
  sensor_msgs::Range m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.radiation_type = static_cast<std::uint8_t>(reading.radiation_type);
  m.field_of_view = static_cast<float>(reading.field_of_view);
  m.min_range = static_cast<float>(reading.min_range);
  m.max_range = static_cast<float>(reading.max_range);
  m.range = static_cast<float>(reading.range);
  return m;
}

ros::Time stampAt(const ros::Time& offset, double seconds)
{
  const double whole = std::floor(seconds);
  auto nanoseconds = static_cast<int64_t>(std::llround((seconds - whole) * 1e9));
  auto secs = static_cast<int64_t>(whole);
  if (nanoseconds >= 1000000000)
  {
    nanoseconds -= 1000000000;
    ++secs;
  }
  ros::Time result = offset;
  result += ros::Duration(static_cast<int32_t>(secs), static_cast<int32_t>(nanoseconds));
  return result;
}

bool stateFromOdometry(const nav_msgs::Odometry& odometry, State* state)
{
  const geometry_msgs::Pose& pose = odometry.pose.pose;
  const geometry_msgs::Twist& twist = odometry.twist.twist;
  Eigen::Quaterniond q(pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z);
  const Eigen::Vector3d v_body(twist.linear.x, twist.linear.y, twist.linear.z);
  const Eigen::Vector3d nu(twist.angular.x, twist.angular.y, twist.angular.z);
  if (!finite(pose.position) || !q.coeffs().allFinite() || !v_body.allFinite() || !nu.allFinite() ||
      std::abs(q.norm() - 1.0) > 1e-3)
    return false;
  q.normalize();
  State s;
  s.position = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  s.orientation = q;
  s.velocity = q * v_body;  // the twist is in the body (child) frame: xi_dot = R V_B
  s.body_rates = nu;
  *state = s;
  return true;
}

bool setpointFromPose(const geometry_msgs::Pose& pose, Setpoint* setpoint)
{
  Eigen::Quaterniond q(pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z);
  if (!finite(pose.position) || !q.coeffs().allFinite() || q.norm() < 1e-6)
    return false;
  q.normalize();
  setpoint->position = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  setpoint->yaw = eulerFromQuaternion(q).z();
  return true;
}

bool targetFromAttitudeMessage(const quadcopter_sim::AttitudeTarget& message, double max_thrust, bool* rates_only,
                               AttitudeSetpoint* attitude, RateSetpoint* rates, std::string* reason)
{
  using Msg = quadcopter_sim::AttitudeTarget;
  const Eigen::Quaterniond q(message.orientation.w, message.orientation.x, message.orientation.y,
                             message.orientation.z);
  const Eigen::Vector3d body_rate(message.body_rate.x, message.body_rate.y, message.body_rate.z);
  const bool ignore_attitude = (message.type_mask & Msg::IGNORE_ATTITUDE) != 0;
  if ((message.type_mask & Msg::IGNORE_THRUST) != 0)
  {
    *reason = "IGNORE_THRUST is not supported: the collective thrust is required";
    return false;
  }
  if (message.thrust_mode != Msg::THRUST_NORMALISED && message.thrust_mode != Msg::THRUST_ABSOLUTE)
  {
    *reason = "unknown thrust_mode " + std::to_string(message.thrust_mode) +
              " (THRUST_NORMALISED = 0, THRUST_ABSOLUTE = 1)";
    return false;
  }
  if (!body_rate.allFinite() || !std::isfinite(message.thrust) || (!ignore_attitude && !q.coeffs().allFinite()))
  {
    *reason = "non-finite orientation, body rate or thrust";
    return false;
  }
  // Rate axes that the mask ignores are zero: no feedforward, or a zero rate.
  Eigen::Vector3d rates_used = body_rate;
  if ((message.type_mask & Msg::IGNORE_ROLL_RATE) != 0)
    rates_used.x() = 0.0;
  if ((message.type_mask & Msg::IGNORE_PITCH_RATE) != 0)
    rates_used.y() = 0.0;
  if ((message.type_mask & Msg::IGNORE_YAW_RATE) != 0)
    rates_used.z() = 0.0;
  const double thrust =
      message.thrust_mode == Msg::THRUST_NORMALISED ? static_cast<double>(message.thrust) * max_thrust : message.thrust;
  if (message.thrust_mode == Msg::THRUST_NORMALISED && !(message.thrust >= 0.0f && message.thrust <= 1.0f))
  {
    std::ostringstream text;
    text << "normalised thrust " << message.thrust << " out of range [0, 1]";
    *reason = text.str();
    return false;
  }
  *rates_only = ignore_attitude;
  if (ignore_attitude)
  {
    rates->body_rates = rates_used;
    rates->thrust = thrust;
  }
  else
  {
    attitude->orientation = q;
    attitude->body_rates = rates_used;
    attitude->thrust = thrust;
  }
  return true;
}

bool velocityFromTwist(const geometry_msgs::Twist& twist, VelocityFrame frame, VelocityCommand* command)
{
  const Eigen::Vector3d v(twist.linear.x, twist.linear.y, twist.linear.z);
  if (!v.allFinite() || !std::isfinite(twist.angular.z))
    return false;
  command->velocity = v;
  command->yaw_rate = twist.angular.z;
  command->frame = frame;
  return true;
}

quadcopter_sim::FaultEntry toFaultMessage(const ActiveFault& fault)
{
  quadcopter_sim::FaultEntry message;
  message.target = toString(fault.fault.target);
  message.type = toString(fault.fault.type);
  message.value.assign(fault.fault.value.begin(), fault.fault.value.begin() + fault.fault.value_count);
  message.since = fault.since;
  message.duration = fault.fault.duration;
  return message;
}

quadcopter_sim::FaultState toFaultState(const std::vector<ActiveFault>& faults, const ros::Time& stamp,
                                        const std::string& frame)
{
  quadcopter_sim::FaultState message;
  message.header.stamp = stamp;
  message.header.frame_id = frame;
  message.active.reserve(faults.size());
  for (const ActiveFault& fault : faults)
    message.active.push_back(toFaultMessage(fault));
  return message;
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
