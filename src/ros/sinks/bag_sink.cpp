#include "quadcopter_sim/ros/sinks/bag_sink.h"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosgraph_msgs/Clock.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <sensor_msgs/FluidPressure.h>
#include <sensor_msgs/MagneticField.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/Range.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include "quadcopter_sim/RotorSpeeds.h"
#include "quadcopter_sim/ros/config/parameter_table.h"
#include "quadcopter_sim/ros/sinks/bag_writer.h"
#include "quadcopter_sim/FaultState.h"
#include "quadcopter_sim/ros/interface/conversions.h"
#include "quadcopter_sim/ros/sinks/markers.h"

namespace quadcopter_sim
{
namespace ros_adapter
{
VehicleBagTopics VehicleBagTopics::under(const std::string& ns)
{
  const std::string prefix = withSlash(ns);
  return { prefix + "odom",     prefix + "imu",      prefix + "rotor_speeds",  prefix + "odometry_sensor/odom",
           prefix + "gnss/fix", prefix + "gnss/vel", prefix + "baro/pressure", prefix + "mag",
           prefix + "range",    prefix + "faults" };
}

namespace
{
/// One vehicle's messages of one step.
struct VehicleSlot
{
  bool odom = false, imu = false, rotor_speeds = false, odometry_sensor = false;
  bool gnss = false, baro = false, mag = false, range = false, faults = false;
  nav_msgs::Odometry odom_message;
  sensor_msgs::Imu imu_message;
  RotorSpeeds rotor_speeds_message;
  nav_msgs::Odometry odometry_sensor_message;
  sensor_msgs::NavSatFix gnss_fix_message;
  geometry_msgs::TwistWithCovarianceStamped gnss_vel_message;
  sensor_msgs::FluidPressure baro_message;
  sensor_msgs::MagneticField mag_message;
  sensor_msgs::Range range_message;
  FaultState faults_message;
};

/// The messages due after one physics step. The simulating thread fills them, the
/// writing thread writes them; slots are reused, so that in the steady state no
/// message is allocated.
struct StepSlot
{
  ros::Time record;
  std::vector<VehicleSlot> vehicles;
  bool tf = false, markers = false, clock = false, tf_static = false;
  tf2_msgs::TFMessage tf_message;
  tf2_msgs::TFMessage tf_static_message;
  visualization_msgs::MarkerArray markers_message;
  rosgraph_msgs::Clock clock_message;
};

/// What rosbag::Bag::write takes to name a stream: its topic.
struct RosbagKeys
{
  RosbagKeys(rosbag::Bag*, const BagSinkOptions& options)
    : vehicles(options.vehicles)
    , tf(options.tf_topic)
    , tf_static(options.tf_static_topic)
    , markers(options.markers_topic)
    , clock(options.clock_topic)
  {
  }
  std::vector<VehicleBagTopics> vehicles;
  std::string tf, tf_static, markers, clock;
};

/// What BagWriter::write takes: a typed connection per stream.
struct BagWriterKeys
{
  struct Vehicle
  {
    BagConnection<nav_msgs::Odometry> odom;
    BagConnection<sensor_msgs::Imu> imu;
    BagConnection<RotorSpeeds> rotor_speeds;
    BagConnection<nav_msgs::Odometry> odometry_sensor;
    BagConnection<sensor_msgs::NavSatFix> gnss_fix;
    BagConnection<geometry_msgs::TwistWithCovarianceStamped> gnss_vel;
    BagConnection<sensor_msgs::FluidPressure> baro;
    BagConnection<sensor_msgs::MagneticField> mag;
    BagConnection<sensor_msgs::Range> range;
    BagConnection<FaultState> faults;
  };
  BagWriterKeys(BagWriter* bag, const BagSinkOptions& options)
    : tf(bag->connection<tf2_msgs::TFMessage>(options.tf_topic))
    , tf_static(bag->connection<tf2_msgs::TFMessage>(options.tf_static_topic))
    , markers(bag->connection<visualization_msgs::MarkerArray>(options.markers_topic))
    , clock(bag->connection<rosgraph_msgs::Clock>(options.clock_topic))
  {
    // Connection ids are given at the first write, so streams never written leave
    // no trace in the file.
    for (const VehicleBagTopics& topics : options.vehicles)
      vehicles.push_back({ bag->connection<nav_msgs::Odometry>(topics.odom),
                           bag->connection<sensor_msgs::Imu>(topics.imu),
                           bag->connection<RotorSpeeds>(topics.rotor_speeds),
                           bag->connection<nav_msgs::Odometry>(topics.odometry_sensor),
                           bag->connection<sensor_msgs::NavSatFix>(topics.gnss_fix),
                           bag->connection<geometry_msgs::TwistWithCovarianceStamped>(topics.gnss_vel),
                           bag->connection<sensor_msgs::FluidPressure>(topics.baro),
                           bag->connection<sensor_msgs::MagneticField>(topics.mag),
                           bag->connection<sensor_msgs::Range>(topics.range),
                           bag->connection<FaultState>(topics.faults) });
  }
  std::vector<Vehicle> vehicles;
  BagConnection<tf2_msgs::TFMessage> tf;
  BagConnection<tf2_msgs::TFMessage> tf_static;
  BagConnection<visualization_msgs::MarkerArray> markers;
  BagConnection<rosgraph_msgs::Clock> clock;
};
}  // namespace

/// Hands slots to the bag, on the calling thread or on a writer thread.
class BagSink::Impl
{
 public:
  virtual ~Impl() = default;
  /// The slot for the next step with outputs; valid until commit().
  virtual StepSlot& next() = 0;
  virtual void commit() = 0;
  virtual void finish() = 0;
};

namespace
{
/// Writes steps into the bag (rosbag::Bag with RosbagKeys or BagWriter with
/// BagWriterKeys), in the order they were committed, either on the calling thread or
/// on a writer thread fed through a bounded ring of batches (the simulation waits
/// when the writer is kBatches batches behind: nothing is dropped), so that the
/// simulation and the message building run alongside the writing.
template <class Bag, class Keys>
class StepWriter : public BagSink::Impl
{
 public:
  StepWriter(Bag* bag, const BagSinkOptions& options, bool thread)
    : bag_(bag), keys_(bag, options), batches_(kBatches)
  {
    for (Batch& batch : batches_)
    {
      batch.steps.resize(kBatchSize);
      for (StepSlot& slot : batch.steps)
        slot.vehicles.resize(options.vehicles.size());
    }
    if (thread)
      thread_ = std::thread([this] { run(); });
  }

