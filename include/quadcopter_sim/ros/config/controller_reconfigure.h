// dynamic_reconfigure for the reference controller: the gains and limits of
// config/controller.yaml (cfg/ControllerReconfigure.cfg) changed at run time. A change
// is checked like the parameter (the controller's table, then
// ControllerGains::validate); a rejected value keeps the old one, the node logs why,
// and the server reports the old value back.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <boost/thread/recursive_mutex.hpp>
#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>

#include "quadcopter_sim/ControllerReconfigureConfig.h"
#include "quadcopter_sim/controller.h"
#include "quadcopter_sim/ros/config/parameter_table.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
/// The gains after a request: `requested` maps knob names ("position_kp_xy") to
/// values; each one that differs from `current` is checked against the controller's
/// table and, with the others, by ControllerGains::validate(gravity). Rejected
/// knobs keep their current values and get a problem (keys resolved in `ns`).
ControllerGains reconfigureGains(const ControllerGains& current, const std::map<std::string, double>& requested,
                                 double gravity, const std::string& ns, std::vector<ConfigProblem>* problems);

/// The knob values of `gains`, by knob name.
std::map<std::string, double> gainKnobs(const ControllerGains& gains);

class ControllerReconfigure
{
 public:
  using Apply = std::function<void(const ControllerGains&)>;

  /// Serves in `private_nh`'s namespace, starting from `gains` (the loaded ones, not
  /// the cfg's defaults); `apply` is called with every accepted change.
  ControllerReconfigure(const ros::NodeHandle& private_nh, const ControllerGains& gains, double gravity, Apply apply);

 private:
  void onRequest(ControllerReconfigureConfig& config, std::uint32_t level);

  boost::recursive_mutex mutex_;
  dynamic_reconfigure::Server<ControllerReconfigureConfig> server_;
  ControllerGains gains_;
  double gravity_;
  Apply apply_;
  std::string ns_;
};

}  // namespace ros_adapter
}  // namespace quadcopter_sim
