// The engine's pieces that need no master: the input queue and the bag sink.
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include "quadcopter_sim/ros/sinks/bag_sink.h"
#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/engine/lockstep_pacer.h"
#include "quadcopter_sim/ros/sinks/bag_writer.h"
#include "quadcopter_sim/ros/engine/input_queue.h"
#include "quadcopter_sim/ros/sinks/markers.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
using Queue = InputQueue<int>;

std::vector<int> inputs(const std::vector<Queue::Entry>& entries)
{
  std::vector<int> values;
  for (const auto& e : entries)
    values.push_back(e.input);
  return values;
}

TEST(InputQueue, CommitHandsOverTheStepsBeforeItsTargetInStepOrder)
{
  Queue queue;
  queue.push(1, [](const int&, std::uint64_t) { return 5; }, false);
  queue.push(2, [](const int&, std::uint64_t) { return 2; }, false);
  queue.push(3, [](const int&, std::uint64_t) { return 5; }, false);  // same step: after the first one
  queue.push(4, [](const int&, std::uint64_t) { return 9; }, false);
  std::vector<Queue::Entry> out;
  queue.commit(6, &out);
  EXPECT_EQ(inputs(out), (std::vector<int> { 2, 1, 3 }));
  EXPECT_EQ(out[0].step, 2u);
  EXPECT_EQ(out[1].step, 5u);
  EXPECT_EQ(queue.size(), 1u);
  EXPECT_EQ(queue.open(), 6u);
}

TEST(InputQueue, APushNeverLandsOnACommittedStep)
{
  Queue queue;
  std::vector<Queue::Entry> out;
  queue.commit(10, &out);
  std::uint64_t seen = 0;
  // The stamp sees the open step; an earlier answer is raised to it.
  EXPECT_EQ(queue.push(1, [&](const int&, std::uint64_t open) { seen = open; return 3; }, false), 10u);
  EXPECT_EQ(seen, 10u);
  EXPECT_EQ(queue.push(2, [](const int&, std::uint64_t) { return 12; }, false), 12u);
  EXPECT_EQ(queue.push(3, false), 10u);
  // take() hands over up to and including the step done, without moving the open step.
  queue.take(10, &out);
  EXPECT_EQ(inputs(out), (std::vector<int> { 1, 3 }));
  EXPECT_EQ(queue.open(), 10u);
}

TEST(InputQueue, RewindMovesLaterInputsToThePauseStep)
{
  Queue queue;
  std::vector<Queue::Entry> out;
  queue.commit(10, &out);
  queue.push(1, [](const int&, std::uint64_t) { return 12; }, false);
  queue.push(2, [](const int&, std::uint64_t) { return 11; }, false);
  queue.rewind(7);
  EXPECT_EQ(queue.open(), 7u);
  EXPECT_EQ(queue.push(3, false), 7u);
  queue.take(7, &out);
  EXPECT_EQ(inputs(out), (std::vector<int> { 2, 1, 3 }));  // order by step, then by push
  for (const auto& e : out)
    EXPECT_EQ(e.step, 7u);
  queue.rewind(9);  // not before the open step: nothing changes
  EXPECT_EQ(queue.open(), 7u);
}

TEST(InputQueue, AWakeIsNotLostAndTheDeadlineEndsAWait)
{
  Queue queue;
  const auto soon = [] { return std::chrono::steady_clock::now() + std::chrono::milliseconds(20); };
  EXPECT_FALSE(queue.waitUntil(soon()));
  queue.push(1, false);  // no wake asked for
  EXPECT_FALSE(queue.waitUntil(soon()));
  queue.push(2, true);  // before the wait: the wait returns at once
  EXPECT_TRUE(queue.waitUntil(std::chrono::steady_clock::now() + std::chrono::hours(1)));
  std::thread other([&] { queue.notify(); });
  EXPECT_TRUE(queue.waitUntil(std::chrono::steady_clock::now() + std::chrono::hours(1)));
  other.join();
  std::vector<Queue::Entry> removed;
  queue.removeIf([](const Queue::Entry& e) { return e.input == 1; }, &removed);
  EXPECT_EQ(inputs(removed), std::vector<int> { 1 });
  EXPECT_EQ(queue.size(), 1u);
}

