#include "quadcopter_sim/ros/simulator_node.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <utility>

#include <rosgraph_msgs/Clock.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif
#include <boost/make_shared.hpp>

#include "quadcopter_sim/ros/conversions.h"
#include "quadcopter_sim/ros/markers.h"
#include "quadcopter_sim/rotation.h"

namespace quadcopter_sim
{
namespace ros_layer
{
namespace
{
/// Behind schedule by more than this many steps, the node stops catching up,
/// re-anchors its schedule and warns: never a burst of thousands of steps.
constexpr int kMaxCatchUpSteps = 100;
constexpr double kMaxCatchUpBurst = 2000.0;

using Clock = std::chrono::steady_clock;

SimulatorConfig loadOrThrow(const ros::NodeHandle& private_nh)
{
  XmlRpc::XmlRpcValue tree;
  if (!private_nh.getParam("", tree))
    tree = XmlRpc::XmlRpcValue();  // nothing set: every key takes its default
  SimulatorConfig config;
  throwIfProblems(loadSimulatorConfig(tree, private_nh.getNamespace(), &config));
  for (const std::string& key : unknownKeys(tree, private_nh.getNamespace()))
    ROS_WARN("quadcopter_sim: ignoring unknown parameter %s (a typo?)", key.c_str());
  ROS_INFO("quadcopter_sim: %s", describeSimulatorConfig(config).c_str());
  return config;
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

SimulatorNode::SimulatorNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
  : nh_(nh)
  , private_nh_(private_nh)
  , config_(loadOrThrow(private_nh))
  , pacing_(config_.lockstep         ? Pacing::kLockstep
            : config_.publish_clock  ? Pacing::kWallClock
            : ros::Time::isSimTime() ? Pacing::kExternalClock
                                     : Pacing::kWallClock)
  , simulator_(config_.params, config_.options)
  , initial_state_(initialState(config_))
  , paused_(config_.start_paused)
  , imu_model_(config_.imu_noise, config_.imu_rate, config_.seed)
  , odometry_model_(config_.odometry_noise, config_.seed)
  , truth_imu_(ImuNoiseParameters(), config_.imu_rate, config_.seed)
  , truth_odometry_(OdometryNoiseParameters(), config_.seed)
  , wind_(config_.wind)
{
  if (!simulator_.setState(initial_state_))
    throw ConfigError("invalid initial state (initial_position, initial_rpy, initial_rotor_speeds)");
  simulator_.setCommand(config_.initial_rotor_speeds);

  // Latched: a subscriber that connects late (a controller in lockstep, a node
  // started while the simulation is paused) gets the current state at once.
  const int queue = config_.output_queue_size;
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", queue, true);
  imu_pub_ = nh_.advertise<sensor_msgs::Imu>("imu", queue, true);
  rotor_speeds_pub_ = nh_.advertise<RotorSpeeds>("rotor_speeds", queue, true);
  if (config_.publish_clock)
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", queue);
  if (config_.odometry_sensor_enabled)
    odometry_sensor_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry_sensor/odom", queue, true);
  if (config_.markers_enabled)
    markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("markers", 1);
  wind_sub_ = nh_.subscribe("wind", 10, &SimulatorNode::onWind, this);
  wrench_sub_ = nh_.subscribe("external_wrench", 10, &SimulatorNode::onWrench, this);
  updateDisturbance();
  command_sub_ =
      nh_.subscribe("command/rotor_speeds", 100, &SimulatorNode::onCommand, this, ros::TransportHints().tcpNoDelay());
  pause_srv_ = private_nh_.advertiseService("pause", &SimulatorNode::onPause, this);
  unpause_srv_ = private_nh_.advertiseService("unpause", &SimulatorNode::onUnpause, this);
  reset_srv_ = private_nh_.advertiseService("reset", &SimulatorNode::onReset, this);
  set_state_srv_ = private_nh_.advertiseService("set_state", &SimulatorNode::onSetState, this);

  diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh_, private_nh_);
  diagnostics_->setHardwareID("quadcopter_sim");
  diagnostics_->add("simulator", this, &SimulatorNode::diagnose);
  // On the wall clock, and forced: the updater's own period runs on ROS time, which
  // stands still while paused and can jump back with an external /clock.
  diagnostics_timer_ =
      nh_.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) { diagnostics_->force_update(); });

