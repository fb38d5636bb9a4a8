#include "quadcopter_sim/ros/external_clock_pacer.h"

#include <chrono>

#include "quadcopter_sim/ros/conversions.h"

namespace quadcopter_sim
{
namespace ros_layer
{
ExternalClockPacer::ExternalClockPacer(ros::NodeHandle nh, Engine* engine) : engine_(engine)
{
  clock_sub_ = nh.subscribe<rosgraph_msgs::Clock>(
      "/clock", 10, [this](const rosgraph_msgs::Clock::ConstPtr& m) { onClock(m->clock); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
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
  const double dt = engine.timeStep();
  bool anchored = false, warned_ahead = false, warned_jump = false, initial_published = false;
  ros::Time origin;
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
      engine.queue().waitUntil(std::chrono::steady_clock::now() + std::chrono::milliseconds(100));
      engine.applyDue();
      continue;
    }
    double sim_time = engine.time();
    const bool paused = engine.paused();
    if (!anchored)
    {
      origin = stampAt(now, -sim_time);
      anchored = true;
    }
    else if ((now - origin).toSec() < sim_time - dt)
    {
      // The clock went backwards (e.g. a bag played with --loop): follow it from here.
      origin = stampAt(now, -sim_time);
      ++engine.counters().clock_jumps;
      if (!warned_jump)
      {
        engine.log(0).warn(
            "/clock jumped backwards; continuing from the new time (warned once; /diagnostics counts the jumps)");
        warned_jump = true;
      }
    }
    if (paused)
      origin = stampAt(now, -sim_time);  // resume without catching up
    engine.setOrigin(origin);
    if (!initial_published && !paused)
    {
      engine.begin();  // the initial state, stamped with the first clock
      initial_published = true;
    }
    const double target = (now - origin).toSec();
    int steps = 0;
    while (!paused && sim_time + 0.5 * dt <= target && steps < kMaxCatchUpSteps)
    {
      sim_time += dt;
      ++steps;
    }
    if (steps > 0)
      engine.advance(engine.steps() + static_cast<std::uint64_t>(steps));
    if (steps == kMaxCatchUpSteps && sim_time + 0.5 * dt <= target)
    {
      ++engine.counters().schedule_resets;
      engine.setOrigin(stampAt(now, -engine.time()));
      origin = engine.origin();
      if (!warned_ahead)
      {
        engine.log(0).warn("/clock ran ahead by more than %d physics steps; skipping ahead", kMaxCatchUpSteps);
        warned_ahead = true;
      }
    }
    engine.applyDue();
    // Until the next /clock message (or an input that asks for the thread).
    const bool behind = engine.queue().locked([&] { return latest_ != now; });
    if (!behind)
      engine.queue().waitUntil(std::chrono::steady_clock::now() + std::chrono::milliseconds(100));
  }
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