VehicleDescription vehicle(const std::string& name)
{
  VehicleDescription d;
  d.ns = "/" + name;
  d.base_frame = name + "/base_link";
  d.marker_ns = d.ns;
  return d;
}

StepOutput stepOf(std::uint64_t step, std::size_t vehicles, bool imu_only)
{
  StepOutput out;
  out.step = step;
  out.time = 0.01 * static_cast<double>(step + 1);  // record times from 0.01 s (a bag holds no 0)
  out.stamp = ros::Time(0, 0) + ros::Duration(out.time);
  out.vehicles.resize(vehicles);
  for (std::size_t i = 0; i < vehicles; ++i)
  {
    VehicleOutput& v = out.vehicles[i];
    v.sample.state.position.x() = static_cast<double>(i);
    v.sample.state.position.z() = out.time;
    v.due.imu = true;
    v.sample.has_imu = true;  // as Vehicle::sample() marks a due IMU sample (a fault may not)
    v.due.odom = v.due.tf = v.due.rotor_speeds = v.due.markers = !imu_only;
  }
  return out;
}

TEST(BagSink, WritesEveryVehicleWithOneTfAndOneMarkerArrayPerStep)
{
  const std::string path = testing::TempDir() + "bag_sink.bag";
  const ImuModel imu_model(ImuNoiseParameters(), 200.0, 0);
  const OdometryNoiseModel odometry_model(OdometryNoiseParameters(), 0);
  for (const bool thread : { false, true })
  {
    SCOPED_TRACE(thread ? "writer thread" : "one thread");
    BagSinkOptions options;
    options.vehicles = { VehicleBagTopics::under("/a"), VehicleBagTopics::under("/b") };
    options.markers_topic = "/markers";
    options.streams.markers = true;
    options.writer_thread = thread;
    std::uint64_t handed = 0;
    {
      BagWriter bag(path);
      BagSink sink(&bag, options, { vehicle("a"), vehicle("b") });
      for (std::uint64_t k = 0; k < 300; ++k)  // more than a ring of batches
      {
        StepOutput out = stepOf(k, 2, k % 2 == 1);
        for (VehicleOutput& v : out.vehicles)
        {
          v.imu_model = &imu_model;
          v.odometry_model = &odometry_model;
        }
        sink.write(out);
      }
      sink.finish();
      handed = sink.messages();
      bag.close();
    }
    // Per vehicle: 150 odom, 300 imu, 150 rotor_speeds; 150 /tf and /markers.
    EXPECT_EQ(handed, 2u * (150 + 300 + 150) + 150 + 150);
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    for (const std::string topic : { "/a/odom", "/b/odom", "/a/rotor_speeds", "/b/rotor_speeds", "/tf", "/markers" })
      EXPECT_EQ(rosbag::View(bag, rosbag::TopicQuery(topic)).size(), 150u) << topic;
    EXPECT_EQ(rosbag::View(bag, rosbag::TopicQuery("/a/imu")).size(), 300u);
    EXPECT_EQ(rosbag::View(bag, rosbag::TopicQuery("/a/odometry_sensor/odom")).size(), 0u);  // never due
    ros::Time previous;
    for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/tf")))
    {
      const auto tf = m.instantiate<tf2_msgs::TFMessage>();
      ASSERT_TRUE(tf);
      ASSERT_EQ(tf->transforms.size(), 2u);
      EXPECT_EQ(tf->transforms[1].child_frame_id, "b/base_link");
      EXPECT_EQ(tf->transforms[1].transform.translation.x, 1.0);
      EXPECT_EQ(tf->transforms[0].header.stamp, m.getTime());
      EXPECT_GT(m.getTime(), previous);  // strictly increasing
      previous = m.getTime();
    }
    for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/markers")))
    {
      const auto markers = m.instantiate<visualization_msgs::MarkerArray>();
      ASSERT_TRUE(markers);
      ASSERT_EQ(markers->markers.size(), 2u * kAirframeMarkerCount);
      EXPECT_EQ(markers->markers.back().ns, "/b");
    }
  }
}