  StepWriter(const StepWriter&) = delete;
  StepWriter& operator=(const StepWriter&) = delete;

  ~StepWriter() override { stopThread(); }

  StepSlot& next() override { return batches_[filled_ % kBatches].steps[used_]; }

  void commit() override
  {
    if (++used_ == kBatchSize)
      handOver();
  }

  void finish() override
  {
    if (used_ > 0)
      handOver();
    stopThread();
    if (error_)
      std::rethrow_exception(error_);
  }

 private:
  static constexpr std::size_t kBatchSize = 64, kBatches = 8;

  struct Batch
  {
    std::vector<StepSlot> steps;
    std::size_t size = 0;
  };

  void stopThread()
  {
    if (!thread_.joinable())
      return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    ready_.notify_one();
    thread_.join();
  }

  void writeBatch(const Batch& batch)
  {
    for (std::size_t i = 0; i < batch.size; ++i)
    {
      const StepSlot& o = batch.steps[i];
      for (std::size_t v = 0; v < o.vehicles.size(); ++v)
      {
        const VehicleSlot& s = o.vehicles[v];
        if (s.odom)
          bag_->write(keys_.vehicles[v].odom, o.record, s.odom_message);
        if (s.imu)
          bag_->write(keys_.vehicles[v].imu, o.record, s.imu_message);
      }
      if (o.tf_static)
        bag_->write(keys_.tf_static, o.record, o.tf_static_message);
      if (o.tf)
        bag_->write(keys_.tf, o.record, o.tf_message);
      for (std::size_t v = 0; v < o.vehicles.size(); ++v)
      {
        const VehicleSlot& s = o.vehicles[v];
        if (s.rotor_speeds)
          bag_->write(keys_.vehicles[v].rotor_speeds, o.record, s.rotor_speeds_message);
        if (s.odometry_sensor)
          bag_->write(keys_.vehicles[v].odometry_sensor, o.record, s.odometry_sensor_message);
        if (s.gnss)
        {
          bag_->write(keys_.vehicles[v].gnss_fix, o.record, s.gnss_fix_message);
          bag_->write(keys_.vehicles[v].gnss_vel, o.record, s.gnss_vel_message);
        }
        if (s.baro)
          bag_->write(keys_.vehicles[v].baro, o.record, s.baro_message);
        if (s.mag)
          bag_->write(keys_.vehicles[v].mag, o.record, s.mag_message);
        if (s.range)
          bag_->write(keys_.vehicles[v].range, o.record, s.range_message);
        if (s.faults)
          bag_->write(keys_.vehicles[v].faults, o.record, s.faults_message);
      }
      if (o.markers)
        bag_->write(keys_.markers, o.record, o.markers_message);
      if (o.clock)
        bag_->write(keys_.clock, o.record, o.clock_message);
    }
  }