  // Run-time knobs (dynamic_reconfigure).
  SimulatorKnobs knobs;
  knobs.real_time_factor = config_.real_time_factor;
  knobs.paused = config_.start_paused;
  knobs.wind = config_.wind;
  knobs.markers_enabled = config_.markers_enabled;
  reconfigure_ = std::make_unique<SimulatorReconfigure>(
      private_nh_, knobs, config_.limits.max_wind,
      SimulatorReconfigure::Setters { [this](double factor) { return setRealTimeFactor(factor); },
                                      [this](bool paused)
                                      {
                                        setPaused(paused);
                                        return std::string();
                                      },
                                      [this](const Eigen::Vector3d& wind) { return setWind(wind); },
                                      [this](bool enabled) { return setNoiseEnabled(enabled); },
                                      [this](bool enabled) { return setMarkersEnabled(enabled); } });

  const char* pacing = pacing_ == Pacing::kLockstep        ? "lockstep"
                       : pacing_ == Pacing::kExternalClock ? "following /clock"
                                                           : "paced by the wall clock";
  ROS_INFO(
      "quadcopter_sim: %s/%s at %g Hz; odom %g Hz, imu %g Hz, tf %g Hz; %s%s; hover speed %.3f rad/s; "
      "frames %s -> %s",
      toString(config_.options.model), toString(config_.options.integrator), config_.physics_rate, config_.odom_rate,
      config_.imu_rate, config_.tf_rate, pacing, config_.publish_clock ? ", publishing /clock" : "",
      config_.params.hoverRotorSpeed(), config_.world_frame.c_str(), config_.base_frame.c_str());
}

SimulatorNode::~SimulatorNode()
{
  stop();
}

void SimulatorNode::start()
{
  if (running_.exchange(true))
    return;
  rate_window_start_ = Clock::now();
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

void SimulatorNode::stop()
{
  running_ = false;
  wake_.notify_all();
  if (thread_.joinable())
    thread_.join();
}

NodeStatistics SimulatorNode::statistics() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

bool SimulatorNode::applyCommand(const Eigen::Vector4d& command)
{
  switch (simulator_.setCommand(command))
  {
    case CommandStatus::kRejected:
      ++stats_.rejected_commands;
      ROS_WARN_THROTTLE(1.0,
                        "quadcopter_sim: rejected a rotor command with a negative or non-finite entry "
                        "[%g, %g, %g, %g] (%llu rejected so far); keeping the previous command",
                        command[0], command[1], command[2], command[3],
                        static_cast<unsigned long long>(stats_.rejected_commands));
      return false;
    case CommandStatus::kClamped:
      ++stats_.clamped_commands;
      ROS_WARN_THROTTLE(1.0,
                        "quadcopter_sim: clamped a rotor command [%g, %g, %g, %g] to max_rotor_speed = %g rad/s "
                        "(%llu clamped so far)",
                        command[0], command[1], command[2], command[3], config_.params.max_rotor_speed,
                        static_cast<unsigned long long>(stats_.clamped_commands));
      break;
    case CommandStatus::kAccepted:
      ++stats_.accepted_commands;
      break;
  }
  last_command_time_ = simulator_.time();
  if (timed_out_)
  {
    timed_out_ = false;
    ROS_INFO("quadcopter_sim: rotor commands resumed");
  }
  return true;
}

void SimulatorNode::onCommand(const RotorSpeeds::ConstPtr& message)
{
  const Eigen::Vector4d command = fromRotorSpeeds(*message);
  std::lock_guard<std::mutex> lock(mutex_);
  if (pacing_ != Pacing::kLockstep)
  {
    catchUpLocked();
    applyCommand(command);  // takes effect at the next physics step
    return;
  }
  // Lockstep: a valid command is queued and advances the simulation by one
  // lockstep_period; a rejected one changes nothing and does not advance it.
  if (!validCommand(command))
  {
    applyCommand(command);  // counts and reports the rejection
    return;
  }
  lockstep_commands_.push_back(command);
  wake_.notify_all();
}

void SimulatorNode::setPaused(bool paused)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (paused_ == paused)
      return;
    catchUpLocked();  // the state of the moment of pausing
    paused_ = paused;
  }
  wake_.notify_all();
  ROS_INFO("quadcopter_sim: %s", paused ? "paused" : "running");
}

