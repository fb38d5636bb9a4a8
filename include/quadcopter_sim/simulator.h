// The simulator: owns the state, the rotor command and the disturbance, and
// advances them by one fixed time step. Time is a double in seconds; the
// simulator never reads a clock (the ROS layer decides when to step).
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "quadcopter_sim/faults.h"
#include "quadcopter_sim/motor_model.h"
#include "quadcopter_sim/newton_euler.h"
#include "quadcopter_sim/parameters.h"
#include "quadcopter_sim/state.h"

namespace quadcopter_sim
{
/// How the simulator should integrate.
struct SimulatorOptions
{
  double time_step = 1e-3;  ///< fixed physics step [s]
  IntegratorType integrator = IntegratorType::kRk4;
  DynamicsModel model = DynamicsModel::kNewtonEuler;
};

/// What setCommand() did with a command.
enum class CommandStatus
{
  kAccepted,  ///< taken as given
  kClamped,   ///< taken, some entries limited to [0, max_rotor_speed]
  kRejected   ///< refused (non-finite or negative entry); previous command kept
};

class Simulator
{
 public:
  /// Throws std::invalid_argument, listing every problem, when the parameters
  /// or options are invalid.
  explicit Simulator(const Parameters& params, const SimulatorOptions& options = SimulatorOptions());

  /// Rotor speed command [rad/s], index 0..3 = rotor 1..4, held constant over each
  /// step. A command with any non-finite or negative entry is rejected whole;
  /// entries above max_rotor_speed are clamped.
  CommandStatus setCommand(const Eigen::Vector4d& rotor_speeds);
  /// The command in use (after clamping) [rad/s].
  const Eigen::Vector4d& command() const { return command_; }

  /// External wind, force and torque, held until changed. Returns false (and
  /// changes nothing) when any entry is non-finite.
  bool setDisturbance(const Disturbance& disturbance);
  const Disturbance& disturbance() const { return disturbance_; }

  /// Replaces the state (the quaternion is normalised; rotor speeds are limited
  /// to [0, max]). Returns false and changes nothing when the state is non-finite
  /// or its quaternion is far from unit norm (|1 - |q|| > 1e-6). While a rotor is
  /// stuck (setRotorFaults()) its stuck speed wins over the speed given here; an off
  /// rotor takes the given speed and decays from it. So a reset that should start from
  /// the given speeds clears the rotor faults first (setRotorFaults(RotorFaults()), as
  /// a vehicle's reset clears its faults), then sets the state.
  bool setState(const State& state);
  /// Sets the simulation time [s] (e.g. on reset). Time then advances as
  /// time + n * time_step (no accumulated rounding).
  void setTime(double time)
  {
    time_base_ = time;
    steps_since_time_base_ = 0;
  }

  /// Advances the state by one time step.
  void step();

  /// The rotors' faults (faults.h), from the next step on, until the next call: rotor
  /// i's thrust and drag coefficients are efficiency[i] k and efficiency[i] b in eqs.
  /// (6)-(8); an off rotor is commanded 0 (its speed decays through the motor model, or
  /// is 0 at once with ideal motors); a stuck rotor's speed is set to stuck_speed[i] at
  /// once and held whatever the command; time_constant[i] >= 0 replaces that rotor's
  /// motor time constant. command() stays what was commanded (the controller is not
  /// told); state().rotor_speeds are the speeds the rotors turn at (a stuck rotor's is
  /// stuck_speed[i] from this call on, in state() at once). Off and stuck together: stuck
  /// wins. Efficiency and time_constant combine with either. The accelerations below and
  /// resting() use the faulted rotors too. RotorFaults() (no fault) restores the nominal
  /// model exactly (the fast path of a vehicle without faults: the same code and the same
  /// doubles as a simulator never given faults); the rotors then go on from the speeds
  /// they have (a released stuck rotor from its stuck speed). Per step, a faulted rotor
  /// costs the wrench of each distinct stage time (no cached wrench; docs/benchmarks.md).
  void setRotorFaults(const RotorFaults& faults);
  const RotorFaults& rotorFaults() const { return rotor_faults_; }

