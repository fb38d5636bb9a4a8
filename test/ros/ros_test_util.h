// Waiting in the rostest gtests: spin the global callback queue until a condition
// holds or a wall-clock deadline passes (wall clock: these tests also run with
// /use_sim_time, where ROS time may stand still).
#pragma once

#include <functional>

#include <ros/ros.h>

namespace quadcopter_sim_test
{
/// Spins until `done()` or `timeout` wall seconds; returns done() at the end.
inline bool waitFor(const std::function<bool()>& done, double timeout, double poll = 0.001)
{
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < deadline)
  {
    ros::spinOnce();
    if (done())
      return true;
    ros::WallDuration(poll).sleep();
  }
  ros::spinOnce();
  return done();
}

/// Spins for `seconds` of wall time.
inline void spinFor(double seconds, double poll = 0.001)
{
  waitFor([] { return false; }, seconds, poll);
}

}  // namespace quadcopter_sim_test
