// A swarm: N Vehicles stepped together in one loop, with vehicle-vehicle contacts
// and an optional in-process flight controller per vehicle.
//
// Each vehicle is a Vehicle (the per-vehicle unit of every front end), stepped
// exactly as a single vehicle is, so the same configuration and the same commands
// give the same state and samples, bit for bit. What the swarm adds sits between the
// vehicles' steps (SwarmCoupling): before a step, the in-process controllers that are
// due compute their vehicles' commands (the core's FlightController, from the true
// state, fed by the vehicle's inputs of any command level: position, velocity,
// attitude, body rates, rotor speeds; with its timeouts, hold, landing and arming);
// after it, the contacts are found and answered.
// The ROS engine owns its Vehicles and calls the coupling around each step; Swarm
// owns both for the core's own use (tests, benchmarks).
//
// ROS-free; time is the step count (and the vehicles' simulated time in seconds);
// nothing here reads a clock.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "quadcopter_sim/contacts.h"
#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/flight_controller.h"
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
  /// An in-process flight controller flies it. It believes in vehicle.params and
  /// refuses inputs beyond vehicle.limits (max_position, max_velocity, max_body_rate),
  /// as the vehicle refuses a set_state beyond them.
  bool controller_enabled = false;
  ControllerGains gains;
  /// Timeouts, arming and landing of the controller (config/controller.yaml's keys).
  FlightControllerOptions flight;
  /// The controller runs every this many physics steps (e.g. 10: 100 Hz at 1 kHz),
  /// starting at the first step after the input that armed it (the first setpoint,
  /// or the arm request), like an external controller that answers each odometry
  /// message.
  int controller_period_steps = 10;
};

/// The answer to a setpoint (setPositionWithStatus(); the other levels answer with an
/// InputResult and its reason).
enum class SetpointStatus
{
  kAccepted,
  kRejected,     ///< non-finite, beyond the limits, no such vehicle, or refused by the controller (disarmed)
  kCrashed,      ///< the vehicle has crashed (contact response "crash"); reset it first
  kNoController  ///< the vehicle has no in-process controller
};
const char* toString(SetpointStatus status);

/// Counts of a swarm's in-process controllers, summed over its vehicles.
struct SwarmControllerCounters
{
  std::size_t controllers = 0;  ///< vehicles with an in-process controller
  std::size_t armed = 0;        ///< of those, armed now
  /// Per command level (CommandLevel as index; hold and land take no input): inputs
  /// accepted, clamped, rejected (also those refused because the vehicle crashed).
  std::array<std::uint64_t, kCommandLevelCount> accepted {}, clamped {}, rejected {};
  /// Inputs for a vehicle without an in-process controller.
  std::uint64_t without_controller = 0;
};

