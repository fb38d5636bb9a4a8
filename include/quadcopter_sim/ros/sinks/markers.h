// The airframe drawn for rviz: arms, rotors coloured by spin direction (a rotor with
// an active fault in red) and thrust arrows scaled by rotor speed, as a
// visualization_msgs/MarkerArray. A pure function of the state, unit-tested without a
// master.
#pragma once

#include <cstdint>
#include <string>

#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// Marker ids of airframeMarkers(), one marker each.
enum AirframeMarkerId : int
{
  kArmsMarker = 0,         ///< LINE_LIST: rotor 1 - rotor 3 and rotor 2 - rotor 4
  kBodyMarker = 1,         ///< CUBE at the centre of mass
  kFirstRotorMarker = 2,   ///< CYLINDER discs of rotors 1..4: ids 2..5
  kFirstThrustMarker = 6,  ///< ARROW of rotors 1..4 along body +z: ids 6..9
  kAirframeMarkerCount = 10
};

/// Colours of the rotor discs (r, g, b): rotors 1 and 3 spin about +z
/// (counter-clockwise seen from above), rotors 2 and 4 about -z.
constexpr float kCounterClockwiseColour[3] = { 0.10f, 0.45f, 0.95f };  // blue
constexpr float kClockwiseColour[3] = { 0.95f, 0.45f, 0.10f };         // orange
/// Colour of the disc of a rotor with an active fault (any type, docs/faults.md),
/// whatever its spin direction.
constexpr float kFaultyRotorColour[3] = { 0.70f, 0.0f, 0.0f };  // dark red

/// The airframe of `state` in `frame` (the world frame of the state's pose), stamped
/// `stamp`, in marker namespace `ns`. Sizes follow `params.arm_length` l: rotor discs
/// of diameter 0.8 l; the thrust arrow of rotor i starts at the rotor and has the
/// length 2 l (w_i / max_rotor_speed)^2, i.e. proportional to its thrust k w_i^2 and
/// 2 l at full thrust (a rotor at rest has an invisible arrow). Bit i of
/// `faulty_rotors` set (VehicleSample::faulty_rotors): rotor i+1 has an active fault,
/// and its disc is drawn in kFaultyRotorColour.
visualization_msgs::MarkerArray airframeMarkers(const State& state, const Parameters& params, const std::string& frame,
                                                const ros::Time& stamp, const std::string& ns = "airframe",
                                                std::uint8_t faulty_rotors = 0);

/// Position of rotor i (0..3 = rotor 1..4) in the body frame [m]: rotor 1 on +x,
/// 2 on -y, 3 on -x, 4 on +y, at distance l.
Eigen::Vector3d rotorPosition(int index, double arm_length);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
