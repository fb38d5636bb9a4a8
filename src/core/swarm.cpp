#include "quadcopter_sim/swarm.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace quadcopter_sim
{
const char* toString(SetpointStatus status)
{
  switch (status)
  {
    case SetpointStatus::kAccepted:
      return "accepted";
    case SetpointStatus::kRejected:
      return "rejected: a non-finite position or yaw, a position beyond the vehicle's limits, no such vehicle, or "
             "refused by the controller (disarmed)";
    case SetpointStatus::kCrashed:
      return "rejected: the vehicle has crashed into another one; reset it first";
    case SetpointStatus::kNoController:
      return "rejected: the vehicle has no in-process controller";
  }
  return "unknown";
}

SwarmCoupling::SwarmCoupling(const std::vector<SwarmVehicleSetup>& setups, const SwarmContactOptions& contacts)
  : contact_options_(contacts)
{
  std::ostringstream problems;
  if (setups.empty())
    problems << "\n  the swarm has no vehicles";
  if (contacts.enabled && (!(contacts.radius > 0.0) || !std::isfinite(contacts.radius)))
    problems << "\n  contacts/radius: must be a finite number > 0 [m], got " << contacts.radius;
  std::set<std::string> names;
  for (const SwarmVehicleSetup& v : setups)
  {
    if (v.name.empty())
      problems << "\n  a vehicle has an empty name";
    else if (!names.insert(v.name).second)
      problems << "\n  " << v.name << ": the name is used twice";
    if (v.controller_enabled && v.controller_period_steps < 1)
      problems << "\n  " << v.name << ": the controller period must be at least one step";
  }
  if (!problems.str().empty())
    throw std::invalid_argument("invalid swarm:" + problems.str());

  for (const SwarmVehicleSetup& v : setups)
  {
    Member m;
    m.name = v.name;
    m.period = v.controller_period_steps;
    m.vehicle = v.vehicle.params;
    m.gains = v.gains;
    m.flight = v.flight;
    m.limits = v.vehicle.limits;
    if (v.controller_enabled)
    {
      try
      {
        // The controller believes in the vehicle's own parameters, and refuses inputs
        // beyond the vehicle's own plausibility bounds.
        m.controller = std::make_unique<FlightController>(v.vehicle.params, v.gains, v.flight, m.limits);
      }
      catch (const std::invalid_argument& error)
      {
        throw std::invalid_argument("vehicle " + v.name + ": " + error.what());
      }
    }
    if (m.controller)
      controlled_.push_back(members_.size());
    members_.push_back(std::move(m));
  }
  if (contacts.enabled)
    finder_ = std::make_unique<KdTreeContactFinder>(contacts.radius);
  positions_.resize(members_.size());
}

std::size_t SwarmCoupling::find(const std::string& name) const
{
  for (std::size_t i = 0; i < members_.size(); ++i)
    if (members_[i].name == name)
      return i;
  return members_.size();
}

template <class Input>
InputResult SwarmCoupling::forward(std::size_t i, CommandLevel level, Input&& input)
{
  if (i >= members_.size())
    return { InputStatus::kRejected, "rejected: no such vehicle" };
  Member& m = members_[i];
  if (!m.controller)
  {
    ++without_controller_;
    return { InputStatus::kRejected, "rejected: the vehicle has no in-process controller" };
  }
  if (m.crashed)
    return m.controller->reject(level, "the vehicle has crashed into another one; reset it first");
  // At the vehicle's own simulated time (a paused vehicle's stands still).
  InputResult result = input(*m.controller, m.time);
  if (!m.started && m.controller->armed())
  {
    // Armed for the first time (since the start or the reset): the controller runs
    // from the next step on, every period.
    m.started = true;
    m.phase = 0;
  }
  return result;
}

SetpointStatus SwarmCoupling::setPositionWithStatus(std::size_t i, const Setpoint& setpoint)
{
  if (i >= members_.size() || !setpoint.position.allFinite() || !std::isfinite(setpoint.yaw))
    return SetpointStatus::kRejected;
  const InputResult result = setPosition(i, setpoint);
  if (result.applied())
    return SetpointStatus::kAccepted;
  if (!members_[i].controller)
    return SetpointStatus::kNoController;
  if (members_[i].crashed)
    return SetpointStatus::kCrashed;
  return SetpointStatus::kRejected;
}

InputResult SwarmCoupling::setPosition(std::size_t i, const Setpoint& setpoint)
{
  return forward(i, CommandLevel::kPosition, [&](FlightController& c, double t) { return c.setPosition(t, setpoint); });
}

InputResult SwarmCoupling::setVelocity(std::size_t i, const VelocityCommand& command)
{
  return forward(i, CommandLevel::kVelocity, [&](FlightController& c, double t) { return c.setVelocity(t, command); });
}

InputResult SwarmCoupling::setAttitude(std::size_t i, const AttitudeSetpoint& target)
{
  return forward(i, CommandLevel::kAttitude, [&](FlightController& c, double t) { return c.setAttitude(t, target); });
}

InputResult SwarmCoupling::setBodyRates(std::size_t i, const RateSetpoint& target)
{
  return forward(i, CommandLevel::kBodyRates, [&](FlightController& c, double t) { return c.setBodyRates(t, target); });
}

InputResult SwarmCoupling::setRotorSpeeds(std::size_t i, const Eigen::Vector4d& rotor_speeds)
{
  return forward(i, CommandLevel::kRotorSpeeds,
                 [&](FlightController& c, double t) { return c.setRotorSpeeds(t, rotor_speeds); });
}

InputResult SwarmCoupling::reject(std::size_t i, CommandLevel level, const std::string& reason)
{
  return forward(i, level, [&](FlightController& c, double) { return c.reject(level, reason); });
}

InputResult SwarmCoupling::arm(std::size_t i)
{
  return forward(i, CommandLevel::kNone, [&](FlightController& c, double t) { return c.arm(t); });
}

InputResult SwarmCoupling::disarm(std::size_t i)
{
  return forward(i, CommandLevel::kNone, [&](FlightController& c, double t) { return c.disarm(t); });
}

std::vector<std::string> SwarmCoupling::takeEvents(std::size_t i)
{
  if (i >= members_.size() || !members_[i].controller)
    return {};
  return members_[i].controller->takeEvents();
}

SwarmControllerCounters SwarmCoupling::controllerCounters() const
{
  SwarmControllerCounters sum;
  sum.without_controller = without_controller_;
  for (const Member& m : members_)
  {
    if (!m.controller)
      continue;
    ++sum.controllers;
    sum.armed += m.controller->armed() ? 1 : 0;
    for (int l = 0; l < kCommandLevelCount; ++l)
    {
      const InputCounters& now = m.controller->counters(static_cast<CommandLevel>(l));
      const InputCounters& before = m.retired[static_cast<std::size_t>(l)];
      sum.accepted[static_cast<std::size_t>(l)] += now.accepted + before.accepted;
      sum.clamped[static_cast<std::size_t>(l)] += now.clamped + before.clamped;
      sum.rejected[static_cast<std::size_t>(l)] += now.rejected + before.rejected;
    }
  }
  return sum;
}

void SwarmCoupling::onReset(std::size_t i)
{
  Member& m = members_[i];
  m.crashed = false;
  m.started = false;
  m.phase = 0;
  if (!m.controller)
    return;
  // A fresh controller: disarmed, no setpoint, armed again by the next input (with
  // arm_on_first_setpoint), so the vehicle stands until it gets one. Its counts are kept.
  for (int l = 0; l < kCommandLevelCount; ++l)
  {
    const InputCounters& now = m.controller->counters(static_cast<CommandLevel>(l));
    InputCounters& before = m.retired[static_cast<std::size_t>(l)];
    before.accepted += now.accepted;
    before.clamped += now.clamped;
    before.rejected += now.rejected;
  }
  m.controller = std::make_unique<FlightController>(m.vehicle, m.gains, m.flight, m.limits);
}

void SwarmCoupling::beforeStep(std::vector<Vehicle>& vehicles)
{
  if (!vehicles.empty())
    time_ = vehicles.front().time();
  for (std::size_t i = 0; i < members_.size(); ++i)
  {
    Member& m = members_[i];
    if (m.crashed)
    {
      if (!vehicles[i].command().isZero(0.0))
        vehicles[i].setCommand(Eigen::Vector4d::Zero());
      continue;
    }
    // Paused: its controller stands still with it (no update, its period's phase
    // kept), so the vehicle goes on after the pause as if it had not been.
    if (!m.controller || !m.started || vehicles[i].paused())
      continue;
    if (m.phase == 0)
    {
      // From the true state, at the vehicle's own simulated time. Disarmed (on request,
      // or landed) the output is zero rotor speeds; never armed, the vehicle keeps its
      // initial command (FlightOutput::active false).
      m.time = vehicles[i].ownTime();
      const FlightOutput output = m.controller->update(m.time, vehicles[i].state());
      if (output.active)
        vehicles[i].setCommand(output.rotor_speeds);
    }
    if (++m.phase == m.period)
      m.phase = 0;
  }
}

void SwarmCoupling::crash(std::size_t i, Vehicle& vehicle)
{
  Member& m = members_[i];
  if (m.crashed)
    return;
  m.crashed = true;
  if (m.controller)
    m.controller->disarm(m.time);
  vehicle.setCommand(Eigen::Vector4d::Zero());  // the rotors stop (with motor lag they spin down); it falls
  ++crash_count_;
}

void SwarmCoupling::afterStep(std::vector<Vehicle>& vehicles)
{
  if (!vehicles.empty())
    time_ = vehicles.front().time();
  // The time of the controllers' inputs until the next step.
  for (const std::size_t i : controlled_)
    members_[i].time = vehicles[i].ownTime();
  if (!finder_)
    return;
  for (std::size_t i = 0; i < members_.size(); ++i)
    positions_[i] = vehicles[i].state().position;
  previous_contacts_.swap(contacts_);
  finder_->find(positions_, &contacts_);
  // A paused vehicle is out of the world while it is held: no contact with it is
  // counted or answered (an answer would change the state that it holds).
  contacts_.erase(std::remove_if(contacts_.begin(), contacts_.end(),
                                 [&vehicles](const ContactPair& pair)
                                 { return vehicles[pair.first].paused() || vehicles[pair.second].paused(); }),
                  contacts_.end());

  // Contacts begun: in contacts_ but not in previous_contacts_ (both sorted).
  auto previous = previous_contacts_.begin();
  for (const ContactPair& pair : contacts_)
  {
    while (previous != previous_contacts_.end() && *previous < pair)
      ++previous;
    if (previous != previous_contacts_.end() && *previous == pair)
      continue;
    ++contact_count_;
    ++members_[pair.first].contacts;
    ++members_[pair.second].contacts;
  }

  switch (contact_options_.response)
  {
    case ContactResponse::kNone:
      break;
    case ContactResponse::kCrash:
      for (const ContactPair& pair : contacts_)
      {
        crash(pair.first, vehicles[pair.first]);
        crash(pair.second, vehicles[pair.second]);
      }
      break;
    case ContactResponse::kPush:
      for (const ContactPair& pair : contacts_)
      {
        Vehicle& a = vehicles[pair.first];
        Vehicle& b = vehicles[pair.second];
        ContactBody body_a { a.config().params.mass, a.state().position, a.state().velocity };
        ContactBody body_b { b.config().params.mass, b.state().position, b.state().velocity };
        if (!elasticPush(2.0 * contact_options_.radius, &body_a, &body_b))
          continue;  // not approaching: nothing to exchange
        ++push_count_;
        // Only the velocities change (Vehicle::setVelocity: no input counted, the
        // command and the watchdog kept). The overlap that elasticPush() would remove
        // is left: the pair now separates at its own speed (it is not a new contact).
        // Refused only beyond the vehicle's velocity limit: then that vehicle keeps
        // its velocity (the push is lost for it, the contact still counted).
        a.setVelocity(body_a.velocity);
        b.setVelocity(body_b.velocity);
      }
      break;
  }
}

std::vector<Vehicle> makeVehicles(const std::vector<SwarmVehicleSetup>& setups)
{
  if (setups.empty())
    throw std::invalid_argument("invalid swarm:\n  the swarm has no vehicles");
  std::vector<Vehicle> vehicles;
  vehicles.reserve(setups.size());
  for (const SwarmVehicleSetup& s : setups)
  {
    try
    {
      vehicles.emplace_back(s.vehicle);
    }
    catch (const std::invalid_argument& error)
    {
      throw std::invalid_argument("vehicle " + s.name + ": " + error.what());
    }
    if (vehicles.back().config().options.time_step != vehicles.front().config().options.time_step)
      throw std::invalid_argument("vehicle " + s.name + ": its time step differs from that of " +
                                  setups.front().name + " (one loop steps every vehicle)");
  }
  return vehicles;
}

Swarm::Swarm(const std::vector<SwarmVehicleSetup>& setups, const SwarmContactOptions& contacts)
  : vehicles_(makeVehicles(setups)), coupling_(setups, contacts)
{
}

void Swarm::step()
{
  coupling_.beforeStep(vehicles_);
  for (Vehicle& v : vehicles_)
    v.step();
  coupling_.afterStep(vehicles_);
}

void Swarm::reset(std::size_t i)
{
  vehicles_[i].reset();
  coupling_.onReset(i);
}

}  // namespace quadcopter_sim