bool SimulatorNode::onPause(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  setPaused(true);
  return true;
}

bool SimulatorNode::onUnpause(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  setPaused(false);
  return true;
}

bool SimulatorNode::onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  std::lock_guard<std::mutex> lock(mutex_);
  catchUpLocked();
  // Simulated time keeps running: a clock that jumped back would make every tf
  // buffer downstream drop its data (docs/time.md).
  simulator_.setState(initial_state_);
  simulator_.setCommand(config_.initial_rotor_speeds);
  last_command_time_ = simulator_.time();
  timed_out_ = false;
  lockstep_commands_.clear();
  imu_model_.reset(config_.seed);  // the same random sequence as from the start
  odometry_model_.reset(config_.seed);
  wind_ = config_.wind;
  wrench_ = ExternalWrench();
  updateDisturbance();
  ROS_INFO("quadcopter_sim: reset to the initial state at simulated time %.6f s", simulator_.time());
  return true;
}

bool SimulatorNode::onSetState(SetState::Request& request, SetState::Response& response)
{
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
    response.message =
        "rejected: the orientation quaternion must have unit norm (|q| = " + std::to_string(state.orientation.norm()) +
        ")";
  else if ((state.rotor_speeds.array() < 0.0).any() ||
           (state.rotor_speeds.array() > config_.params.max_rotor_speed).any())
    response.message =
        "rejected: rotor speeds must be in [0, max_rotor_speed = " + std::to_string(config_.params.max_rotor_speed) +
        "] rad/s";
  else if (config_.params.ground_enabled && state.position.z() < config_.params.ground_height)
    response.message = "rejected: the position is below the ground plane (ground/height = " +
                       std::to_string(config_.params.ground_height) + " m)";
  if (!response.message.empty())
  {
    ROS_WARN("quadcopter_sim: set_state %s", response.message.c_str());
    return true;
  }
  state.orientation.normalize();
  state.velocity = state.orientation * body_velocity;  // the twist is given in the body frame, as in odom
  std::lock_guard<std::mutex> lock(mutex_);
  catchUpLocked();
  if (!simulator_.setState(state))
  {
    response.message = "rejected by the simulator";
    return true;
  }
  simulator_.setCommand(state.rotor_speeds);
  last_command_time_ = simulator_.time();
  timed_out_ = false;
  response.success = true;
  response.message = "state set at simulated time " + std::to_string(simulator_.time()) + " s";
  return true;
}

void SimulatorNode::onWind(const geometry_msgs::Vector3Stamped::ConstPtr& message)
{
  const Eigen::Vector3d wind(message->vector.x, message->vector.y, message->vector.z);
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string& frame = message->header.frame_id;
  if (!wind.allFinite() || !(frame.empty() || frame == config_.world_frame))
  {
    ++stats_.rejected_disturbances;
    ROS_WARN_THROTTLE(1.0, "quadcopter_sim: rejected a wind message (it must be finite and in the frame \"%s\")",
                      config_.world_frame.c_str());
    return;
  }
  catchUpLocked();
  wind_ = wind;
  updateDisturbance();
}

