// Faults to test against (docs/faults.md): what can fail, how, and the one rule that
// checks a fault, for the schedule in the parameters (key `faults`), the services
// (~inject_fault) and every front end. Rotor faults act in the dynamics (eqs. (6)-(8)
// with a per-rotor k and b, the motor model: Simulator::setRotorFaults()); sensor
// faults act between a sensor's model and its message (Vehicle::sample()). The
// controller is not told. ROS-free.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "quadcopter_sim/input_result.h"
#include "quadcopter_sim/parameters.h"

namespace quadcopter_sim
{
/// What fails: one of the four rotors (1..4 as the paper numbers them, index 0..3) or
/// one sensor stream. Names: "rotor/1" .. "rotor/4", "imu", "odometry_sensor", "gnss",
/// "baro", "mag", "range".
enum class FaultTarget : std::uint8_t
{
  kRotor1,
  kRotor2,
  kRotor3,
  kRotor4,
  kImu,
  kOdometrySensor,
  kGnss,
  kBaro,
  kMag,
  kRange
};
constexpr int kFaultTargetCount = 10;
constexpr int kSensorFaultTargetCount = 6;  ///< imu .. range
inline bool isRotor(FaultTarget target) { return target <= FaultTarget::kRotor4; }
/// 0..3 for rotor/1..rotor/4.
inline int rotorIndex(FaultTarget target) { return static_cast<int>(target); }
/// 0..5 for imu, odometry_sensor, gnss, baro, mag, range.
inline int sensorIndex(FaultTarget target) { return static_cast<int>(target) - static_cast<int>(FaultTarget::kImu); }

/// How it fails. Which types a target takes, and the values (Fault::value):
///   rotor:  off            (no value) its command is 0: the speed decays to 0 through the
///                          motor model (at once without one)
///           stuck          [w] its speed held at w [rad/s] in [0, max_rotor_speed] whatever
///                          the command (no value: the speed it has when the fault starts)
///           efficiency     [eta], eta in [0, 1]: its k and b of eqs. (6)-(8) times eta
///           time_constant  [tau] >= 0 [s]: its motor's time constant (0: ideal)
///   sensor: off            (no value) nothing published (counted)
///           stuck          (no value) the first sample of the fault repeated, new stamps
///           bias           a step added per axis (values as the target's axes, below)
///           noise_scale    [s] >= 0: the error (sample - truth) times s, the same draws
///           delay          [d] > 0 [s], a whole number of the stream's periods: published
///                          d later than it would be, with the stamp it had
///           intermittent   [p] in [0, 1]: each sample dropped with probability p (its
///                          own seeded stream)
///           garbage        [g]: every measured field of the message 0: NaN, 1: +Inf,
///                          2: -1e30 (absurd but finite); the state stays finite
/// Bias axes: imu 6 (accelerometer x y z [m/s^2], gyroscope x y z [rad/s], sensor frame),
/// odometry_sensor 6 (position x y z [m], world; linear velocity x y z [m/s], its own
/// axes), gnss 3 (east, north, up [m]), baro 1 [Pa], mag 3 [T], sensor frame), range 1 [m].
enum class FaultType : std::uint8_t
{
  kOff,
  kStuck,
  kEfficiency,
  kTimeConstant,
  kBias,
  kNoiseScale,
  kDelay,
  kIntermittent,
  kGarbage
};
constexpr int kFaultTypeCount = 9;

/// "rotor/1", ..., "range".
const char* toString(FaultTarget target);
/// "off", "stuck", "efficiency", "time_constant", "bias", "noise_scale", "delay",
/// "intermittent", "garbage".
const char* toString(FaultType type);
/// The target or type of a name; false for an unknown name (out unchanged).
bool parseFaultTarget(const std::string& name, FaultTarget* out);
bool parseFaultType(const std::string& name, FaultType* out);

/// One fault. Acts from the step after it is injected (or from the step of its
/// schedule entry) for `duration`; a new fault of the same target and type replaces
/// the active one, and a rotor's off and stuck replace each other.
struct Fault
{
  FaultTarget target = FaultTarget::kRotor1;
  FaultType type = FaultType::kOff;
  std::array<double, 6> value{};  ///< the first value_count entries are used
  std::uint8_t value_count = 0;
  /// How long it acts [s of simulated time, the front end's clock]; 0 = until cleared.
  double duration = 0.0;
};

/// An entry of the schedule (key `faults`): the fault acts from the physics step of
/// `at` (the step k = round(at / time_step) of the front end's clock, whose stamp is
/// at), so every time mode applies it at the same step.
struct ScheduledFault
{
  double at = 0.0;  ///< [s] of simulated time
  Fault fault;
};

/// What a fault is checked against, all fixed at construction (so the check may run on
/// any thread while another steps).
struct FaultLimits
{
  double max_rotor_speed = 0.0;  ///< [rad/s]
  double time_step = 1e-3;       ///< physics step [s]
  /// Publication rate of each sensor stream [Hz] (sensorIndex()); 0 = the stream is off,
  /// and a fault on it is refused.
  std::array<double, kSensorFaultTargetCount> stream_rate{};
  double max_delay = 10.0;     ///< longest delay fault [s]
  double max_duration = 1e9;   ///< longest duration [s]
};

/// The number of values (target, type) takes; -1 when the type does not apply to the
/// target (e.g. efficiency of the barometer). A rotor's stuck takes 0 or 1.
int faultValueCount(FaultTarget target, FaultType type);

/// The one rule for a fault: empty when it can act, otherwise the reason, naming the
/// offending value and the bound ("efficiency of rotor/2 must be in [0, 1] (got 1.5)",
/// "gnss is not enabled (gnss/enabled false)", "delay of imu must be a whole number of
/// its 0.005 s period and of the physics step (got 0.0123 s)", "duration must be finite and >= 0 (got -1)").
std::string faultProblem(const Fault& fault, const FaultLimits& limits);

/// Builds a fault from its names and values (the service's request, a schedule
/// entry): rejected with the reason ("rejected: unknown fault target "rotor/5" (one of
/// rotor/1..rotor/4, imu, odometry_sensor, gnss, baro, mag, range)") or accepted with
/// *out filled.
InputResult makeFault(const std::string& target, const std::string& type, const std::vector<double>& value,
                      double duration, const FaultLimits& limits, Fault* out);

/// "rotor/2 efficiency 0.5", "gnss bias [1, 0, 0]", "imu off", with " for 2 s" when
/// it has a duration.
std::string describe(const Fault& fault);

/// A fault that acts on a vehicle: when it started, and the step it ends.
struct ActiveFault
{
  Fault fault;
  double since = 0.0;            ///< simulated time of its first step [s]
  std::uint64_t since_step = 0;  ///< its first step (front end's clock)
  std::uint64_t until_step = 0;  ///< the first step without it; 0 = until cleared
};

/// What the rotors' faults make of the dynamics (Simulator::setRotorFaults()): the
/// combination of every active rotor fault. Default: no fault.
struct RotorFaults
{
  /// eta_i: rotor i's thrust and drag coefficients are eta_i k and eta_i b (eqs. (6)-(8)).
  std::array<double, 4> efficiency{ { 1.0, 1.0, 1.0, 1.0 } };
  /// Rotor i's motor time constant [s]; < 0: the vehicle's motor_time_constant.
  std::array<double, 4> time_constant{ { -1.0, -1.0, -1.0, -1.0 } };
  std::array<bool, 4> off{};          ///< command 0 for rotor i
  std::array<bool, 4> stuck{};        ///< speed held at stuck_speed[i]
  std::array<double, 4> stuck_speed{};  ///< [rad/s]

  /// True when any rotor has a fault (the Simulator's fast path is taken otherwise).
  bool any() const;
};

}  // namespace quadcopter_sim
