// One simulated vehicle with everything that belongs to it and not to a front end:
// the Simulator (Luukkonen's model), the IMU and odometry noise models, the sensor suite
// (GNSS, barometer, magnetometer, rangefinder, with mounts and delays), wind and the
// timed external wrench, the command watchdog, plausibility bounds and the counters.
// Every input is answered with accepted / clamped / rejected and a reason.
//
// ROS-free (Eigen and the standard library). Time is simulated time in seconds; the
// vehicle never reads a clock. The node (every time mode), the offline tool and the
// swarm step Vehicles, so the rules of the simulation live here once.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quadcopter_sim/faults.h"
#include "quadcopter_sim/imu_model.h"
#include "quadcopter_sim/input_result.h"
#include "quadcopter_sim/output_schedule.h"
#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/random.h"
#include "quadcopter_sim/sensor_suite.h"
#include "quadcopter_sim/simulator.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
/// Plausibility bounds. An input beyond them is rejected (with the bound in the
/// reason); a state that leaves them in flight is reported once per excursion
/// (Vehicle::boundExcursion()). Generous: they catch hostile or broken input (a wind
/// of 1e300 m/s), not aggressive flight. Keys limits/<field> (validate()).
struct VehicleLimits
{
  /// Largest |position| [m]. 100 km: far beyond any flight the model is meant for,
  /// and where a double still resolves 1.5e-11 m.
  double max_position = 1e5;
  /// Largest |velocity| [m/s]. Table 1's vehicle reaches at most ~66 m/s (upside
  /// down at full thrust, with gravity, against drag) and falls at 18 m/s; 1 km/s
  /// (Mach 3) leaves room for any vehicle and for external forces.
  double max_velocity = 1e3;
  /// Largest |nu| [rad/s]. The model has no rotational damping, so sustained full
  /// differential thrust can spin Table 1's vehicle up to this in ~7 s (138 rad/s^2
  /// in roll); at 1 kHz a body at 1000 rad/s turns 1 rad per step, about where RK4
  /// stops representing the rotation well. Real propellers break long before.
  double max_body_rate = 1e3;
  /// Largest |wind| [m/s]: above the strongest gust ever measured (113 m/s).
  double max_wind = 200.0;
  /// Largest |external force| [N]: ~2000 times Table 1's weight.
  double max_external_force = 1e4;
  /// Largest |external torque| [N m]: ~1500 times Table 1's largest rotor torque.
  double max_external_torque = 1e3;

  /// Every problem (a bound that is not finite and positive), each naming its key,
  /// e.g. "limits/max_wind".
  std::vector<ParameterProblem> validate() const;

  /// The one rule for a wind [m/s]: at start (VehicleConfig::validate(), and the
  /// parameter check of the key wind), at run time (Vehicle::setWind()) and from
  /// dynamic_reconfigure. Empty when `wind` is finite and |wind| <= max_wind, otherwise
  /// the reason: "must be finite [m/s] (got [..])" or "|wind| = 300 m/s exceeds
  /// limits/max_wind = 200 m/s". |wind| is stableNorm(), so 1e300 on an axis reads
  /// 1e+300, not the infinity that squaring it gives. A max_wind that is not finite
  /// bounds nothing (validate() names it).
  std::string windProblem(const Eigen::Vector3d& wind) const;
};

/// The reason of an input beyond a limit: "|what| = 1e+300 unit exceeds limits/key =
/// 200 unit" when `magnitude` > `bound`, empty when within. `magnitude` from
/// stableNorm(), so a hostile 1e300 on an axis is reported as 1e+300, not as the
/// infinity that squaring it gives. The Vehicle's and the FlightController's bounds.
std::string beyondLimit(const char* what, double magnitude, const char* key, double bound, const char* unit);

/// Frame of an external wrench (and of wind, which is world-frame only).
enum class WrenchFrame
{
  kWorld,  ///< force and torque in the world frame
  kBody    ///< force and torque in the body frame, turning with the vehicle
};