std::string SimulatorNode::setWind(const Eigen::Vector3d& wind)
{
  std::lock_guard<std::mutex> lock(mutex_);
  catchUpLocked();  // the steps before the change feel the old wind
  wind_ = wind;
  updateDisturbance();
  return std::string();
}

std::string SimulatorNode::setRealTimeFactor(double factor)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (pacing_ != Pacing::kWallClock)
    return pacing_ == Pacing::kLockstep ? "the node runs in lockstep, paced by its commands"
                                        : "the node follows an external /clock";
  catchUpLocked();
  config_.real_time_factor = factor;
  if (schedule_active_)
  {
    // The new pace from the current step on.
    step_period_ = config_.options.time_step / (factor > 0.0 ? factor : config_.lossless_real_time_factor);
    schedule_anchor_ = Clock::now();
    schedule_anchor_step_ = stats_.steps;
  }
  return std::string();
}

std::string SimulatorNode::setNoiseEnabled(bool enabled)
{
  std::lock_guard<std::mutex> lock(mutex_);
  noise_enabled_ = enabled;
  return std::string();
}

std::string SimulatorNode::setMarkersEnabled(bool enabled)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (enabled && !markers_pub_)
    markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("markers", 1);
  config_.markers_enabled = enabled;
  return std::string();
}

void SimulatorNode::onWrench(const geometry_msgs::WrenchStamped::ConstPtr& message)
{
  const auto& f = message->wrench.force;
  const auto& t = message->wrench.torque;
  ExternalWrench wrench;
  wrench.force = Eigen::Vector3d(f.x, f.y, f.z);
  wrench.torque = Eigen::Vector3d(t.x, t.y, t.z);
  const std::string& frame = message->header.frame_id;
  std::lock_guard<std::mutex> lock(mutex_);
  const bool known_frame = frame.empty() || frame == config_.world_frame || frame == config_.base_frame;
  if (!wrench.force.allFinite() || !wrench.torque.allFinite() || !known_frame)
  {
    ++stats_.rejected_disturbances;
    ROS_WARN_THROTTLE(1.0,
                      "quadcopter_sim: rejected an external wrench (it must be finite and in \"%s\" or \"%s\"; "
                      "got \"%s\")",
                      config_.world_frame.c_str(), config_.base_frame.c_str(), frame.c_str());
    return;
  }
  catchUpLocked();
  wrench.active = true;
  wrench.in_body_frame = frame == config_.base_frame;
  wrench.until = simulator_.time() + config_.wrench_duration;
  wrench_ = wrench;
  updateDisturbance();
}

void SimulatorNode::updateDisturbance()
{
  Disturbance d;
  d.wind_velocity = wind_;
  if (wrench_.active && config_.wrench_duration > 0.0 && simulator_.time() >= wrench_.until - 1e-12)
    wrench_.active = false;
  if (wrench_.active)
  {
    const Eigen::Quaterniond& q = simulator_.state().orientation;
    d.force_world = wrench_.in_body_frame ? Eigen::Vector3d(q * wrench_.force) : wrench_.force;
    d.torque_body = wrench_.in_body_frame ? wrench_.torque : Eigen::Vector3d(q.conjugate() * wrench_.torque);
  }
  simulator_.setDisturbance(d);
}

