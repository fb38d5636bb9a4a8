#include "quadcopter_sim/ros/engine/engine.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <utility>

#ifdef __linux__
#include <sys/prctl.h>
#endif

#include "quadcopter_sim/ros/interface/conversions.h"
#include "quadcopter_sim/ros/engine/pacer.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
bool sameSensor(const SensorStreamRate& a, const SensorStreamRate& b)
{
  return a.enabled == b.enabled && a.rate == b.rate && a.delay == b.delay;
}

bool sameRates(const OutputRates& a, const OutputRates& b)
{
  return a.physics_rate == b.physics_rate && a.odom == b.odom && a.imu == b.imu && a.tf == b.tf &&
         a.rotor_speeds == b.rotor_speeds && a.odometry_sensor == b.odometry_sensor &&
         a.odometry_sensor_enabled == b.odometry_sensor_enabled && sameSensor(a.gnss, b.gnss) &&
         sameSensor(a.baro, b.baro) && sameSensor(a.mag, b.mag) && sameSensor(a.range, b.range);
}
}  // namespace

VehicleConfig vehicleConfig(const SimulatorConfig& config, bool lockstep)
{
  VehicleConfig v;
  v.params = config.params;
  v.options = config.options;
  v.outputs.physics_rate = config.physics_rate;
  v.outputs.odom = config.odom_rate;
  v.outputs.imu = config.imu_rate;
  v.outputs.tf = config.tf_rate;
  v.outputs.rotor_speeds = config.rotor_speeds_rate;
  v.outputs.odometry_sensor = config.odometry_sensor_rate;
  v.outputs.markers = config.markers_rate;
  v.outputs.clock = config.clock_rate;
  v.outputs.odometry_sensor_enabled = config.odometry_sensor_enabled;
  v.outputs.markers_enabled = config.markers_enabled;
  v.outputs.clock_enabled = config.publish_clock;
  v.outputs.gnss = config.gnss;
  v.outputs.baro = config.baro;
  v.outputs.mag = config.mag;
  v.outputs.range = config.range;
  v.sensors = config.sensors;
  v.initial_state = initialState(config);
  v.command_timeout = lockstep ? 0.0 : config.command_timeout;
  v.seed = config.seed;
  v.noise_enabled = config.noise_enabled;
  v.imu_noise = config.imu_noise;
  v.odometry_noise = config.odometry_noise;
  v.wind = config.wind;
  v.wrench_duration = config.wrench_duration;
  v.world_frame = config.world_frame;
  v.base_frame = config.base_frame;
  v.limits = config.limits;
  v.faults = config.faults;
  return v;
}

Engine::Engine(std::vector<Vehicle> vehicles, std::vector<VehicleDescription> descriptions,
               const EngineOptions& options)
  : vehicles_(std::move(vehicles)), descriptions_(std::move(descriptions)), options_(options), paused_(options.start_paused), markers_(options.markers)
{
  if (vehicles_.empty())
    throw std::invalid_argument("the engine needs at least one vehicle");
  if (descriptions_.size() != vehicles_.size())
    throw std::invalid_argument("the engine needs one description per vehicle");
  time_step_ = vehicles_.front().simulator().options().time_step;
  for (const Vehicle& v : vehicles_)
    if (v.simulator().options().time_step != time_step_)
      throw std::invalid_argument("every vehicle of the engine needs the same time step");
  for (const VehicleDescription& d : descriptions_)
    logs_.emplace_back(d.ns);
  // The grouping: the first vehicle of each distinct set of rates founds a group.
  group_of_vehicle_.assign(vehicles_.size(), 0);
  std::vector<std::size_t> founders;
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
  {
    std::size_t g = 0;
    while (g < founders.size() && !sameRates(vehicles_[founders[g]].config().outputs, vehicles_[i].config().outputs))
      ++g;
    if (g == founders.size())
      founders.push_back(i);
    group_of_vehicle_[i] = g;
  }
  first_of_group_ = std::move(founders);
  rebuildSchedules();
  group_due_.resize(schedules_.size());
  output_.vehicles.resize(vehicles_.size());
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
  {
    output_.vehicles[i].imu_model = &vehicles_[i].imuModel();
    output_.vehicles[i].odometry_model = &vehicles_[i].odometryModel();
    fault_changes_seen_.push_back(vehicles_[i].faultChanges());
  }
  faults_seen_.resize(vehicles_.size());
}

Engine::~Engine()
{
  stop();
}