/// Everything a Vehicle needs. Units in brackets; defaults are config/default.yaml's.
struct VehicleConfig
{
  Parameters params;
  /// time_step must equal 1 / outputs.physics_rate (the loader derives it so).
  SimulatorOptions options;
  /// Rates of the output streams; outputs.imu is the IMU model's sample rate, and the
  /// schedule of schedule() comes from here.
  OutputRates outputs;
  /// The state at start and after reset(); its rotor speeds are also the initial
  /// command [rad/s]. Must pass the checks of setState().
  State initial_state;
  /// Watchdog: with no accepted command for this long [s of simulated time], the
  /// command becomes zero (counted, StepEvents::command_timeout). 0 = never; lockstep
  /// and offline runs pass 0 (their commands are the schedule).
  double command_timeout = 0.0;
  /// Seeds every noise model: the IMU's, the odometry sensor's and the suite's (each
  /// mixes in a constant of its own).
  std::uint64_t seed = 0;
  /// Sensor noise at start (Vehicle::setNoiseEnabled()); false: every sample is the truth.
  bool noise_enabled = true;
  ImuNoiseParameters imu_noise;
  OdometryNoiseParameters odometry_noise;
  /// The barometer, GNSS, magnetometer and rangefinder (their switches, rates and delays
  /// are in outputs).
  SensorSuiteConfig sensors;
  /// World-frame air velocity at start and after reset() [m/s].
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();
  /// How long an external wrench acts [s]; 0 = until the next one.
  double wrench_duration = 0.0;
  VehicleLimits limits;
  /// Frame names that the frame ids of wind and wrench inputs are checked against (an
  /// empty frame id means the world frame).
  std::string world_frame = "world";
  std::string base_frame = "base_link";
  /// The fault schedule (key `faults`, docs/faults.md): each entry acts from the
  /// physics step of its `at` for its duration; any order (the Vehicle sorts them).
  std::vector<ScheduledFault> faults;

  /// Every problem of the parameters, options, rates, noise, limits, command_timeout,
  /// wrench_duration, wind, initial state and fault schedule, each naming its ROS key
  /// (the initial state as "initial_state", a schedule entry as "faults[2]"); empty
  /// when a Vehicle can be built from it.
  std::vector<ParameterProblem> validate() const;
};

/// What a fault of this vehicle is checked against (faultProblem()): its
/// max_rotor_speed, time step and the publication rates of its sensor streams (0 for a
/// stream that is off).
FaultLimits faultLimits(const VehicleConfig& config);

// InputStatus and InputResult are in input_result.h. A Vehicle's reasons start with
// "rejected: " or "clamped: ", so they can be shown to the sender as they are (the
// set_state service's message).

/// A set_state request, as quadcopter_sim/SetState carries it: the twist in the body
/// frame, the quaternion as sent (checked for unit norm, then normalised).
struct StateRequest
{
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               ///< world [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< body -> world
  Eigen::Vector3d body_velocity = Eigen::Vector3d::Zero();          ///< R^T d(xi)/dt [m/s]
  Eigen::Vector3d body_rates = Eigen::Vector3d::Zero();             ///< nu [rad/s]
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();           ///< also the new command [rad/s]
};

/// What happened in one step(), for the front end to log. All false in an ordinary step.
struct StepEvents
{
  bool command_timeout = false;    ///< the watchdog set the command to zero before this step
  bool numerical_failure = false;  ///< this step was not finite; the state before it was kept
  bool singular_step = false;      ///< Euler-Lagrange fell back to Newton-Euler in this step
  bool bound_excursion = false;    ///< the state left the bounds in this step (once per excursion)
  /// A scheduled fault started or an active one ended before this step (faultChanges()
  /// moved; an injection or clear moves it outside the steps).
  bool faults_changed = false;
  /// Always false: pads the events to one 8-byte word, which any() tests at once (and
  /// a step returns in one register).
  bool unused[3] = { false, false, false };
  bool any() const
  {
    std::uint64_t word;
    std::memcpy(&word, this, sizeof word);  // five flags and three false bytes
    return word != 0;
  }
};