TEST(BagSink, PassesAFaultsGarbageAndDelayedStampsAndSkipsWhatAFaultHeldBack)
{
  // Sensor faults (Vehicle::sample()): a garbage sample's NaN / +Inf / -1e30 go into the
  // messages as they are; a sample held back (has_ false) is not written; a delayed one
  // carries the stamp of its measurement.
  const std::string path = testing::TempDir() + "bag_sink_faults.bag";
  const ImuModel imu_model(ImuNoiseParameters(), 200.0, 0);
  const OdometryNoiseModel odometry_model(OdometryNoiseParameters(), 0);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  BagSinkOptions options;
  options.vehicles = { VehicleBagTopics::under("/a") };
  {
    BagWriter bag(path);
    BagSink sink(&bag, options, { vehicle("a") });
    for (std::uint64_t k = 0; k < 10; ++k)
    {
      StepOutput out = stepOf(k, 1, true);
      VehicleOutput& v = out.vehicles[0];
      v.imu_model = &imu_model;
      v.odometry_model = &odometry_model;
      v.sample.step = v.sample.imu_step = k;
      v.sample.sensor_stamps = true;  // as under a sensor fault: the samples' own stamps
      v.sample.has_imu = k % 3 != 1;
      v.sample.imu.angular_velocity.setConstant(nan);
      v.sample.imu.linear_acceleration.setConstant(inf);
      v.sample.imu.orientation.coeffs().setConstant(-1e30);
      v.due.odometry_sensor = v.sample.has_odometry_sensor = true;
      v.sample.odometry_sensor_step = k == 0 ? 0 : k - 1;  // delayed by one step of 0.01 s
      v.sample.odometry_sensor_time = out.time - (k == 0 ? 0.0 : 0.01);
      v.sample.odometry_sensor.position.setConstant(nan);
      v.sample.odometry_sensor.linear_velocity.setConstant(-inf);
      sink.write(out);
    }
    sink.finish();
    bag.close();
  }
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  std::size_t imu = 0, odometry = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/a/imu")))
  {
    const auto message = m.instantiate<sensor_msgs::Imu>();
    ASSERT_TRUE(message);
    EXPECT_TRUE(std::isnan(message->angular_velocity.x));
    EXPECT_EQ(message->linear_acceleration.z, inf);
    EXPECT_EQ(message->orientation.w, -1e30);
    EXPECT_EQ(message->header.stamp, m.getTime());
    ++imu;
  }
  EXPECT_EQ(imu, 7u);  // steps 1, 4 and 7 held back
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery("/a/odometry_sensor/odom")))
  {
    const auto message = m.instantiate<nav_msgs::Odometry>();
    ASSERT_TRUE(message);
    EXPECT_TRUE(std::isnan(message->pose.pose.position.y));
    EXPECT_EQ(message->twist.twist.linear.x, -inf);
    EXPECT_NEAR((m.getTime() - message->header.stamp).toSec(), odometry == 0 ? 0.0 : 0.01, 1e-9);
    ++odometry;
  }
  EXPECT_EQ(odometry, 10u);
}

TEST(BagSink, RecordsOnlyTheSelectedStreams)
{
  const std::string path = testing::TempDir() + "bag_sink_selected.bag";
  const ImuModel imu_model(ImuNoiseParameters(), 200.0, 0);
  BagSinkOptions options;
  options.vehicles = { VehicleBagTopics::under("/a") };
  options.streams = DueOutputs();
  options.streams.odom = true;
  options.streams.clock = true;
  {
    BagWriter bag(path);
    BagSink sink(&bag, options, { vehicle("a") });
    for (std::uint64_t k = 0; k < 10; ++k)
    {
      StepOutput out = stepOf(k, 1, k % 2 == 1);
      out.vehicles[0].imu_model = &imu_model;
      out.clock = true;
      sink.write(out);
    }
    sink.finish();
    EXPECT_EQ(sink.messages(), 5u + 10u);
    bag.close();
  }
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  EXPECT_EQ(rosbag::View(bag, rosbag::TopicQuery("/a/odom")).size(), 5u);
  EXPECT_EQ(rosbag::View(bag, rosbag::TopicQuery("/clock")).size(), 10u);
  EXPECT_EQ(rosbag::View(bag).size(), 15u);
}