void SimulatorNode::stepLocked()
{
  if (pacing_ != Pacing::kLockstep && config_.command_timeout > 0.0 && !timed_out_ &&
      simulator_.time() - last_command_time_ >= config_.command_timeout - 1e-12)
  {
    timed_out_ = true;
    ++stats_.command_timeouts;
    simulator_.setCommand(Eigen::Vector4d::Zero());
    ROS_WARN("quadcopter_sim: no valid rotor command for %g s (command_timeout): rotor command set to zero",
             config_.command_timeout);
  }
  updateDisturbance();
  simulator_.step();
  ++stats_.steps;
  if (simulator_.numericalFailures() != reported_numerical_failures_)
  {
    if (reported_numerical_failures_ == 0)
      ROS_ERROR("quadcopter_sim: a physics step gave a non-finite state; keeping the last finite state");
    reported_numerical_failures_ = simulator_.numericalFailures();
  }
  if (simulator_.singularSteps() != reported_singular_steps_)
  {
    reported_singular_steps_ = simulator_.singularSteps();
    ROS_ERROR_THROTTLE(5.0,
                       "quadcopter_sim: pitch at or moving fast near +-90 deg (within %.2f deg, or an Euler "
                       "angle moving by more than a tenth of cos(theta) in one step): the Euler-Lagrange model "
                       "cannot represent this attitude; these steps use Newton-Euler (%llu so far)",
                       90.0 - std::acos(Simulator::kEulerLagrangeMinCosPitch) * 180.0 / M_PI,
                       static_cast<unsigned long long>(reported_singular_steps_));
  }
}

void SimulatorNode::stepAndPublish()
{
  Outputs outputs;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stepLocked();
    collectOutputsLocked(stats_.steps, true, &outputs);
  }
  publishOutputs(&outputs);
}

bool SimulatorNode::isOutputStep(std::uint64_t step) const
{
  return dueOutputs(config_, step).any() ||
         (config_.odometry_sensor_enabled && isDue(step, config_.odometry_sensor_rate, config_.physics_rate)) ||
         (config_.markers_enabled && isDue(step, config_.markers_rate, config_.physics_rate)) ||
         (config_.publish_clock && isDue(step, config_.clock_rate, config_.physics_rate));
}

Clock::time_point SimulatorNode::deadlineLocked(std::uint64_t step) const
{
  return schedule_anchor_ + wallDuration((static_cast<double>(step) - static_cast<double>(schedule_anchor_step_)) *
                                         step_period_);
}

void SimulatorNode::catchUpLocked()
{
  if (pacing_ != Pacing::kWallClock || !schedule_active_ || paused_)
    return;
  const Clock::time_point now = Clock::now();
  while (!isOutputStep(stats_.steps + 1) && deadlineLocked(stats_.steps + 1) <= now)
    stepLocked();
}

void SimulatorNode::collectOutputsLocked(std::uint64_t step, bool with_clock, Outputs* outputs)
{
  Outputs& out = *outputs;
  out.step = step;
  out.due = dueOutputs(config_, step);
  out.odometry_sensor =
      config_.odometry_sensor_enabled && isDue(step, config_.odometry_sensor_rate, config_.physics_rate);
  out.markers = config_.markers_enabled && isDue(step, config_.markers_rate, config_.physics_rate);
  out.clock = with_clock && config_.publish_clock && !(clock_published_ && step == last_clock_step_) &&
              (!clock_published_ || isDue(step, config_.clock_rate, config_.physics_rate));
  if (!out.any())
    return;
  out.state = simulator_.state();
  out.stamp = stampAt(time_origin_, simulator_.time());
  if (out.clock)
  {
    last_clock_step_ = step;
    clock_published_ = true;
  }
  // The sensor models advance one sample per publication (their rates are the
  // output rates), in step order, so a seed gives the same samples in every mode.
  if (out.due.imu)
  {
    out.imu = toImu(imu_model_.measure(out.state.body_rates, simulator_.specificForce(), out.state.orientation),
                    imu_model_, out.stamp, config_.base_frame);
    if (!noise_enabled_)
      out.imu = toImu(truth_imu_.measure(out.state.body_rates, simulator_.specificForce(), out.state.orientation),
                      truth_imu_, out.stamp, config_.base_frame);
  }
  if (out.odometry_sensor)
  {
    out.noisy_odom = toOdometry(odometry_model_.measure(out.state), odometry_model_, out.stamp, config_.world_frame,
                                config_.base_frame);
    if (!noise_enabled_)
      out.noisy_odom = toOdometry(truth_odometry_.measure(out.state), truth_odometry_, out.stamp, config_.world_frame,
                                  config_.base_frame);
  }
}

