// The airframe markers for rviz: placement, colours by spin direction (a faulty rotor
// in the fault colour), thrust arrows.
#include <cmath>
#include <cstdint>
#include <set>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "quadcopter_sim/faults.h"
#include "quadcopter_sim/ros/sinks/markers.h"
#include "quadcopter_sim/rotation.h"
#include "quadcopter_sim/vehicle.h"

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

Eigen::Vector3f rgbOf(const Marker& m)
{
  return Eigen::Vector3f(m.color.r, m.color.g, m.color.b);
}

Eigen::Vector3f rgbOf(const float* c)
{
  return Eigen::Vector3f(c[0], c[1], c[2]);
}

TEST(AirframeMarkers, FaultyRotorsAreDrawnInTheFaultColourAndNothingElseChanges)
{
  const Parameters p;
  const State s = someState();
  const auto healthy = airframeMarkers(s, p, "world", ros::Time(1, 0), "quad1");
  // The fault colour is none of the spin colours.
  EXPECT_GT((rgbOf(kFaultyRotorColour) - rgbOf(kCounterClockwiseColour)).norm(), 0.5f);
  EXPECT_GT((rgbOf(kFaultyRotorColour) - rgbOf(kClockwiseColour)).norm(), 0.5f);
  // Every combination of faulty rotors (bit i: rotor i+1).
  for (unsigned mask = 0; mask < 16; ++mask)
  {
    const auto array = airframeMarkers(s, p, "world", ros::Time(1, 0), "quad1", static_cast<std::uint8_t>(mask));
    ASSERT_EQ(array.markers.size(), healthy.markers.size());
    for (int i = 0; i < 4; ++i)
    {
      const Marker& disc = array.markers[kFirstRotorMarker + i];
      const float* spin = (i % 2 == 0) ? kCounterClockwiseColour : kClockwiseColour;
      EXPECT_EQ(rgbOf(disc), rgbOf((mask >> i) & 1u ? kFaultyRotorColour : spin))
          << "mask " << mask << " rotor " << i + 1;
      EXPECT_EQ(disc.color.a, healthy.markers[kFirstRotorMarker + i].color.a);
    }
    // Only the discs' colours differ from the healthy airframe.
    for (std::size_t j = 0; j < array.markers.size(); ++j)
    {
      Marker m = array.markers[j];
      if (m.id >= kFirstRotorMarker && m.id < kFirstRotorMarker + 4)
        m.color = healthy.markers[j].color;
      EXPECT_EQ(m, healthy.markers[j]) << "mask " << mask << " marker " << j;
    }
  }
}

TEST(AirframeMarkers, TheVehicleSampleNamesTheRotorsWithAnActiveFault)
{
  VehicleConfig c;
  c.initial_state.position.z() = 5.0;
  c.initial_state.rotor_speeds.setConstant(c.params.hoverRotorSpeed());
  Vehicle vehicle(c);
  VehicleSample sample;
  DueOutputs due;
  due.markers = true;
  const auto step = [&]()
  {
    vehicle.step();
    vehicle.sample(due, &sample);
  };
  step();
  EXPECT_EQ(sample.faulty_rotors, 0u);
  const auto inject = [&](const char* target, const char* type, const std::vector<double>& value)
  {
    Fault f;
    ASSERT_TRUE(makeFault(target, type, value, 0.0, vehicle.faultLimits(), &f).applied());
    ASSERT_TRUE(vehicle.injectFault(f).applied());
  };
  inject("rotor/3", "efficiency", { 0.7 });
  inject("imu", "off", {});  // a sensor fault draws no rotor
  step();
  EXPECT_EQ(sample.faulty_rotors, 1u << 2);
  inject("rotor/1", "off", {});
  step();
  EXPECT_EQ(sample.faulty_rotors, (1u << 0) | (1u << 2));
  const auto array =
      airframeMarkers(sample.state, c.params, "world", ros::Time(1, 0), "airframe", sample.faulty_rotors);
  EXPECT_EQ(rgbOf(array.markers[kFirstRotorMarker + 0]), rgbOf(kFaultyRotorColour));
  EXPECT_EQ(rgbOf(array.markers[kFirstRotorMarker + 1]), rgbOf(kClockwiseColour));
  EXPECT_EQ(rgbOf(array.markers[kFirstRotorMarker + 2]), rgbOf(kFaultyRotorColour));
  EXPECT_EQ(rgbOf(array.markers[kFirstRotorMarker + 3]), rgbOf(kClockwiseColour));
  vehicle.clearFaults();
  step();
  EXPECT_EQ(sample.faulty_rotors, 0u);
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
