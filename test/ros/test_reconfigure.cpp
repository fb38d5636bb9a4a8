// The dynamic_reconfigure definitions come from the parameter tables, and a change is
// checked like a parameter (without a master: the pure checks of the servers).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "quadcopter_sim/ros/config/controller_config.h"
#include "quadcopter_sim/ros/config/controller_reconfigure.h"
#include "quadcopter_sim/ros/config/reconfigure_util.h"
#include "quadcopter_sim/ros/config/simulator_reconfigure.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
const std::string kNs = "/uav/controller";

TEST(Reconfigure, ControllerKnobsAreTheTablesGainsWithItsDefaults)
{
  // Every gain of the table is a knob, with the table's default, and nothing else is.
  const auto knobs = reconfigureDoubles(ControllerReconfigureConfig::__getDefault__());
  std::size_t gains = 0;
  for (const ParameterSpec& spec : controllerParameterTable().specs())
  {
    ControllerGains scratch;
    if (gainField(&scratch, spec.key) == nullptr)
      continue;
    ++gains;
    const auto it = knobs.find(reconfigureName(spec.key));
    ASSERT_NE(it, knobs.end()) << spec.key << " has no knob";
    EXPECT_EQ(it->second, spec.default_number) << spec.key;
  }
  EXPECT_EQ(knobs.size(), gains);
}

TEST(Reconfigure, SimulatorKnobDefaultsAreTheTables)
{
  const SimulatorReconfigureConfig config = SimulatorReconfigureConfig::__getDefault__();
  const ParameterTable& table = simulatorParameterTable();
  EXPECT_EQ(config.real_time_factor, table.find("real_time_factor")->default_number);
  EXPECT_EQ(config.paused, table.find("start_paused")->default_bool);
  EXPECT_EQ(config.wind_x, table.find("wind")->default_vector[0]);
  EXPECT_EQ(config.wind_y, table.find("wind")->default_vector[1]);
  EXPECT_EQ(config.wind_z, table.find("wind")->default_vector[2]);
  EXPECT_EQ(config.markers_enabled, table.find("markers/enabled")->default_bool);
  EXPECT_TRUE(config.noise_enabled);
  // Round trip through the config's fields.
  SimulatorKnobs knobs;
  knobs.real_time_factor = 3.0;
  knobs.wind = Eigen::Vector3d(1.0, -2.0, 0.5);
  knobs.noise_enabled = false;
  SimulatorReconfigureConfig c = config;
  toReconfigureConfig(knobs, &c);
  const SimulatorKnobs back = fromReconfigureConfig(c);
  EXPECT_EQ(back.real_time_factor, 3.0);
  EXPECT_EQ(back.wind, knobs.wind);
  EXPECT_FALSE(back.noise_enabled);
}

TEST(Reconfigure, AValidGainChangeIsTaken)
{
  const ControllerGains current;
  auto requested = gainKnobs(current);
  requested["position_kp_z"] = 9.0;
  std::vector<ConfigProblem> problems;
  const ControllerGains next = reconfigureGains(current, requested, 9.81, kNs, &problems);
  EXPECT_TRUE(problems.empty()) << formatConfigProblems(problems);
  EXPECT_EQ(next.position_kp_z, 9.0);
  EXPECT_EQ(next.position_kp_xy, current.position_kp_xy);
}

TEST(Reconfigure, AnInvalidGainKeepsTheOldValueAndSaysWhy)
{
  const ControllerGains current;
  auto requested = gainKnobs(current);
  requested["position_kp_xy"] = -1.0;                       // not positive
  requested["limits_max_tilt"] = 2.0;                       // beyond pi/2
  requested["limits_max_vertical_acceleration"] = 12.0;     // above gravity
  requested["attitude_kd_yaw"] = std::nan("");              // not a number
  requested["position_kd_z"] = 6.0;                         // valid: taken
  std::vector<ConfigProblem> problems;
  const ControllerGains next = reconfigureGains(current, requested, 9.81, kNs, &problems);
  ASSERT_EQ(problems.size(), 4u) << formatConfigProblems(problems);
  EXPECT_EQ(problems[0].key, kNs + "/position/kp_xy");
  EXPECT_EQ(problems[0].reason, "must be > 0 [1/s^2] (got -1)");
  EXPECT_EQ(next.position_kp_xy, current.position_kp_xy);
  EXPECT_EQ(next.max_tilt, current.max_tilt);
  EXPECT_EQ(next.max_vertical_acceleration, current.max_vertical_acceleration);
  EXPECT_EQ(next.attitude_kd_yaw, current.attitude_kd_yaw);
  EXPECT_EQ(next.position_kd_z, 6.0);
  bool gravity_named = false;
  for (const ConfigProblem& problem : problems)
    gravity_named = gravity_named || (problem.key == kNs + "/limits/max_vertical_acceleration" &&
                                      problem.reason.find("g = 9.81") != std::string::npos);
  EXPECT_TRUE(gravity_named) << formatConfigProblems(problems);
}

TEST(Reconfigure, SimulatorKnobsAreChecked)
{
  const SimulatorKnobs current;
  SimulatorKnobs requested = current;
  requested.real_time_factor = -1.0;
  requested.wind = Eigen::Vector3d(300.0, 0.0, 0.0);
  requested.paused = true;
  std::vector<ConfigProblem> problems;
  SimulatorKnobs next = checkSimulatorKnobs(current, requested, 200.0, "/uav/sim", &problems);
  ASSERT_EQ(problems.size(), 2u) << formatConfigProblems(problems);
  EXPECT_EQ(problems[0].key, "/uav/sim/real_time_factor");
  EXPECT_EQ(problems[0].reason, "must be >= 0 (got -1)");
  EXPECT_EQ(problems[1].key, "/uav/sim/wind");
  EXPECT_NE(problems[1].reason.find("exceeds limits/max_wind = 200 m/s"), std::string::npos) << problems[1].reason;
  EXPECT_EQ(next.real_time_factor, current.real_time_factor);
  EXPECT_EQ(next.wind, current.wind);
  EXPECT_TRUE(next.paused);  // valid: taken

  problems.clear();
  requested = current;
  requested.real_time_factor = 0.0;  // as fast as possible
  requested.wind = Eigen::Vector3d(3.0, -1.0, 0.0);
  next = checkSimulatorKnobs(current, requested, 200.0, "/uav/sim", &problems);
  EXPECT_TRUE(problems.empty()) << formatConfigProblems(problems);
  EXPECT_EQ(next.real_time_factor, 0.0);
  EXPECT_EQ(next.wind, requested.wind);

  requested.wind.y() = std::numeric_limits<double>::infinity();
  next = checkSimulatorKnobs(current, requested, 200.0, "/uav/sim", &problems);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].reason.find("finite"), std::string::npos);
  EXPECT_EQ(next.wind, current.wind);
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
