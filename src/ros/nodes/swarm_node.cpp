#include "quadcopter_sim/ros/nodes/swarm_node.h"

#include <algorithm>
#include <cmath>

#include <boost/make_shared.hpp>
#include <std_msgs/UInt64.h>

#include "quadcopter_sim/ros/config/node_parameters.h"
#include "quadcopter_sim/ros/interface/conversions.h"
#include "quadcopter_sim/ros/engine/external_clock_pacer.h"
#include "quadcopter_sim/ros/engine/lockstep_pacer.h"
#include "quadcopter_sim/ros/engine/pacer_factory.h"
#include "quadcopter_sim/ros/interface/swarm_inputs.h"
#include "quadcopter_sim/ros/interface/vehicle_description.h"
#include "quadcopter_sim/ros/engine/wall_clock_pacer.h"

namespace quadcopter_sim
{
namespace ros_layer
{
SwarmNode::SwarmNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
  : nh_(nh)
  , private_nh_(private_nh)
  , config_(loadOrThrow<SwarmConfig>(private_nh, loadSwarmConfig, unknownSwarmKeys, NamedLog("swarm"),
                                     "quadcopter_sim swarm: "))
  , timing_(config_.vehicles.front().simulator)
  , setups_(toSwarmVehicleSetups(config_))
  , coupling_(setups_, config_.contacts)
  , decoder_(config_, setups_)
{
  std::vector<VehicleDescription> descriptions;
  std::vector<ros::NodeHandle> handles;
  bool odometry_sensor = false;
  for (std::size_t i = 0; i < config_.vehicles.size(); ++i)
  {
    const SwarmVehicleConfig& v = config_.vehicles[i];
    handles.emplace_back(nh_, v.name);
    descriptions.push_back(describeSwarmVehicle(v, handles.back().getNamespace()));
    odometry_sensor = odometry_sensor || v.simulator.odometry_sensor_enabled;
  }
  EngineOptions options;
  options.clock = timing_.publish_clock;
  options.clock_rate = timing_.clock_rate;
  options.markers = timing_.markers_enabled;
  options.markers_rate = timing_.markers_rate;
  try
  {
    engine_ = std::make_unique<Engine>(makeVehicles(setups_), descriptions, options);
  }
  catch (const std::invalid_argument& error)
  {
    throw ParameterError(error.what());
  }
  PublisherSinkOptions sink_options;
  sink_options.queue_size = timing_.output_queue_size;
  sink_options.odometry_sensor = odometry_sensor;
  sink_options.markers = timing_.markers_enabled;
  sink_options.markers_topic = "markers";  // on the private handle: ~markers, one array for every airframe
  sink_options.clock = timing_.publish_clock;
  sink_options.publisher_thread = !timing_.lockstep;  // real time: publish beside the physics thread
  sink_ = std::make_unique<RosPublisherSink>(handles, private_nh_, descriptions, sink_options);
  engine_->addSink(sink_.get());
  if (!config_.record.path.empty())  // the own recording: every vehicle into one bag
  {
    recording_ = std::make_unique<OwnRecording>(config_.record, private_nh_.resolveName("record/path"), handles,
                                                descriptions, private_nh_.resolveName("markers"), NamedLog("swarm"));
    engine_->addSink(recording_->sink());
  }
  hook_ = std::make_unique<SwarmStepHook>(&coupling_, engine_.get());
  hook_->onContacts(
      [this](std::uint64_t contacts)
      {
        auto message = boost::make_shared<std_msgs::UInt64>();
        message->data = contacts;
        contacts_pub_.publish(message);
      });

  pacer_ = makePacer(timing_, nh_, engine_.get());
  // Lockstep: the vehicles flown by their in-process controllers have their command
  // source inside; the others pace the periods (the loader refuses a swarm without any).
  for (const SwarmVehicleConfig& v : config_.vehicles)
    has_controller_.push_back(v.controller_enabled);
  if (auto* lockstep = dynamic_cast<LockstepPacer*>(pacer_.get()))
  {
    std::vector<bool> needs_command;
    for (const bool controlled : has_controller_)
      needs_command.push_back(!controlled);
    lockstep->setNeedsCommand(needs_command);
  }
  engine_->setPacer(pacer_.get());
  if (timing_.start_paused)
    engine_->post([](Engine& e) { e.pauseNow(true); }, false);

  io_.resize(config_.vehicles.size());
  for (std::size_t i = 0; i < config_.vehicles.size(); ++i)
  {
    ros::NodeHandle& vnh = handles[i];
    ros::NodeHandle sim_nh(vnh, "sim");
    VehicleIo& io = io_[i];
    // A vehicle flown by its in-process controller takes the controller node's
    // inputs (every command level) and its arming services; the others rotor commands.
    if (config_.vehicles[i].controller_enabled)
    {
      ros::NodeHandle controller_nh(vnh, "controller");
      io.setpoint_sub = vnh.subscribe<geometry_msgs::PoseStamped>(
          topicName(SwarmTopic::kSetpoint), 10,
          [this, i](const geometry_msgs::PoseStamped::ConstPtr& m) { onSetpoint(i, m); });
      io.cmd_vel_sub = vnh.subscribe<geometry_msgs::Twist>(
          topicName(SwarmTopic::kCmdVel), 10, [this, i](const geometry_msgs::Twist::ConstPtr& m) { onCmdVel(i, m); });
      io.cmd_vel_stamped_sub = vnh.subscribe<geometry_msgs::TwistStamped>(
          topicName(SwarmTopic::kCmdVelStamped), 10,
          [this, i](const geometry_msgs::TwistStamped::ConstPtr& m) { onCmdVelStamped(i, m); });
      io.attitude_sub = vnh.subscribe<quadcopter_sim::AttitudeTarget>(
          topicName(SwarmTopic::kAttitudeTarget), 10,
          [this, i](const quadcopter_sim::AttitudeTarget::ConstPtr& m) { onAttitudeTarget(i, m); }, ros::VoidConstPtr(),
          ros::TransportHints().tcpNoDelay());
      io.rotor_speeds_sub = vnh.subscribe<RotorSpeeds>(
          topicName(SwarmTopic::kCmdRotorSpeeds), 10,
          [this, i](const RotorSpeeds::ConstPtr& m) { onControllerRotorSpeeds(i, m); }, ros::VoidConstPtr(),
          ros::TransportHints().tcpNoDelay());
      io.arm_srv = controller_nh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
          "arm", [this, i](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& r) { return onArm(i, true, r); });
      io.disarm_srv = controller_nh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
          "disarm",
          [this, i](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& r) { return onArm(i, false, r); });
    }
    else
      io.command_sub = vnh.subscribe<RotorSpeeds>(
          topicName(SwarmTopic::kCommand), 100, [this, i](const RotorSpeeds::ConstPtr& m) { onCommand(i, m); },
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
    // Disturbances of this vehicle only (the single node's topics).
    io.wind_sub = vnh.subscribe<geometry_msgs::Vector3Stamped>(
        topicName(SwarmTopic::kWind), 10,
        [this, i](const geometry_msgs::Vector3Stamped::ConstPtr& m) { onWind(i, m); });
    io.wrench_sub = vnh.subscribe<geometry_msgs::WrenchStamped>(
        topicName(SwarmTopic::kExternalWrench), 10,
        [this, i](const geometry_msgs::WrenchStamped::ConstPtr& m) { onWrench(i, m); });
    io.reset_srv = sim_nh.advertiseService<std_srvs::Empty::Request, std_srvs::Empty::Response>(
        "reset", [this, i](std_srvs::Empty::Request&, std_srvs::Empty::Response&) { return onVehicleReset(i); });
    io.set_state_srv = sim_nh.advertiseService<SetState::Request, SetState::Response>(
        "set_state", [this, i](SetState::Request& q, SetState::Response& r) { return onSetState(i, q, r); });
    // This vehicle alone: its own time stands still, the swarm's clock runs on.
    io.pause_srv = sim_nh.advertiseService<std_srvs::Empty::Request, std_srvs::Empty::Response>(
        "pause", [this, i](std_srvs::Empty::Request&, std_srvs::Empty::Response&) { return onVehiclePause(i, true); });
    io.unpause_srv = sim_nh.advertiseService<std_srvs::Empty::Request, std_srvs::Empty::Response>(
        "unpause",
        [this, i](std_srvs::Empty::Request&, std_srvs::Empty::Response&) { return onVehiclePause(i, false); });
  }
  contacts_pub_ = private_nh_.advertise<std_msgs::UInt64>("contacts", 1, true);
  contacts_pub_.publish(boost::make_shared<std_msgs::UInt64>());
  pause_srv_ = private_nh_.advertiseService<std_srvs::Empty::Request, std_srvs::Empty::Response>(
      "pause", [this](std_srvs::Empty::Request&, std_srvs::Empty::Response&)
      {
        engine_->setPaused(true);
        return true;
      });
  unpause_srv_ = private_nh_.advertiseService<std_srvs::Empty::Request, std_srvs::Empty::Response>(
      "unpause", [this](std_srvs::Empty::Request&, std_srvs::Empty::Response&)
      {
        engine_->setPaused(false);
        return true;
      });
  reset_srv_ = private_nh_.advertiseService("reset", &SwarmNode::onReset, this);

  diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh_, private_nh_);
  diagnostics_->setHardwareID("quadcopter_sim_swarm");
  diagnostics_->add("swarm", this, &SwarmNode::diagnose);
  diagnostics_timer_ =
      nh_.createWallTimer(ros::WallDuration(0.5), [this](const ros::WallTimerEvent&) { diagnostics_->force_update(); });

  ROS_INFO_NAMED("swarm", "quadcopter_sim swarm: %s", startupLine(config_, pacer_->description()).c_str());
}

SwarmNode::~SwarmNode()
{
  stop();
}

void SwarmNode::start()
{
  engine_->start(pacer_.get());
}

void SwarmNode::stop()
{
  if (engine_)
    engine_->stop();
  if (recording_)
    recording_->close();
}

// ---------------------------------------------------------------------------
// Inputs: queued; the physics thread applies them.

void SwarmNode::onCommand(std::size_t vehicle, const RotorSpeeds::ConstPtr& message)
{
  engine_->submitCommand(vehicle, fromRotorSpeeds(*message));
}

void SwarmNode::onWind(std::size_t vehicle, const geometry_msgs::Vector3Stamped::ConstPtr& message)
{
  disturbance(vehicle, SwarmTopic::kWind, decodeWind(*message));
}

void SwarmNode::onWrench(std::size_t vehicle, const geometry_msgs::WrenchStamped::ConstPtr& message)
{
  disturbance(vehicle, SwarmTopic::kExternalWrench, decodeWrench(*message));
}

