#include "quadcopter_sim/ros/interface/engine_diagnostics.h"

#include <utility>

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using diagnostic_msgs::DiagnosticStatus;
using diagnostic_updater::DiagnosticStatusWrapper;

/// The paused names are cut here: a readable line; the count says how many.
constexpr std::size_t kPausedNamesLength = 200;

void addCounters(VehicleCounters& sum, const VehicleCounters& c)
{
  sum.steps += c.steps;
  sum.accepted_commands += c.accepted_commands;
  sum.clamped_commands += c.clamped_commands;
  sum.rejected_commands += c.rejected_commands;
  sum.command_timeouts += c.command_timeouts;
  sum.rejected_disturbances += c.rejected_disturbances;
  sum.rejected_state_requests += c.rejected_state_requests;
  sum.resets += c.resets;
  sum.numerical_failures += c.numerical_failures;
  sum.singular_steps += c.singular_steps;
  sum.bound_excursions += c.bound_excursions;
  sum.held_steps += c.held_steps;
  sum.injected_faults += c.injected_faults;
  sum.rejected_faults += c.rejected_faults;
  for (std::size_t i = 0; i < sum.fault_dropped_samples.size(); ++i)
    sum.fault_dropped_samples[i] += c.fault_dropped_samples[i];
}
}  // namespace

VehicleStatus vehicleStatus(const Vehicle& vehicle)
{
  VehicleStatus s;
  s.counters = vehicle.counters();
  s.paused = vehicle.paused();
  s.timed_out = vehicle.timedOut();
  s.command_age = vehicle.commandAge();
  s.bound_excursion = vehicle.boundExcursion();
  s.model = toString(vehicle.simulator().options().model);
  s.integrator = toString(vehicle.simulator().options().integrator);
  s.noise = vehicle.noiseEnabled();
  if (!vehicle.activeFaults().empty())
    s.faults = faultSummary(vehicle);
  return s;
}

std::string faultSummary(const Vehicle& vehicle)
{
  std::string out;
  for (const ActiveFault& a : vehicle.activeFaults())
    out += (out.empty() ? "" : "; ") + describe(a.fault) + " since " + formatNumber(a.since) + " s";
  return out;
}

std::string sensorSummary(const Vehicle& vehicle)
{
  const OutputSchedule& schedule = vehicle.schedule();
  std::string out;
  for (OutputStream stream : { OutputStream::kImu, OutputStream::kOdometrySensor, OutputStream::kGnss,
                               OutputStream::kBaro, OutputStream::kMag, OutputStream::kRange })
  {
    if (!schedule.enabled(stream))
      continue;
    if (!out.empty())
      out += ", ";
    out += std::string(toString(stream)) + " " + formatNumber(schedule.rate(stream)) + " Hz";
    const std::uint64_t delay = schedule.delaySteps(stream);
    if (delay > 0)
      out += " (delay " + formatNumber(static_cast<double>(delay) / schedule.rates().physics_rate) + " s)";
  }
  return out;
}

void FleetStatus::add(const VehicleStatus& vehicle, const std::string& name)
{
  ++vehicles;
  addCounters(counters, vehicle.counters);
  timed_out += vehicle.timed_out ? 1 : 0;
  if (vehicle.paused)
  {
    ++paused;
    if (paused_names.size() < kPausedNamesLength)
      paused_names += (paused_names.empty() ? "" : ", ") + name;
  }
  if (!vehicle.faults.empty())
  {
    ++faulty;
    if (faults.size() < kPausedNamesLength)
      faults += (faults.empty() ? "" : "; ") + (name.empty() ? vehicle.faults : name + ": " + vehicle.faults);
  }
  if (bound_excursion.empty() && !vehicle.bound_excursion.empty())
    bound_excursion = name.empty() ? vehicle.bound_excursion : name + ": " + vehicle.bound_excursion;
}

EngineStatus engineStatus(Engine& engine)
{
  EngineStatus s;
  s.paused = engine.paused();
  s.time = engine.time();
  s.steps = engine.steps();
  s.counters = engine.counters();
  return s;
}

void summarize(DiagnosticStatusWrapper& status, const EngineStatus& engine, const FleetStatus& fleet,
               const std::string& warning)
{
  if (fleet.counters.numerical_failures > 0)
    status.summary(DiagnosticStatus::ERROR, "a physics step was not finite; last finite state kept");
  else if (!fleet.bound_excursion.empty())
    status.summary(DiagnosticStatus::ERROR, "the state left the plausibility bounds: " + fleet.bound_excursion);
  else if (!warning.empty())
    status.summary(DiagnosticStatus::WARN, warning);
  else if (fleet.faulty > 0)
    status.summary(DiagnosticStatus::WARN, fleet.vehicles > 1 ? std::to_string(fleet.faulty) +
                                                                    " vehicles have faults: " + fleet.faults
                                                              : "faults active: " + fleet.faults);
  else if (fleet.timed_out > 0)
    status.summary(DiagnosticStatus::WARN,
                   fleet.vehicles > 1 ? "command timeout: rotors commanded to zero (" +
                                            std::to_string(fleet.timed_out) + " vehicles)"
                                      : std::string("command timeout: rotors commanded to zero"));
  else if (engine.paused)
    status.summary(DiagnosticStatus::OK, "paused");
  else if (fleet.paused > 0)
    status.summary(DiagnosticStatus::OK,
                   "running, " + std::to_string(fleet.paused) + " vehicles paused: " + fleet.paused_names);
  else
    status.summary(DiagnosticStatus::OK, "running");
}

