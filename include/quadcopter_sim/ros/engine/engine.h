// The simulation engine of every front end: it owns the Vehicles (one for the node,
// N for the swarm), the input queue and the output sinks, and steps the physics on
// one thread. A pacer (pacer.h) decides when that thread steps: the wall clock, an
// external /clock, lockstep; the offline tool steps it itself. After every step
// with an output due, the engine samples the vehicles and hands the outputs to each
// sink (ROS publishers, a bag). Callbacks never touch a Vehicle: they queue inputs,
// stamped with the step they take effect at, and only the physics thread applies
// them. So "offline equals lockstep" and "a vehicle in a swarm equals a single node"
// hold by construction.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <ros/time.h>
#include <Eigen/Core>

#include "quadcopter_sim/output_schedule.h"
#include "quadcopter_sim/ros/engine/input_queue.h"
#include "quadcopter_sim/ros/interface/named_log.h"
#include "quadcopter_sim/ros/sinks/output_sink.h"
#include "quadcopter_sim/ros/config/simulator_config.h"
#include "quadcopter_sim/vehicle.h"
#include "quadcopter_sim/wall_clock_schedule.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
class Engine;
class Pacer;

/// An input of the engine's queue: a rotor command (the hot path, no allocation), or
/// a call run on the physics thread (set_state, reset, pause, a setter, a
/// diagnostics snapshot).
struct EngineInput
{
  enum class Kind
  {
    kCommand,
    kCall
  };
  Kind kind = Kind::kCall;
  std::size_t vehicle = 0;
  Eigen::Vector4d command = Eigen::Vector4d::Zero();
  /// Lockstep: a command that the vehicle will take, so it advances a period.
  bool advances_period = false;
  std::function<void(Engine&)> call;
};

/// Thrown by Engine::call() when the physics thread did not answer in time (it is
/// stopped, or blocked).
class EngineTimeout : public std::runtime_error
{
 public:
  using std::runtime_error::runtime_error;
};

/// What a front end adds around each physics step of every vehicle: the swarm's
/// in-process controllers (before) and vehicle-vehicle contacts (after). Called on the
/// physics thread only, with the engine's vehicles in their order.
class StepHook
{
 public:
  virtual ~StepHook() = default;
  virtual void beforeStep(std::vector<Vehicle>& vehicles) = 0;
  virtual void afterStep(std::vector<Vehicle>& vehicles) = 0;
};

struct EngineOptions
{
  /// /clock: the engine is the time source and hands /clock to the sinks at
  /// clock_rate [Hz of simulated time], and always at the start and, in lockstep,
  /// after every period. Thinned by clock_wall_rate > 0: faster than real time at most
  /// that many per wall second (throttleClock()), in lockstep only after every period
  /// (clockPerPeriod()).
  bool clock = false;
  double clock_rate = 1000.0;
  /// Airframe markers at markers_rate [Hz]; switchable at run time (setMarkersEnabled).
  bool markers = false;
  double markers_rate = 20.0;
  /// Start paused (the initial state is still handed out).
  bool start_paused = false;
};

class Engine
{
 public:
  using Queue = InputQueue<EngineInput>;

  /// `vehicles` and `descriptions` in the same order; every vehicle with the same time
  /// step. Throws std::invalid_argument otherwise.
  Engine(std::vector<Vehicle> vehicles, std::vector<VehicleDescription> descriptions, const EngineOptions& options);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  /// Adds a destination of the outputs (before start() or begin()); not owned.
  void addSink(OutputSink* sink) { sinks_.push_back(sink); }
  /// Sets what runs around each step (before start() or begin()); not owned.
  void setStepHook(StepHook* hook) { hook_ = hook; }

  // --- the physics thread ---------------------------------------------------------
  /// Starts the physics thread running `pacer` (not owned; it must outlive stop()).
  void start(Pacer* pacer);
  /// Stops the physics thread (also done by the destructor). Sinks are not finished.
  void stop();
  bool running() const { return running_; }

  // --- any thread: inputs ---------------------------------------------------------
  /// A rotor command for `vehicle`, from the step the pacer stamps on it.
  void submitCommand(std::size_t vehicle, const Eigen::Vector4d& command);
  /// Runs `fn` on the physics thread at the step the pacer stamps; no answer. With
  /// `wake`, the physics thread is woken for it.
  void post(std::function<void(Engine&)> fn, bool wake, std::size_t vehicle = 0);
  /// Runs `fn` on the physics thread and returns its result; waits at most `timeout`
  /// seconds of wall time (throws EngineTimeout). For services: the physics thread is
  /// woken, so the answer comes at once in every mode (within one wake-up of the
  /// wall-clock pacer: the input takes effect at the step due now).
  template <class R>
  R call(std::function<R(Engine&)> fn, double timeout = 5.0, std::size_t vehicle = 0)
  {
    auto promise = std::make_shared<std::promise<R>>();
    std::future<R> answer = promise->get_future();
    post([fn = std::move(fn), promise](Engine& engine) { promise->set_value(fn(engine)); }, true, vehicle);
    if (answer.wait_for(std::chrono::duration<double>(timeout)) != std::future_status::ready)
      throw EngineTimeout("the simulation did not answer within " + std::to_string(timeout) + " s");
    return answer.get();
  }