void SwarmNode::disturbance(std::size_t vehicle, SwarmTopic topic, DisturbanceInput input)
{
  hook_->postDisturbance(vehicle, topic, std::move(input));
}

void SwarmNode::controllerInput(std::size_t vehicle, SwarmTopic topic, ControllerInput input)
{
  hook_->postControllerInput(vehicle, topic, std::move(input));
}

void SwarmNode::onSetpoint(std::size_t vehicle, const geometry_msgs::PoseStamped::ConstPtr& message)
{
  controllerInput(vehicle, SwarmTopic::kSetpoint, decoder_.setpoint(vehicle, *message));
}

void SwarmNode::onCmdVel(std::size_t vehicle, const geometry_msgs::Twist::ConstPtr& message)
{
  controllerInput(vehicle, SwarmTopic::kCmdVel, decoder_.cmdVel(vehicle, *message));
}

void SwarmNode::onCmdVelStamped(std::size_t vehicle, const geometry_msgs::TwistStamped::ConstPtr& message)
{
  controllerInput(vehicle, SwarmTopic::kCmdVelStamped, decoder_.cmdVelStamped(vehicle, *message));
}

void SwarmNode::onAttitudeTarget(std::size_t vehicle, const quadcopter_sim::AttitudeTarget::ConstPtr& message)
{
  controllerInput(vehicle, SwarmTopic::kAttitudeTarget, decoder_.attitudeTarget(vehicle, *message));
}

