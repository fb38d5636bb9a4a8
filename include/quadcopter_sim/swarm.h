// A swarm: N Vehicles stepped together in one loop, with vehicle-vehicle contacts
// and an optional in-process reference controller per vehicle.
//
// Each vehicle is a Vehicle (the per-vehicle unit of every front end), stepped
// exactly as a single vehicle is, so the same configuration and the same commands
// give the same state and samples, bit for bit. What the swarm adds sits between the
// vehicles' steps (SwarmCoupling): before a step, the in-process controllers that are
// due compute their vehicles' commands (the core's Controller, from the true state,
// fed by the vehicle's setpoint); after it, the contacts are found and answered.
// The ROS engine owns its Vehicles and calls the coupling around each step; Swarm
// owns both for the core's own use (tests, benchmarks).
//
// ROS-free; time is the step count (and the vehicles' simulated time in seconds);
// nothing here reads a clock.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "quadcopter_sim/contacts.h"
#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
/// How the swarm treats vehicle-vehicle contacts. Off by default.
struct SwarmContactOptions
{
  bool enabled = false;
  double radius = 0.3;  ///< r of every vehicle's sphere [m] (Table 1's arm is 0.225 m)
  ContactResponse response = ContactResponse::kNone;
};

/// One vehicle of the swarm, as configured.
struct SwarmVehicleSetup
{
  std::string name;
  VehicleConfig vehicle;
  bool controller_enabled = false;  ///< an in-process reference controller flies it
  ControllerGains gains;
  /// The controller runs every this many physics steps (e.g. 10: 100 Hz at 1 kHz),
  /// starting at the first step after the first setpoint, like an external controller
  /// that answers each odometry message.
  int controller_period_steps = 10;
};

/// The answer to a setpoint.
enum class SetpointStatus
{
  kAccepted,
  kRejected,      ///< non-finite position or yaw, or no such vehicle
  kCrashed,       ///< the vehicle has crashed (contact response "crash"); reset it first
  kNoController   ///< the vehicle has no in-process controller
};
const char* toString(SetpointStatus status);

/// What is between the vehicles of a swarm: the in-process controllers and the
/// contacts. It does not own the vehicles; the caller steps them and calls
/// beforeStep() / afterStep() around each step, with the same vehicles in the same
/// order every time.
class SwarmCoupling
{
 public:
  /// Throws std::invalid_argument listing every problem (no vehicles, duplicate or
  /// empty names, a bad controller period, bad gains or vehicle parameters, a bad
  /// contact radius).
  SwarmCoupling(const std::vector<SwarmVehicleSetup>& setups, const SwarmContactOptions& contacts);

  std::size_t size() const { return members_.size(); }
  const std::string& name(std::size_t i) const { return members_[i].name; }
  /// Index of the vehicle called `name`, or size() when there is none.
  std::size_t find(const std::string& name) const;
  bool hasController(std::size_t i) const { return members_[i].controller != nullptr; }

  /// A setpoint for vehicle i's controller. The first one starts it; until then the
  /// vehicle keeps its initial command (it stands on the ground).
  SetpointStatus setSetpoint(std::size_t i, const Setpoint& setpoint);
  bool hasSetpoint(std::size_t i) const { return members_[i].has_setpoint; }
  const Setpoint& setpoint(std::size_t i) const { return members_[i].setpoint; }
  /// True from a crash to the vehicle's reset: its rotor command is held at zero.
  bool crashed(std::size_t i) const { return members_[i].crashed; }
  /// After Vehicle::reset() of vehicle i: no setpoint, not crashed.
  void onReset(std::size_t i);

  /// Before every step: the controllers that are due command their vehicles; a
  /// crashed vehicle's command is set to zero (whatever came from outside).
  void beforeStep(std::vector<Vehicle>& vehicles);
  /// After every step: contacts found (sorted pairs), counted and answered.
  void afterStep(std::vector<Vehicle>& vehicles);

  const SwarmContactOptions& contactOptions() const { return contact_options_; }
  /// The pairs touching after the last step, sorted.
  const std::vector<ContactPair>& contacts() const { return contacts_; }
  /// Contacts begun (a pair touching that did not touch at the step before), in total.
  std::uint64_t contactCount() const { return contact_count_; }
  /// Contacts begun by vehicle i.
  std::uint64_t contactCount(std::size_t i) const { return members_[i].contacts; }
  /// Vehicles crashed so far (response "crash").
  std::uint64_t crashCount() const { return crash_count_; }
  /// Elastic pushes applied so far (response "push"; approaching pairs only).
  std::uint64_t pushCount() const { return push_count_; }

 private:
  struct Member
  {
    std::string name;
    std::shared_ptr<const Controller> controller;
    int period = 10;
    Setpoint setpoint;
    bool has_setpoint = false;
    bool crashed = false;
    int phase = 0;  ///< steps since the controller last ran, modulo its period
    std::uint64_t contacts = 0;
  };

  void crash(std::size_t i, Vehicle& vehicle);

  std::vector<Member> members_;
  SwarmContactOptions contact_options_;
  std::unique_ptr<KdTreeContactFinder> finder_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<ContactPair> contacts_;
  std::vector<ContactPair> previous_contacts_;
  std::uint64_t contact_count_ = 0;
  std::uint64_t crash_count_ = 0;
  std::uint64_t push_count_ = 0;
};

/// N Vehicles and their coupling, stepped in one loop.
class Swarm
{
 public:
  /// Throws std::invalid_argument listing every problem (those of SwarmCoupling, a
  /// vehicle configuration that VehicleConfig::validate() refuses, naming the vehicle,
  /// and vehicles with different time steps).
  Swarm(const std::vector<SwarmVehicleSetup>& setups, const SwarmContactOptions& contacts = SwarmContactOptions());

  std::size_t size() const { return vehicles_.size(); }
  Vehicle& vehicle(std::size_t i) { return vehicles_[i]; }
  const Vehicle& vehicle(std::size_t i) const { return vehicles_[i]; }
  std::vector<Vehicle>& vehicles() { return vehicles_; }
  SwarmCoupling& coupling() { return coupling_; }
  const SwarmCoupling& coupling() const { return coupling_; }

  /// One physics step of every vehicle: coupling.beforeStep, each vehicle's step,
  /// coupling.afterStep.
  void step();
  /// Vehicle i back to its initial state (Vehicle::reset) and the coupling's too.
  void reset(std::size_t i);

 private:
  std::vector<Vehicle> vehicles_;
  SwarmCoupling coupling_;
};

/// The vehicles of `setups`, in order; throws std::invalid_argument naming the
/// vehicle of the first configuration that a Vehicle refuses.
std::vector<Vehicle> makeVehicles(const std::vector<SwarmVehicleSetup>& setups);

}  // namespace quadcopter_sim
