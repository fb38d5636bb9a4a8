#include "quadcopter_sim/ros/swarm_node.h"

#include <algorithm>
#include <cmath>

#ifdef __linux__
#include <sys/prctl.h>
#endif

#include <boost/make_shared.hpp>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/UInt64.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include "quadcopter_sim/ros/controller_node.h"
#include "quadcopter_sim/ros/conversions.h"
#include "quadcopter_sim/ros/markers.h"
#include "quadcopter_sim/ros/output_schedule.h"

namespace quadcopter_sim
{
namespace ros_layer
{
namespace
{
using Clock = std::chrono::steady_clock;

/// Behind schedule by more than this many steps, the node re-anchors its schedule
/// instead of catching up with a burst (as the single node).
constexpr int kMaxCatchUpSteps = 100;

SwarmConfig loadOrThrow(const ros::NodeHandle& private_nh)
{
  XmlRpc::XmlRpcValue tree;
  if (!private_nh.getParam("", tree))
    tree = XmlRpc::XmlRpcValue();
  SwarmConfig config;
  const std::vector<ConfigProblem> problems = loadSwarmConfig(tree, private_nh.getNamespace(), &config);
  if (!problems.empty())
    throw SwarmConfigError("invalid parameters (" + std::to_string(problems.size()) + "):\n" +
                           formatConfigProblems(problems));
  for (const std::string& key : unknownSwarmKeys(tree, private_nh.getNamespace()))
    ROS_WARN_NAMED("swarm", "quadcopter_sim swarm: ignoring unknown parameter %s (a typo?)", key.c_str());
  return config;
}

std::vector<SwarmVehicleSetup> setups(const SwarmConfig& config)
{
  std::vector<SwarmVehicleSetup> result;
  for (const SwarmVehicleConfig& v : config.vehicles)
    result.push_back(toSwarmVehicleSetup(v));
  return result;
}

Clock::duration wallDuration(double seconds)
{
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

bool validCommand(const Eigen::Vector4d& command)
{
  return command.allFinite() && (command.array() >= 0.0).all();
}
}  // namespace

SwarmNode::SwarmNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
  : nh_(nh)
  , private_nh_(private_nh)
  , config_(loadOrThrow(private_nh))
  , timing_(config_.vehicles.front().simulator)
  , pacing_(timing_.lockstep         ? Pacing::kLockstep
            : timing_.publish_clock  ? Pacing::kWallClock
            : ros::Time::isSimTime() ? Pacing::kExternalClock
                                     : Pacing::kWallClock)
  , swarm_(setups(config_), config_.contacts)
  , paused_(timing_.start_paused)
{
  for (const SwarmVehicleConfig& v : config_.vehicles)
    if (!v.controller_enabled)
      ++external_vehicles_;
  if (pacing_ == Pacing::kLockstep && external_vehicles_ == 0)
    throw SwarmConfigError(private_nh_.resolveName("lockstep") +
                           ": lockstep waits for the rotor commands of the vehicles without an in-process "
                           "controller, and every vehicle has one (set controller/enabled false for some, or "
                           "use real_time_factor)");

  const int queue = timing_.output_queue_size;
  io_.resize(config_.vehicles.size());
  for (std::size_t i = 0; i < config_.vehicles.size(); ++i)
  {
    const SwarmVehicleConfig& v = config_.vehicles[i];
    VehicleIo& io = io_[i];
    ros::NodeHandle vnh(nh_, v.name);
    ros::NodeHandle sim_nh(vnh, "sim");
    io.base_frame = v.name + "/" + v.simulator.base_frame;
    io.imu_model = std::make_unique<ImuModel>(v.simulator.imu_noise, v.simulator.imu_rate, v.simulator.seed);
    // Latched as in the single node: a controller that connects late (lockstep) gets the latest state.
    io.odom_pub = vnh.advertise<nav_msgs::Odometry>("odom", queue, true);
    io.imu_pub = vnh.advertise<sensor_msgs::Imu>("imu", queue, true);
    io.rotor_speeds_pub = vnh.advertise<RotorSpeeds>("rotor_speeds", queue, true);
    io.command_sub = vnh.subscribe<RotorSpeeds>(
        "command/rotor_speeds", 100, [this, i](const RotorSpeeds::ConstPtr& m) { onCommand(i, m); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
    if (v.controller_enabled)
      io.setpoint_sub = vnh.subscribe<geometry_msgs::PoseStamped>(
          "setpoint", 10, [this, i](const geometry_msgs::PoseStamped::ConstPtr& m) { onSetpoint(i, m); });
    io.reset_srv = sim_nh.advertiseService<std_srvs::Empty::Request, std_srvs::Empty::Response>(
        "reset", [this, i](std_srvs::Empty::Request& q, std_srvs::Empty::Response& r) { return onVehicleReset(i, q, r); });
    io.set_state_srv = sim_nh.advertiseService<SetState::Request, SetState::Response>(
        "set_state", [this, i](SetState::Request& q, SetState::Response& r) { return onSetState(i, q, r); });
  }
  tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", 100);
  if (timing_.markers_enabled)
    markers_pub_ = private_nh_.advertise<visualization_msgs::MarkerArray>("markers", 1);
  if (timing_.publish_clock)
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", queue);
  contacts_pub_ = private_nh_.advertise<std_msgs::UInt64>("contacts", 1, true);
  pause_srv_ = private_nh_.advertiseService("pause", &SwarmNode::onPause, this);
  unpause_srv_ = private_nh_.advertiseService("unpause", &SwarmNode::onUnpause, this);
  reset_srv_ = private_nh_.advertiseService("reset", &SwarmNode::onReset, this);
  if (pacing_ == Pacing::kExternalClock)
    clock_sub_ = nh_.subscribe("/clock", 10, &SwarmNode::onClock, this, ros::TransportHints().tcpNoDelay());

  diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh_, private_nh_);
  diagnostics_->setHardwareID("quadcopter_sim_swarm");
  diagnostics_->add("swarm", this, &SwarmNode::diagnose);
  diagnostics_timer_ =
      nh_.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) { diagnostics_->force_update(); });
  rate_window_start_ = Clock::now();

