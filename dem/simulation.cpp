// The time step of the engine (velocity Verlet, as LIGGGHTS' nve/sphere):
//   v += dt/2 F/m, omega += dt/2 T/I, x += dt v;  forces at the new positions;
//   v += dt/2 F/m, omega += dt/2 T/I;  whole-step effects after integration.
// With constant force this reproduces the free-fall parabola exactly. The two
// half-steps are in dem/integration.cpp; run_steps lets the next step's first
// half-step do this step's second half-kick where nothing reads the velocities
// between them (bit for bit the same: defer_second_half_kick below).
#include "dem/simulation.hpp"

#include "dem/parallel.hpp"
#include "dem/spatial_order.hpp"
#include "dem/work_columns.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <type_traits>
#include <utility>

namespace talus::dem {

double EnergyReport::total() const {
  double sum = kinetic_translation + kinetic_rotation + potential + elastic + removed;
  for (const auto& [name, joules] : dissipated) sum += joules;
  return sum;
}

Simulation::Simulation(Particles particles, std::vector<Wall> walls, const ContactSetup& contact_setup,
                       std::vector<std::unique_ptr<Effect>> effects, const SimulationSettings& settings)
    : particles_(std::move(particles)),
      walls_(std::move(walls)),
      contacts_(make_contact_model(contact_setup)),
      effects_(std::move(effects)),
      settings_(settings),
      search_(settings.skin) {
  if (settings_.threads > 0) omp_set_num_threads(settings_.threads);
  if (settings_.sleep) sleep_ = std::make_unique<SleepControl>(*settings_.sleep, particles_.size());
  if (!(settings_.skin > 0.0)) throw std::invalid_argument("neighbour skin must be > 0 m");
  for (const auto& effect : effects_) {
    effect->check(particles_);
    if (const auto acceleration = effect->uniform_acceleration()) {
      if (effect->hooks() & hook_body_force)  // the engine would never call its add_body_forces
        throw std::invalid_argument("effect '" + effect->name() + "' declares both a uniform acceleration and a body-force hook");
      uniform_acceleration_ += *acceleration;
    } else if (effect->hooks() & hook_body_force) {
      body_force_effects_.push_back(effect.get());
    }
    if (effect->hooks() & hook_force_modifier) force_modifier_effects_.push_back(effect.get());
    if (effect->hooks() & hook_after_integration) after_integration_effects_.push_back(effect.get());
    if (effect->hooks() & hook_after_step) after_step_effects_.push_back(effect.get());
    if (effect->hooks() & hook_pair_force) pair_force_effects_.push_back(effect.get());
    if (const PairExclusion* exclusion = effect->pair_exclusion()) {
      if (contacts_->excludes_pairs()) throw std::invalid_argument("two effects exclude ball pairs from the contacts: at most one bond law per scene");
      contacts_->set_pair_exclusion(exclusion);
    }
  }
  accelerated_ = uniform_acceleration_ != Vector3::Zero();  // zero gravity: the forces start from zero, no mass column read
  critical_dt_ = contacts_->critical_time_step(particles_);
  for (const auto& effect : effects_) critical_dt_ = effect->limit_time_step(critical_dt_, particles_);
  if (settings_.time_step > 0.0) {
    if (settings_.time_step > critical_dt_) {
      std::ostringstream message;
      message << "time step " << settings_.time_step << " s exceeds the stable limit " << critical_dt_
              << " s (min sqrt(m/k) over balls and contact types)";
      throw std::invalid_argument(message.str());
    }
    dt_ = settings_.time_step;
  } else {
    if (!(settings_.safety_factor > 0.0 && settings_.safety_factor <= 1.0))
      throw std::invalid_argument("time-step safety factor must be in (0, 1]");
    if (!std::isfinite(critical_dt_)) throw std::invalid_argument("no balls: give an explicit time step");
    dt_ = settings_.safety_factor * critical_dt_;
  }
  rebuild();
  compute_forces(0.0, true);  // forces at t = 0; dt = 0 leaves the springs' history untouched
}

const Effect* Simulation::find_effect(const std::string& name) const {
  for (const auto& effect : effects_)
    if (effect->name() == name) return effect.get();
  return nullptr;
}

std::vector<std::string> Simulation::effect_names() const {
  std::vector<std::string> names;
  for (const auto& effect : effects_) names.push_back(effect->name());
  return names;
}

bool Simulation::compute_forces(double dt, bool measure_energy, ForceTeamTail* tail) {
  if (!forces_cleared_) {  // forces start from the uniform body forces m a (none: zero)
    // Of the awake balls only, when balls sleep: nothing reads a sleeper's force, and waking
    // clears it (the quiet end of the Åknes-scale scene spent 8 % of its time clearing sleepers).
    const ActiveBalls balls = active_balls();
#pragma omp parallel for schedule(static) num_threads(thread_count_for(balls.count))
    for (std::size_t k = 0; k < balls.count; ++k) {
      const std::size_t i = balls[k];
      particles_.force[i] = particles_.mass[i] * uniform_acceleration_;
      particles_.torque[i].setZero();
    }
  }
  forces_cleared_ = false;
  tally_ = ContactStepTally{};
  for (Effect* effect : pair_force_effects_) effect->prepare_pairs(particles_, time_);
  // The tail only where nothing adds forces after the contacts.
  const bool tail_possible = pair_force_effects_.empty() && body_force_effects_.empty() && force_modifier_effects_.empty();
  const bool tail_ran = contacts_->compute(particles_, search_, walls_, dt, measure_energy, tally_, sleep_ ? sleep_->asleep() : nullptr,
                                           sleep_ ? sleep_->awake().size() : particles_.size(), tail_possible ? tail : nullptr);
  for (Effect* effect : pair_force_effects_) effect->add_pair_forces(particles_, time_, dt);
  contact_dissipation_ += tally_.dissipation;
  if (measure_energy) last_elastic_ = tally_.elastic_energy;
  dropped_wall_contacts_ += tally_.dropped_wall_contacts;
  const ActiveBalls balls = active_balls();
  for (Effect* effect : body_force_effects_) effect->add_body_forces(particles_, balls);
  for (Effect* effect : force_modifier_effects_) effect->modify_forces(particles_, balls, dt);
  return tail_ran;
}

void Simulation::step(bool measure_energy) { advance(measure_energy, false); }

void Simulation::advance(bool measure_energy, bool next_step_follows) {
  const bool moved = first_half_step_done_ ? finish_first_half_step_done_in_team() : first_half_step();
  time_ += dt_;
  remove_walls_due();
  if (rebuild_requested_ || !pending_removals_.empty() || moved) rebuild();
  // The second half-kick in the contact model's team where it can (one parallel region a step
  // less), unless the next step's first half-step may do it; in run_steps, the next step's first
  // half-step after it where nothing reads the state between the steps (one region less again).
  KickInForceTeam kick_in_force_team(*this, next_step_follows && first_half_step_can_join_kick());
  const bool may_wait = next_step_follows && second_half_kick_can_wait();
  if (compute_forces(dt_, measure_energy, may_wait || !settings_.kick_in_force_team ? nullptr : &kick_in_force_team)) {
    ++totals_.kicks_in_force_team;
    if (!kick_in_force_team.finish()) run_after_integration_effects();
  } else if (next_step_follows && defer_second_half_kick()) {
    ++totals_.fused_half_kicks;
  } else if (!second_half_step()) {
    run_after_integration_effects();
  }
  ++steps_;
  totals_.particle_steps += static_cast<double>(particles_.size());
  totals_.ball_ball_contacts += static_cast<double>(tally_.ball_ball_contacts);
  totals_.ball_wall_contacts += static_cast<double>(tally_.ball_wall_contacts);
  totals_.listed_pairs += static_cast<double>(search_.pair_count());
  if (sleep_ && sleep_->update(particles_, search_, contacts_->pair_touching(), ball_links(), dt_, steps_)) repartition_pairs();
  if (!after_step_effects_.empty()) run_after_step_effects();
}

// Balls an after-step effect flags leave at once, so that what RemovedBall
// records (time, position, velocity) is the state the effect saw.
void Simulation::run_after_step_effects() {
  std::vector<std::int64_t> removals;
  for (Effect* effect : after_step_effects_) {
    removals.clear();
    effect->after_step(particles_, time_, removals);
    if (!removals.empty()) remove_balls(removals, effect->removal_reason());
  }
  if (!pending_removals_.empty()) rebuild();
}

void Simulation::run_steps(std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s) advance(false, s + 1 < steps);
}