void SwarmNode::onControllerRotorSpeeds(std::size_t vehicle, const RotorSpeeds::ConstPtr& message)
{
  controllerInput(vehicle, SwarmTopic::kCmdRotorSpeeds, decoder_.cmdRotorSpeeds(vehicle, *message));
}

bool SwarmNode::onArm(std::size_t vehicle, bool arm, std_srvs::Trigger::Response& response)
{
  try
  {
    const InputResult result = engine_->call<InputResult>(
        [this, vehicle, arm](Engine&)
        {
          const InputResult r = arm ? coupling_.arm(vehicle) : coupling_.disarm(vehicle);
          reportControllerInput(coupling_, engine_->log(vehicle), vehicle, arm ? "controller/arm" : "controller/disarm",
                                r);
          return r;
        },
        5.0, vehicle);
    response.success = result.applied();
    response.message = result.reason.empty() ? (arm ? "armed" : "disarmed") : result.reason;
  }
  catch (const EngineTimeout& e)
  {
    response.success = false;
    response.message = e.what();
  }
  return true;
}

bool SwarmNode::onVehicleReset(std::size_t vehicle)
{
  engine_->call<bool>(
      [this, vehicle](Engine& engine)
      {
        engine.vehicle(vehicle).reset();
        coupling_.onReset(vehicle);
        if (engine.pacer())
          engine.pacer()->onReset(engine, vehicle);
        engine.log(vehicle).info("reset to the initial state at simulated time %.6f s", engine.time());
        return true;
      },
      5.0, vehicle);
  return true;
}

bool SwarmNode::onVehiclePause(std::size_t vehicle, bool paused)
{
  try
  {
    engine_->setVehiclePaused(vehicle, paused);
  }
  catch (const EngineTimeout& e)
  {
    engine_->log(vehicle).error("%s: %s", paused ? "pause" : "unpause", e.what());
    return false;
  }
  return true;
}

bool SwarmNode::onReset(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  engine_->call<bool>(
      [this](Engine& engine)
      {
        for (std::size_t i = 0; i < engine.size(); ++i)
        {
          engine.vehicle(i).reset();
          coupling_.onReset(i);
          if (engine.pacer())
            engine.pacer()->onReset(engine, i);
        }
        return true;
      });
  ROS_INFO_NAMED("swarm", "quadcopter_sim swarm: every vehicle reset to its initial state");
  return true;
}

bool SwarmNode::onSetState(std::size_t vehicle, SetState::Request& request, SetState::Response& response)
{
  StateRequest state;
  const auto& p = request.pose.position;
  const auto& o = request.pose.orientation;
  state.position = Eigen::Vector3d(p.x, p.y, p.z);
  state.orientation = Eigen::Quaterniond(o.w, o.x, o.y, o.z);
  state.body_velocity = Eigen::Vector3d(request.twist.linear.x, request.twist.linear.y, request.twist.linear.z);
  state.body_rates = Eigen::Vector3d(request.twist.angular.x, request.twist.angular.y, request.twist.angular.z);
  state.rotor_speeds = Eigen::Vector4d(request.rotor_speeds[0], request.rotor_speeds[1], request.rotor_speeds[2],
                                       request.rotor_speeds[3]);
  const InputResult result = engine_->call<InputResult>(
      [vehicle, state](Engine& engine) { return engine.vehicle(vehicle).setState(state); }, 5.0, vehicle);
  response.success = result.applied();
  response.message = result.applied() ? "state set" : result.reason;
  if (!result.applied())
    engine_->log(vehicle).warn("set_state %s", result.reason.c_str());
  return true;
}

void SwarmNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status)
{
  struct Snapshot
  {
    double time = 0.0;
    std::uint64_t steps = 0, contacts = 0, crashes = 0, pushes = 0, touching = 0, crashed = 0;
    std::uint64_t rejected_commands = 0, numerical_failures = 0, schedule_resets = 0, rejected_disturbances = 0,
                  applied_disturbances = 0;
    SwarmControllerCounters controllers;
    bool paused = false;
    std::string excursion;
    std::string paused_vehicles;  ///< the names of the paused vehicles, comma-separated
    std::uint64_t paused_count = 0;
  };
  Snapshot s;
  try
  {
    s = engine_->call<Snapshot>(
        [this](Engine& engine)
        {
          Snapshot r;
          r.time = engine.time();
          r.steps = engine.steps();
          r.paused = engine.paused();
          r.schedule_resets = engine.counters().schedule_resets;
          r.applied_disturbances = hook_->appliedDisturbances();
          r.contacts = coupling_.contactCount();
          r.crashes = coupling_.crashCount();
          r.pushes = coupling_.pushCount();
          r.touching = coupling_.contacts().size();
          r.controllers = coupling_.controllerCounters();
          for (std::size_t i = 0; i < engine.size(); ++i)
          {
            const VehicleCounters c = engine.vehicle(i).counters();
            r.rejected_commands += c.rejected_commands;
            r.rejected_disturbances += c.rejected_disturbances;
            r.numerical_failures += c.numerical_failures;
            r.crashed += coupling_.crashed(i) ? 1 : 0;
            if (engine.vehicle(i).paused())
            {
              ++r.paused_count;
              if (r.paused_vehicles.size() < 200)  // a readable line; the count says how many
                r.paused_vehicles += (r.paused_vehicles.empty() ? "" : ", ") + coupling_.name(i);
            }
            if (r.excursion.empty() && !engine.vehicle(i).boundExcursion().empty())
              r.excursion = coupling_.name(i) + ": " + engine.vehicle(i).boundExcursion();
          }
          return r;
        },
        1.0);
  }
  catch (const EngineTimeout&)
  {
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "the simulation does not answer");
    return;
  }
  if (s.numerical_failures > 0)
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "a physics step was not finite; last finite state kept");
  else if (!s.excursion.empty())
    status.summary(diagnostic_msgs::DiagnosticStatus::ERROR, s.excursion);
  else if (s.crashed > 0)
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, std::to_string(s.crashed) + " vehicles crashed");
  else
    status.summary(diagnostic_msgs::DiagnosticStatus::OK,
                   s.paused ? std::string("paused")
                   : s.paused_count > 0
                       ? "running, " + std::to_string(s.paused_count) + " vehicles paused: " + s.paused_vehicles
                       : std::string("running"));
  status.add("vehicles", engine_->size());
  status.add("fleet size", config_.fleet_size);
  status.add("time mode", pacer_->description());
  status.add("paused", s.paused);
  status.add("paused vehicles", s.paused_count);
  status.add("paused vehicle names", s.paused_vehicles);
  status.add("simulated time [s]", s.time);
  status.add("physics steps", s.steps);
  status.add("schedule resets", s.schedule_resets);
  status.add("rejected commands", s.rejected_commands);
  status.add("applied disturbances", s.applied_disturbances);
  status.add("rejected disturbances", s.rejected_disturbances);
  // The in-process controllers: how many are armed, and their inputs per command level.
  const SwarmControllerCounters& k = s.controllers;
  status.add("in-process controllers", k.controllers);
  status.add("armed controllers", k.armed);
  status.add("rejected setpoints", k.rejected[static_cast<std::size_t>(CommandLevel::kPosition)]);
  for (const CommandLevel level : { CommandLevel::kPosition, CommandLevel::kVelocity, CommandLevel::kAttitude,
                                    CommandLevel::kBodyRates, CommandLevel::kRotorSpeeds })
  {
    const auto l = static_cast<std::size_t>(level);
    const std::string name = std::string(toString(level)) + " inputs ";
    status.add(name + "accepted", k.accepted[l]);
    status.add(name + "clamped", k.clamped[l]);
    status.add(name + "rejected", k.rejected[l]);
  }
  status.add("arm and disarm requests rejected", k.rejected[static_cast<std::size_t>(CommandLevel::kNone)]);
  status.add("contacts enabled", config_.contacts.enabled);
  status.add("contact response", toString(config_.contacts.response));
  status.add("contacts", s.contacts);
  status.add("pairs touching now", s.touching);
  status.add("crashes", s.crashes);
  status.add("crashed vehicles", s.crashed);
  status.add("pushes", s.pushes);
  status.add("numerical failures", s.numerical_failures);
}

}  // namespace ros_layer
}  // namespace quadcopter_sim
