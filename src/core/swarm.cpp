#include "quadcopter_sim/swarm.h"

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
      return "rejected: a non-finite position or yaw, or no such vehicle";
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
    if (v.controller_enabled)
    {
      try
      {
        // The controller believes in the vehicle's own parameters.
        m.controller = std::make_shared<const Controller>(v.vehicle.params, v.gains);
      }
      catch (const std::invalid_argument& error)
      {
        throw std::invalid_argument("vehicle " + v.name + ": " + error.what());
      }
    }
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

SetpointStatus SwarmCoupling::setSetpoint(std::size_t i, const Setpoint& setpoint)
{
  if (i >= members_.size() || !setpoint.position.allFinite() || !std::isfinite(setpoint.yaw))
    return SetpointStatus::kRejected;
  Member& m = members_[i];
  if (!m.controller)
    return SetpointStatus::kNoController;
  if (m.crashed)
    return SetpointStatus::kCrashed;
  if (!m.has_setpoint)
    m.phase = 0;  // the controller runs at the next step
  m.setpoint = setpoint;
  m.has_setpoint = true;
  return SetpointStatus::kAccepted;
}

void SwarmCoupling::onReset(std::size_t i)
{
  Member& m = members_[i];
  m.has_setpoint = false;
  m.crashed = false;
  m.phase = 0;
}

void SwarmCoupling::beforeStep(std::vector<Vehicle>& vehicles)
{
  for (std::size_t i = 0; i < members_.size(); ++i)
  {
    Member& m = members_[i];
    if (m.crashed)
    {
      if (!vehicles[i].command().isZero(0.0))
        vehicles[i].setCommand(Eigen::Vector4d::Zero());
      continue;
    }
    if (!m.controller || !m.has_setpoint)
      continue;
    if (m.phase == 0)
      vehicles[i].setCommand(m.controller->compute(vehicles[i].state(), m.setpoint).rotor_speeds);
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
  m.has_setpoint = false;
  vehicle.setCommand(Eigen::Vector4d::Zero());  // the rotors stop (with motor lag they spin down); it falls
  ++crash_count_;
}

void SwarmCoupling::afterStep(std::vector<Vehicle>& vehicles)
{
  if (!finder_)
    return;
  for (std::size_t i = 0; i < members_.size(); ++i)
    positions_[i] = vehicles[i].state().position;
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
        if (elasticPush(2.0 * contact_options_.radius, &body_a, &body_b))
          ++push_count_;
        for (const auto& moved : { std::make_pair(&a, &body_a), std::make_pair(&b, &body_b) })
        {
          Vehicle& v = *moved.first;
          const State& s = v.state();
          StateRequest request;
          request.position = moved.second->position;
          request.orientation = s.orientation;
          request.body_velocity = s.orientation.conjugate() * moved.second->velocity;
          request.body_rates = s.body_rates;
          request.rotor_speeds = s.rotor_speeds;
          const Eigen::Vector4d command = v.command();
          // Refused only beyond the vehicle's limits or below the ground: then the
          // vehicle keeps its state (the push is lost, the contact still counted).
          if (v.setState(request).applied())
            v.setCommand(command);  // set_state sets the command to the rotor speeds; keep the one in use
        }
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