/// Keeps what the engine hands out.
class RecordingSink : public OutputSink
{
 public:
  void write(const StepOutput& outputs) override { steps.push_back(outputs); }
  std::vector<StepOutput> steps;
};

Engine oneVehicleEngine()
{
  std::vector<Vehicle> vehicles;
  vehicles.emplace_back(VehicleConfig());
  return Engine(std::move(vehicles), { vehicle("a") }, EngineOptions());
}

void expectSameState(const State& a, const State& b)
{
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.orientation.coeffs(), b.orientation.coeffs());
  EXPECT_EQ(a.body_rates, b.body_rates);
  EXPECT_EQ(a.rotor_speeds, b.rotor_speeds);
}

/// A Vehicle stepped by hand, taking `command` before physics step `at` + 1.
State byHand(std::uint64_t steps, std::uint64_t at, const Eigen::Vector4d& command)
{
  Vehicle v { VehicleConfig() };
  for (std::uint64_t n = 0; n < steps; ++n)
  {
    if (n == at)
      v.setCommand(command);
    v.step();
  }
  return v.state();
}

TEST(Engine, AnInputTakesEffectAtExactlyItsStep)
{
  const Eigen::Vector4d takeoff = Eigen::Vector4d::Constant(700.0);
  Engine engine(oneVehicleEngine());
  RecordingSink sink;
  engine.addSink(&sink);
  EngineInput input;
  input.kind = EngineInput::Kind::kCommand;
  input.command = takeoff;
  engine.queue().push(input, [](const EngineInput&, std::uint64_t) { return 5; }, false);
  engine.begin();
  engine.advance(7);  // in two batches, as a pacer would
  engine.advance(40);
  EXPECT_EQ(engine.steps(), 40u);
  expectSameState(engine.vehicle(0).state(), byHand(40, 5, takeoff));
  // One step later is another trajectory: the check can fail.
  EXPECT_NE(byHand(40, 6, takeoff).velocity, byHand(40, 5, takeoff).velocity);
  // The outputs: every stream at step 0, then by the schedule (imu every 5 steps).
  ASSERT_FALSE(sink.steps.empty());
  EXPECT_EQ(sink.steps.front().step, 0u);
  EXPECT_TRUE(sink.steps.front().vehicles[0].due.odom);
  EXPECT_EQ(sink.steps.back().step, 40u);
  EXPECT_EQ(sink.steps.size(), 9u);  // steps 0, 5, ..., 40
}

/// The steps at which `sink` got a changed fault set, and the number of faults each had.
std::vector<std::pair<std::uint64_t, std::size_t>> faultChanges(const RecordingSink& sink)
{
  std::vector<std::pair<std::uint64_t, std::size_t>> changes;
  for (const StepOutput& out : sink.steps)
    if (out.vehicles[0].faults_changed)
      changes.emplace_back(out.step, out.vehicles[0].faults.size());
  return changes;
}