  std::size_t controlled = config_.vehicles.size() - external_vehicles_;
  ROS_INFO_NAMED("swarm",
                 "quadcopter_sim swarm: %zu vehicles (%zu of a fleet of %zu; %zu with in-process controllers), "
                 "physics %g Hz, %s, contacts %s",
                 config_.vehicles.size(), config_.vehicles.size(), config_.fleet_size, controlled,
                 timing_.physics_rate,
                 pacing_ == Pacing::kLockstep        ? "lockstep"
                 : pacing_ == Pacing::kExternalClock ? "following /clock"
                                                     : "wall clock",
                 config_.contacts.enabled ? toString(config_.contacts.response) : "off");
}

SwarmNode::~SwarmNode()
{
  stop();
}

void SwarmNode::start()
{
  if (running_.exchange(true))
    return;
  contacts_pub_.publish(boost::make_shared<std_msgs::UInt64>());
  thread_ = std::thread(
      [this]
      {
        switch (pacing_)
        {
          case Pacing::kWallClock:
            runWallClock();
            break;
          case Pacing::kExternalClock:
            runExternalClock();
            break;
          case Pacing::kLockstep:
            runLockstep();
            break;
        }
      });
}

void SwarmNode::stop()
{
  if (!running_.exchange(false))
    return;
  wake_.notify_all();
  if (thread_.joinable())
    thread_.join();
}

SwarmStatistics SwarmNode::statistics() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

// ---------------------------------------------------------------------------
// Inputs: queued, applied by the physics thread.

std::uint64_t SwarmNode::inputStepLocked() const
{
  // Wall clock: the first step whose deadline has not passed, as if the thread had
  // woken for every step; otherwise the next step.
  if (pacing_ != Pacing::kWallClock || !schedule_active_ || paused_)
    return stats_.steps;
  const double elapsed = std::chrono::duration<double>(Clock::now() - anchor_).count() / step_period_;
  const auto passed = anchor_step_ + static_cast<std::uint64_t>(std::max(0.0, std::ceil(elapsed)));
  return std::max(stats_.steps, passed);
}

void SwarmNode::onCommand(std::size_t vehicle, const RotorSpeeds::ConstPtr& message)
{
  const Eigen::Vector4d command = fromRotorSpeeds(*message);
  std::lock_guard<std::mutex> lock(mutex_);
  if (pacing_ == Pacing::kLockstep)
  {
    // A valid command is queued for the vehicle's next period; a rejected one is
    // counted and does not advance anything.
    if (!validCommand(command) || swarm_.crashed(vehicle) || config_.vehicles[vehicle].controller_enabled)
    {
      ++stats_.rejected_inputs;
      ROS_WARN_THROTTLE_NAMED(1.0, "swarm", "quadcopter_sim swarm: %s: rotor command rejected",
                              swarm_.name(vehicle).c_str());
      return;
    }
    io_[vehicle].lockstep_commands.push_back(command);
    wake_.notify_all();
    return;
  }
  Input input;
  input.kind = Input::Kind::kCommand;
  input.vehicle = vehicle;
  input.step = inputStepLocked();
  input.command = command;
  inputs_.push_back(input);
}

void SwarmNode::onSetpoint(std::size_t vehicle, const geometry_msgs::PoseStamped::ConstPtr& message)
{
  Setpoint setpoint;
  if (!setpointFromPose(message->pose, &setpoint) ||
      (!message->header.frame_id.empty() && message->header.frame_id != timing_.world_frame))
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.rejected_inputs;
    ROS_WARN_THROTTLE_NAMED(1.0, "swarm",
                            "quadcopter_sim swarm: %s: setpoint rejected (non-finite, a bad orientation, or a frame "
                            "other than \"%s\")",
                            swarm_.name(vehicle).c_str(), timing_.world_frame.c_str());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  Input input;
  input.kind = Input::Kind::kSetpoint;
  input.vehicle = vehicle;
  input.step = inputStepLocked();
  input.setpoint = setpoint;
  inputs_.push_back(input);
  wake_.notify_all();
}

bool SwarmNode::onVehicleReset(std::size_t vehicle, std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  std::lock_guard<std::mutex> lock(mutex_);
  // As the single node: simulated time keeps running.
  swarm_.reset(vehicle, swarm_.simulator(vehicle).time());
  io_[vehicle].lockstep_commands.clear();
  io_[vehicle].imu_model->reset(config_.vehicles[vehicle].simulator.seed);
  ROS_INFO_NAMED("swarm", "quadcopter_sim swarm: %s reset to its initial state", swarm_.name(vehicle).c_str());
  return true;
}

bool SwarmNode::onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < swarm_.size(); ++i)
  {
    swarm_.reset(i, swarm_.simulator(i).time());
    io_[i].lockstep_commands.clear();
    io_[i].imu_model->reset(config_.vehicles[i].simulator.seed);
  }
  inputs_.clear();
  ROS_INFO_NAMED("swarm", "quadcopter_sim swarm: every vehicle reset to its initial state");
  return true;
}