void Engine::rebuildSchedules()
{
  schedules_.clear();
  for (std::size_t founder : first_of_group_)
  {
    OutputRates rates = vehicles_[founder].config().outputs;
    rates.markers = options_.markers_rate;
    rates.markers_enabled = markers_;
    rates.clock = options_.clock_rate;
    rates.clock_enabled = options_.clock;
    schedules_.emplace_back(rates);
  }
}

void Engine::start(Pacer* pacer)
{
  if (running_.exchange(true))
    return;
  pacer_ = pacer;
  thread_ = std::thread(
      [this]
      {
#ifdef __linux__
        // The default timer slack (50 us) would make every wake-up up to 50 us late.
        prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
        prctl(PR_SET_NAME, "qs_physics", 0UL, 0UL, 0UL);  // its own line in top -H and perf
#endif
        try
        {
          pacer_->run(*this, running_);
        }
        catch (const std::exception& e)
        {
          logs_.front().error("the simulation stopped: %s", e.what());
          running_ = false;
        }
      });
}

void Engine::stop()
{
  running_ = false;
  queue_.notify();
  if (thread_.joinable())
    thread_.join();
}

void Engine::submitCommand(std::size_t vehicle, const Eigen::Vector4d& command)
{
  EngineInput input;
  input.kind = EngineInput::Kind::kCommand;
  input.vehicle = vehicle;
  input.command = command;
  Pacer* pacer = pacer_;
  // Only a command the vehicle will take advances a lockstep period; the check reads
  // the vehicle's configuration only, which nothing changes after construction.
  if (pacer && pacer->lockstep())
    input.advances_period = vehicles_[vehicle].checkCommand(command).applied();
  const bool wake = pacer && pacer->wakeFor(input);
  queue_.push(std::move(input),
              [pacer](const EngineInput& in, std::uint64_t open) { return pacer ? pacer->stamp(in, open) : open; },
              wake);
}

void Engine::post(std::function<void(Engine&)> fn, bool wake, std::size_t vehicle)
{
  EngineInput input;
  input.kind = EngineInput::Kind::kCall;
  input.vehicle = vehicle;
  input.call = std::move(fn);
  Pacer* pacer = pacer_;
  queue_.push(std::move(input),
              [pacer](const EngineInput& in, std::uint64_t open) { return pacer ? pacer->stamp(in, open) : open; },
              wake);
}

double Engine::time() const
{
  return vehicles_.front().time();
}

std::uint64_t Engine::nextOutputStep(std::uint64_t step) const
{
  std::uint64_t next = std::numeric_limits<std::uint64_t>::max();
  for (const OutputSchedule& s : schedules_)
    next = std::min(next, s.nextOutputStep(step, clock_from_));
  return next;
}

bool Engine::anyDue(std::uint64_t step) const
{
  for (const OutputSchedule& s : schedules_)
    if (s.anyDue(step))
      return true;
  return false;
}

void Engine::begin()
{
  // The faults topic starts with the set acting now (none, unless a schedule's entry is
  // at step 0: it starts with the first step and goes out after it).
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
  {
    VehicleOutput& out = output_.vehicles[i];
    out.faults_changed = true;
    out.faults_initial = true;
    out.faults = vehicles_[i].activeFaults();
    faults_seen_[i] = out.faults;
    fault_changes_seen_[i] = vehicles_[i].faultChanges();
  }
  faults_pending_ = true;
  emit(steps_, nullptr);
  publishClock();
}

void Engine::apply(EngineInput& input, std::uint64_t step)
{
  if (input.kind == EngineInput::Kind::kCall)
  {
    if (input.call)
      input.call(*this);
    return;
  }
  Vehicle& v = vehicles_[input.vehicle];
  if (input.advances_period && v.paused())
  {
    // Lockstep: a period's command of a paused vehicle is for a period of its own that
    // has not come yet; the pacer queues it again when the vehicle runs again.
    held_commands_.push_back(Queue::Entry { step, std::move(input) });
    return;
  }
  const NamedLog& log = logs_[input.vehicle];
  const bool was_timed_out = v.timedOut();
  const InputResult result = v.setCommand(input.command);
  const Eigen::Vector4d& c = input.command;
  // The reason without its "rejected: " / "clamped: " (the message says it).
  const auto detail = [&result]
  {
    const std::string::size_type colon = result.reason.find(": ");
    return colon == std::string::npos ? result.reason : result.reason.substr(colon + 2);
  };
  if (result.status == InputStatus::kRejected)
  {
    if (log.allow(NamedLog::kRejectedCommand, 1.0))
      log.warn("rejected a rotor command: %s (%llu rejected so far)", detail().c_str(),
               static_cast<unsigned long long>(v.counters().rejected_commands));
    return;
  }
  if (result.status == InputStatus::kClamped && log.allow(NamedLog::kClampedCommand, 1.0))
    log.warn("clamped a rotor command [%g, %g, %g, %g]: %s (%llu clamped so far)", c[0], c[1], c[2], c[3],
             detail().c_str(), static_cast<unsigned long long>(v.counters().clamped_commands));
  if (was_timed_out)
    log.info("rotor commands resumed");
}