static_assert(sizeof(StepEvents) == 8, "StepEvents::any() reads it as one word");

/// Counters since construction (reset() does not clear them).
struct VehicleCounters
{
  std::uint64_t steps = 0;
  std::uint64_t accepted_commands = 0;  ///< accepted as given
  std::uint64_t clamped_commands = 0;   ///< accepted, clamped to max_rotor_speed
  std::uint64_t rejected_commands = 0;
  std::uint64_t command_timeouts = 0;
  std::uint64_t rejected_disturbances = 0;  ///< wind and wrench inputs refused
  std::uint64_t rejected_state_requests = 0;
  std::uint64_t resets = 0;
  std::uint64_t numerical_failures = 0;  ///< Simulator::numericalFailures()
  std::uint64_t singular_steps = 0;      ///< Simulator::singularSteps()
  std::uint64_t bound_excursions = 0;    ///< times the state left the bounds in flight
  std::uint64_t held_steps = 0;          ///< steps held while paused (not in `steps`)
  std::uint64_t injected_faults = 0;     ///< faults that started (injected or scheduled)
  std::uint64_t rejected_faults = 0;     ///< injectFault() refused
  /// Sensor samples not published because of a fault (off, intermittent), per stream
  /// (sensorIndex(): imu, odometry_sensor, gnss, baro, mag, range).
  std::array<std::uint64_t, kSensorFaultTargetCount> fault_dropped_samples{};
};

/// The switches of a vehicle that each of its samples carries (VehicleSample's first
/// bytes): 4 bytes, which Vehicle::sample() copies in one move.
struct alignas(4) SampleFlags
{
  /// True when the samples carry the noise models' errors (their covariances apply);
  /// false when the noise is switched off (Vehicle::setNoiseEnabled()): the samples
  /// are the truth and their covariances zero.
  bool noisy = true;
  /// Bit i set: rotor i+1 has an active fault of any type (activeFaults()), for the
  /// markers, which draw that rotor in the fault colour.
  std::uint8_t faulty_rotors = 0;
  /// True while a sensor fault acts: VehicleSample::imu_step / imu_time and
  /// odometry_sensor_step / odometry_sensor_time are written (a delay fault's are older
  /// than step / time). False: they are not written (no cost without faults) and the
  /// samples are of step / time.
  bool sensor_stamps = false;
  /// Unused: makes the struct a whole 4-byte word without padding, which a copy moves
  /// at once (three bytes take two moves).
  std::uint8_t reserved = 0;
};
static_assert(sizeof(SampleFlags) == 4, "SampleFlags is copied as one 4-byte word");

/// The outputs of one step: the true state and the sensor samples that were due.
/// Filled in place by Vehicle::sample() (no allocation), converted to messages by
/// the front end (the covariances from imuModel() / odometryModel()).
struct VehicleSample : SampleFlags
{
  std::uint64_t step = 0;  ///< the step the outputs describe
  double time = 0.0;       ///< its simulated time [s]; every stamp is this time
  State state;             ///< the truth: odom, tf, rotor_speeds, markers
  bool has_imu = false;
  ImuSample imu;
  /// The step and simulated time the IMU sample measures: its message's stamp. `step`
  /// and `time` except under a delay fault, which publishes an earlier sample.
  /// Written only while sensor_stamps; use imuStep() / imuTime().
  std::uint64_t imu_step = 0;
  double imu_time = 0.0;
  bool has_odometry_sensor = false;
  OdometrySample odometry_sensor;
  /// The same for the odometry sensor's sample (odometrySensorStep() / odometrySensorTime()).
  std::uint64_t odometry_sensor_step = 0;
  double odometry_sensor_time = 0.0;
  /// The samples of the sensor suite published at this step (each with its own
  /// measurement time when delayed).
  SensorSamples sensors;