// Leaves this step's second half-kick to the next step's first half-step when nothing reads the
// velocities before it: no sleeping (its update reads the speeds), no after-step effect, and
// after-integration effects only that work on one list of balls (those balls are kicked now and
// the effects run on them, as in step()). Returns false, changing nothing, otherwise.
bool Simulation::defer_second_half_kick() {
  if (!second_half_kick_can_wait()) return false;
  const std::vector<std::int32_t>* listed = nullptr;
  for (Effect* effect : after_integration_effects_) {
    const std::vector<std::int32_t>* balls = effect->after_integration_balls(*contacts_);
    if (balls == nullptr || (listed != nullptr && balls != listed)) return false;
    listed = balls;
  }
  if (listed && !second_half_kick(listed->data(), listed->size(), true)) run_after_integration_effects();
  kicked_ = listed;
  kick_pending_ = true;
  return true;
}

// The conditions of defer_second_half_kick but for its effects' lists (whose table the next force
// computation may lay out anew): where they fail, the kick cannot wait for the next step.
bool Simulation::second_half_kick_can_wait() const {
  return !sleep_ && after_step_effects_.empty() && particles_.size() >= settings_.fused_half_kick_minimum_balls;
}

// Whether run_steps' next first half-step may run in this step's contact team, after the second
// half-kick: what advance() does between the two must neither read nor change the balls. Without
// sleeping balls and after-step effects it only counts the step. (From fused_half_kick_minimum_balls
// balls on, run_steps fuses the kick into the next first half-step instead.)
bool Simulation::first_half_step_can_join_kick() const {
  return !sleep_ && after_step_effects_.empty() && particles_.size() < settings_.fused_half_kick_minimum_balls;
}