/// What is between the vehicles of a swarm: the in-process controllers and the
/// contacts. It does not own the vehicles; the caller steps them and calls
/// beforeStep() / afterStep() around each step, with the same vehicles in the same
/// order every time.
///
/// Inputs of the controllers (setPosition() ... disarm()) take effect at once, at the
/// simulated time of the last step seen (time()): call them between steps. Each is
/// answered with accepted / clamped / rejected and a reason, and counted: by the
/// vehicle's FlightController, or, without one, in without_controller.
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

  /// A position setpoint for vehicle i's controller (setPosition()). With the default
  /// arm_on_first_setpoint the first one arms and starts it; until the controller is
  /// armed the vehicle keeps its initial command (it stands on the ground).
  SetpointStatus setPositionWithStatus(std::size_t i, const Setpoint& setpoint);
  /// The position level (FlightController::setPosition()).
  InputResult setPosition(std::size_t i, const Setpoint& setpoint);
  /// The velocity level: velocity + yaw rate (FlightController::setVelocity()).
  InputResult setVelocity(std::size_t i, const VelocityCommand& command);
  /// The attitude level: attitude + collective thrust.
  InputResult setAttitude(std::size_t i, const AttitudeSetpoint& target);
  /// The body-rate level: body rates + collective thrust.
  InputResult setBodyRates(std::size_t i, const RateSetpoint& target);
  /// Rotor speeds through the controller (its timeout, arming), not the vehicle's
  /// own command input.
  InputResult setRotorSpeeds(std::size_t i, const Eigen::Vector4d& rotor_speeds);
  /// Counts an input that the caller rejected before it got here (e.g. a message in
  /// an unknown frame) under `level` of vehicle i's controller.
  InputResult reject(std::size_t i, CommandLevel level, const std::string& reason);
  /// Arms vehicle i's controller (it holds where it is until an input comes).
  InputResult arm(std::size_t i);
  /// Disarms at once: zero rotor speeds from the controller's next step (within a
  /// controller period).
  InputResult disarm(std::size_t i);

  /// True when a setpoint of any level has armed vehicle i's controller since the
  /// start or its reset (it commands the vehicle; when it disarms, with zero).
  bool hasSetpoint(std::size_t i) const { return members_[i].started; }
  /// The controller of vehicle i (its level, arming, counters since the last reset);
  /// hasController(i) must hold.
  const FlightController& controller(std::size_t i) const { return *members_[i].controller; }
  /// The state changes of vehicle i's controller since the last call (for logging).
  std::vector<std::string> takeEvents(std::size_t i);
  /// Every controller's counts, since the start (resets included).
  SwarmControllerCounters controllerCounters() const;
  /// The simulated time of the last step seen [s] (the clock of the vehicles,
  /// Vehicle::time()).
  double time() const { return time_; }
  /// Vehicle i's own simulated time at the last step seen (Vehicle::ownTime()), at which
  /// the inputs of its controller take effect; its controller runs on this time, so a
  /// pause of the vehicle trips none of its timeouts. Kept for vehicles with a
  /// controller only (0 for the others).
  double time(std::size_t i) const { return members_[i].time; }
  /// True from a crash to the vehicle's reset: its rotor command is held at zero.
  bool crashed(std::size_t i) const { return members_[i].crashed; }
  /// After Vehicle::reset() of vehicle i: not crashed, and its controller as at the
  /// start (disarmed, no setpoint: the vehicle stands until its next setpoint).
  void onReset(std::size_t i);

  /// Before every step: the controllers that are due command their vehicles; a
  /// crashed vehicle's command is set to zero (whatever came from outside). The
  /// controller of a paused vehicle (Vehicle::paused()) is not run and its period does
  /// not advance: it goes on with the vehicle.
  void beforeStep(std::vector<Vehicle>& vehicles);
  /// After every step: contacts found (sorted pairs), counted and answered; a pair with
  /// a paused vehicle is left out (not counted, not answered).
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
    std::unique_ptr<FlightController> controller;
    Parameters vehicle;  ///< what the controller believes in (for a fresh one at reset)
    ControllerGains gains;
    FlightControllerOptions flight;
    VehicleLimits limits;  ///< the vehicle's: the controller's bounds of its inputs
    int period = 10;
    bool started = false;  ///< armed once since the start or the reset: it commands the vehicle
    bool crashed = false;
    int phase = 0;      ///< steps since the controller last ran, modulo its period
    double time = 0.0;  ///< the vehicle's own time at the last step seen (with a controller)
    std::uint64_t contacts = 0;
    /// Counts of the controllers replaced at resets.
    std::array<InputCounters, kCommandLevelCount> retired;
  };

  /// Runs `input` (controller, own time) on vehicle i's controller (refused without
  /// one, or crashed) and starts the controller when the input armed it.
  template <class Input>
  InputResult forward(std::size_t i, CommandLevel level, Input&& input);
  void crash(std::size_t i, Vehicle& vehicle);

  std::vector<Member> members_;
  std::vector<std::size_t> controlled_;  ///< the members with a controller
  double time_ = 0.0;
  std::uint64_t without_controller_ = 0;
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