TEST(Engine, AFaultChangeGoesOutWithTheFirstStateItActedOn)
{
  // rotor/1 at half efficiency from step 10 for 5 steps (the schedule); rotor/3 off
  // injected after step 20 (an input of that step), cleared after step 30.
  VehicleConfig config;
  ScheduledFault scheduled;
  scheduled.at = 0.010;
  scheduled.fault.target = FaultTarget::kRotor1;
  scheduled.fault.type = FaultType::kEfficiency;
  scheduled.fault.value[0] = 0.5;
  scheduled.fault.value_count = 1;
  scheduled.fault.duration = 0.005;
  config.faults.push_back(scheduled);
  std::vector<Vehicle> vehicles;
  vehicles.emplace_back(config);
  Engine engine(std::move(vehicles), { vehicle("a") }, EngineOptions());
  RecordingSink sink;
  engine.addSink(&sink);
  Fault off;
  off.target = FaultTarget::kRotor3;
  off.type = FaultType::kOff;
  engine.queue().push(EngineInput { EngineInput::Kind::kCall, 0, Eigen::Vector4d::Zero(), false,
                                    [off](Engine& e) { EXPECT_TRUE(e.vehicle(0).injectFault(off).applied()); } },
                      [](const EngineInput&, std::uint64_t) { return 20; }, false);
  engine.queue().push(EngineInput { EngineInput::Kind::kCall, 0, Eigen::Vector4d::Zero(), false,
                                    [](Engine& e) { e.vehicle(0).clearFaults(); } },
                      [](const EngineInput&, std::uint64_t) { return 30; }, false);
  engine.begin();
  engine.advance(13);
  engine.advance(40);
  // At the start (the empty set), then one step after each change, also between the
  // steps with outputs due (every 5th).
  const std::vector<std::pair<std::uint64_t, std::size_t>> expected = { { 0, 0 }, { 11, 1 }, { 16, 0 },
                                                                         { 21, 1 }, { 31, 0 } };
  EXPECT_EQ(faultChanges(sink), expected);
  for (const StepOutput& out : sink.steps)
  {
    const VehicleOutput& v = out.vehicles[0];
    EXPECT_EQ(v.faults_initial, out.step == 0) << out.step;
    if (out.step == 11)
    {
      EXPECT_FALSE(v.due.odom);  // a step without outputs: only the faults
      EXPECT_EQ(v.faults[0].since, 0.010);
      EXPECT_EQ(v.faults[0].fault.target, FaultTarget::kRotor1);
    }
    if (out.step == 21)
    {
      EXPECT_EQ(v.faults[0].fault.target, FaultTarget::kRotor3);
    }
  }
}

TEST(Engine, APauseInsideABatchStopsThereAndLaterInputsWaitForIt)
{
  const Eigen::Vector4d takeoff = Eigen::Vector4d::Constant(700.0);
  Engine engine(oneVehicleEngine());
  engine.queue().push(
      EngineInput { EngineInput::Kind::kCall, 0, Eigen::Vector4d::Zero(), false,
                    [](Engine& e) { e.setPausedOnPhysicsThread(true); } },
      [](const EngineInput&, std::uint64_t) { return 3; }, false);
  EngineInput command;
  command.kind = EngineInput::Kind::kCommand;
  command.command = takeoff;
  engine.queue().push(command, [](const EngineInput&, std::uint64_t) { return 8; }, false);
  engine.begin();
  engine.advance(10);
  EXPECT_TRUE(engine.paused());
  EXPECT_EQ(engine.steps(), 3u);
  // Pushed now, while paused: at the pause step too.
  EXPECT_EQ(engine.queue().push(EngineInput(), false), 3u);
  engine.setPausedOnPhysicsThread(false);
  engine.advance(30);
  EXPECT_EQ(engine.steps(), 30u);
  expectSameState(engine.vehicle(0).state(), byHand(30, 3, takeoff));
}

TEST(Engine, StepHooksRunAroundEveryPhysicsStep)
{
  // Records the vehicles' step count before and after every physics step.
  struct Recorder : StepHook
  {
    std::vector<std::uint64_t> before, after;
    void beforeStep(std::vector<Vehicle>& vehicles) override { before.push_back(vehicles.at(0).stepCount()); }
    void afterStep(std::vector<Vehicle>& vehicles) override { after.push_back(vehicles.at(0).stepCount()); }
  } recorder;
  Engine engine(oneVehicleEngine());
  engine.setStepHook(&recorder);
  engine.begin();
  engine.advance(3);
  EXPECT_EQ(recorder.before, (std::vector<std::uint64_t> { 0, 1, 2 }));
  EXPECT_EQ(recorder.after, (std::vector<std::uint64_t> { 1, 2, 3 }));
  EXPECT_EQ(engine.steps(), 3u);
}