  /// The step and time the IMU sample measures (its message's stamp).
  std::uint64_t imuStep() const { return sensor_stamps ? imu_step : step; }
  double imuTime() const { return sensor_stamps ? imu_time : time; }
  /// The same for the odometry sensor's sample.
  std::uint64_t odometrySensorStep() const { return sensor_stamps ? odometry_sensor_step : step; }
  double odometrySensorTime() const { return sensor_stamps ? odometry_sensor_time : time; }
};

/// One vehicle. Movable, so std::vector<Vehicle> works; a copy clones the random
/// generators too (it goes on with the same samples as the original). step() and
/// sample() allocate nothing; an input allocates only for its reason text.
///
/// Order of one physics step:
///   1. watchdog: with command_timeout > 0, no accepted command for command_timeout
///      seconds -> command zero (once, until the next accepted command);
///   2. disturbance: the wrench ends when its duration is over; wind plus the wrench
///      at the current attitude (a body-frame wrench turns with the vehicle) go to
///      the simulator;
///   3. Simulator::step() (eqs. (9)-(11), or (13)-(20) corrected, with RK4);
///   4. bounds: the new state checked against limits.
/// Inputs between steps take effect at the next step.
///
/// Pause (setPaused()): a paused vehicle's step() holds it instead: nothing of the
/// above runs, the state stays bit for bit, and only the front end's clock counts on
/// (heldSteps()). Two clocks follow from it:
///   - the clock of the front end, time() and stepCount(): every step, held or not
///     (a swarm's vehicles all read the same time; stamps and the output schedule);
///   - the vehicle's own simulated time, ownTime() and ownStepCount(): the steps it
///     was integrated only. Everything measured in simulated time runs on it: the
///     watchdog, the wrench's duration, commandAge(), an in-process controller's
///     timeouts. So a pause of any length trips none of them, and after it the vehicle
///     goes on exactly as if the held steps had not been.
/// Inputs while paused are taken as always (a command, wind, a wrench, setState(),
/// reset()) and act once it runs again; it stays paused. sample() draws nothing while
/// paused (a front end publishes nothing of a paused vehicle).
class Vehicle
{
 public:
  /// Throws std::invalid_argument listing every problem of config.validate().
  explicit Vehicle(const VehicleConfig& config);

  Vehicle(Vehicle&&) = default;
  Vehicle& operator=(Vehicle&&) = default;
  Vehicle(const Vehicle&) = default;
  Vehicle& operator=(const Vehicle&) = default;

  // --- inputs -------------------------------------------------------------------
  /// Rotor speed command [rad/s], index 0..3 = rotor 1..4, held until the next.
  /// Rejected (previous command kept) when an entry is non-finite or negative; clamped
  /// when an entry exceeds max_rotor_speed. Accepted and clamped commands feed the
  /// watchdog.
  InputResult setCommand(const Eigen::Vector4d& rotor_speeds);
  /// The answer setCommand() would give, without applying or counting anything (the
  /// lockstep pacer queues only commands that will be taken). Reads only what the
  /// constructor set, so it may be called from any thread while another steps.
  InputResult checkCommand(const Eigen::Vector4d& rotor_speeds) const;

  /// World-frame air velocity [m/s], held until the next (reset() restores
  /// config.wind). `frame_id`: empty or world_frame; anything else is rejected.
  /// Rejected when non-finite or |wind| > limits.max_wind.
  InputResult setWind(const Eigen::Vector3d& wind, const std::string& frame_id = std::string());

  /// External force [N] and torque [N m] in `frame`, acting from the next step for
  /// wrench_duration seconds (0: until the next wrench), replacing any earlier one.
  /// Rejected when non-finite or beyond limits.max_external_force / _torque.
  InputResult applyWrench(const Eigen::Vector3d& force, const Eigen::Vector3d& torque, WrenchFrame frame);
  /// The same with the frame given by name: empty or world_frame = kWorld, base_frame
  /// = kBody; anything else is rejected.
  InputResult applyWrench(const Eigen::Vector3d& force, const Eigen::Vector3d& torque, const std::string& frame_id);

