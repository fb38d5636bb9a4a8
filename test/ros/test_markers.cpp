// The airframe markers for rviz: placement, colours by spin direction, thrust arrows.
#include <cmath>
#include <set>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "quadcopter_sim/ros/sinks/markers.h"
#include "quadcopter_sim/rotation.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using visualization_msgs::Marker;

constexpr double kExact = 1e-12;

Eigen::Vector3d vec(const geometry_msgs::Point& p)
{
  return Eigen::Vector3d(p.x, p.y, p.z);
}

Eigen::Quaterniond quat(const geometry_msgs::Quaternion& q)
{
  return Eigen::Quaterniond(q.w, q.x, q.y, q.z);
}

/// A point of a marker in the marker's frame (its pose applied).
Eigen::Vector3d inFrame(const Marker& m, const geometry_msgs::Point& p)
{
  return vec(m.pose.position) + quat(m.pose.orientation) * vec(p);
}

State someState()
{
  State s;
  s.position = Eigen::Vector3d(1.0, -2.0, 3.0);
  s.orientation = quaternionFromEuler(Eigen::Vector3d(0.2, -0.3, 1.1));
  s.rotor_speeds = Eigen::Vector4d(500.0, 600.0, 700.0, 0.0);
  return s;
}

TEST(AirframeMarkers, HeaderIdsAndTypes)
{
  const Parameters p;
  const ros::Time stamp(12, 345);
  const auto array = airframeMarkers(someState(), p, "world", stamp, "quad1");
  ASSERT_EQ(array.markers.size(), static_cast<std::size_t>(kAirframeMarkerCount));
  std::set<int> ids;
  for (const Marker& m : array.markers)
  {
    EXPECT_EQ(m.header.frame_id, "world");
    EXPECT_EQ(m.header.stamp, stamp);
    EXPECT_EQ(m.ns, "quad1");
    EXPECT_EQ(m.action, Marker::ADD);
    EXPECT_NEAR(quat(m.pose.orientation).norm(), 1.0, kExact);
    ids.insert(m.id);
  }
  EXPECT_EQ(ids.size(), array.markers.size());
  EXPECT_EQ(array.markers[kArmsMarker].type, Marker::LINE_LIST);
  EXPECT_EQ(array.markers[kBodyMarker].type, Marker::CUBE);
  for (int i = 0; i < 4; ++i)
  {
    EXPECT_EQ(array.markers[kFirstRotorMarker + i].type, Marker::CYLINDER);
    EXPECT_EQ(array.markers[kFirstThrustMarker + i].type, Marker::ARROW);
  }
}

TEST(AirframeMarkers, RotorsSitAtTheEndsOfTheArmsInTheWorld)
{
  const Parameters p;
  const State s = someState();
  const auto array = airframeMarkers(s, p, "world", ros::Time(1, 0));
  const Marker& arms = array.markers[kArmsMarker];
  ASSERT_EQ(arms.points.size(), 4u);
  // Layout of the conventions: rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y.
  const Eigen::Vector3d expected[4] = {
    { p.arm_length, 0, 0 }, { 0, -p.arm_length, 0 }, { -p.arm_length, 0, 0 }, { 0, p.arm_length, 0 }
  };
  for (int i = 0; i < 4; ++i)
  {
    const Eigen::Vector3d world = s.position + s.orientation * expected[i];
    EXPECT_LT((vec(array.markers[kFirstRotorMarker + i].pose.position) - world).norm(), kExact) << i;
    // The disc is in the body's attitude (its axis is body z).
    EXPECT_LT(quat(array.markers[kFirstRotorMarker + i].pose.orientation).angularDistance(s.orientation), 1e-9);
    // The thrust arrow starts at the rotor.
    EXPECT_LT((inFrame(array.markers[kFirstThrustMarker + i], array.markers[kFirstThrustMarker + i].points[0]) - world)
                  .norm(),
              kExact)
        << i;
  }
  // The arms join rotor 1 to 3 and rotor 2 to 4.
  EXPECT_LT((inFrame(arms, arms.points[0]) - (s.position + s.orientation * expected[0])).norm(), kExact);
  EXPECT_LT((inFrame(arms, arms.points[1]) - (s.position + s.orientation * expected[2])).norm(), kExact);
  EXPECT_LT((inFrame(arms, arms.points[2]) - (s.position + s.orientation * expected[1])).norm(), kExact);
  EXPECT_LT((inFrame(arms, arms.points[3]) - (s.position + s.orientation * expected[3])).norm(), kExact);
}

TEST(AirframeMarkers, RotorsAreColouredBySpinDirection)
{
  const auto array = airframeMarkers(someState(), Parameters(), "world", ros::Time(1, 0));
  auto rgb = [&](int rotor)
  {
    const auto& c = array.markers[kFirstRotorMarker + rotor].color;
    return Eigen::Vector3f(c.r, c.g, c.b);
  };
  // Rotors 1 and 3 spin about +z, 2 and 4 about -z.
  EXPECT_EQ(rgb(0), rgb(2));
  EXPECT_EQ(rgb(1), rgb(3));
  EXPECT_GT((rgb(0) - rgb(1)).norm(), 0.5f);
  EXPECT_EQ(rgb(0),
            Eigen::Vector3f(kCounterClockwiseColour[0], kCounterClockwiseColour[1], kCounterClockwiseColour[2]));
  EXPECT_EQ(rgb(1), Eigen::Vector3f(kClockwiseColour[0], kClockwiseColour[1], kClockwiseColour[2]));
}

TEST(AirframeMarkers, ThrustArrowsPointAlongBodyZWithLengthProportionalToThrust)
{
  const Parameters p;
  const State s = someState();
  const auto array = airframeMarkers(s, p, "world", ros::Time(1, 0));
  const Eigen::Vector3d body_z = s.orientation * Eigen::Vector3d::UnitZ();
  double length[4];
  for (int i = 0; i < 4; ++i)
  {
    const Marker& arrow = array.markers[kFirstThrustMarker + i];
    ASSERT_EQ(arrow.points.size(), 2u);
    const Eigen::Vector3d along = inFrame(arrow, arrow.points[1]) - inFrame(arrow, arrow.points[0]);
    length[i] = along.norm();
    if (s.rotor_speeds[i] > 0.0)
    {
      EXPECT_LT((along.normalized() - body_z).norm(), 1e-9) << i;
      const double ratio = s.rotor_speeds[i] / p.max_rotor_speed;
      EXPECT_NEAR(length[i], 2.0 * p.arm_length * ratio * ratio, kExact) << i;
      EXPECT_GT(arrow.color.a, 0.0f);
    }
  }
  // Length ~ w^2: rotor 3 at 700 rad/s against rotor 1 at 500 rad/s.
  EXPECT_NEAR(length[2] / length[0], (700.0 * 700.0) / (500.0 * 500.0), 1e-9);
  // A rotor at rest draws no arrow.
  EXPECT_LT(length[3], 1e-5);
  EXPECT_EQ(array.markers[kFirstThrustMarker + 3].color.a, 0.0f);
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