bool SwarmNode::onSetState(std::size_t vehicle, SetState::Request& request, SetState::Response& response)
{
  const SimulatorConfig& c = config_.vehicles[vehicle].simulator;
  const auto& p = request.pose.position;
  const auto& o = request.pose.orientation;
  const auto& v = request.twist.linear;
  const auto& w = request.twist.angular;
  State state;
  state.position = Eigen::Vector3d(p.x, p.y, p.z);
  state.orientation = Eigen::Quaterniond(o.w, o.x, o.y, o.z);
  state.body_rates = Eigen::Vector3d(w.x, w.y, w.z);
  state.rotor_speeds = Eigen::Vector4d(request.rotor_speeds[0], request.rotor_speeds[1], request.rotor_speeds[2],
                                       request.rotor_speeds[3]);
  const Eigen::Vector3d body_velocity(v.x, v.y, v.z);
  response.success = false;
  if (!state.position.allFinite() || !state.orientation.coeffs().allFinite() || !body_velocity.allFinite() ||
      !state.body_rates.allFinite() || !state.rotor_speeds.allFinite())
    response.message = "rejected: every value must be finite";
  else if (std::abs(state.orientation.norm() - 1.0) > 1e-6)
    response.message = "rejected: the orientation quaternion must have unit norm";
  else if ((state.rotor_speeds.array() < 0.0).any() || (state.rotor_speeds.array() > c.params.max_rotor_speed).any())
    response.message = "rejected: rotor speeds must be in [0, max_rotor_speed] rad/s";
  else if (c.params.ground_enabled && state.position.z() < c.params.ground_height)
    response.message = "rejected: the position is below the ground plane";
  std::lock_guard<std::mutex> lock(mutex_);
  if (response.message.empty())
  {
    state.orientation.normalize();
    state.velocity = state.orientation * body_velocity;  // the twist is in the body frame, as in odom
    if (swarm_.simulator(vehicle).setState(state))
    {
      if (!config_.vehicles[vehicle].controller_enabled && !swarm_.crashed(vehicle))
        swarm_.setCommand(vehicle, state.rotor_speeds);
      response.success = true;
      response.message = "state set at simulated time " + std::to_string(swarm_.simulator(vehicle).time()) + " s";
    }
    else
      response.message = "rejected by the simulator";
  }
  if (!response.success)
  {
    ++stats_.rejected_inputs;
    ROS_WARN_NAMED("swarm", "quadcopter_sim swarm: %s: set_state %s", swarm_.name(vehicle).c_str(),
                   response.message.c_str());
  }
  return true;
}

