#include "quadcopter_sim/parameters.h"

#include <cmath>
#include <sstream>

namespace quadcopter_sim
{
namespace
{
/// Adds a problem unless `value` is finite and satisfies the sign requirement.
void check(std::vector<ParameterProblem>* problems, const std::string& field, double value, bool allow_zero,
           const char* unit)
{
  if (!std::isfinite(value))
  {
    problems->push_back(
        { field, "must be a finite number [" + std::string(unit) + "] (got " + formatNumber(value) + ")" });
    return;
  }
  if (allow_zero ? value < 0.0 : value <= 0.0)
  {
    problems->push_back({ field, std::string(allow_zero ? "must be >= 0" : "must be > 0") + " [" + unit + "] (got " +
                                     formatNumber(value) + ")" });
  }
}
}  // namespace

std::vector<ParameterProblem> Parameters::validate() const
{
  std::vector<ParameterProblem> problems;
  check(&problems, "gravity", gravity, true, "m/s^2");
  check(&problems, "mass", mass, false, "kg");
  check(&problems, "arm_length", arm_length, false, "m");
  check(&problems, "thrust_coefficient", thrust_coefficient, false, "N s^2/rad^2");
  check(&problems, "torque_coefficient", torque_coefficient, true, "N m s^2/rad^2");
  check(&problems, "rotor_inertia", rotor_inertia, true, "kg m^2");
  check(&problems, "gyro_rotor_inertia", gyro_rotor_inertia, true, "kg m^2");
  const char* axes[3] = { "xx", "yy", "zz" };
  const char* drag_axes[3] = { "x", "y", "z" };
  for (int i = 0; i < 3; ++i)
  {
    check(&problems, std::string("inertia/") + axes[i], inertia[i], false, "kg m^2");
    check(&problems, std::string("linear_drag/") + drag_axes[i], linear_drag[i], true, "kg/s");
  }
  // A rigid body's principal moments obey the triangle inequality (each is at most
  // the sum of the other two); otherwise the "body" has negative mass somewhere.
  if (inertia.allFinite() && (inertia.array() > 0.0).all())
  {
    for (int i = 0; i < 3; ++i)
    {
      const double others = inertia[(i + 1) % 3] + inertia[(i + 2) % 3];
      if (inertia[i] > others * (1.0 + 1e-12))
      {
        problems.push_back({ std::string("inertia/") + axes[i],
                             "exceeds the sum of the other two principal moments (" + formatNumber(inertia[i]) + " > " +
                                 formatNumber(others) + "): no rigid body has this inertia" });
      }
    }
  }
  check(&problems, "motor_time_constant", motor_time_constant, true, "s");
  check(&problems, "max_rotor_speed", max_rotor_speed, false, "rad/s");
  if (!std::isfinite(ground_height))
    problems.push_back({ "ground/height", "must be a finite number [m] (got " + formatNumber(ground_height) + ")" });

  const double hover = hoverRotorSpeed();
  if (std::isfinite(hover) && std::isfinite(max_rotor_speed) && max_rotor_speed > 0.0 && max_rotor_speed < hover)
  {
    problems.push_back({ "max_rotor_speed", "is below the hover speed sqrt(m g / (4 k)) = " + formatNumber(hover) +
                                                " rad/s (got " + formatNumber(max_rotor_speed) +
                                                "): the vehicle cannot fly" });
  }
  return problems;
}

double Parameters::hoverRotorSpeed() const
{
  return std::sqrt(mass * gravity / (4.0 * thrust_coefficient));  // eq. (7) with T = m g
}

std::string formatNumber(double value)
{
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

std::string formatProblems(const std::vector<ParameterProblem>& problems)
{
  std::string text;
  for (const ParameterProblem& problem : problems)
  {
    if (!text.empty())
      text += '\n';
    text += problem.field + ": " + problem.reason;
  }
  return text;
}

bool parseDynamicsModel(const std::string& name, DynamicsModel* model)
{
  if (name == "newton_euler")
    *model = DynamicsModel::kNewtonEuler;
  else if (name == "euler_lagrange")
    *model = DynamicsModel::kEulerLagrange;
  else
    return false;
  return true;
}

bool parseIntegratorType(const std::string& name, IntegratorType* integrator)
{
  if (name == "rk4")
    *integrator = IntegratorType::kRk4;
  else if (name == "euler")
    *integrator = IntegratorType::kEuler;
  else
    return false;
  return true;
}

const char* toString(DynamicsModel model)
{
  return model == DynamicsModel::kNewtonEuler ? "newton_euler" : "euler_lagrange";
}

const char* toString(IntegratorType integrator)
{
  return integrator == IntegratorType::kRk4 ? "rk4" : "euler";
}

}  // namespace quadcopter_sim