  /// Replaces the state (simulated time keeps running) and the command (the request's
  /// rotor speeds), and restarts the watchdog. Rejected when a value is non-finite, the
  /// quaternion is not of unit norm (|1 - |q|| > 1e-6), a rotor speed is outside [0,
  /// max_rotor_speed], the position is below the ground plane, or the position,
  /// velocity or body rates are beyond the limits.
  InputResult setState(const StateRequest& request);
  /// The answer setState() would give, without applying or counting anything.
  InputResult checkState(const StateRequest& request) const;

  /// Replaces the world-frame velocity only [m/s], e.g. a contact response of a swarm
  /// (an elastic push); position, attitude, rates, rotor speeds, the command and the
  /// watchdog are kept. Rejected (counted as a state request) when non-finite or
  /// beyond limits.max_velocity.
  InputResult setVelocity(const Eigen::Vector3d& velocity);

  /// Back to the initial state, command and wind, no wrench, no active fault (the
  /// schedule's entries still to come stay scheduled), the watchdog restarted,
  /// and the noise models re-seeded (the same samples as from the start). Simulated
  /// time and the step count keep running (a clock going back would make tf buffers
  /// downstream drop their data). Counters are kept. Always accepted.
  InputResult reset();

  /// Switches the sensor noise off or on (a run-time switch, e.g. dynamic_reconfigure).
  /// Off, sample() returns the truth and draws no random numbers (VehicleSample::noisy
  /// false); on again, the models go on from where they stopped (biases as they were),
  /// so a seed and the same switching give the same samples. reset() does not change
  /// the switch. At construction as config.noise_enabled.
  void setNoiseEnabled(bool enabled) { flags_.noisy = enabled; }
  bool noiseEnabled() const { return flags_.noisy; }

  /// Pauses (true) or resumes (false) this vehicle (see the class comment). Not paused
  /// at construction; reset() and setState() keep the switch.
  void setPaused(bool paused);
  bool paused() const { return paused_; }

  // --- faults (faults.h, docs/faults.md) -----------------------------------------
  /// Starts a fault at the next step (the step of stepCount(): a rotor fault is in the
  /// state one step later, a sensor fault in the samples after that step), for
  /// fault.duration (0: until cleared). Replaces an active fault of the same target and
  /// type (a rotor's off and stuck replace each other). Rejected (counted, nothing
  /// changed) when faultProblem() finds a problem; the reason starts with "rejected: ".
  InputResult injectFault(const Fault& fault);
  /// The answer injectFault() would give, without applying or counting anything. Reads
  /// only what the constructor set, so it may be called from any thread while another steps.
  InputResult checkFault(const Fault& fault) const;
  /// Ends every active fault (the scheduled ones still to come stay scheduled).
  void clearFaults();
  /// The faults acting now, in the order they started.
  const std::vector<ActiveFault>& activeFaults() const { return active_faults_; }
  /// Grows with every change of activeFaults() (a start, an end, a clear, a reset): a
  /// front end logs and republishes its faults when this moved.
  std::uint64_t faultChanges() const { return fault_changes_; }
  const FaultLimits& faultLimits() const { return fault_limits_; }

  // --- stepping and sampling ----------------------------------------------------
  /// One physics step (see the class comment); while paused, hold() instead (no events).
  StepEvents step()
  {
    if (paused_)
    {
      hold();
      return StepEvents();
    }
    return integrate();
  }
  /// One step of the front end's clock without the vehicle: time() and stepCount()
  /// advance, the state, the own time and everything measured in it do not.
  void hold() { ++held_steps_; }
  /// The outputs due at the current step: the state, an IMU sample when due.imu, a
  /// noisy odometry sample when due.odometry_sensor. While paused no sample is taken
  /// (has_imu and has_odometry_sensor false, no random number drawn). Call it exactly
  /// once for each step with outputs due, in step order: each sample advances its noise
  /// model, so the same seed gives the same samples in every front end (the node's
  /// historic order: the IMU first, then the odometry sensor). The other flags of `due` are ignored.
  /// With the noise switched off the samples are the truth.
  ///
  /// Sensor faults (faults.h, docs/noise.md "Sensor faults") act here, on the samples
  /// of whatever faults are active when it is called (a fault injected at stepCount()
  /// n acts on the samples from step n + 1; one ending at until_step still on the
  /// sample of until_step), after the models have drawn exactly as without them. Per
  /// stream, in this order: noise_scale, then bias on the value; stuck; garbage; delay;
  /// off, then intermittent. A sample not published (off, intermittent, a delay line
  /// still filling) has has_imu / has_odometry_sensor / Published::has false; those of
  /// off and intermittent are counted (VehicleCounters::fault_dropped_samples).
  void sample(const DueOutputs& due, VehicleSample* out);
  /// sample() with schedule().due(stepCount()).
  void sampleDue(VehicleSample* out) { sample(schedule_.due(stepCount()), out); }