  // --- the physics thread (pacers, the offline tool) -------------------------------
  /// Stamps are origin + simulated time.
  void setOrigin(const ros::Time& origin) { origin_ = origin; }
  const ros::Time& origin() const { return origin_; }
  /// The outputs of the current step (at the start: every output of step 0) and
  /// /clock.
  void begin();
  /// Integrates up to step `target` (stops earlier at a pause), applying each queued
  /// input at its step and handing the outputs of each step to the sinks. When
  /// `deadline` is given, the outputs of `target` are timed against it.
  void advance(std::uint64_t target, const std::chrono::steady_clock::time_point* deadline = nullptr);
  /// Applies the queued inputs of the steps done (while paused, idle, between wake-ups).
  void applyDue();
  /// Hands /clock at the current step to the sinks, unless already done for this step.
  void publishClock();
  /// /clock at a bounded rate of wall time (the wall-clock pacer, faster than real
  /// time): at a step the schedule has it due only when ClockThrottle(`wall_rate`)
  /// says so, with the step's deadline on `schedule` as its wall time (not owned: the
  /// pacer's, which stamps inputs under the queue's lock, as this reads it then). A
  /// /clock handed out at the current step counts as the last one. `wall_rate` 0 or
  /// no schedule: /clock at every step the schedule has it due. Physics thread, not
  /// under the queue's lock; throws std::invalid_argument for a bad rate.
  void throttleClock(double wall_rate, const WallClockSchedule* schedule);
  /// True while throttleClock() bounds /clock.
  bool clockThrottled() const { return clock_line_ != nullptr; }
  /// Lockstep: /clock only from publishClock(), at the start and at the end of each
  /// period, not at the steps inside it. Physics thread, not under the queue's lock.
  void clockPerPeriod();
  /// Physics steps done (the same for every vehicle).
  std::uint64_t steps() const { return steps_; }
  double time() const;
  double timeStep() const { return time_step_; }
  /// The first step after `step` with an output (or /clock) due.
  std::uint64_t nextOutputStep(std::uint64_t step) const;
  /// True when some output (or /clock) is due at `step`.
  bool anyDue(std::uint64_t step) const;
  bool paused() const { return paused_; }
  /// Pauses or resumes (physics thread; the services go through setPaused()).
  void setPausedOnPhysicsThread(bool paused);
  /// Pauses or resumes one vehicle (physics thread; the services go through
  /// setVehiclePaused()). The others and the clock run on; the paused vehicle is held
  /// (Vehicle::setPaused()) and publishes nothing. Its inputs are taken as always; in
  /// lockstep its period commands wait (takeHeldCommands()) and the pacer hands them out
  /// when it runs again (Pacer::onVehiclePause()).
  void setVehiclePausedOnPhysicsThread(std::size_t vehicle, bool paused);
  /// Lockstep: takes vehicle `vehicle`'s period commands that came due while it was
  /// paused (in their order, with their steps).
  std::vector<Queue::Entry> takeHeldCommands(std::size_t vehicle);
  Queue& queue() { return queue_; }
  Pacer* pacer() const { return pacer_; }
  /// Wires a pacer for stamping without a thread (tests, the offline tool's).
  void setPacer(Pacer* pacer) { pacer_ = pacer; }
  /// Finishes every sink (the bag's last chunk), rethrowing a sink's error.
  void finishSinks();

  std::size_t size() const { return vehicles_.size(); }
  Vehicle& vehicle(std::size_t i) { return vehicles_[i]; }
  const Vehicle& vehicle(std::size_t i) const { return vehicles_[i]; }
  const VehicleDescription& description(std::size_t i) const { return descriptions_[i]; }
  const NamedLog& log(std::size_t i) const { return logs_[i]; }
  bool markersEnabled() const { return markers_; }
  /// Physics thread: markers on or off from the next output step.
  void setMarkersEnabledOnPhysicsThread(bool on);

  // --- any thread: the runtime setters (dynamic_reconfigure) -------------------------
  /// Pause or resume at the step due now; returns once it took effect (throws
  /// EngineTimeout after `timeout` seconds of wall time without an answer).
  void setPaused(bool paused, double timeout = 5.0);
  /// Pause or resume one vehicle at the step due now; returns once it took effect.
  void setVehiclePaused(std::size_t vehicle, bool paused, double timeout = 5.0);
  /// A new real-time factor (wall-clock pacing only; 0 = the lossless factor). The
  /// answer says why when refused.
  InputResult setRealTimeFactor(double factor);
  /// Wind for every vehicle [m/s, world frame]; the first refusal's reason.
  InputResult setWind(const Eigen::Vector3d& wind);
  /// Markers on or off.
  void setMarkersEnabled(bool on);
  /// Sensor noise on or off for every vehicle (off: the IMU and odometry_sensor
  /// outputs are the truth, with zero covariances).
  void setNoiseEnabled(bool on);