  const State& state() const { return state_; }
  double time() const { return time_base_ + static_cast<double>(steps_since_time_base_) * options_.time_step; }
  /// The time `extra_steps` steps after time(), computed as time() is (time_base + n *
  /// time_step, one rounding), so a clock that counts steps the simulator did not take
  /// (a held vehicle's, Vehicle::hold()) reads exactly what an unheld one reads.
  double timeAfter(std::uint64_t extra_steps) const
  {
    return time_base_ + static_cast<double>(steps_since_time_base_ + extra_steps) * options_.time_step;
  }
  std::uint64_t stepCount() const { return step_count_; }
  const Parameters& parameters() const { return params_; }
  const SimulatorOptions& options() const { return options_; }

  /// d^2(xi)/dt^2 at the current state and command, world frame [m/s^2],
  /// including the reaction of the ground when resting on it.
  Eigen::Vector3d linearAcceleration() const
  {
    return rotor_faults_active_ ? linearAccelerationOf<true>() : linearAccelerationOf<false>();
  }
  /// d(nu)/dt at the current state and command, body frame [rad/s^2]: eq. (11),
  /// I dnu/dt + nu x (I nu) + I_r (nu x e_z) omega_Gamma = tau_B + tau_ext, with the
  /// rotors' wrench at the start of the next step (as linearAcceleration()); zero
  /// while resting(). The same body-frame formula serves the Euler-Lagrange model: its
  /// eqs. (13)-(20), corrected, describe the same rigid body in the coordinates eta,
  /// so its nu_dot = W_eta eta_ddot + (dW_eta/dt) eta_dot equals eq. (11)'s (the
  /// equivalence that test_euler_lagrange.cpp checks on trajectories). The input of an
  /// accelerometer at a lever arm (specificForceAtPoint() of sensor_mount.h).
  Eigen::Vector3d angularAcceleration() const
  {
    return rotor_faults_active_ ? angularAccelerationOf<true>() : angularAccelerationOf<false>();
  }
  /// Accelerometer reading R^T (d^2 xi/dt^2 + g e_z), body frame [m/s^2].
  Eigen::Vector3d specificForce() const
  {
    return rotor_faults_active_ ? specificForceOf<true>() : specificForceOf<false>();
  }
  /// The three above for a caller that knows whether a rotor has a fault
  /// (kRotorFaults == rotorFaultsActive(), which they do not check): the same results
  /// without asking. Vehicle::sample()'s path without faults uses the <false> ones, so
  /// that its samples cost what they did before the faults.
  template <bool kRotorFaults>
  Eigen::Vector3d linearAccelerationOf() const;
  template <bool kRotorFaults>
  Eigen::Vector3d angularAccelerationOf() const;
  template <bool kRotorFaults>
  Eigen::Vector3d specificForceOf() const;
  /// Some rotor has a fault (setRotorFaults() with RotorFaults::any()).
  bool rotorFaultsActive() const { return rotor_faults_active_; }

  /// True while the vehicle touches the ground plane. Inline: every step asks.
  bool inContact() const { return params_.ground_enabled && state_.position.z() <= params_.ground_height; }
  /// True while the ground holds the vehicle: in contact, not moving up, and the
  /// thrust (with any external force) too small to lift it.
  bool resting() const { return rotor_faults_active_ ? restingOf<true>() : restingOf<false>(); }
  /// resting() for a caller that knows whether a rotor has a fault (as the accelerations'
  /// Of versions below). Inline: the flight's answer (not in contact, or moving up)
  /// costs no call.
  template <bool kRotorFaults>
  bool restingOf() const
  {
    return inContact() && !(state_.velocity.z() > 0.0) && groundHolds<kRotorFaults>();  // as before for any z
  }
  /// Steps whose result was not finite and was discarded (the state was kept).
  std::uint64_t numericalFailures() const { return numerical_failures_; }
  /// Steps of the Euler-Lagrange model taken with Newton-Euler because the
  /// attitude was at, or moving fast near, theta = +-90 deg (see docs/model.md).
  std::uint64_t singularSteps() const { return singular_steps_; }

