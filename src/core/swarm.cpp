#include "quadcopter_sim/swarm.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace quadcopter_sim
{
const char* toString(SwarmInputStatus status)
{
  switch (status)
  {
    case SwarmInputStatus::kAccepted:
      return "accepted";
    case SwarmInputStatus::kClamped:
      return "clamped to [0, max_rotor_speed]";
    case SwarmInputStatus::kRejected:
      return "rejected: a non-finite or negative value, or no such vehicle";
    case SwarmInputStatus::kCrashed:
      return "rejected: the vehicle has crashed into another one; reset it first";
    case SwarmInputStatus::kNoController:
      return "rejected: the vehicle has no in-process controller";
    case SwarmInputStatus::kUnderControl:
      return "rejected: the vehicle is flown by its in-process controller";
  }
  return "unknown";
}

Swarm::Swarm(std::vector<SwarmVehicleSetup> vehicles, const SwarmContactOptions& contacts)
  : contact_options_(contacts)
{
  std::ostringstream problems;
  if (vehicles.empty())
    problems << "\n  the swarm has no vehicles";
  if (contacts.enabled && (!(contacts.radius > 0.0) || !std::isfinite(contacts.radius)))
    problems << "\n  contacts/radius: must be a finite number > 0 [m], got " << contacts.radius;
  std::set<std::string> names;
  for (const SwarmVehicleSetup& v : vehicles)
  {
    if (v.name.empty())
      problems << "\n  a vehicle has an empty name";
    else if (!names.insert(v.name).second)
      problems << "\n  " << v.name << ": the name is used twice";
    if (v.options.time_step != vehicles.front().options.time_step)
      problems << "\n  " << v.name << ": time step " << v.options.time_step << " s differs from "
               << vehicles.front().options.time_step << " s of " << vehicles.front().name
               << " (one loop steps every vehicle)";
    if (v.controller_enabled && v.controller_period_steps < 1)
      problems << "\n  " << v.name << ": the controller period must be at least one step";
  }
  if (!problems.str().empty())
    throw std::invalid_argument("invalid swarm:" + problems.str());

  vehicles_.reserve(vehicles.size());
  for (SwarmVehicleSetup& setup : vehicles)
  {
    Member member;
    try
    {
      member.simulator = std::make_unique<Simulator>(setup.params, setup.options);
      if (setup.controller_enabled)
        member.controller = std::make_unique<Controller>(setup.params, setup.gains);
    }
    catch (const std::invalid_argument& error)
    {
      throw std::invalid_argument("vehicle " + setup.name + ": " + error.what());
    }
    member.setup = std::move(setup);
    vehicles_.push_back(std::move(member));
  }
  if (contacts.enabled)
    finder_ = std::make_unique<ContactFinder>(contacts.radius);
  positions_.resize(vehicles_.size());
  resetAll(0.0);
}

std::size_t Swarm::find(const std::string& name) const
{
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
    if (vehicles_[i].setup.name == name)
      return i;
  return vehicles_.size();
}

SwarmInputStatus Swarm::setCommand(std::size_t i, const Eigen::Vector4d& rotor_speeds)
{
  if (i >= vehicles_.size())
    return SwarmInputStatus::kRejected;
  Member& v = vehicles_[i];
  if (v.crashed)
    return SwarmInputStatus::kCrashed;
  if (v.controller)
    return SwarmInputStatus::kUnderControl;
  switch (v.simulator->setCommand(rotor_speeds))
  {
    case CommandStatus::kAccepted:
      return SwarmInputStatus::kAccepted;
    case CommandStatus::kClamped:
      return SwarmInputStatus::kClamped;
    case CommandStatus::kRejected:
      break;
  }
  return SwarmInputStatus::kRejected;
}

SwarmInputStatus Swarm::setSetpoint(std::size_t i, const Setpoint& setpoint)
{
  if (i >= vehicles_.size() || !setpoint.position.allFinite() || !std::isfinite(setpoint.yaw))
    return SwarmInputStatus::kRejected;
  Member& v = vehicles_[i];
  if (!v.controller)
    return SwarmInputStatus::kNoController;
  if (v.crashed)
    return SwarmInputStatus::kCrashed;
  if (!v.has_setpoint)
    v.control_phase = 0;  // the controller starts at the next step
  v.setpoint = setpoint;
  v.has_setpoint = true;
  return SwarmInputStatus::kAccepted;
}

void Swarm::step()
{
  for (Member& v : vehicles_)
  {
    if (v.controller && v.has_setpoint && !v.crashed)
    {
      if (v.control_phase == 0)
        v.simulator->setCommand(v.controller->compute(v.simulator->state(), v.setpoint).rotor_speeds);
      if (++v.control_phase == static_cast<std::uint64_t>(v.setup.controller_period_steps))
        v.control_phase = 0;
    }
    v.simulator->step();
  }
  ++steps_;
  if (finder_)
    findContacts();
}

void Swarm::crash(std::size_t i)
{
  Member& v = vehicles_[i];
  if (v.crashed)
    return;
  v.crashed = true;
  v.has_setpoint = false;
  v.simulator->setCommand(Eigen::Vector4d::Zero());  // the rotors stop; with motor lag they spin down
  ++crash_count_;
}

void Swarm::findContacts()
{
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
    positions_[i] = vehicles_[i].simulator->state().position;
  previous_contacts_.swap(contacts_);
  finder_->find(positions_, &contacts_);

  // Contacts begun: in contacts_ but not in previous_contacts_ (both sorted).
  auto previous = previous_contacts_.begin();
  for (const ContactPair& pair : contacts_)
  {
    while (previous != previous_contacts_.end() && *previous < pair)
      ++previous;
    if (previous != previous_contacts_.end() && *previous == pair)
      continue;
    ++contact_count_;
    ++vehicles_[pair.first].contacts;
    ++vehicles_[pair.second].contacts;
  }

  switch (contact_options_.response)
  {
    case ContactResponse::kNone:
      break;
    case ContactResponse::kCrash:
      for (const ContactPair& pair : contacts_)
      {
        crash(pair.first);
        crash(pair.second);
      }
      break;
    case ContactResponse::kPush:
      for (const ContactPair& pair : contacts_)
      {
        Simulator& a = *vehicles_[pair.first].simulator;
        Simulator& b = *vehicles_[pair.second].simulator;
        ContactBody body_a { a.parameters().mass, a.state().position, a.state().velocity };
        ContactBody body_b { b.parameters().mass, b.state().position, b.state().velocity };
        elasticPush(2.0 * contact_options_.radius, &body_a, &body_b);
        State state_a = a.state();
        State state_b = b.state();
        state_a.position = body_a.position;
        state_a.velocity = body_a.velocity;
        state_b.position = body_b.position;
        state_b.velocity = body_b.velocity;
        a.setState(state_a);  // finite in, finite out: cannot be refused
        b.setState(state_b);
      }
      break;
  }
}

void Swarm::reset(std::size_t i, double time)
{
  Member& v = vehicles_[i];
  v.simulator->setState(v.setup.initial_state);
  v.simulator->setCommand(v.setup.initial_command);
  v.simulator->setTime(time);
  v.has_setpoint = false;
  v.crashed = false;
  v.control_phase = 0;
}

void Swarm::resetAll(double time)
{
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
  {
    reset(i, time);
    vehicles_[i].contacts = 0;
  }
  contacts_.clear();
  previous_contacts_.clear();
  steps_ = 0;
  contact_count_ = 0;
  crash_count_ = 0;
}

}  // namespace quadcopter_sim