void Engine::report(std::size_t i, const StepEvents& events)
{
  const Vehicle& v = vehicles_[i];
  const NamedLog& log = logs_[i];
  if (events.command_timeout)
    log.warn("no valid rotor command for %g s (command_timeout): rotor command set to zero",
             v.config().command_timeout);
  if (events.numerical_failure && v.counters().numerical_failures == 1)
    log.error("a physics step gave a non-finite state; keeping the last finite state");
  if (events.singular_step && log.allow(NamedLog::kSingularStep, 5.0))
    log.error(
        "pitch at or moving fast near +-90 deg (within %.2f deg, or an Euler angle moving by more than a tenth of "
        "cos(theta) in one step): the Euler-Lagrange model cannot represent this attitude; these steps use "
        "Newton-Euler (%llu so far)",
        90.0 - std::acos(Simulator::kEulerLagrangeMinCosPitch) * 180.0 / M_PI,
        static_cast<unsigned long long>(v.counters().singular_steps));
  if (events.bound_excursion)
    log.error("the state left the plausibility bounds: %s", v.boundExcursion().c_str());
}

void Engine::faultsChanged(std::size_t i, double time)
{
  const Vehicle& v = vehicles_[i];
  const NamedLog& log = logs_[i];
  const std::vector<ActiveFault>& now = v.activeFaults();
  std::vector<ActiveFault>& before = faults_seen_[i];
  const auto same = [](const ActiveFault& a, const ActiveFault& b)
  { return a.fault.target == b.fault.target && a.fault.type == b.fault.type && a.since_step == b.since_step; };
  const auto in = [&same](const std::vector<ActiveFault>& set, const ActiveFault& a)
  { return std::any_of(set.begin(), set.end(), [&](const ActiveFault& b) { return same(a, b); }); };
  // Ended by its duration: its last step is behind.
  const auto expired = [&v](const ActiveFault& a) { return a.until_step != 0 && a.until_step <= v.stepCount(); };
  if (now.empty() && !before.empty() && std::none_of(before.begin(), before.end(), expired))
    log.info("faults cleared at t = %g s (%zu ended)", time, before.size());
  else
  {
    for (const ActiveFault& a : before)
      if (!in(now, a))
        log.info("fault ended: %s at t = %g s", describe(a.fault).c_str(), time);
    for (const ActiveFault& a : now)
      if (!in(before, a))
        log.warn("fault started: %s at t = %g s", describe(a.fault).c_str(), a.since);
  }
  before = now;
  fault_changes_seen_[i] = v.faultChanges();
  VehicleOutput& out = output_.vehicles[i];
  out.faults_changed = true;
  out.faults = now;
  faults_pending_ = true;
}

void Engine::checkFaultChanges()
{
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
    if (vehicles_[i].faultChanges() != fault_changes_seen_[i])
      faultsChanged(i, vehicles_[i].time());
}

void Engine::stepAll()
{
  if (hook_)
    hook_->beforeStep(vehicles_);
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
  {
    const StepEvents events = vehicles_[i].step();
    if (events.any())
    {
      report(i, events);
      // A scheduled fault started or a duration ended at the start of this step.
      if (events.faults_changed)
        faultsChanged(i, vehicles_[i].time() - time_step_);
    }
  }
  if (hook_)
    hook_->afterStep(vehicles_);
  ++steps_;
}