void summarizeNoAnswer(DiagnosticStatusWrapper& status, const EngineTimeout& timeout)
{
  status.summary(DiagnosticStatus::ERROR, std::string("no answer from the simulation: ") + timeout.what());
}

void addVehicleValues(DiagnosticStatusWrapper& status, const VehicleStatus& vehicle)
{
  status.add("model", vehicle.model);
  status.add("integrator", vehicle.integrator);
  status.add("command age [s]", vehicle.command_age);
  if (!vehicle.sensors.empty())
    status.add("sensors", vehicle.sensors);
  status.add("sensor noise", vehicle.noise ? "on" : "off");
}

void addCounterValues(DiagnosticStatusWrapper& status, const FleetStatus& fleet)
{
  const VehicleCounters& c = fleet.counters;
  status.add("accepted commands", c.accepted_commands);
  status.add("clamped commands", c.clamped_commands);
  status.add("rejected commands", c.rejected_commands);
  status.add("command timeouts", c.command_timeouts);
  status.add("rejected disturbances", c.rejected_disturbances);
  status.add("rejected state requests", c.rejected_state_requests);
  status.add("resets", c.resets);
  status.add("numerical failures", c.numerical_failures);
  status.add("singular steps", c.singular_steps);
  status.add("bound excursions", c.bound_excursions);
  if (!fleet.bound_excursion.empty())
    status.add("bound excursion", fleet.bound_excursion);
}

void addFaultValues(DiagnosticStatusWrapper& status, const FleetStatus& fleet)
{
  status.add("injected faults", fleet.counters.injected_faults);
  status.add("rejected faults", fleet.counters.rejected_faults);
  if (fleet.vehicles > 1)
    status.add("vehicles with faults", fleet.faulty);
  status.add("active faults", fleet.faults.empty() ? std::string("none") : fleet.faults);
}

void addPausedValues(DiagnosticStatusWrapper& status, const FleetStatus& fleet)
{
  status.add("paused vehicles", fleet.paused);
  status.add("paused vehicle names", fleet.paused_names);
}

EngineReport::EngineReport(Engine* engine, const RosPublisherSink* publisher, bool wall_clock)
  : engine_(engine), publisher_(publisher), wall_clock_(wall_clock), window_start_(std::chrono::steady_clock::now())
{
}

void EngineReport::reportVehicle(DiagnosticStatusWrapper& status, std::size_t vehicle)
{
  std::pair<EngineStatus, VehicleStatus> s;
  try
  {
    s = engine_->call<std::pair<EngineStatus, VehicleStatus>>(
        [vehicle](Engine& engine)
        {
          VehicleStatus v = vehicleStatus(engine.vehicle(vehicle));
          v.sensors = sensorSummary(engine.vehicle(vehicle));
          return std::make_pair(engineStatus(engine), v);
        },
        kSnapshotTimeout, vehicle);
  }
  catch (const EngineTimeout& e)
  {
    summarizeNoAnswer(status, e);
    return;
  }
  FleetStatus fleet;
  fleet.add(s.second);
  summarize(status, s.first, fleet);
  addVehicleValues(status, s.second);
  addEngineValues(status, s.first);
  addCounterValues(status, fleet);
  addFaultValues(status, fleet);
  addLatenessValues(status);
}

void EngineReport::addEngineValues(DiagnosticStatusWrapper& status, const EngineStatus& engine)
{
  const auto now = std::chrono::steady_clock::now();
  const double wall = std::chrono::duration<double>(now - window_start_).count();
  const double physics_rate = wall > 0.0 ? static_cast<double>(engine.steps - window_steps_) / wall : 0.0;
  const double factor = wall > 0.0 ? (engine.time - window_time_) / wall : 0.0;
  window_start_ = now;
  window_steps_ = engine.steps;
  window_time_ = engine.time;

  status.add("paused", engine.paused);
  status.add("simulated time [s]", engine.time);
  status.add("physics steps", engine.steps);
  status.add("achieved physics rate [Hz]", physics_rate);
  status.add("achieved real-time factor", factor);
  status.add("schedule resets", engine.counters.schedule_resets);
  status.add("clock jumps", engine.counters.clock_jumps);
}

void EngineReport::addLatenessValues(DiagnosticStatusWrapper& status) const
{
  if (!wall_clock_ || !publisher_)
    return;
  // Since the start: wall time from each message's deadline (anchor + k dt / factor) to
  // its publish() call.
  const LatenessHistogram lateness = publisher_->lateness();
  status.add("publications timed", lateness.count());
  status.add("publication lateness p50 [us]", lateness.percentileMicroseconds(0.50));
  status.add("publication lateness p99 [us]", lateness.percentileMicroseconds(0.99));
  status.add("publication lateness max [us]", lateness.maxMicroseconds());
}

EngineDiagnostics::EngineDiagnostics(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh, Engine* engine,
                                     const Options& options, Diagnose diagnose)
  : report_(engine, options.publisher, options.wall_clock)
{
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh, private_nh);
  updater_->setHardwareID(options.hardware_id);
  updater_->add(options.task, [this, diagnose = std::move(diagnose)](DiagnosticStatusWrapper& status)
                { diagnose(report_, status); });
  // On the wall clock, and forced: the updater's own period runs on ROS time.
  timer_ = ros::NodeHandle(nh).createWallTimer(ros::WallDuration(options.period),
                                               [this](const ros::WallTimerEvent&) { updater_->force_update(); });
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