  // --- state and status ---------------------------------------------------------
  const State& state() const { return simulator_.state(); }
  /// Simulated time of the front end's clock [s]: time_step x steps since construction,
  /// held steps included (the stamps of the outputs).
  double time() const { return simulator_.timeAfter(held_steps_); }
  /// time() `steps` steps later, computed as time() will be then (bit for bit).
  double timeAfter(std::uint64_t steps) const { return simulator_.timeAfter(held_steps_ + steps); }
  /// Steps since construction, held steps included (not reset by reset()); the output
  /// schedule's step.
  std::uint64_t stepCount() const { return simulator_.stepCount() + held_steps_; }
  /// The vehicle's own simulated time [s]: time_step x steps integrated (time() without
  /// the held steps, computed as an unpaused vehicle's time() is, so bit for bit the
  /// same). The watchdog, the wrench and an in-process controller run on it.
  double ownTime() const { return simulator_.time(); }
  /// Steps integrated since construction (stepCount() without the held steps).
  std::uint64_t ownStepCount() const { return simulator_.stepCount(); }
  /// Steps held while paused since construction.
  std::uint64_t heldSteps() const { return held_steps_; }
  /// The command in use (after clamping; zero after a timeout) [rad/s].
  const Eigen::Vector4d& command() const { return simulator_.command(); }
  const Eigen::Vector3d& wind() const { return wind_; }
  /// True while an external wrench acts (until its duration ends or the next reset()).
  bool wrenchActive() const { return wrench_.active; }
  /// True from a watchdog timeout to the next accepted command.
  bool timedOut() const { return timed_out_; }
  /// Own simulated time since the last accepted command (or start, reset, set_state) [s].
  double commandAge() const { return simulator_.time() - last_command_time_; }
  /// Accelerometer truth R^T (d^2 xi/dt^2 + g e_z) at the current state [m/s^2].
  Eigen::Vector3d specificForce() const { return simulator_.specificForce(); }

  /// Empty while the state has stayed within the limits; afterwards the reason of the
  /// first excursion ("... at t = 12.5 s: |velocity| = 1200 m/s exceeds
  /// limits/max_velocity = 1000 m/s"). Latched for the vehicle's life, as numerical
  /// failures are: /diagnostics stays ERROR.
  const std::string& boundExcursion() const { return bound_excursion_; }
  /// True while the state is beyond the limits (a new excursion is counted only after
  /// it has come back, e.g. by reset() or setState()).
  bool outOfBounds() const { return out_of_bounds_; }

  VehicleCounters counters() const;

  const VehicleConfig& config() const { return config_; }
  const OutputSchedule& schedule() const { return schedule_; }
  const Simulator& simulator() const { return simulator_; }
  /// For the IMU message's covariances.
  const ImuModel& imuModel() const { return imu_model_; }
  /// For the noisy odometry message's covariances.
  const OdometryNoiseModel& odometryModel() const { return odometry_model_; }
  /// The barometer, GNSS, magnetometer and rangefinder.
  const SensorSuite& sensors() const { return sensors_; }

 private:
  struct ExternalWrench
  {
    bool active = false;
    WrenchFrame frame = WrenchFrame::kWorld;
    Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< [N], in `frame`
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< [N m], in `frame`
    double until = 0.0;                                ///< simulated time it ends [s]; unused for wrench_duration 0
  };