bool SwarmNode::onPause(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    paused_ = true;
  }
  wake_.notify_all();
  ROS_INFO_NAMED("swarm", "quadcopter_sim swarm: paused");
  return true;
}

bool SwarmNode::onUnpause(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    paused_ = false;
  }
  wake_.notify_all();
  ROS_INFO_NAMED("swarm", "quadcopter_sim swarm: running");
  return true;
}

void SwarmNode::onClock(const rosgraph_msgs::Clock::ConstPtr& message)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    external_time_ = message->clock;
  }
  wake_.notify_all();
}

// ---------------------------------------------------------------------------
// The physics thread.

void SwarmNode::stepLocked()
{
  const std::uint64_t step = stats_.steps;
  if (!inputs_.empty())
  {
    // In arrival order, those due at this step; the rest wait.
    std::size_t kept = 0;
    for (std::size_t k = 0; k < inputs_.size(); ++k)
    {
      const Input& input = inputs_[k];
      if (input.step > step)
      {
        inputs_[kept++] = input;
        continue;
      }
      const SwarmInputStatus status = input.kind == Input::Kind::kCommand
                                          ? swarm_.setCommand(input.vehicle, input.command)
                                          : swarm_.setSetpoint(input.vehicle, input.setpoint);
      if (status == SwarmInputStatus::kAccepted || status == SwarmInputStatus::kClamped)
        ++stats_.accepted_inputs;
      else
      {
        ++stats_.rejected_inputs;
        ROS_WARN_THROTTLE_NAMED(1.0, "swarm", "quadcopter_sim swarm: %s: %s %s", swarm_.name(input.vehicle).c_str(),
                                input.kind == Input::Kind::kCommand ? "rotor command" : "setpoint", toString(status));
      }
    }
    inputs_.resize(kept);
  }
  const std::uint64_t contacts_before = swarm_.contactCount();
  swarm_.step();
  ++stats_.steps;
  if (swarm_.contactCount() != contacts_before)
  {
    stats_.contacts = swarm_.contactCount();
    stats_.crashes = swarm_.crashCount();
    auto message = boost::make_shared<std_msgs::UInt64>();
    message->data = stats_.contacts;
    contacts_pub_.publish(message);
  }
}