void SimulatorNode::publishOutputs(Outputs* outputs)
{
  Outputs& out = *outputs;
  if (!out.any())
    return;
  // Lateness of each publication against its deadline (wall-clock pacing only).
  std::array<double, 6> lateness {};
  std::size_t late = 0;
  const auto mark = [&]
  {
    if (out.has_deadline)
      lateness[late++] = std::chrono::duration<double>(Clock::now() - out.deadline).count();
  };
  const State& state = out.state;
  // Published as shared pointers: subscribers in the same process (nodelets) get the
  // message itself, without serialisation.
  if (out.due.odom)
  {
    mark();
    odom_pub_.publish(
        boost::make_shared<nav_msgs::Odometry>(toOdometry(state, out.stamp, config_.world_frame, config_.base_frame)));
  }
  if (out.due.imu)
  {
    mark();
    imu_pub_.publish(boost::make_shared<sensor_msgs::Imu>(std::move(out.imu)));
  }
  if (out.odometry_sensor)
  {
    mark();
    odometry_sensor_pub_.publish(boost::make_shared<nav_msgs::Odometry>(std::move(out.noisy_odom)));
  }
  if (out.markers)
    markers_pub_.publish(airframeMarkers(state, config_.params, config_.world_frame, out.stamp, nh_.getNamespace()));
  if (out.due.tf)
  {
    mark();
    tf_broadcaster_.sendTransform(toTransform(state, out.stamp, config_.world_frame, config_.base_frame));
  }
  if (out.due.rotor_speeds)
  {
    mark();
    rotor_speeds_pub_.publish(
        boost::make_shared<RotorSpeeds>(toRotorSpeeds(state.rotor_speeds, out.stamp, config_.base_frame)));
  }
  if (out.clock)
  {
    mark();
    rosgraph_msgs::Clock clock;
    clock.clock = out.stamp;
    clock_pub_.publish(clock);
  }
  if (late > 0)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < late; ++i)
      publication_lateness_.add(lateness[i]);
  }
}

void SimulatorNode::publishDue(std::uint64_t step)
{
  Outputs outputs;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    collectOutputsLocked(step, false, &outputs);
  }
  publishOutputs(&outputs);
}

void SimulatorNode::publishClock(bool force)
{
  if (!config_.publish_clock)
    return;
  rosgraph_msgs::Clock clock;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::uint64_t step = stats_.steps;
    if (clock_published_ && step == last_clock_step_)
      return;
    if (!force && clock_published_ && !isDue(step, config_.clock_rate, config_.physics_rate))
      return;
    last_clock_step_ = step;
    clock_published_ = true;
    clock.clock = stampAt(time_origin_, simulator_.time());
  }
  clock_pub_.publish(clock);
}