  /// The current batch is complete: write it (no thread) or pass it to the writer
  /// and wait, if need be, until the next one is free.
  void handOver()
  {
    batches_[filled_ % kBatches].size = used_;
    used_ = 0;
    if (!thread_.joinable())
    {
      writeBatch(batches_[filled_ % kBatches]);
      return;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    ++filled_;
    ready_.notify_one();
    free_.wait(lock, [this] { return filled_ - written_ < kBatches || error_; });
    if (error_)
      std::rethrow_exception(error_);
  }

  void run()
  {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true)
    {
      ready_.wait(lock, [this] { return written_ < filled_ || done_; });
      if (written_ == filled_)
        return;  // done and everything written
      const Batch& batch = batches_[written_ % kBatches];
      lock.unlock();
      try
      {
        writeBatch(batch);
      }
      catch (...)
      {
        lock.lock();
        error_ = std::current_exception();
        free_.notify_one();
        return;
      }
      lock.lock();
      ++written_;
      free_.notify_one();
    }
  }

  Bag* bag_;
  const Keys keys_;
  std::vector<Batch> batches_;
  std::size_t used_ = 0;       // slots of the current batch filled (the simulating thread's own)
  std::uint64_t filled_ = 0;   // batches handed over; the current batch is filled_ % kBatches
  std::uint64_t written_ = 0;  // batches written; the writer's batch is written_ % kBatches
  std::mutex mutex_;           // guards filled_, written_, done_, error_ while the thread runs
  std::condition_variable ready_, free_;
  bool done_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};
}  // namespace

BagSink::BagSink(BagWriter* bag, BagSinkOptions options, std::vector<VehicleDescription> vehicles)
  : impl_(std::make_unique<StepWriter<BagWriter, BagWriterKeys>>(bag, options, options.writer_thread))
  , options_(std::move(options))
  , vehicles_(std::move(vehicles))
{
}

BagSink::BagSink(rosbag::Bag* bag, BagSinkOptions options, std::vector<VehicleDescription> vehicles)
  : impl_(std::make_unique<StepWriter<rosbag::Bag, RosbagKeys>>(bag, options, options.writer_thread))
  , options_(std::move(options))
  , vehicles_(std::move(vehicles))
{
}

BagSink::~BagSink() = default;

void BagSink::write(const StepOutput& out)
{
  const DueOutputs& record = options_.streams;
  StepSlot& slot = impl_->next();
  // A bag cannot hold a record time of 0; the messages keep their stamps.
  slot.record = std::max(out.stamp, ros::TIME_MIN);
  std::uint64_t count = 0;
  std::size_t transforms = 0;
  slot.markers = false;
  for (std::size_t i = 0; i < slot.vehicles.size(); ++i)
  {
    static const VehicleOutput kNothing;
    const VehicleOutput& v = i < out.vehicles.size() ? out.vehicles[i] : kNothing;
    const VehicleDescription& d = vehicles_[i];
    VehicleSlot& s = slot.vehicles[i];
    s.odom = v.due.odom && record.odom;
    // has_imu / has_odometry_sensor false: a fault held the sample back (off,
    // intermittent, delay); a delayed sample keeps the stamp of its measurement.
    s.imu = v.due.imu && v.sample.has_imu && record.imu;
    s.rotor_speeds = v.due.rotor_speeds && record.rotor_speeds;
    s.odometry_sensor = v.due.odometry_sensor && v.sample.has_odometry_sensor && record.odometry_sensor;
    if (s.odom)
      s.odom_message = toOdometry(v.sample.state, out.stamp, d.world_frame, d.base_frame);
    if (s.imu)
      s.imu_message =
          toImu(v.sample.imu, *v.imu_model,
                v.sample.imuStep() == v.sample.step ? out.stamp : stampAt(out.origin, v.sample.imuTime()), d.imu_frame);
    if (s.rotor_speeds)
      s.rotor_speeds_message = toRotorSpeeds(v.sample.state.rotor_speeds, out.stamp, d.base_frame);
    if (s.odometry_sensor)
      s.odometry_sensor_message = toOdometry(v.sample.odometry_sensor, *v.odometry_model,
                                             v.sample.odometrySensorStep() == v.sample.step
                                                 ? out.stamp
                                                 : stampAt(out.origin, v.sample.odometrySensorTime()),
                                             d.world_frame, d.odometry_sensor_frame);
    const SensorSamples& sensors = v.sample.sensors;
    s.gnss = v.due.gnss && sensors.gnss.has && d.gnss && record.gnss;
    if (s.gnss)
    {
      const ros::Time stamp = stampAt(out.origin, sensors.gnss.time);
      s.gnss_fix_message = toNavSatFix(sensors.gnss.value, stamp, d.gnss_frame);
      s.gnss_vel_message = toGnssVelocity(sensors.gnss.value, stamp, d.world_frame);
    }
    s.baro = v.due.baro && sensors.baro.has && d.baro && record.baro;
    if (s.baro)
      s.baro_message = toFluidPressure(sensors.baro.value, stampAt(out.origin, sensors.baro.time), d.baro_frame);
    s.mag = v.due.mag && sensors.mag.has && d.mag && record.mag;
    if (s.mag)
      s.mag_message = toMagneticField(sensors.mag.value, stampAt(out.origin, sensors.mag.time), d.mag_frame);
    s.range = v.due.range && sensors.range.has && d.range && record.range;
    if (s.range)
      s.range_message = toRange(sensors.range.value, stampAt(out.origin, sensors.range.time), d.range_frame);
    s.faults = v.faults_changed && options_.faults && !(v.faults_initial && v.faults.empty());
    if (s.faults)
      s.faults_message = toFaultState(v.faults, out.stamp, d.base_frame);
    if (v.due.tf && record.tf)
    {
      if (slot.tf_message.transforms.size() <= transforms)
        slot.tf_message.transforms.resize(transforms + 1);
      slot.tf_message.transforms[transforms++] = toTransform(v.sample.state, out.stamp, d.world_frame, d.base_frame);
    }
    if (v.due.markers && record.markers)
    {
      visualization_msgs::MarkerArray airframe =
          airframeMarkers(v.sample.state, d.params, d.world_frame, out.stamp, d.marker_ns, v.sample.faulty_rotors);
      if (!slot.markers)
        slot.markers_message.markers.clear();
      slot.markers = true;
      for (auto& marker : airframe.markers)
        slot.markers_message.markers.push_back(std::move(marker));
    }
    count += static_cast<std::uint64_t>(s.odom) + s.imu + s.rotor_speeds + s.odometry_sensor + 2 * s.gnss + s.baro +
             s.mag + s.range + s.faults;
  }
  // The sensors' mounts, once, with the first step written (a recording of a vehicle
  // without mounted sensors has no /tf_static).
  slot.tf_static = false;
  if (!tf_static_written_ && record.tf)
  {
    slot.tf_static_message.transforms.clear();
    for (const VehicleDescription& d : vehicles_)
      for (const VehicleDescription::SensorFrame& f : d.sensor_frames)
        slot.tf_static_message.transforms.push_back(toMountTransform(f.position, f.rotation, out.stamp, d.base_frame, f.frame));
    slot.tf_static = !slot.tf_static_message.transforms.empty();
    tf_static_written_ = true;
  }
  count += slot.tf_static;
  slot.tf = transforms > 0;
  if (slot.tf)
    slot.tf_message.transforms.resize(transforms);
  slot.clock = out.clock && record.clock;
  if (slot.clock)
    slot.clock_message.clock = out.stamp;
  count += static_cast<std::uint64_t>(slot.tf) + slot.markers + slot.clock;
  if (count == 0)
    return;  // nothing recorded at this step: the slot is used again
  messages_ += count;
  impl_->commit();
}

void BagSink::finish()
{
  impl_->finish();
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