  /// Ends the wrench when its time is over, and gives the simulator the disturbance of
  /// now (wind, the wrench at the current attitude) when it may have changed.
  void updateDisturbance();
  /// The reason text of a state beyond the limits, or empty.
  std::string checkBounds(const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                          const Eigen::Vector3d& body_rates) const;
  InputResult reject(std::string reason, std::uint64_t* counter);
  /// step() of a vehicle that is not paused.
  StepEvents integrate();
  /// Starts the schedule's entries due at this step and ends the faults whose duration
  /// is over; then next_fault_event_ is the step of the next such event.
  void updateFaults();
  /// Adds (or replaces) an active fault starting at the current step; no check.
  void startFault(const Fault& fault);
  /// After a change of active_faults_: the simulator's rotor faults, the sensor faults'
  /// state, the next fault event, the change count.
  void faultsChanged();
  /// The step of the next scheduled start or end of a duration (UINT64_MAX: none).
  std::uint64_t nextFaultEvent() const;
  /// After a command (or reset, setState(), construction): timeout_step_, the
  /// simulator step at which the watchdog fires (max: never); then updateNextEvent().
  void armCommandTimeout();
  /// next_event_ from next_fault_event_ and timeout_step_.
  void updateNextEvent();
  /// integrate()'s events at next_event_: the faults' (updateFaults()) and the
  /// watchdog's, into *events.
  void scheduledEvents(StepEvents* events);
  /// sample() while paused or while some fault acts.
  void sampleSpecial(const DueOutputs& due, VehicleSample* out);
  /// sample_special_ from the pause and the faults.
  void updateSampleSpecial();
  /// The samples due (the sensor models' draws), before sensor faults; kRotorFaults:
  /// simulator_.rotorFaultsActive().
  template <bool kRotorFaults>
  inline void takeSamples(const DueOutputs& due, VehicleSample* out);
  /// The sensor faults' state from active_faults_ (configureSensorFaults(), in the
  /// sampling part).
  void configureSensorFaults();

  /// One sensor stream's faults as sample() applies them, made by
  /// configureSensorFaults() from active_faults_. What a fault keeps between samples
  /// (the stuck copy, the delay line, the truth line) belongs to the fault that made
  /// it (its since_step) and is allocated when that fault starts; it is kept while the
  /// fault goes on through other faults' changes. `Sample` is what the stream publishes.
  template <class Sample>
  struct StreamFaults
  {
    struct Entry
    {
      std::uint64_t step = 0;
      double time = 0.0;
      Sample sample;
    };
    bool active = false;  ///< some fault acts on the stream
    bool off = false;
    bool stuck = false;
    bool bias = false;
    bool noise_scale = false;
    bool delay = false;
    bool intermittent = false;
    bool garbage = false;
    std::array<double, 6> bias_value{};  ///< the step, per axis as faults.h lists them
    double scale = 1.0;                  ///< noise_scale s
    double drop_probability = 0.0;       ///< intermittent p
    double garbage_value = 0.0;          ///< NaN, +Inf or -1e30
    /// since_step of the stuck and delay faults the state below belongs to.
    std::uint64_t stuck_since = 0, delay_since = 0;
    bool stuck_taken = false;  ///< stuck_sample holds the first sample of the fault
    Sample stuck_sample;
    /// Delay of D publications: the last D publications of the stream, oldest at
    /// delay_head (a ring of D entries, filled in the fault's first D publications).
    std::vector<Entry> delay_ring;
    std::size_t delay_head = 0, delay_count = 0;
    /// noise_scale of a suite stream: the noise-free reading at each measurement step
    /// since the fault started, until its (possibly delayed) publication.
    DelayLine<Sample> truth_line;
  };
  /// Makes one stream's StreamFaults from active_faults_; `truth_capacity` is the
  /// truth line's for a suite stream (0: none). True when some fault acts on it.
  template <class Sample>
  bool configureStream(StreamFaults<Sample>* f, FaultTarget target, std::size_t truth_capacity);
  /// stuck, garbage, delay, off and intermittent on a sample about to be published
  /// (`index` = sensorIndex()): false when it is not published; otherwise *value,
  /// *step and *time are what is published. `garbage(Sample*, double)` writes the
  /// garbage value into every measured field.
  template <class Sample, class Garbage>
  bool passStream(StreamFaults<Sample>* f, int index, Sample* value, std::uint64_t* step, double* time,
                  const Garbage& garbage);
  /// The sensor faults on the samples sample() has just taken (flags_.sensor_stamps).
  void applySensorFaults(const DueOutputs& due, VehicleSample* out);

