// ThreadedSink: the outputs reach the inner sink whole, in step order, the same as
// written directly; a full ring makes the writer wait; finish() drains first.
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/ros/engine/engine.h"
#include "quadcopter_sim/ros/sinks/threaded_sink.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
namespace
{
/// Keeps what it is handed, and whether (and after how many outputs) it was finished.
class Recorder : public OutputSink
{
 public:
  void write(const StepOutput& outputs) override { steps.push_back(outputs); }
  void finish() override { finished_after = steps.size(); }
  std::vector<StepOutput> steps;
  std::size_t finished_after = 0;
};

/// Three noisy vehicles under different commands, each with its own seed.
Engine noisyEngine()
{
  std::vector<Vehicle> vehicles;
  std::vector<VehicleDescription> descriptions;
  for (int i = 0; i < 3; ++i)
  {
    VehicleConfig c;
    c.seed = 11 + static_cast<std::uint64_t>(i);
    c.imu_noise.gyroscope.noise_density = Eigen::Vector3d::Constant(0.01);
    c.imu_noise.accelerometer.noise_density = Eigen::Vector3d::Constant(0.02);
    c.odometry_noise.position_noise = Eigen::Vector3d::Constant(0.05);
    c.outputs.odometry_sensor_enabled = true;
    c.initial_state.position = Eigen::Vector3d(2.0 * i, 0.0, 1.0);
    vehicles.emplace_back(c);
    vehicles.back().setCommand(Eigen::Vector4d::Constant(600.0 + 20.0 * i));
    VehicleDescription d;
    d.ns = "/v" + std::to_string(i);
    descriptions.push_back(d);
  }
  return Engine(std::move(vehicles), std::move(descriptions), EngineOptions());
}

std::vector<StepOutput> run(OutputSink* sink, Recorder* recorder, std::uint64_t steps)
{
  Engine engine(noisyEngine());
  engine.addSink(sink);
  engine.begin();
  for (std::uint64_t target = 7; target < steps; target += 7)
    engine.advance(target);
  engine.advance(steps);
  engine.finishSinks();
  return recorder->steps;
}

void expectSame(const StepOutput& a, const StepOutput& b)
{
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.stamp, b.stamp);
  EXPECT_EQ(a.clock, b.clock);
  ASSERT_EQ(a.vehicles.size(), b.vehicles.size());
  for (std::size_t i = 0; i < a.vehicles.size(); ++i)
  {
    const VehicleOutput& x = a.vehicles[i];
    const VehicleOutput& y = b.vehicles[i];
    EXPECT_EQ(x.due.odom, y.due.odom);
    EXPECT_EQ(x.due.imu, y.due.imu);
    EXPECT_EQ(x.due.tf, y.due.tf);
    EXPECT_EQ(x.due.rotor_speeds, y.due.rotor_speeds);
    EXPECT_EQ(x.due.odometry_sensor, y.due.odometry_sensor);
    EXPECT_EQ(x.imu_model == nullptr, y.imu_model == nullptr);
    EXPECT_EQ(x.sample.step, y.sample.step);
    EXPECT_EQ(x.sample.state.position, y.sample.state.position);
    EXPECT_EQ(x.sample.state.velocity, y.sample.state.velocity);
    EXPECT_EQ(x.sample.state.orientation.coeffs(), y.sample.state.orientation.coeffs());
    EXPECT_EQ(x.sample.state.rotor_speeds, y.sample.state.rotor_speeds);
    EXPECT_EQ(x.sample.has_imu, y.sample.has_imu);
    EXPECT_EQ(x.sample.imu.angular_velocity, y.sample.imu.angular_velocity);
    EXPECT_EQ(x.sample.imu.linear_acceleration, y.sample.imu.linear_acceleration);
    EXPECT_EQ(x.sample.has_odometry_sensor, y.sample.has_odometry_sensor);
    EXPECT_EQ(x.sample.odometry_sensor.position, y.sample.odometry_sensor.position);
  }
}

TEST(ThreadedSink, HandsOnEveryOutputInStepOrderAsWrittenDirectly)
{
  constexpr std::uint64_t kSteps = 200;
  Recorder direct;
  const std::vector<StepOutput> expected = run(&direct, &direct, kSteps);
  // The run has outputs, noisy ones among them (else the comparison would prove little).
  ASSERT_GT(expected.size(), 20u);
  bool noisy = false;
  for (const StepOutput& s : expected)
    noisy = noisy || (s.vehicles[0].sample.has_imu && !s.vehicles[0].sample.imu.angular_velocity.isZero(0.0));
  EXPECT_TRUE(noisy);
  for (std::size_t depth : { 1u, 4u })
  {
    Recorder inner;
    ThreadedSink threaded(&inner, depth);
    const std::vector<StepOutput> got = run(&threaded, &inner, kSteps);
    EXPECT_EQ(threaded.written(), expected.size());
    EXPECT_EQ(inner.finished_after, expected.size());  // finish() came after the last output
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t k = 0; k < got.size(); ++k)
      expectSame(got[k], expected[k]);
  }
}

/// Blocks in write() until opened.
class Gate : public OutputSink
{
 public:
  void write(const StepOutput& outputs) override
  {
    std::unique_lock<std::mutex> lock(mutex_);
    ++entered_;
    entered_cv_.notify_all();
    open_cv_.wait(lock, [this] { return open_; });
    steps.push_back(outputs.step);
  }
  void waitEntered(int n)
  {
    std::unique_lock<std::mutex> lock(mutex_);
    entered_cv_.wait(lock, [this, n] { return entered_ >= n; });
  }
  void open()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    open_ = true;
    open_cv_.notify_all();
  }
  std::vector<std::uint64_t> steps;

 private:
  std::mutex mutex_;
  std::condition_variable entered_cv_, open_cv_;
  int entered_ = 0;
  bool open_ = false;
};

TEST(ThreadedSink, AFullRingMakesTheWriterWaitAndLosesNothing)
{
  Gate gate;
  ThreadedSink threaded(&gate, 2);
  StepOutput out;
  out.step = 1;
  threaded.write(out);  // taken by the thread, which blocks in the gate
  gate.waitEntered(1);
  out.step = 2;
  threaded.write(out);  // the ring (2) is full now
  std::atomic<bool> returned { false };
  std::thread writer(
      [&]
      {
        StepOutput third;
        third.step = 3;
        threaded.write(third);
        returned = true;
      });
  while (threaded.waits() == 0)  // the third write waits for a free slot
    std::this_thread::yield();
  EXPECT_FALSE(returned);
  gate.open();
  writer.join();
  threaded.finish();
  EXPECT_TRUE(returned);
  EXPECT_EQ(threaded.waits(), 1u);
  EXPECT_EQ(gate.steps, (std::vector<std::uint64_t> { 1, 2, 3 }));
}

TEST(ThreadedSink, TheDestructorWritesWhatIsLeft)
{
  Recorder inner;
  {
    ThreadedSink threaded(&inner, 3);
    for (std::uint64_t k = 0; k < 10; ++k)
    {
      StepOutput out;
      out.step = k;
      threaded.write(out);
    }
  }
  ASSERT_EQ(inner.steps.size(), 10u);
  for (std::uint64_t k = 0; k < 10; ++k)
    EXPECT_EQ(inner.steps[k].step, k);
  EXPECT_EQ(inner.finished_after, 0u);  // the destructor writes, it does not finish
}

TEST(ThreadedSink, NeedsASink)
{
  EXPECT_THROW(ThreadedSink(nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace ros_adapter
}  // namespace quadcopter_sim
