#include "quadcopter_sim/ros/engine/pacer_factory.h"

#include <cstdint>

#include <ros/time.h>

#include "quadcopter_sim/ros/engine/external_clock_pacer.h"
#include "quadcopter_sim/ros/engine/lockstep_pacer.h"
#include "quadcopter_sim/ros/engine/wall_clock_pacer.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
Pacing pacingOf(const SimulatorConfig& config)
{
  if (config.lockstep)
    return Pacing::kLockstep;
  if (config.publish_clock || !ros::Time::isSimTime())
    return Pacing::kWallClock;
  return Pacing::kExternalClock;
}

std::unique_ptr<Pacer> makePacer(Pacing pacing, const SimulatorConfig& config, const ros::NodeHandle& nh,
                                 Engine* engine)
{
  switch (pacing)
  {
    case Pacing::kLockstep:
      return std::make_unique<LockstepPacer>(static_cast<std::uint64_t>(config.lockstep_steps), engine->size(),
                                             config.clock_wall_rate > 0.0);
    case Pacing::kExternalClock:
      return std::make_unique<ExternalClockPacer>(nh, engine);
    case Pacing::kWallClock:
      break;
  }
  return std::make_unique<WallClockPacer>(config.options.time_step, config.real_time_factor,
                                          config.lossless_real_time_factor, config.publish_clock,
                                          config.clock_wall_rate);
}

std::unique_ptr<Pacer> makePacer(const SimulatorConfig& config, const ros::NodeHandle& nh, Engine* engine)
{
  return makePacer(pacingOf(config), config, nh, engine);
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
