// A swarm: N vehicles stepped together in one loop, with vehicle-vehicle
// contacts and an optional in-process reference controller per vehicle.
//
// Each vehicle is its own Simulator, stepped exactly as a single vehicle is
// (the same parameters and the same commands give the same state, bit for bit);
// the swarm adds only what is between vehicles (contacts) and what replaces an
// external controller process (the core's Controller, run at a fixed period of
// steps from the vehicle's true state, fed by the vehicle's setpoint).
//
// ROS-free; time is the step count (and each simulator's time in seconds); the
// swarm never reads a clock.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "quadcopter_sim/contacts.h"
#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/simulator.h"
#include "quadcopter_sim/state.h"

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
  Parameters params;
  SimulatorOptions options;  ///< time_step must be the same for every vehicle (one loop)
  State initial_state;
  Eigen::Vector4d initial_command = Eigen::Vector4d::Zero();  ///< [rad/s]
  bool controller_enabled = false;  ///< an in-process reference controller flies it
  ControllerGains gains;
  /// The controller runs every this many physics steps (e.g. 10: 100 Hz at 1 kHz),
  /// at the steps k = 0, n, 2n, ... after the first setpoint, like an external
  /// controller that answers each odometry message.
  int controller_period_steps = 10;
};

/// Why a command or setpoint of the swarm was refused.
enum class SwarmInputStatus
{
  kAccepted,
  kClamped,        ///< rotor command taken, some entries limited to [0, max_rotor_speed]
  kRejected,       ///< invalid (non-finite, negative, unknown vehicle)
  kCrashed,        ///< the vehicle has crashed (contact response "crash"); reset it first
  kNoController,   ///< a setpoint for a vehicle without an in-process controller
  kUnderControl    ///< a rotor command for a vehicle flown by its in-process controller
};
const char* toString(SwarmInputStatus status);

class Swarm
{
 public:
  /// Throws std::invalid_argument listing every problem (no vehicles, duplicate
  /// names, different time steps, invalid parameters, gains or contact radius).
  Swarm(std::vector<SwarmVehicleSetup> vehicles, const SwarmContactOptions& contacts = SwarmContactOptions());

  std::size_t size() const { return vehicles_.size(); }
  const std::string& name(std::size_t i) const { return vehicles_[i].setup.name; }
  const SwarmVehicleSetup& setup(std::size_t i) const { return vehicles_[i].setup; }
  /// The vehicle's simulator (state, time, counters; inputs like wind go here).
  Simulator& simulator(std::size_t i) { return *vehicles_[i].simulator; }
  const Simulator& simulator(std::size_t i) const { return *vehicles_[i].simulator; }
  /// Index of the vehicle called `name`, or size() when there is none.
  std::size_t find(const std::string& name) const;

  /// A rotor speed command [rad/s] for vehicle i (not for one under its controller).
  SwarmInputStatus setCommand(std::size_t i, const Eigen::Vector4d& rotor_speeds);
  /// A setpoint for vehicle i's in-process controller. The first one starts the
  /// controller; until then the vehicle keeps its initial command (standing on the ground).
  SwarmInputStatus setSetpoint(std::size_t i, const Setpoint& setpoint);
  bool hasSetpoint(std::size_t i) const { return vehicles_[i].has_setpoint; }
  const Setpoint& setpoint(std::size_t i) const { return vehicles_[i].setpoint; }
  bool crashed(std::size_t i) const { return vehicles_[i].crashed; }

  /// One physics step of every vehicle: controllers that are due compute their
  /// command from the state, every simulator steps, then contacts are found and
  /// answered (in sorted pair order, so the result is deterministic).
  void step();

  /// Vehicle i back to its initial state and command at `time` [s]: no setpoint,
  /// not crashed.
  void reset(std::size_t i, double time);
  /// Every vehicle back to its initial state at `time` [s]; the contact counters restart.
  void resetAll(double time);

  /// Steps taken since construction or resetAll().
  std::uint64_t stepCount() const { return steps_; }
  const SwarmContactOptions& contactOptions() const { return contact_options_; }
  /// The pairs touching after the last step, sorted.
  const std::vector<ContactPair>& contacts() const { return contacts_; }
  /// Contacts begun (a pair touching that did not touch at the step before), in total.
  std::uint64_t contactCount() const { return contact_count_; }
  /// Contacts begun per vehicle.
  std::uint64_t contactCount(std::size_t i) const { return vehicles_[i].contacts; }
  /// Vehicles crashed so far (response "crash").
  std::uint64_t crashCount() const { return crash_count_; }

 private:
  struct Member
  {
    SwarmVehicleSetup setup;
    std::unique_ptr<Simulator> simulator;
    std::unique_ptr<Controller> controller;
    Setpoint setpoint;
    bool has_setpoint = false;
    bool crashed = false;
    std::uint64_t control_phase = 0;  ///< steps since the first setpoint, modulo the period
    std::uint64_t contacts = 0;
  };

  void findContacts();
  void crash(std::size_t i);

  std::vector<Member> vehicles_;
  SwarmContactOptions contact_options_;
  std::unique_ptr<ContactFinder> finder_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<ContactPair> contacts_;
  std::vector<ContactPair> previous_contacts_;
  std::uint64_t steps_ = 0;
  std::uint64_t contact_count_ = 0;
  std::uint64_t crash_count_ = 0;
};

}  // namespace quadcopter_sim