void Engine::emit(std::uint64_t step, const std::chrono::steady_clock::time_point* deadline)
{
  bool any = faults_pending_;
  for (std::size_t g = 0; g < schedules_.size(); ++g)
  {
    group_due_[g] = schedules_[g].due(step);
    any = any || group_due_[g].any();
  }
  if (!any)
    return;
  const bool clock = options_.clock && group_due_[0].clock && takeClock(step);
  output_.step = step;
  output_.time = time();
  output_.stamp = stampAt(origin_, output_.time);
  output_.origin = origin_;
  output_.clock = clock;
  output_.has_deadline = deadline != nullptr;
  if (deadline)
    output_.deadline = *deadline;
  any = clock;
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
  {
    VehicleOutput& out = output_.vehicles[i];
    out.due = group_due_[group_of_vehicle_[i]];
    out.due.clock = false;
    if (vehicles_[i].paused())
      out.due = DueOutputs();  // held: nothing of its own, no sample drawn
    if (out.faults_changed)
      any = true;
    if (out.due.any())
    {
      // The sensor models advance one sample per output, in step order, so a seed
      // gives the same samples in every front end.
      vehicles_[i].sample(out.due, &out.sample);
      out.imu_model = out.sample.noisy ? &vehicles_[i].imuModel() : &truth_imu_;
      out.odometry_model = out.sample.noisy ? &vehicles_[i].odometryModel() : &truth_odometry_;
      any = true;
    }
  }
  if (any)
    for (OutputSink* sink : sinks_)
      sink->write(output_);
  if (faults_pending_)
    faultsSent();
}

void Engine::faultsSent()
{
  for (VehicleOutput& out : output_.vehicles)
  {
    out.faults_changed = out.faults_initial = false;
    out.faults.clear();  // the set goes out once; copies of later outputs stay cheap
  }
  faults_pending_ = false;
}

void Engine::emitFaultsWhilePaused()
{
  if (!paused_ || !faults_pending_)
    return;
  output_.step = steps_ + 1;
  output_.time = vehicles_.front().timeAfter(1);
  output_.stamp = stampAt(origin_, output_.time);
  output_.origin = origin_;
  output_.clock = false;
  output_.has_deadline = false;
  for (VehicleOutput& out : output_.vehicles)
    out.due = DueOutputs();  // the faults only: no sample is drawn, nothing else goes out
  for (OutputSink* sink : sinks_)
    sink->write(output_);
  faultsSent();
}

bool Engine::takeClock(std::uint64_t step)
{
  if (step < clock_from_ || (clock_published_ && last_clock_step_ == step))
    return false;
  if (clock_line_ && !clock_throttle_.due(true, clock_line_->deadline(step)))
  {
    // The schedule was re-anchored since the last /clock (a new factor): where it is due
    // now.
    queue_.locked([&] { clock_from_ = clock_line_->firstStepAtOrAfter(clock_throttle_.nextTime(), step); });
    return false;
  }
  clockPublished(step);
  return true;
}

void Engine::clockPublished(std::uint64_t step)
{
  clock_published_ = true;
  last_clock_step_ = step;
  if (!clock_line_)
    return;
  clock_throttle_.published(clock_line_->deadline(step));
  queue_.locked([&] { clock_from_ = clock_line_->firstStepAtOrAfter(clock_throttle_.nextTime(), step); });
}

void Engine::throttleClock(double wall_rate, const WallClockSchedule* schedule)
{
  if (wall_rate != clock_throttle_.wallRate())
    clock_throttle_ = ClockThrottle(wall_rate);
  clock_line_ = clock_throttle_.bounded() ? schedule : nullptr;
  if (clock_line_ && clock_published_ && last_clock_step_ == steps_)
  {
    clockPublished(steps_);
    return;
  }
  queue_.locked(
      [&] { clock_from_ = clock_line_ ? clock_line_->firstStepAtOrAfter(clock_throttle_.nextTime(), steps_) : 0; });
}

void Engine::clockPerPeriod()
{
  clock_line_ = nullptr;
  queue_.locked([&] { clock_from_ = std::numeric_limits<std::uint64_t>::max(); });
}

void Engine::publishClock()
{
  if (!options_.clock || (clock_published_ && last_clock_step_ == steps_))
    return;
  clockPublished(steps_);
  StepOutput clock;
  clock.step = steps_;
  clock.time = time();
  clock.stamp = stampAt(origin_, clock.time);
  clock.clock = true;
  for (OutputSink* sink : sinks_)
    sink->write(clock);
}

void Engine::advance(std::uint64_t target, const std::chrono::steady_clock::time_point* deadline)
{
  queue_.commit(target, &incoming_);
  for (Queue::Entry& e : incoming_)
    pending_.push_back(std::move(e));
  incoming_.clear();
  // Only the steps with an output due are looked at (most are not: at the default
  // rates four in five).
  std::uint64_t next_output = nextOutputStep(steps_);
  while (true)
  {
    if (!pending_.empty() && pending_.front().step <= steps_)
    {
      applyPending();
      next_output = nextOutputStep(steps_);  // an input may have switched the markers
    }
    if (paused_ || steps_ >= target)
      break;
    stepAll();
    if (steps_ == next_output || faults_pending_)
    {
      emit(steps_, steps_ == target ? deadline : nullptr);
      next_output = nextOutputStep(steps_);
    }
  }
  if (paused_ && steps_ < target)
  {
    // Paused inside the batch: what came later takes effect when it resumes.
    queue_.rewind(steps_);
    for (Queue::Entry& e : pending_)
      e.step = steps_;
  }
}