  /// Below this |cos(theta)| the Euler-Lagrange model cannot represent the
  /// attitude well; the step is then taken with Newton-Euler instead.
  static constexpr double kEulerLagrangeMinCosPitch = 0.02;  // |theta| > ~88.85 deg

 private:
  /// In contact and not moving up: whether the thrust (with any external force) is
  /// too small to lift the body (restingOf()).
  template <bool kRotorFaults>
  bool groundHolds() const;
  /// One step of `model`; kFaulted: some rotor has a fault (integrateFaulted()).
  template <class Model, bool kFaulted>
  void integrate(const Model& model);
  /// integrate()'s step while a rotor has a fault: writes next's kinematic part and
  /// rotor speeds.
  template <class Model>
  void integrateFaulted(const Model& model, const State& start, bool rest, State* next) const;
  template <bool kFaulted>
  void stepEulerLagrange();
  /// step() while a rotor has a fault (out of line).
  void stepFaulted();
  /// With rotor faults: the speeds of the rotors after 0, half or a whole step (stage =
  /// 0, 1, 2) from `speed`, and their accelerations dw/dt, in *acceleration.
  Eigen::Vector4d faultedSpeeds(int stage, const Eigen::Vector4d& speed, Eigen::Vector4d* acceleration) const;
  /// With rotor faults: eqs. (6)-(8) with k_i = eta_i k, b_i = eta_i b at faultedSpeeds().
  RotorWrench faultedWrench(int stage, const Eigen::Vector4d& speed) const;

  Parameters params_;
  SimulatorOptions options_;
  MotorModel motor_;
  NewtonEulerModel::Coefficients newton_euler_coefficients_;  ///< of params_, made once
  /// With ideal motors: the rotors' wrench of the command and the Newton-Euler forces
  /// of it and of the disturbance, valid until setCommand() or setDisturbance().
  RotorWrench ideal_wrench_;
  NewtonEulerModel::Forces ideal_forces_;
  bool ideal_forces_valid_ = false;
  State state_;
  Eigen::Vector4d command_ = Eigen::Vector4d::Zero();
  Disturbance disturbance_;
  double time_base_ = 0.0;
  std::uint64_t steps_since_time_base_ = 0;
  std::uint64_t step_count_ = 0;
  std::uint64_t numerical_failures_ = 0;
  std::uint64_t singular_steps_ = 0;
  RotorFaults rotor_faults_;
  bool rotor_faults_active_ = false;  ///< rotor_faults_.any()
  /// What step() runs: the model (options_.model), or the faulted step while
  /// rotor_faults_active_.
  enum class Stepping : std::uint8_t
  {
    kNewtonEuler,
    kEulerLagrange,
    kFaulted
  };
  static Stepping nominalStepping(DynamicsModel model)
  {
    return model == DynamicsModel::kEulerLagrange ? Stepping::kEulerLagrange : Stepping::kNewtonEuler;
  }
  Stepping stepping_;
  /// rotor_faults_ made ready for the steps (setRotorFaults()); used only while
  /// rotor_faults_active_.
  struct FaultedRotors
  {
    PerRotorMotorModel motors;  ///< each rotor's time constant
    Eigen::Vector4d efficiency = Eigen::Vector4d::Ones();  ///< eta_i
    Eigen::Vector4d command_gain = Eigen::Vector4d::Ones();  ///< 0 for an off rotor, else 1
    Eigen::Vector4d stuck_speed = Eigen::Vector4d::Zero();  ///< [rad/s]
    bool stuck[4] = { false, false, false, false };
    bool any_stuck = false;
    /// No rotor lags (each is ideal or stuck): the speeds are the same at every stage.
    bool constant_speeds = true;
  };
  FaultedRotors faulted_;
};

}  // namespace quadcopter_sim
