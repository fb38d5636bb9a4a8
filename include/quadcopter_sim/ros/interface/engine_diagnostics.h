// /diagnostics of every front end, built of the same pieces: a vehicle's status (its
// counters, state and command watchdog), a fleet's (the vehicles' counters summed,
// the names of the paused ones, the first out of bounds), the engine's (steps,
// simulated time, pause, the pacing's schedule resets and clock jumps, the achieved
// rates) and the publication lateness of the ROS publisher sink. The statuses are read
// on the physics thread in one go, so they are consistent. The single node reports its
// one vehicle (EngineReport::reportVehicle()), the swarm its fleet with its own values
// beside.
// Published every `period` seconds of wall time: ROS time stands still while paused
// and can jump back with an external /clock.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>

#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/sinks/ros_publisher_sink.h"
#include "quadcopter_sim/vehicle.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// What /diagnostics shows of one vehicle.
struct VehicleStatus
{
  VehicleCounters counters;
  bool paused = false;          ///< this vehicle alone (Engine::setVehiclePausedOnPhysicsThread())
  bool timed_out = false;       ///< the command watchdog commands its rotors to zero
  double command_age = 0.0;     ///< [s] of its own time since its last accepted command
  std::string bound_excursion;  ///< what is out of the plausibility bounds now ("" = nothing)
  const char* model = "";
  const char* integrator = "";
  /// The sensors it publishes with their rates and delays (sensorSummary()); empty
  /// when not asked for (a swarm reports one vehicle's).
  std::string sensors;
  bool noise = true;  ///< its sensor noise is on
  /// Its active faults: "rotor/2 efficiency 0.5 since 5 s; gnss off since 7 s" ("" = none).
  std::string faults;
};
/// Physics thread.
VehicleStatus vehicleStatus(const Vehicle& vehicle);
/// The sensors of `vehicle` that publish, with their rates and delays: "imu 200 Hz,
/// odometry_sensor 100 Hz, baro 50 Hz, gnss 10 Hz (delay 0.12 s)".
std::string sensorSummary(const Vehicle& vehicle);

/// What /diagnostics shows of one or more vehicles together.
struct FleetStatus
{
  std::size_t vehicles = 0;
  VehicleCounters counters;  ///< every counter summed over the vehicles
  std::size_t timed_out = 0;
  std::size_t paused = 0;
  std::string paused_names;     ///< comma-separated, cut after ~200 characters (`paused` counts all)
  std::string bound_excursion;  ///< the first vehicle's out of bounds: "<name>: <what>" (unnamed: <what>)
  std::size_t faulty = 0;       ///< vehicles with an active fault
  /// The first few of them with their faults: "uav1: rotor/2 efficiency 0.5 since 5 s"
  /// (unnamed: the faults), cut after ~200 characters (`faulty` counts all).
  std::string faults;
  /// Adds `vehicle`, named `name` in the names and the excursion.
  void add(const VehicleStatus& vehicle, const std::string& name = std::string());
};

/// What /diagnostics shows of the engine.
struct EngineStatus
{
  bool paused = false;
  double time = 0.0;  ///< [s] simulated
  std::uint64_t steps = 0;
  Engine::Counters counters;
};
/// Physics thread.
EngineStatus engineStatus(Engine& engine);

/// The status's level and message, the first that holds: a physics step not finite
/// (ERROR), a state out of the plausibility bounds (ERROR), `warning` (a front end's
/// own, WARN), active faults (WARN: "faults active: rotor/2 efficiency 0.5 since 5 s",
/// a fleet "2 vehicles have faults: uav1: ..."), a command timeout (WARN), paused,
/// running (with the paused vehicles).
void summarize(diagnostic_updater::DiagnosticStatusWrapper& status, const EngineStatus& engine,
               const FleetStatus& fleet, const std::string& warning = std::string());
/// ERROR: the physics thread did not answer.
void summarizeNoAnswer(diagnostic_updater::DiagnosticStatusWrapper& status, const EngineTimeout& timeout);

/// A vehicle's own values: its model, integrator and command age.
void addVehicleValues(diagnostic_updater::DiagnosticStatusWrapper& status, const VehicleStatus& vehicle);
/// The counters (a vehicle's, or a fleet's sums) and what is out of bounds.
void addCounterValues(diagnostic_updater::DiagnosticStatusWrapper& status, const FleetStatus& fleet);
/// The active faults: the injected and refused counts, how many vehicles have faults
/// and which (a fleet), or the vehicle's faults.
void addFaultValues(diagnostic_updater::DiagnosticStatusWrapper& status, const FleetStatus& fleet);
/// "rotor/2 efficiency 0.5 since 5 s; gnss off since 7 s" of `vehicle`'s active faults.
std::string faultSummary(const Vehicle& vehicle);
/// How many vehicles are paused, and their names.
void addPausedValues(diagnostic_updater::DiagnosticStatusWrapper& status, const FleetStatus& fleet);

/// The values that need the engine, or state between updates: a vehicle's whole
/// status (the single node's), the engine's values with the rates achieved between
/// updates, the publication lateness. No ROS master needed.
class EngineReport
{
 public:
  /// `publisher`'s lateness is reported (it may be null) when `wall_clock` is set.
  EngineReport(Engine* engine, const RosPublisherSink* publisher, bool wall_clock);

  /// Vehicle `vehicle` and the engine, read on the physics thread in one go.
  void reportVehicle(diagnostic_updater::DiagnosticStatusWrapper& status, std::size_t vehicle);
  /// The engine's values, with the rates achieved since the last call.
  void addEngineValues(diagnostic_updater::DiagnosticStatusWrapper& status, const EngineStatus& engine);
  /// The publisher's lateness since the start (on the wall clock only).
  void addLatenessValues(diagnostic_updater::DiagnosticStatusWrapper& status) const;

  /// [s of wall time] a snapshot waits for the physics thread.
  static constexpr double kSnapshotTimeout = 1.0;

 private:
  Engine* engine_;
  const RosPublisherSink* publisher_;
  bool wall_clock_;
  // The achieved-rate window.
  std::chrono::steady_clock::time_point window_start_;
  std::uint64_t window_steps_ = 0;
  double window_time_ = 0.0;
};

/// The diagnostic updater of a front end, forced on a wall timer (its own period runs
/// on ROS time).
class EngineDiagnostics
{
 public:
  struct Options
  {
    std::string hardware_id = "quadcopter_sim";
    std::string task = "simulator";
    double period = 0.5;  ///< [s of wall time] between updates
    /// Its publication lateness is reported (may be null) when `wall_clock` is set.
    const RosPublisherSink* publisher = nullptr;
    bool wall_clock = false;
  };
  /// Fills the status at every update (the updater's thread) with the values of
  /// `report`, e.g. report.reportVehicle().
  using Diagnose = std::function<void(EngineReport& report, diagnostic_updater::DiagnosticStatusWrapper& status)>;

  EngineDiagnostics(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh, Engine* engine,
                    const Options& options, Diagnose diagnose);

  /// Publishes now (the timer does it every period).
  void update() { updater_->force_update(); }

 private:
  EngineReport report_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::WallTimer timer_;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