// The first half-step done in the last step's contact team, finished where it would have run.
bool Simulation::finish_first_half_step_done_in_team() {
  HalfStepOutcome outcome;
  for (const HalfStepOutcome& share : first_half_step_outcomes_) outcome.combine(share);
  const FirstHalfStepPlan plan = *first_half_step_done_;
  first_half_step_done_.reset();
  ++totals_.first_half_steps_in_force_team;
  return finish_first_half_step(plan, outcome);
}

void Simulation::run_after_integration_effects() {
  const ActiveBalls balls = active_balls();
  for (Effect* effect : after_integration_effects_) effect->after_integration(particles_, *contacts_, balls, dt_);
}

void Simulation::remove_walls_due() {
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (walls_[w].active && time_ >= walls_[w].removal_time) remove_wall(w);
}

void Simulation::remove_wall(std::size_t wall) {
  if (wall >= walls_.size() || !walls_[wall].active) return;
  walls_[wall].active = false;
  contacts_->forget_wall(static_cast<std::int32_t>(wall), particles_);
  if (sleep_) sleep_->wake_all(particles_);
  rebuild_requested_ = true;
}

void Simulation::remove_balls(const std::vector<std::int64_t>& ids, const std::string& reason) {
  for (const std::int64_t id : ids) pending_removals_.emplace(id, reason);  // the first reason given stays
}

namespace {
double mean_radius(const Particles& p) {
  double sum = 0.0;
  for (const double r : p.radius) sum += r;
  return sum / static_cast<double>(p.size());
}

// The energy that leaves with removed balls, taken before and after their removal: kinetic,
// potential, and what the effects' springs attached to them hold (intact bonds).
double energy_carried_by_balls(const Particles& p, const std::vector<std::unique_ptr<Effect>>& effects) {
  double energy = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    energy += 0.5 * p.mass[i] * p.velocity[i].squaredNorm() + 0.5 / p.inverse_inertia[i] * p.spin[i].squaredNorm();
  for (const auto& effect : effects) energy += effect->potential_energy(p) + effect->elastic_energy(p);
  return energy;
}
}  // namespace

void Simulation::rebuild() {
  std::vector<std::int32_t>& kept = kept_balls_;
  kept.clear();
  reserve_with_headroom(kept, particles_.size());
  const std::size_t before = removed_.size();
  const bool any_requested = !pending_removals_.empty();
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const bool outside = settings_.domain && !settings_.domain->contains(particles_.position[i]);
    const auto request = any_requested ? pending_removals_.find(particles_.id[i]) : pending_removals_.end();
    if (!outside && request == pending_removals_.end()) {
      kept.push_back(static_cast<std::int32_t>(i));
      continue;
    }
    removed_.push_back({particles_.id[i], time_, particles_.position[i], particles_.velocity[i], particles_.radius[i],
                        particles_.mass[i], request != pending_removals_.end() ? request->second : "left the domain"});
  }
  pending_removals_.clear();
  if (removed_.size() != before) {
    const double energy_before = energy_carried_by_balls(particles_, effects_);
    if (sleep_) sleep_->before_removal(kept, search_, contacts_->pair_touching(), particles_);
    permute_balls(kept);
    removed_energy_ += energy_before - energy_carried_by_balls(particles_, effects_);
  }
  if (settings_.sort_interval > 0 && search_.rebuild_count() % settings_.sort_interval == 0 && particles_.size() > 1) {
    const double cell_size = 2.0 * mean_radius(particles_) + search_.skin();  // the search's cells
    spatial_order(particles_, cell_size, sorted_balls_, sort_keys_);
    permute_balls(sorted_balls_);
  }
  search_.rebuild(particles_, walls_, sleep_ ? sleep_->asleep() : nullptr);
  contacts_->on_rebuild(particles_, search_);
  if (sleep_) sleep_->on_rebuild(search_, contacts_->pair_touching());
  note_whether_balls_near_domain_faces();
  rebuild_requested_ = false;
}

