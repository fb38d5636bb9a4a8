// Physical and simulation parameters of the quadcopter model, with Table 1 of the
// seed (Luukkonen, "Modelling and control of quadcopter") as defaults.
//
// ROS-free: the ROS layer fills this struct from the parameter server, and the
// struct itself says what is wrong with it (validate()), so validation is tested
// without a master.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace quadcopter_sim
{
/// Which rotational dynamics the simulator integrates.
enum class DynamicsModel
{
  kNewtonEuler,   ///< eqs. (9)-(11) on a unit quaternion (default; no singularity)
  kEulerLagrange  ///< eqs. (13)-(20), corrected, in generalised coordinates eta
};

/// Fixed-step integration scheme.
enum class IntegratorType
{
  kRk4,   ///< classical fourth-order Runge-Kutta (default)
  kEuler  ///< explicit Euler, for comparison only
};

/// One problem found by a validation: the offending field (named exactly as the
/// ROS parameter key, e.g. "inertia/xx") and a human-readable reason.
struct ParameterProblem
{
  std::string field;
  std::string reason;
};

/// Model parameters. Units in brackets. Defaults are Table 1 of the paper.
struct Parameters
{
  double gravity = 9.81;                                     ///< g [m/s^2]
  double mass = 0.468;                                       ///< m [kg]
  double arm_length = 0.225;                                 ///< l, rotor to centre of mass [m]
  double thrust_coefficient = 2.980e-6;                      ///< k, f_i = k w_i^2, eq. (6) [N s^2/rad^2]
  double torque_coefficient = 1.140e-7;                      ///< b, tau_Mi = b w_i^2, eq. (6) [N m s^2/rad^2]
  double rotor_inertia = 3.357e-5;                           ///< I_M, reaction torque I_M dw/dt, eq. (6) [kg m^2]
  double gyro_rotor_inertia = 3.357e-5;                      ///< I_r of the gyroscopic term of eq. (11) [kg m^2]
  Eigen::Vector3d inertia { 4.856e-3, 4.856e-3, 8.801e-3 };  ///< I_xx, I_yy, I_zz, eq. (5) [kg m^2]
  Eigen::Vector3d linear_drag { 0.25, 0.25, 0.25 };          ///< A_x, A_y, A_z, eq. (21) [kg/s]
  double motor_time_constant = 0.0;  ///< first-order motor lag [s]; 0 = ideal motors (the paper)
  double max_rotor_speed = 1000.0;   ///< rotor command saturation [rad/s]
  bool ground_enabled = true;        ///< a horizontal ground plane exists
  double ground_height = 0.0;        ///< z of the ground plane in the world frame [m]

  /// Every problem with these values; empty when they are usable.
  std::vector<ParameterProblem> validate() const;

  /// Rotor speed at which the four rotors together carry the weight:
  /// sqrt(m g / (4 k)), from eq. (7) with T = m g [rad/s].
  double hoverRotorSpeed() const;
};

/// Joins problems into one message, one "field: reason" per line.
std::string formatProblems(const std::vector<ParameterProblem>& problems);

/// A number as the core's problem and reason texts show it: up to 10 significant
/// digits ("1e+300", "0.468"). Every core and ROS-layer message formats numbers so.
std::string formatNumber(double value);

/// Parses "newton_euler" / "euler_lagrange"; returns false for anything else.
bool parseDynamicsModel(const std::string& name, DynamicsModel* model);
/// Parses "rk4" / "euler"; returns false for anything else.
bool parseIntegratorType(const std::string& name, IntegratorType* integrator);
const char* toString(DynamicsModel model);
const char* toString(IntegratorType integrator);

}  // namespace quadcopter_sim