void Engine::applyDue()
{
  queue_.take(steps_, &incoming_);
  for (Queue::Entry& e : incoming_)
    pending_.push_back(std::move(e));
  incoming_.clear();
  applyPending();
}

void Engine::applyPending()
{
  bool calls = false;
  while (!pending_.empty() && pending_.front().step <= steps_)
  {
    Queue::Entry entry = std::move(pending_.front());
    pending_.pop_front();
    calls = calls || entry.input.kind == EngineInput::Kind::kCall;
    apply(entry.input, entry.step);
  }
  if (calls)
  {
    checkFaultChanges();      // a call may have injected or cleared a fault (a command cannot)
    emitFaultsWhilePaused();  // and while paused the change is seen at once
  }
}

void Engine::setPausedOnPhysicsThread(bool paused)
{
  if (paused_ == paused)
    return;
  paused_ = paused;
  if (pacer_)
    pacer_->onPause(*this, paused);
  logs_.front().info("%s", paused ? "paused" : "running");
}

void Engine::setVehiclePausedOnPhysicsThread(std::size_t vehicle, bool paused)
{
  Vehicle& v = vehicles_.at(vehicle);
  if (v.paused() == paused)
    return;
  v.setPaused(paused);
  if (pacer_)
    pacer_->onVehiclePause(*this, vehicle, paused);
  logs_[vehicle].info("%s at simulated time %.6f s (its own %.6f s)", paused ? "paused" : "running", v.time(),
                      v.ownTime());
}

std::vector<Engine::Queue::Entry> Engine::takeHeldCommands(std::size_t vehicle)
{
  std::vector<Queue::Entry> taken;
  auto keep = std::stable_partition(held_commands_.begin(), held_commands_.end(),
                                    [vehicle](const Queue::Entry& e) { return e.input.vehicle != vehicle; });
  std::move(keep, held_commands_.end(), std::back_inserter(taken));
  held_commands_.erase(keep, held_commands_.end());
  return taken;
}

void Engine::setMarkersEnabledOnPhysicsThread(bool on)
{
  if (markers_ == on)
    return;
  markers_ = on;
  // Under the queue's lock: pacers read the schedules when they stamp inputs.
  queue_.locked([this] { rebuildSchedules(); });
}

void Engine::finishSinks()
{
  for (OutputSink* sink : sinks_)
    sink->finish();
}

void Engine::setPaused(bool paused, double timeout)
{
  call<bool>(
      [paused](Engine& engine)
      {
        engine.setPausedOnPhysicsThread(paused);
        return true;
      },
      timeout);
}

void Engine::setVehiclePaused(std::size_t vehicle, bool paused, double timeout)
{
  call<bool>(
      [vehicle, paused](Engine& engine)
      {
        engine.setVehiclePausedOnPhysicsThread(vehicle, paused);
        return true;
      },
      timeout, vehicle);
}

InputResult Engine::setRealTimeFactor(double factor)
{
  return call<InputResult>(
      [factor](Engine& engine)
      {
        if (!engine.pacer_)
          return InputResult { InputStatus::kRejected, "rejected: the engine is not paced" };
        return engine.pacer_->setRealTimeFactor(engine, factor);
      });
}

InputResult Engine::setWind(const Eigen::Vector3d& wind)
{
  return call<InputResult>(
      [wind](Engine& engine)
      {
        InputResult first;
        for (Vehicle& v : engine.vehicles_)
        {
          InputResult r = v.setWind(wind);
          if (!r.applied() && first.applied())
            first = std::move(r);
        }
        return first;
      });
}

void Engine::setMarkersEnabled(bool on)
{
  call<bool>(
      [on](Engine& engine)
      {
        engine.setMarkersEnabledOnPhysicsThread(on);
        return true;
      });
}

void Engine::setNoiseEnabled(bool on)
{
  call<bool>(
      [on](Engine& engine)
      {
        for (Vehicle& v : engine.vehicles_)
          v.setNoiseEnabled(on);
        engine.logs_.front().info("sensor noise %s", on ? "on" : "off");
        return true;
      });
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
