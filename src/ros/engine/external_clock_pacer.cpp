#include "quadcopter_sim/ros/engine/external_clock_pacer.h"

#include <chrono>

#include "quadcopter_sim/ros/interface/conversions.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
/// The longest wait for a /clock message: inputs and stop() wake the thread earlier.
constexpr std::chrono::milliseconds kIdleWait(100);
}  // namespace

ExternalClockPacer::ExternalClockPacer(ros::NodeHandle nh, Engine* engine)
  : engine_(engine), schedule_(engine->timeStep())
{
  clock_sub_ = nh.subscribe<rosgraph_msgs::Clock>(
      "/clock", 10, [this](const rosgraph_msgs::Clock::ConstPtr& m) { onClock(m->clock); }, ros::VoidConstPtr(),
      ros::TransportHints().tcpNoDelay());
}

void ExternalClockPacer::onClock(const ros::Time& time)
{
  engine_->queue().locked(
      [&]
      {
        latest_ = time;
        have_clock_ = !time.isZero();
      });
  engine_->queue().notify();
}

void ExternalClockPacer::run(Engine& engine, const std::atomic<bool>& running)
{
  schedule_.restart();
  while (running)
  {
    ros::Time now;
    const bool have = engine.queue().locked(
        [&]
        {
          now = latest_;
          return have_clock_;
        });
    if (!have)
    {
      engine.queue().waitUntil(std::chrono::steady_clock::now() + kIdleWait);
      engine.applyDue();
      continue;
    }
    if (!have_reference_)
    {
      reference_ = now;
      have_reference_ = true;
    }
    const ExternalClockSchedule::Due due =
        schedule_.onReading((now - reference_).toSec(), engine.steps(), engine.paused());
    if (due.anchored)
      engine.setOrigin(stampAt(now, -engine.time()));  // this reading is the time of the current step
    if (due.clock_jump)
    {
      ++engine.counters().clock_jumps;
      if (schedule_.clockJumps() == 1)
        engine.log(0).warn(
            "/clock jumped backwards; continuing from the new time (warned once; /diagnostics counts the jumps)");
    }
    if (due.begin)
      engine.begin();  // the initial state, stamped with the first clock
    if (due.target > engine.steps())
      engine.advance(due.target);
    if (due.skipped)
    {
      ++engine.counters().schedule_resets;
      engine.setOrigin(stampAt(now, -engine.time()));
      if (schedule_.resets() == 1)
        engine.log(0).warn("/clock ran ahead by more than %llu physics steps; skipping ahead",
                           static_cast<unsigned long long>(schedule_.maxCatchUpSteps()));
    }
    engine.applyDue();
    // Until the next /clock message (or an input that asks for the thread).
    const bool behind = engine.queue().locked([&] { return latest_ != now; });
    if (!behind)
      engine.queue().waitUntil(std::chrono::steady_clock::now() + kIdleWait);
  }
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
