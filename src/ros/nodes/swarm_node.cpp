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
namespace ros_adapter
{
SwarmNode::SwarmNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
  : nh_(nh)
  , private_nh_(private_nh)
  , config_(loadOrThrow<SwarmConfig>(private_nh, loadSwarmConfig, unknownSwarmKeys, NamedLog("swarm"),
                                     "quadcopter_sim swarm: "))
  , swarm_wide_(config_.vehicles.front().simulator)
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
  options.clock = swarm_wide_.publish_clock;
  options.clock_rate = swarm_wide_.clock_rate;
  options.markers = swarm_wide_.markers_enabled;
  options.markers_rate = swarm_wide_.markers_rate;
  try
  {
    engine_ = std::make_unique<Engine>(makeVehicles(setups_), descriptions, options);
  }
  catch (const std::invalid_argument& error)
  {
    throw ParameterError(error.what());
  }
  PublisherSinkOptions sink_options;
  sink_options.queue_size = swarm_wide_.output_queue_size;
  sink_options.odometry_sensor = odometry_sensor;
  sink_options.markers = swarm_wide_.markers_enabled;
  sink_options.markers_topic = "markers";  // on the private handle: ~markers, one array for every airframe
  sink_options.clock = swarm_wide_.publish_clock;
  sink_options.publisher_thread = !swarm_wide_.lockstep;  // real time: publish beside the physics thread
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

  pacer_ = makePacer(swarm_wide_, nh_, engine_.get());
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
  if (swarm_wide_.start_paused)
    engine_->post([](Engine& e) { e.setPausedOnPhysicsThread(true); }, false);

  // A vehicle's reset also resets its in-process controller and its contacts.
  services_ = std::make_unique<VehicleServices>(engine_.get(),
                                                [this](Engine&, std::size_t vehicle) { coupling_.onReset(vehicle); });
  io_.resize(config_.vehicles.size());
  for (std::size_t i = 0; i < config_.vehicles.size(); ++i)
  {
    ros::NodeHandle& vnh = handles[i];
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
    // Pause: this vehicle alone; its own time stands still, the swarm's clock runs on.
    services_->advertise(ros::NodeHandle(vnh, "sim"), i, VehicleServices::PauseScope::kVehicle);
  }
  contacts_pub_ = private_nh_.advertise<std_msgs::UInt64>("contacts", 1, true);
  contacts_pub_.publish(boost::make_shared<std_msgs::UInt64>());
  services_->advertiseEngine(private_nh_, NamedLog("swarm"));

  EngineDiagnostics::Options diagnostics;
  diagnostics.hardware_id = "quadcopter_sim_swarm";
  diagnostics.task = "swarm";
  diagnostics.publisher = sink_.get();
  diagnostics.wall_clock = dynamic_cast<WallClockPacer*>(pacer_.get()) != nullptr;
  diagnostics_ = std::make_unique<EngineDiagnostics>(
      nh_, private_nh_, engine_.get(), diagnostics,
      [this](EngineReport& report, diagnostic_updater::DiagnosticStatusWrapper& status) { diagnose(report, status); });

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

void SwarmNode::diagnose(EngineReport& report, diagnostic_updater::DiagnosticStatusWrapper& status)
{
  struct Snapshot
  {
    EngineStatus engine;
    FleetStatus fleet;
    std::uint64_t contacts = 0, crashes = 0, pushes = 0, touching = 0, crashed = 0, applied_disturbances = 0;
    SwarmControllerCounters controllers;
    std::string sensors;      ///< of the first vehicle (its overrides may differ per vehicle)
    std::size_t noisy = 0;    ///< vehicles with their sensor noise on
  };
  Snapshot s;
  try
  {
    s = engine_->call<Snapshot>(
        [this](Engine& engine)
        {
          Snapshot r;
          r.engine = engineStatus(engine);
          for (std::size_t i = 0; i < engine.size(); ++i)
          {
            r.fleet.add(vehicleStatus(engine.vehicle(i)), coupling_.name(i));
            r.crashed += coupling_.crashed(i) ? 1 : 0;
            r.noisy += engine.vehicle(i).noiseEnabled() ? 1 : 0;
          }
          if (engine.size() > 0)
            r.sensors = sensorSummary(engine.vehicle(0));
          r.applied_disturbances = hook_->appliedDisturbances();
          r.contacts = coupling_.contactCount();
          r.crashes = coupling_.crashCount();
          r.pushes = coupling_.pushCount();
          r.touching = coupling_.contacts().size();
          r.controllers = coupling_.controllerCounters();
          return r;
        },
        EngineReport::kSnapshotTimeout);
  }
  catch (const EngineTimeout& e)
  {
    summarizeNoAnswer(status, e);
    return;
  }
  summarize(status, s.engine, s.fleet, s.crashed > 0 ? std::to_string(s.crashed) + " vehicles crashed" : "");
  status.add("vehicles", engine_->size());
  status.add("fleet size", config_.fleet_size);
  status.add("time mode", pacer_->description());
  status.add("sensors (first vehicle)", s.sensors);
  status.add("vehicles with sensor noise on", s.noisy);
  report.addEngineValues(status, s.engine);
  addPausedValues(status, s.fleet);
  addCounterValues(status, s.fleet);
  addFaultValues(status, s.fleet);
  status.add("applied disturbances", s.applied_disturbances);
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
  report.addLatenessValues(status);
}

}  // namespace ros_adapter
}  // namespace quadcopter_sim