void SimulatorNode::runWallClock()
{
  // Absolute deadlines on the monotonic clock: deadline_k = anchor + k dt / factor,
  // so the schedule does not drift however long each step takes.
  const double factor = config_.real_time_factor > 0.0 ? config_.real_time_factor : config_.lossless_real_time_factor;
  const double period = config_.options.time_step / factor;  // wall time per step [s]
#ifdef __linux__
  // The default timer slack (50 us) would make every wake-up up to 50 us late.
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
#endif
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // The node as time source starts its clock at 0; otherwise stamps are the ROS
    // (wall) time at start plus the simulated time.
    time_origin_ = config_.publish_clock ? ros::Time(0, 0) : ros::Time::now();
  }
  publishClock(true);
  publishDue(0);
  // Catch up after a hiccup of up to 20 ms of wall time (at least kMaxCatchUpSteps,
  // at most kMaxCatchUpBurst steps); beyond that, skip ahead.
  // Faster than real time the exact factor matters less than not flooding the
  // subscribers with a burst: then at most kMaxCatchUpSteps.
  const double catch_up_limit =
      factor > 1.0 ? static_cast<double>(kMaxCatchUpSteps)
                   : std::min(kMaxCatchUpBurst, std::max(static_cast<double>(kMaxCatchUpSteps), 0.02 / period));
  // The thread wakes only for steps with an output due (e.g. 200 times a second for
  // imu at 200 Hz, instead of 1000 for every step) and integrates the steps before
  // them then; inputs integrate the passed steps first (catchUpLocked). At most this
  // many steps per wake-up, so pause and stop stay responsive with slow outputs.
  const std::uint64_t max_steps_per_wake =
      static_cast<std::uint64_t>(std::clamp(std::floor(0.01 / period), 1.0, static_cast<double>(kMaxCatchUpSteps)));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    step_period_ = period;
    schedule_anchor_ = Clock::now();
    schedule_anchor_step_ = stats_.steps;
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
        // Nothing is integrated and /clock stands still; resume without catching up.
        wake_.wait_for(lock, std::chrono::milliseconds(20), [this] { return !paused_ || !running_; });
        schedule_anchor_ = Clock::now();
        schedule_anchor_step_ = stats_.steps;
        continue;
      }
      target = stats_.steps + 1;
      while (target - stats_.steps < max_steps_per_wake && !isOutputStep(target))
        ++target;
      deadline = deadlineLocked(target);
    }
    std::this_thread::sleep_until(deadline);
    const Clock::time_point woke = Clock::now();
    double period_now = period;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      period_now = step_period_;  // setRealTimeFactor() may have changed it
    }
    const double behind = std::chrono::duration<double>(woke - deadline).count() / period_now;
    Outputs outputs;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (paused_)
        continue;  // paused while asleep: the pause integrated the steps up to it
      if (behind > catch_up_limit)
      {
        // Suspended or overloaded: give up the lost time rather than run a burst.
        schedule_anchor_ = woke;
        schedule_anchor_step_ = target;
        deadline = woke;
        ++stats_.schedule_resets;
        if (!config_.publish_clock)
        {
          const double target_time =
              simulator_.time() + static_cast<double>(target - stats_.steps) * config_.options.time_step;
          time_origin_ = stampAt(ros::Time::now(), -target_time);
        }
        if (!warned)
        {
          ROS_WARN(
              "quadcopter_sim: fell %.0f physics steps behind schedule; skipping ahead instead of catching up "
              "(warned once; /diagnostics counts the schedule resets)",
              behind);
          warned = true;
        }
      }
      while (stats_.steps < target)
        stepLocked();
      collectOutputsLocked(target, true, &outputs);
      outputs.has_deadline = true;
      outputs.deadline = deadline;
    }
    publishOutputs(&outputs);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  schedule_active_ = false;
}