  // What step() reads comes first, together, so that a swarm stepping many vehicles
  // touches a few cache lines of each (a Vehicle is ~6.5 kB with its sensor suite;
  // the noise models and the suite come after it).
  Simulator simulator_;
  double command_timeout_;                                 ///< config_.command_timeout
  double wrench_duration_;                                 ///< config_.wrench_duration
  double last_command_time_ = 0.0;                         ///< simulated time of the last accepted command [s]
  double max_position2_, max_velocity2_, max_body_rate2_;  ///< squared limits
  bool timed_out_ = false;
  bool out_of_bounds_ = false;
  bool paused_ = false;
  std::uint64_t held_steps_ = 0;  ///< steps of the front end's clock held while paused
  /// The next step (of stepCount()) at which integrate() has something to do besides
  /// stepping: a scheduled fault starts, an active one ends, or the command times out.
  /// One comparison per step for all of them.
  std::uint64_t next_event_ = UINT64_MAX;
  /// The next step at which a scheduled fault starts or an active one ends (max: none).
  std::uint64_t next_fault_event_ = UINT64_MAX;
  /// The simulator step (simulator_.stepCount()) at which the watchdog fires (max:
  /// none, or already timed out).
  std::uint64_t timeout_step_ = UINT64_MAX;
  /// The disturbance given to the simulator may be stale: wind or wrench changed, or
  /// a wrench acts (it turns with the attitude, in one of the two frames).
  bool disturbance_dirty_ = true;
  std::uint64_t reported_singular_steps_ = 0;
  std::uint64_t reported_numerical_failures_ = 0;
  ExternalWrench wrench_;
  Eigen::Vector3d wind_;
  VehicleCounters counters_;
  // The rest: read by inputs, sampling and status.
  VehicleConfig config_;
  OutputSchedule schedule_;
  ImuModel imu_model_;
  OdometryNoiseModel odometry_model_;
  SensorSuite sensors_;
  /// Copied into every sample: the noise switch, the faulty rotors, and whether some
  /// sensor fault acts (sample() then applies them, with the samples' own stamps).
  SampleFlags flags_;
  /// paused_, or a sensor or rotor fault acts: sample() takes sampleSpecial().
  bool sample_special_ = false;
  std::string bound_excursion_;
  std::string clamped_reason_;  ///< made once: a saturating controller clamps often
  // Faults.
  FaultLimits fault_limits_;
  std::vector<ScheduledFault> schedule_faults_;  ///< config_.faults sorted by step
  std::vector<std::uint64_t> schedule_steps_;    ///< the step of each entry
  std::size_t next_scheduled_ = 0;               ///< the first entry not started yet
  std::vector<ActiveFault> active_faults_;
  std::uint64_t fault_changes_ = 0;
  StreamFaults<ImuSample> imu_faults_;
  StreamFaults<OdometrySample> odometry_faults_;
  StreamFaults<GnssReading> gnss_faults_;
  StreamFaults<BaroSample> baro_faults_;
  StreamFaults<MagReading> mag_faults_;
  StreamFaults<RangeReading> range_faults_;
  /// The intermittent faults' draws, one generator per stream (sensorIndex()), seeded
  /// at construction and by reset() from config_.seed and a constant of the stream's own.
  std::array<Xoshiro256PlusPlus, kSensorFaultTargetCount> drop_generators_;
};

}  // namespace quadcopter_sim