bool SwarmNode::isOutputStep(std::uint64_t step) const
{
  const SimulatorConfig& c = timing_;
  if (isDue(step, c.odom_rate, c.physics_rate) || isDue(step, c.imu_rate, c.physics_rate) ||
      isDue(step, c.tf_rate, c.physics_rate) || isDue(step, c.rotor_speeds_rate, c.physics_rate) ||
      (c.publish_clock && isDue(step, c.clock_rate, c.physics_rate)) ||
      (c.markers_enabled && isDue(step, c.markers_rate, c.physics_rate)))
    return true;
  // Vehicles with rates of their own.
  for (const SwarmVehicleConfig& v : config_.vehicles)
    if (v.simulator.odom_rate != c.odom_rate || v.simulator.imu_rate != c.imu_rate ||
        v.simulator.tf_rate != c.tf_rate || v.simulator.rotor_speeds_rate != c.rotor_speeds_rate)
      if (dueOutputs(v.simulator, step).any())
        return true;
  return false;
}

void SwarmNode::publishDueLocked(std::uint64_t step, bool with_clock)
{
  const bool always = pacing_ != Pacing::kWallClock;  // lockstep and followers: every message, for every reader
  tf2_msgs::TFMessagePtr tf;
  visualization_msgs::MarkerArrayPtr markers;
  const bool markers_due = timing_.markers_enabled && isDue(step, timing_.markers_rate, timing_.physics_rate);
  if (markers_due)
    markers = boost::make_shared<visualization_msgs::MarkerArray>();
  for (std::size_t i = 0; i < swarm_.size(); ++i)
  {
    const SimulatorConfig& c = config_.vehicles[i].simulator;
    const DueOutputs due = dueOutputs(c, step);
    if (!due.any() && !markers_due)
      continue;
    VehicleIo& io = io_[i];
    const Simulator& simulator = swarm_.simulator(i);
    const State& state = simulator.state();
    const ros::Time stamp = stampAt(time_origin_, simulator.time());
    if (due.odom && (always || io.odom_pub.getNumSubscribers() > 0))
      io.odom_pub.publish(boost::make_shared<nav_msgs::Odometry>(toOdometry(state, stamp, c.world_frame, io.base_frame)));
    if (due.imu)
    {
      // The noise model advances one sample per publication, published or not, so a
      // seed gives the same samples in every mode (as the single node).
      const ImuSample sample = io.imu_model->measure(state.body_rates, simulator.specificForce(), state.orientation);
      if (always || io.imu_pub.getNumSubscribers() > 0)
        io.imu_pub.publish(boost::make_shared<sensor_msgs::Imu>(toImu(sample, *io.imu_model, stamp, io.base_frame)));
    }
    if (due.rotor_speeds && (always || io.rotor_speeds_pub.getNumSubscribers() > 0))
      io.rotor_speeds_pub.publish(
          boost::make_shared<RotorSpeeds>(toRotorSpeeds(state.rotor_speeds, stamp, io.base_frame)));
    if (due.tf)
    {
      if (!tf)
        tf = boost::make_shared<tf2_msgs::TFMessage>();
      tf->transforms.push_back(toTransform(state, stamp, c.world_frame, io.base_frame));
    }
    if (markers_due)
    {
      visualization_msgs::MarkerArray one = airframeMarkers(state, c.params, c.world_frame, stamp, swarm_.name(i));
      for (auto& marker : one.markers)
        markers->markers.push_back(std::move(marker));
    }
  }
  if (tf)
    tf_pub_.publish(tf);  // one message: every vehicle whose tf is due
  if (markers)
    markers_pub_.publish(markers);
  if (with_clock && timing_.publish_clock && !(clock_published_ && step == last_clock_step_) &&
      (!clock_published_ || isDue(step, timing_.clock_rate, timing_.physics_rate)))
  {
    last_clock_step_ = step;
    clock_published_ = true;
    auto clock = boost::make_shared<rosgraph_msgs::Clock>();
    clock->clock = stampAt(time_origin_, swarm_.simulator(0).time());
    clock_pub_.publish(clock);
  }
}

