#include "quadcopter_sim/ros/interface/simulator_diagnostics.h"

#include "quadcopter_sim/ros/engine/pacer.h"

namespace quadcopter_sim
{
namespace ros_layer
{
namespace
{
/// What the diagnostics show, read on the physics thread in one go.
struct Snapshot
{
  VehicleCounters counters;
  Engine::Counters engine;
  bool paused = false;
  bool timed_out = false;
  double time = 0.0;
  double command_age = 0.0;
  std::string bound_excursion;
  std::string model, integrator;
};
}  // namespace

SimulatorDiagnostics::SimulatorDiagnostics(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh,
                                           Engine* engine, std::size_t vehicle, const RosPublisherSink* publisher,
                                           bool wall_clock, double period, const std::string& task)
  : engine_(engine)
  , vehicle_(vehicle)
  , publisher_(publisher)
  , wall_clock_(wall_clock)
  , window_start_(std::chrono::steady_clock::now())
{
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh, private_nh);
  updater_->setHardwareID("quadcopter_sim");
  updater_->add(task, this, &SimulatorDiagnostics::diagnose);
  // On the wall clock, and forced: the updater's own period runs on ROS time.
  timer_ = ros::NodeHandle(nh).createWallTimer(ros::WallDuration(period),
                                               [this](const ros::WallTimerEvent&) { updater_->force_update(); });
}

void SimulatorDiagnostics::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  const std::size_t i = vehicle_;
  Snapshot s;
  try
  {
    s = engine_->call<Snapshot>(
        [i](Engine& engine)
        {
          Snapshot snap;
          const Vehicle& v = engine.vehicle(i);
          snap.counters = v.counters();
          snap.engine = engine.counters();
          snap.paused = engine.paused();
          snap.timed_out = v.timedOut();
          snap.time = v.time();
          snap.command_age = v.commandAge();
          snap.bound_excursion = v.boundExcursion();
          snap.model = toString(v.simulator().options().model);
          snap.integrator = toString(v.simulator().options().integrator);
          return snap;
        },
        1.0, i);
  }
  catch (const EngineTimeout& e)
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, std::string("no answer from the simulation: ") + e.what());
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  const double wall = std::chrono::duration<double>(now - window_start_).count();
  const double physics_rate = wall > 0.0 ? static_cast<double>(s.counters.steps - window_steps_) / wall : 0.0;
  const double factor = wall > 0.0 ? (s.time - window_time_) / wall : 0.0;
  window_start_ = now;
  window_steps_ = s.counters.steps;
  window_time_ = s.time;

  if (s.counters.numerical_failures > 0)
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "a physics step was not finite; last finite state kept");
  else if (!s.bound_excursion.empty())
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "the state left the plausibility bounds: " + s.bound_excursion);
  else if (s.timed_out)
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "command timeout: rotors commanded to zero");
  else if (s.paused)
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "paused");
  else
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "running");
  status.add("model", s.model);
  status.add("integrator", s.integrator);
  status.add("paused", s.paused);
  status.add("simulated time [s]", s.time);
  status.add("physics steps", s.counters.steps);
  status.add("achieved physics rate [Hz]", physics_rate);
  status.add("achieved real-time factor", factor);
  status.add("schedule resets", s.engine.schedule_resets);
  status.add("clock jumps", s.engine.clock_jumps);
  status.add("command age [s]", s.command_age);
  status.add("accepted commands", s.counters.accepted_commands);
  status.add("clamped commands", s.counters.clamped_commands);
  status.add("rejected commands", s.counters.rejected_commands);
  status.add("command timeouts", s.counters.command_timeouts);
  status.add("rejected disturbances", s.counters.rejected_disturbances);
  status.add("rejected state requests", s.counters.rejected_state_requests);
  status.add("resets", s.counters.resets);
  if (wall_clock_ && publisher_)
  {
    // Since the start: wall time from each message's deadline (anchor + k dt / factor)
    // to its publish() call.
    const LatenessHistogram lateness = publisher_->lateness();
    status.add("publications timed", lateness.count());
    status.add("publication lateness p50 [us]", lateness.percentileMicroseconds(0.50));
    status.add("publication lateness p99 [us]", lateness.percentileMicroseconds(0.99));
    status.add("publication lateness max [us]", lateness.maxMicroseconds());
  }
  status.add("numerical failures", s.counters.numerical_failures);
  status.add("singular steps", s.counters.singular_steps);
  status.add("bound excursions", s.counters.bound_excursions);
  if (!s.bound_excursion.empty())
    status.add("bound excursion", s.bound_excursion);
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