// Sets domain_near_: whether a ball lies within half the skin of a face of the domain (with a margin for rounding):
// until the next rebuild, every ball stays within half the skin of where it is now (a ball moving
// farther makes the step rebuild, and the rebuild removes the balls outside), so otherwise none
// can leave the domain before then, and the half-steps need not bound the positions.
void Simulation::note_whether_balls_near_domain_faces() {
  domain_near_ = false;
  if (!settings_.domain) return;
  const Box& domain = *settings_.domain;
  const double reach = 0.5 * search_.skin() * (1.0 + 1e-6);
  for (std::size_t i = 0; i < particles_.size() && !domain_near_; ++i) {
    const Vector3& p = particles_.position[i];
    const double margin = 1e-12 * (1.0 + p.cwiseAbs().maxCoeff());  // rounding of the positions added up over the steps
    domain_near_ = !((p.array() - domain.low.array()).minCoeff() > reach + margin && (domain.high.array() - p.array()).minCoeff() > reach + margin);
  }
}

// Balls fell asleep or woke: the pairs of two sleepers go to the end of the list (or come back),
// the histories follow their pairs (by the balls' ids, as at a rebuild), and the sleep control
// lists its boundary pairs anew. No search: the lists still hold every pair within reach.
void Simulation::repartition_pairs() {
  search_.repartition(sleep_->asleep());
  contacts_->on_rebuild(particles_, search_);
  sleep_->on_rebuild(search_, contacts_->pair_touching());
}

// The effects' links between balls (bonds), for the sleep control; no allocation once grown.
std::span<const BallLinks> Simulation::ball_links() {
  links_.clear();
  for (const auto& effect : effects_)
    if (const BallLinks links = effect->ball_links(); links.count > 0) links_.push_back(links);
  return links_;
}

ActiveBalls Simulation::active_balls() const {
  if (sleep_) return {sleep_->awake().data(), sleep_->awake().size()};
  return {nullptr, particles_.size()};
}

void Simulation::permute_balls(const std::vector<std::int32_t>& kept) {
  if (sleep_) sleep_->on_permute(kept);
  contacts_->on_permute(kept, particles_, search_);
  search_.on_permute(kept);
  for (const auto& effect : effects_) effect->on_permute(kept);
  particles_.permute(kept, column_spares_);
}

EnergyReport Simulation::energy() const {
  EnergyReport report;
  report.time = time_;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    report.kinetic_translation += 0.5 * particles_.mass[i] * particles_.velocity[i].squaredNorm();
    report.kinetic_rotation += 0.5 / particles_.inverse_inertia[i] * particles_.spin[i].squaredNorm();
  }
  for (const auto& effect : effects_) {
    report.potential += effect->potential_energy(particles_);
    report.elastic += effect->elastic_energy(particles_);
    if (effect->hooks() & (hook_force_modifier | hook_after_integration | hook_pair_force))
      report.dissipated[effect->dissipation_name()] = effect->dissipated_energy();
  }
  report.elastic += last_elastic_;
  report.dissipated["normal_damping"] = contact_dissipation_.normal_damping;
  report.dissipated["shear_damping"] = contact_dissipation_.shear_damping;
  report.dissipated["slip"] = contact_dissipation_.slip;
  report.dissipated["rolling_slip"] = contact_dissipation_.rolling_slip;
  report.dissipated["spring_release"] = contact_dissipation_.spring_release;
  report.dissipated["stiffness_change"] = contact_dissipation_.stiffness_change;
  if (sleep_) report.dissipated["sleep"] = sleep_->dissipated_energy();
  report.removed = removed_energy_;
  return report;
}

}  // namespace talus::dem