void SwarmNode::runWallClock()
{
  const double factor = timing_.real_time_factor > 0.0 ? timing_.real_time_factor : timing_.lossless_real_time_factor;
  const double period = timing_.options.time_step / factor;
#ifdef __linux__
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);  // the default 50 us slack would make every wake-up late
#endif
  const double catch_up_limit = factor > 1.0 ? static_cast<double>(kMaxCatchUpSteps)
                                             : std::max(static_cast<double>(kMaxCatchUpSteps), 0.02 / period);
  const std::uint64_t max_steps_per_wake =
      static_cast<std::uint64_t>(std::clamp(std::floor(0.01 / period), 1.0, static_cast<double>(kMaxCatchUpSteps)));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    time_origin_ = timing_.publish_clock ? ros::Time(0, 0) : ros::Time::now();
    publishDueLocked(0, true);
    step_period_ = period;
    anchor_ = Clock::now();
    anchor_step_ = stats_.steps;
    schedule_active_ = true;
  }
  bool warned = false;
  while (running_ && ros::ok())
  {
    std::uint64_t target = 0;
    Clock::time_point deadline;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (paused_)
      {
        wake_.wait_for(lock, std::chrono::milliseconds(20), [this] { return !paused_ || !running_; });
        anchor_ = Clock::now();
        anchor_step_ = stats_.steps;
        continue;
      }
      target = stats_.steps + 1;
      while (target - stats_.steps < max_steps_per_wake && !isOutputStep(target))
        ++target;
      deadline = anchor_ + wallDuration((static_cast<double>(target) - static_cast<double>(anchor_step_)) * period);
    }
    std::this_thread::sleep_until(deadline);
    const Clock::time_point woke = Clock::now();
    const double behind = std::chrono::duration<double>(woke - deadline).count() / period;
    std::lock_guard<std::mutex> lock(mutex_);
    if (paused_)
      continue;
    if (behind > catch_up_limit)
    {
      anchor_ = woke;
      anchor_step_ = target;
      ++stats_.schedule_resets;
      if (!timing_.publish_clock)
        time_origin_ = stampAt(ros::Time::now(), -(swarm_.simulator(0).time() +
                                                   static_cast<double>(target - stats_.steps) * timing_.options.time_step));
      if (!warned)
      {
        ROS_WARN_NAMED("swarm",
                       "quadcopter_sim swarm: fell %.0f physics steps behind schedule; skipping ahead (warned "
                       "once; /diagnostics counts the schedule resets)",
                       behind);
        warned = true;
      }
    }
    while (stats_.steps < target)
      stepLocked();
    publishDueLocked(target, true);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  schedule_active_ = false;
}