void SimulatorNode::runExternalClock()
{
  // Follow another node's /clock: advance until the simulated time reaches it.
  const double dt = config_.options.time_step;
  bool anchored = false;
  bool warned_ahead = false;
  bool warned_jump = false;
  bool initial_published = false;
  while (running_ && ros::ok())
  {
    const ros::Time now = ros::Time::now();
    if (now.isZero())
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));  // no clock yet
      continue;
    }
    double sim_time = 0.0;
    bool paused = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      sim_time = simulator_.time();
      paused = paused_;
      if (!anchored)
      {
        time_origin_ = stampAt(now, -sim_time);
        anchored = true;
      }
      else if ((now - time_origin_).toSec() < sim_time - dt)
      {
        // The clock went backwards (e.g. a bag played with --loop): follow it from here.
        time_origin_ = stampAt(now, -sim_time);
        ++stats_.clock_jumps;
        if (!warned_jump)
        {
          ROS_WARN(
              "quadcopter_sim: /clock jumped backwards; continuing from the new time (warned once; "
              "/diagnostics counts the jumps)");
          warned_jump = true;
        }
      }
      if (paused)
        time_origin_ = stampAt(now, -sim_time);  // resume without catching up
    }
    if (!initial_published && !paused)
    {
      publishDue(0);  // the initial state, stamped with the first clock
      initial_published = true;
    }
    const double target = (now - time_origin_).toSec();
    int steps = 0;
    while (!paused && running_ && sim_time + 0.5 * dt <= target && steps < kMaxCatchUpSteps)
    {
      stepAndPublish();
      sim_time += dt;
      ++steps;
    }
    if (steps == kMaxCatchUpSteps && sim_time + 0.5 * dt <= target)
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.schedule_resets;
      time_origin_ = stampAt(now, -simulator_.time());
      if (!warned_ahead)
      {
        ROS_WARN("quadcopter_sim: /clock ran ahead by more than %d physics steps; skipping ahead", kMaxCatchUpSteps);
        warned_ahead = true;
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

void SimulatorNode::runLockstep()
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    time_origin_ = ros::Time(0, 0);  // deterministic stamps: the simulated time itself
  }
  publishClock(true);
  publishDue(0);
  while (running_ && ros::ok())
  {
    Eigen::Vector4d command;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      if (!wake_.wait_for(lock, std::chrono::milliseconds(100),
                          [this] { return !running_ || (!paused_ && !lockstep_commands_.empty()); }))
        continue;
      if (!running_)
        break;
      command = lockstep_commands_.front();
      lockstep_commands_.pop_front();
      applyCommand(command);
    }
    for (int i = 0; i < config_.lockstep_steps && running_; ++i)
      stepAndPublish();
    publishClock(true);
  }
}

void SimulatorNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = Clock::now();
  const double wall = std::chrono::duration<double>(now - rate_window_start_).count();
  const double physics_rate = wall > 0.0 ? static_cast<double>(stats_.steps - rate_window_steps_) / wall : 0.0;
  achieved_factor_ = wall > 0.0 ? (simulator_.time() - rate_window_sim_time_) / wall : 0.0;
  rate_window_start_ = now;
  rate_window_steps_ = stats_.steps;
  rate_window_sim_time_ = simulator_.time();

  if (simulator_.numericalFailures() > 0)
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "a physics step was not finite; last finite state kept");
  else if (timed_out_)
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "command timeout: rotors commanded to zero");
  else if (paused_)
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "paused");
  else
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "running");
  status.add("model", toString(config_.options.model));
  status.add("integrator", toString(config_.options.integrator));
  status.add("paused", paused_);
  status.add("simulated time [s]", simulator_.time());
  status.add("physics steps", stats_.steps);
  status.add("achieved physics rate [Hz]", physics_rate);
  status.add("achieved real-time factor", achieved_factor_);
  status.add("schedule resets", stats_.schedule_resets);
  status.add("clock jumps", stats_.clock_jumps);
  status.add("command age [s]", simulator_.time() - last_command_time_);
  status.add("accepted commands", stats_.accepted_commands);
  status.add("clamped commands", stats_.clamped_commands);
  status.add("rejected commands", stats_.rejected_commands);
  status.add("command timeouts", stats_.command_timeouts);
  status.add("rejected disturbances", stats_.rejected_disturbances);
  if (pacing_ == Pacing::kWallClock)
  {
    // Since the start: wall time from each message's deadline (anchor + k dt / factor)
    // to its publish() call.
    status.add("publications timed", publication_lateness_.count());
    status.add("publication lateness p50 [us]", publication_lateness_.percentileMicroseconds(0.50));
    status.add("publication lateness p99 [us]", publication_lateness_.percentileMicroseconds(0.99));
    status.add("publication lateness max [us]", publication_lateness_.maxMicroseconds());
  }
  status.add("numerical failures", simulator_.numericalFailures());
  status.add("singular steps", simulator_.singularSteps());
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