  /// Counters of the engine (diagnostics).
  struct Counters
  {
    std::uint64_t schedule_resets = 0;  ///< the pacer fell behind and re-anchored
    std::uint64_t clock_jumps = 0;      ///< an external /clock went backwards
    std::uint64_t lockstep_periods = 0;
  };
  /// Physics thread (the pacers count into it).
  Counters& counters() { return counters_; }

 private:
  void apply(EngineInput& input, std::uint64_t step);
  /// Applies the pending inputs of the steps done (up to steps_), in order; after a call
  /// (a service), the faults it may have changed (emitted at once while paused).
  void applyPending();
  void stepAll();
  void emit(std::uint64_t step, const std::chrono::steady_clock::time_point* deadline);
  /// While paused: the faults that changed (an injection or clear by a service) go out
  /// at once, alone, stamped as the next step's outputs will be (the first state they
  /// act on, as when running); nothing else is sampled or published.
  void emitFaultsWhilePaused();
  /// After the faults that changed went out: they are not sent again.
  void faultsSent();
  /// Whether /clock goes out with the outputs of `step`, which the schedule has it due
  /// at; records it when it does.
  bool takeClock(std::uint64_t step);
  void clockPublished(std::uint64_t step);
  void rebuildSchedules();
  void report(std::size_t vehicle, const StepEvents& events);
  /// Vehicle `vehicle`'s faults changed (faultChanges() moved) at simulated time `time`:
  /// one log line per fault that started or ended ("faults cleared" when a clear or a
  /// reset ended them), and the new set handed out with the next outputs.
  void faultsChanged(std::size_t vehicle, double time);
  /// After inputs were applied: faultsChanged() for each vehicle whose faults they changed.
  void checkFaultChanges();

  std::vector<Vehicle> vehicles_;
  std::vector<VehicleDescription> descriptions_;
  std::vector<NamedLog> logs_;
  EngineOptions options_;
  double time_step_ = 0.0;
  std::vector<OutputSink*> sinks_;
  StepHook* hook_ = nullptr;
  Queue queue_;
  std::deque<Queue::Entry> pending_;  ///< taken from the queue, not yet applied (physics thread)
  std::vector<Queue::Entry> incoming_;
  /// Lockstep: period commands of paused vehicles, not applied (physics thread).
  std::vector<Queue::Entry> held_commands_;
  Pacer* pacer_ = nullptr;

  // Physics thread only.
  std::uint64_t steps_ = 0;
  ros::Time origin_;
  bool paused_ = false;
  bool markers_ = false;
  bool clock_published_ = false;
  std::uint64_t last_clock_step_ = 0;
  /// throttleClock(): the rule, and the schedule whose deadlines are the steps' wall times.
  ClockThrottle clock_throttle_;
  const WallClockSchedule* clock_line_ = nullptr;
  /// The first step at which /clock may be due (the throttle's next time on the
  /// schedule; never in lockstep); under the queue's lock, as the stamps read it.
  std::uint64_t clock_from_ = 0;
  /// Vehicles with equal output rates share one schedule: the outputs due are found
  /// once per group and step, not once per vehicle.
  std::vector<OutputSchedule> schedules_;
  std::vector<std::size_t> first_of_group_;  ///< the first vehicle of each group
  std::vector<std::size_t> group_of_vehicle_;
  std::vector<DueOutputs> group_due_;
  StepOutput output_;
  /// Per vehicle: its faultChanges() when last looked at, and the set then (for the log).
  std::vector<std::uint64_t> fault_changes_seen_;
  std::vector<std::vector<ActiveFault>> faults_seen_;
  /// Some vehicle's faults changed and go out with the next step's outputs.
  bool faults_pending_ = false;
  Counters counters_;
  /// The covariances (zero) of samples taken with the noise switched off.
  ImuModel truth_imu_ { ImuNoiseParameters(), 1.0, 0 };
  OdometryNoiseModel truth_odometry_ { OdometryNoiseParameters(), 0 };

  std::atomic<bool> running_ { false };
  std::thread thread_;
};

/// The configuration of the engine's vehicle from the node's (time step, rates, the
/// initial state, noise, limits, ...). `lockstep` turns the command watchdog off (in
/// lockstep and offline the commands are the schedule).
VehicleConfig vehicleConfig(const SimulatorConfig& config, bool lockstep);

}  // namespace ros_adapter
}  // namespace quadcopter_sim