void SwarmNode::runExternalClock()
{
  // Follow another node's /clock: woken by each /clock message, step until the
  // simulated time reaches it. No polling.
  const double dt = timing_.options.time_step;
  bool anchored = false;
  std::unique_lock<std::mutex> lock(mutex_);
  while (running_ && ros::ok())
  {
    wake_.wait_for(lock, std::chrono::milliseconds(100));
    if (!running_)
      break;
    if (external_time_.isZero())
      continue;
    const double sim_time = swarm_.simulator(0).time();
    if (!anchored)
    {
      time_origin_ = stampAt(external_time_, -sim_time);
      publishDueLocked(0, false);
      anchored = true;
      continue;
    }
    if (paused_ || (external_time_ - time_origin_).toSec() < sim_time - dt)
    {
      time_origin_ = stampAt(external_time_, -sim_time);  // paused, or the clock went back: follow from here
      continue;
    }
    const double target = (external_time_ - time_origin_).toSec();
    int steps = 0;
    while (running_ && swarm_.simulator(0).time() + 0.5 * dt <= target && steps < kMaxCatchUpSteps)
    {
      stepLocked();
      publishDueLocked(stats_.steps, false);
      ++steps;
    }
    if (steps == kMaxCatchUpSteps && swarm_.simulator(0).time() + 0.5 * dt <= target)
    {
      ++stats_.schedule_resets;
      time_origin_ = stampAt(external_time_, -swarm_.simulator(0).time());
    }
  }
}

void SwarmNode::runLockstep()
{
  std::unique_lock<std::mutex> lock(mutex_);
  time_origin_ = ros::Time(0, 0);  // deterministic stamps: the simulated time itself
  publishDueLocked(0, true);
  while (running_ && ros::ok())
  {
    // A period advances when every vehicle without an in-process controller has its command.
    const auto ready = [this]
    {
      if (!running_)
        return true;
      if (paused_)
        return false;
      for (std::size_t i = 0; i < io_.size(); ++i)
        if (!config_.vehicles[i].controller_enabled && io_[i].lockstep_commands.empty())
          return false;
      return true;
    };
    if (!wake_.wait_for(lock, std::chrono::milliseconds(100), ready) || !running_)
      continue;
    for (std::size_t i = 0; i < io_.size(); ++i)
    {
      if (config_.vehicles[i].controller_enabled)
        continue;
      const SwarmInputStatus status = swarm_.setCommand(i, io_[i].lockstep_commands.front());
      io_[i].lockstep_commands.pop_front();
      if (status == SwarmInputStatus::kAccepted || status == SwarmInputStatus::kClamped)
        ++stats_.accepted_inputs;
      else
        ++stats_.rejected_inputs;
    }
    for (int k = 0; k < timing_.lockstep_steps && running_; ++k)
    {
      stepLocked();
      publishDueLocked(stats_.steps, false);
    }
    publishDueLocked(stats_.steps, true);  // /clock at the end of the period
  }
}

void SwarmNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = Clock::now();
  const double wall = std::chrono::duration<double>(now - rate_window_start_).count();
  achieved_rate_ = wall > 0.0 ? static_cast<double>(stats_.steps - rate_window_steps_) / wall : 0.0;
  rate_window_start_ = now;
  rate_window_steps_ = stats_.steps;
  std::uint64_t failures = 0;
  std::size_t crashed = 0;
  for (std::size_t i = 0; i < swarm_.size(); ++i)
  {
    failures += swarm_.simulator(i).numericalFailures();
    crashed += swarm_.crashed(i) ? 1 : 0;
  }
  if (failures > 0)
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "a physics step was not finite; last finite state kept");
  else if (crashed > 0)
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, std::to_string(crashed) + " vehicles crashed");
  else
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, paused_ ? "paused" : "running");
  status.add("vehicles", swarm_.size());
  status.add("fleet size", config_.fleet_size);
  status.add("paused", paused_);
  status.add("simulated time [s]", swarm_.simulator(0).time());
  status.add("physics steps", stats_.steps);
  status.add("achieved physics rate [Hz]", achieved_rate_);
  status.add("schedule resets", stats_.schedule_resets);
  status.add("accepted inputs", stats_.accepted_inputs);
  status.add("rejected inputs", stats_.rejected_inputs);
  status.add("contacts enabled", config_.contacts.enabled);
  status.add("contact response", toString(config_.contacts.response));
  status.add("contacts", swarm_.contactCount());
  status.add("pairs touching now", swarm_.contacts().size());
  status.add("crashed vehicles", crashed);
  status.add("numerical failures", failures);
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