TEST(LockstepPacer, APeriodNeedsACommandOfEveryVehicle)
{
  LockstepPacer pacer(10, 2);
  EngineInput a;
  a.kind = EngineInput::Kind::kCommand;
  a.advances_period = true;
  EngineInput b = a;
  b.vehicle = 1;
  EXPECT_EQ(pacer.stamp(a, 0), 0u);
  EXPECT_EQ(pacer.stamp(a, 0), 10u);  // a burst: the next period
  EXPECT_EQ(pacer.stamp(b, 0), 0u);
  EXPECT_EQ(pacer.stamp(b, 20), 20u);  // periods before the open step are gone
  EngineInput rejected = a;
  rejected.advances_period = false;  // a command the vehicle would refuse: no period
  EXPECT_EQ(pacer.stamp(rejected, 20), 20u);
  EXPECT_EQ(pacer.stamp(a, 20), 20u);
  EXPECT_TRUE(pacer.wakeFor(a));
  EXPECT_FALSE(pacer.wakeFor(rejected));
}

TEST(LockstepPacer, OnlyTheVehiclesThatNeedACommandPaceThePeriods)
{
  // Vehicle 1 is flown by an in-process controller: its commands are no periods.
  LockstepPacer pacer(10, 3);
  EXPECT_THROW(pacer.setNeedsCommand({ true, false }), std::invalid_argument);
  pacer.setNeedsCommand({ true, false, true });
  EXPECT_FALSE(pacer.needsCommand(1));
  EngineInput a;
  a.kind = EngineInput::Kind::kCommand;
  a.advances_period = true;
  EngineInput b = a, c = a;
  b.vehicle = 1;
  c.vehicle = 2;
  EXPECT_FALSE(pacer.ready(0));
  EXPECT_EQ(pacer.stamp(b, 0), 0u);
  EXPECT_EQ(pacer.stamp(b, 0), 0u);  // not queued as periods: at once, every time
  EXPECT_FALSE(pacer.ready(0));
  EXPECT_EQ(pacer.stamp(a, 0), 0u);
  EXPECT_FALSE(pacer.ready(0));  // vehicle 2 has none yet
  EXPECT_EQ(pacer.stamp(c, 0), 0u);
  EXPECT_TRUE(pacer.ready(0));
  EXPECT_FALSE(pacer.ready(1));
  // Without a mask every vehicle needs one (the single node, a swarm without controllers).
  LockstepPacer all(10, 2);
  EXPECT_EQ(all.stamp(a, 0), 0u);
  EXPECT_FALSE(all.ready(0));
  EXPECT_EQ(all.stamp(b, 0), 0u);
  EXPECT_TRUE(all.ready(0));
}

/// Vehicle `vehicle`'s command for its own lockstep period `period`: above hover, a
/// little different each period, so a command taken at another period shows.
Eigen::Vector4d periodCommand(std::size_t vehicle, std::uint64_t period)
{
  const double hover = Parameters().hoverRotorSpeed();
  const double f = 1.05 + 0.01 * static_cast<double>(period % 7) + 0.005 * static_cast<double>(vehicle);
  return Eigen::Vector4d(f * hover, f * hover, (f + 0.002) * hover, f * hover);
}

