// Checkpoint support of the Simulation: its state between two steps written
// into a StateArchive and read back. Kept apart from simulation.cpp because
// it touches every part of the engine once and none of the step's logic.
// What is saved: every particle column (forces included: the next step's
// first half-kick uses them), the neighbour lists as they are (so the pair
// order and the summation order stay those of the run), the contact
// histories, the effects' own state, walls removed so far, the clock, the
// removal record and the energy ledger.
#include "dem/simulation.hpp"

#include <sstream>

namespace talus::dem {

namespace {

void put_particles(StateArchive& archive, const Particles& p) {
  archive.put("particles/id", p.id);
  archive.put("particles/position", p.position);
  archive.put("particles/velocity", p.velocity);
  archive.put("particles/spin", p.spin);
  archive.put("particles/force", p.force);
  archive.put("particles/torque", p.torque);
  archive.put("particles/radius", p.radius);
  archive.put("particles/mass", p.mass);
  archive.put("particles/inverse_mass", p.inverse_mass);
  archive.put("particles/inverse_inertia", p.inverse_inertia);
  archive.put("particles/material", p.material);
}

Particles get_particles(const StateArchive& archive) {
  Particles p;
  p.id = archive.get<std::int64_t>("particles/id");
  p.position = archive.get<Vector3>("particles/position");
  p.velocity = archive.get<Vector3>("particles/velocity");
  p.spin = archive.get<Vector3>("particles/spin");
  p.force = archive.get<Vector3>("particles/force");
  p.torque = archive.get<Vector3>("particles/torque");
  p.radius = archive.get<double>("particles/radius");
  p.mass = archive.get<double>("particles/mass");
  p.inverse_mass = archive.get<double>("particles/inverse_mass");
  p.inverse_inertia = archive.get<double>("particles/inverse_inertia");
  p.material = archive.get<std::int32_t>("particles/material");
  const std::size_t n = p.id.size();
  for (std::size_t size : {p.position.size(), p.velocity.size(), p.spin.size(), p.force.size(), p.torque.size(),
                           p.radius.size(), p.mass.size(), p.inverse_mass.size(), p.inverse_inertia.size(), p.material.size()})
    if (size != n) throw std::runtime_error("checkpoint particle columns have different lengths");
  return p;
}

// Removed balls as columns; the reasons as one text, a line each.
void put_removed(StateArchive& archive, const std::vector<RemovedBall>& removed) {
  std::vector<std::int64_t> id;
  std::vector<double> time, radius, mass;
  std::vector<Vector3> position, velocity;
  std::string reasons;
  for (const RemovedBall& ball : removed) {
    id.push_back(ball.id);
    time.push_back(ball.time);
    position.push_back(ball.position);
    velocity.push_back(ball.velocity);
    radius.push_back(ball.radius);
    mass.push_back(ball.mass);
    reasons += ball.reason + '\n';
  }
  archive.put("removed/id", id);
  archive.put("removed/time", time);
  archive.put("removed/position", position);
  archive.put("removed/velocity", velocity);
  archive.put("removed/radius", radius);
  archive.put("removed/mass", mass);
  archive.put_text("removed/reason", reasons);
}

std::vector<RemovedBall> get_removed(const StateArchive& archive) {
  const auto id = archive.get<std::int64_t>("removed/id");
  const auto time = archive.get<double>("removed/time");
  const auto position = archive.get<Vector3>("removed/position");
  const auto velocity = archive.get<Vector3>("removed/velocity");
  const auto radius = archive.get<double>("removed/radius");
  const auto mass = archive.get<double>("removed/mass");
  std::istringstream reasons(archive.get_text("removed/reason"));
  std::vector<RemovedBall> removed(id.size());
  for (std::size_t k = 0; k < id.size(); ++k) {
    removed[k] = {id[k], time.at(k), position.at(k), velocity.at(k), radius.at(k), mass.at(k), ""};
    std::getline(reasons, removed[k].reason);
  }
  return removed;
}

std::string joined_effect_names(const std::vector<std::unique_ptr<Effect>>& effects) {
  std::string names;
  for (const auto& effect : effects) names += effect->name() + ' ';
  return names;
}

}  // namespace

void Simulation::save_state(StateArchive& archive) const {
  archive.put_text("engine/contact_model", contacts_->name());
  archive.put_text("engine/effects", joined_effect_names(effects_));
  archive.put_value("engine/time", time_);
  archive.put_value("engine/time_step", dt_);
  archive.put_value("engine/critical_time_step", critical_dt_);
  archive.put_value("engine/steps", steps_);
  archive.put_value("engine/rebuild_requested", static_cast<std::uint8_t>(rebuild_requested_));
  archive.put_value("engine/forces_cleared", static_cast<std::uint8_t>(forces_cleared_));
  std::vector<std::int64_t> pending_ids;
  std::string pending_reasons;
  for (const auto& [id, reason] : pending_removals_) {
    pending_ids.push_back(id);
    pending_reasons += reason + '\n';
  }
  archive.put("engine/pending_removals", pending_ids);
  archive.put_text("engine/pending_reasons", pending_reasons);
  archive.put_value("engine/removed_energy", removed_energy_);
  archive.put_value("engine/contact_dissipation", contact_dissipation_);
  archive.put_value("engine/last_elastic", last_elastic_);
  archive.put_value("engine/dropped_wall_contacts", dropped_wall_contacts_);
  std::vector<std::uint8_t> active;
  for (const Wall& wall : walls_) active.push_back(wall.active);
  archive.put("engine/wall_active", active);
  put_particles(archive, particles_);
  put_removed(archive, removed_);
  search_.save_state(archive);
  contacts_->save_state(archive);
  archive.put_text("engine/sleeping", sleep_ ? "on" : "off");
  if (sleep_) sleep_->save_state(archive);
  for (const auto& effect : effects_) effect->save_state(archive, "effects/" + effect->name() + "/");
}

void Simulation::restore_state(const StateArchive& archive) {
  const auto expect_same = [&](const std::string& entry, const std::string& here) {
    const std::string there = archive.get_text(entry);
    if (there != here)
      throw std::runtime_error("the checkpoint was written by another scene: its " + entry + " is '" + there +
                               "', this scene's is '" + here + "'");
  };
  expect_same("engine/contact_model", contacts_->name());
  expect_same("engine/effects", joined_effect_names(effects_));
  expect_same("engine/sleeping", sleep_ ? "on" : "off");
  const auto active = archive.get<std::uint8_t>("engine/wall_active");
  if (active.size() != walls_.size())
    throw std::runtime_error("the checkpoint was written by another scene: it has " + std::to_string(active.size()) +
                             " walls, this scene " + std::to_string(walls_.size()));
  for (std::size_t w = 0; w < walls_.size(); ++w) walls_[w].active = active[w] != 0;
  time_ = archive.get_value<double>("engine/time");
  dt_ = archive.get_value<double>("engine/time_step");
  critical_dt_ = archive.get_value<double>("engine/critical_time_step");
  steps_ = archive.get_value<std::uint64_t>("engine/steps");
  rebuild_requested_ = archive.get_value<std::uint8_t>("engine/rebuild_requested") != 0;
  forces_cleared_ = archive.get_value<std::uint8_t>("engine/forces_cleared") != 0;
  domain_near_ = true;  // not archived: the half-steps bound the positions until the next rebuild finds out
  pending_removals_.clear();
  std::istringstream pending_reasons(archive.get_text("engine/pending_reasons"));
  for (const std::int64_t id : archive.get<std::int64_t>("engine/pending_removals")) std::getline(pending_reasons, pending_removals_[id]);
  removed_energy_ = archive.get_value<double>("engine/removed_energy");
  contact_dissipation_ = archive.get_value<DissipationTally>("engine/contact_dissipation");
  last_elastic_ = archive.get_value<double>("engine/last_elastic");
  dropped_wall_contacts_ = archive.get_value<std::uint64_t>("engine/dropped_wall_contacts");
  particles_ = get_particles(archive);
  removed_ = get_removed(archive);
  search_.restore_state(archive);
  contacts_->restore_state(archive);
  if (sleep_) sleep_->restore_state(archive);
  for (const auto& effect : effects_) effect->restore_state(archive, "effects/" + effect->name() + "/");
}

}  // namespace talus::dem
