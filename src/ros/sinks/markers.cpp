#include "quadcopter_sim/ros/sinks/markers.h"

#include <algorithm>

#include <tf2_eigen/tf2_eigen.h>

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
std_msgs::ColorRGBA colour(float r, float g, float b, float a = 1.0f)
{
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

geometry_msgs::Point point(const Eigen::Vector3d& v)
{
  geometry_msgs::Point p;
  p.x = v.x();
  p.y = v.y();
  p.z = v.z();
  return p;
}

visualization_msgs::Marker marker(int id, int type, const std::string& frame, const ros::Time& stamp,
                                  const std::string& ns, const Eigen::Vector3d& position,
                                  const Eigen::Quaterniond& orientation)
{
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.position = tf2::toMsg(position);
  m.pose.orientation = tf2::toMsg(orientation);
  return m;
}
}  // namespace

Eigen::Vector3d rotorPosition(int index, double arm_length)
{
  switch (index)
  {
    case 0:
      return Eigen::Vector3d(arm_length, 0.0, 0.0);
    case 1:
      return Eigen::Vector3d(0.0, -arm_length, 0.0);
    case 2:
      return Eigen::Vector3d(-arm_length, 0.0, 0.0);
    default:
      return Eigen::Vector3d(0.0, arm_length, 0.0);
  }
}

visualization_msgs::MarkerArray airframeMarkers(const State& state, const Parameters& params, const std::string& frame,
                                                const ros::Time& stamp, const std::string& ns,
                                                std::uint8_t faulty_rotors)
{
  using visualization_msgs::Marker;
  const double l = params.arm_length;
  const Eigen::Quaterniond& q = state.orientation;
  visualization_msgs::MarkerArray array;
  array.markers.reserve(kAirframeMarkerCount);

  // Arms: points in the body frame, the marker posed at the body.
  Marker arms = marker(kArmsMarker, Marker::LINE_LIST, frame, stamp, ns, state.position, q);
  arms.scale.x = 0.08 * l;  // line width
  arms.color = colour(0.3f, 0.3f, 0.3f);
  for (int i : { 0, 2, 1, 3 })
    arms.points.push_back(point(rotorPosition(i, l)));
  array.markers.push_back(arms);

  Marker body = marker(kBodyMarker, Marker::CUBE, frame, stamp, ns, state.position, q);
  body.scale.x = 0.35 * l;
  body.scale.y = 0.25 * l;
  body.scale.z = 0.12 * l;
  body.color = colour(0.2f, 0.2f, 0.2f);
  array.markers.push_back(body);

  for (int i = 0; i < 4; ++i)
  {
    // Rotor disc at the rotor, in the body's attitude.
    const Eigen::Vector3d at = state.position + q * rotorPosition(i, l);
    Marker disc = marker(kFirstRotorMarker + i, Marker::CYLINDER, frame, stamp, ns, at, q);
    disc.scale.x = disc.scale.y = 0.8 * l;
    disc.scale.z = 0.05 * l;
    const bool faulty = (faulty_rotors >> i) & 1u;
    const float* c = faulty         ? kFaultyRotorColour
                     : (i % 2 == 0) ? kCounterClockwiseColour
                                    : kClockwiseColour;  // rotors 1, 3 vs 2, 4
    disc.color = colour(c[0], c[1], c[2], 0.8f);
    array.markers.push_back(disc);
  }

  for (int i = 0; i < 4; ++i)
  {
    // Thrust arrow along body +z, length proportional to k w^2: 2 l at max_rotor_speed.
    const double ratio = params.max_rotor_speed > 0.0 ? state.rotor_speeds[i] / params.max_rotor_speed : 0.0;
    const double length = 2.0 * l * ratio * ratio;
    Marker arrow = marker(kFirstThrustMarker + i, Marker::ARROW, frame, stamp, ns, state.position, q);
    const Eigen::Vector3d start = rotorPosition(i, l);
    arrow.points.push_back(point(start));
    arrow.points.push_back(point(start + Eigen::Vector3d(0.0, 0.0, std::max(length, 1e-6))));
    arrow.scale.x = 0.05 * l;                         // shaft diameter
    arrow.scale.y = 0.12 * l;                         // head diameter
    arrow.scale.z = std::min(0.2 * l, 0.5 * length);  // head length, never longer than half the arrow
    arrow.color = colour(0.1f, 0.75f, 0.2f, length > 0.0 ? 0.9f : 0.0f);
    array.markers.push_back(arrow);
  }
  return array;
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