/// Two vehicles in lockstep (10 steps a period), the pacer's loop run by hand: vehicle
/// 0 sends each period's command, vehicle 1 a burst of its first six, then one per
/// period of its own time. With `pause`, vehicle 1 is paused from period 3 to period
/// 11 and gets its seventh command while paused. The states after `periods` periods;
/// `outputs` gets the engine's outputs.
std::vector<State> lockstepRun(bool pause, std::uint64_t periods, std::vector<StepOutput>* outputs)
{
  std::vector<Vehicle> vehicles;
  vehicles.emplace_back(VehicleConfig());
  vehicles.emplace_back(VehicleConfig());
  Engine engine(std::move(vehicles), { vehicle("a"), vehicle("b") }, EngineOptions());
  LockstepPacer pacer(10, 2);
  engine.setPacer(&pacer);
  RecordingSink sink;
  engine.addSink(&sink);
  engine.begin();
  for (std::uint64_t q = 0; q < 6; ++q)
    engine.submitCommand(1, periodCommand(1, q));
  for (std::uint64_t period = 0; period < periods; ++period)
  {
    if (pause && period == 3)
      engine.setVehiclePausedOnPhysicsThread(1, true);
    if (pause && period == 5)
      engine.submitCommand(1, periodCommand(1, 6));  // while paused: kept for its own period 6
    if (pause && period == 11)
      engine.setVehiclePausedOnPhysicsThread(1, false);
    engine.submitCommand(0, periodCommand(0, period));
    const std::uint64_t own = engine.vehicle(1).ownStepCount() / 10;
    if (!engine.vehicle(1).paused() && own >= 6 && !(pause && own == 6))
      engine.submitCommand(1, periodCommand(1, own));
    EXPECT_TRUE(engine.queue().locked([&] { return pacer.ready(period); })) << "period " << period << " held back";
    engine.advance((period + 1) * 10);
    engine.applyDue();
  }
  *outputs = sink.steps;
  return { engine.vehicle(0).state(), engine.vehicle(1).state() };
}

TEST(LockstepPacer, APausedVehicleHoldsNoPeriodBackAndGoesOnWithItsCommandsShifted)
{
  std::vector<StepOutput> outputs, reference_outputs;
  const std::vector<State> paused = lockstepRun(true, 20, &outputs);
  // Vehicle 1 ran 12 of the 20 periods: as 12 periods without the pause.
  const std::vector<State> reference = lockstepRun(false, 20, &reference_outputs);
  const std::vector<State> reference_12 = lockstepRun(false, 12, &reference_outputs);
  expectSameState(paused[0], reference[0]);
  expectSameState(paused[1], reference_12[1]);
  EXPECT_GT(paused[1].position.z(), 0.01);  // it flew
  // A period late would be another state: the check can fail.
  const std::vector<State> reference_13 = lockstepRun(false, 13, &reference_outputs);
  EXPECT_NE(reference_13[1].position, reference_12[1].position);
  // Nothing of vehicle 1 while paused; vehicle 0 as always.
  std::size_t held = 0, after = 0;
  for (const StepOutput& out : outputs)
  {
    ASSERT_EQ(out.vehicles.size(), 2u);
    if (out.step > 30 && out.step <= 110)
    {
      EXPECT_FALSE(out.vehicles[1].any()) << "step " << out.step;
      EXPECT_TRUE(out.vehicles[0].any());
      ++held;
    }
    else if (out.step > 110)
      after += out.vehicles[1].any() ? 1 : 0;
  }
  EXPECT_EQ(held, 16u);  // steps 35, 40, ..., 110
  EXPECT_EQ(after, 18u);  // steps 115, ..., 200
}

TEST(LockstepPacer, WhileEveryVehicleThatNeedsACommandIsPausedThePeriodsWait)
{
  std::vector<Vehicle> vehicles;
  vehicles.emplace_back(VehicleConfig());
  vehicles.emplace_back(VehicleConfig());
  Engine engine(std::move(vehicles), { vehicle("a"), vehicle("b") }, EngineOptions());
  LockstepPacer pacer(10, 2);
  pacer.setNeedsCommand({ true, false });  // vehicle 1: an in-process controller's
  engine.setPacer(&pacer);
  EXPECT_FALSE(pacer.ready(0));
  engine.setVehiclePausedOnPhysicsThread(0, true);
  EXPECT_FALSE(pacer.ready(0));  // nothing paces the periods
  engine.setVehiclePausedOnPhysicsThread(0, false);
  engine.submitCommand(0, periodCommand(0, 0));
  EXPECT_TRUE(pacer.ready(0));
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
