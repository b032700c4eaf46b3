// The time step of the engine (velocity Verlet, as LIGGGHTS' nve/sphere):
//   v += dt/2 F/m, omega += dt/2 T/I, x += dt v;  forces at the new positions;
//   v += dt/2 F/m, omega += dt/2 T/I;  whole-step effects after integration.
// With constant force this reproduces the free-fall parabola exactly.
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

void Simulation::compute_forces(double dt, bool measure_energy) {
  const std::size_t n = particles_.size();
  if (!forces_cleared_) {  // forces start from the uniform body forces m a (none: zero)
#pragma omp parallel for schedule(static) num_threads(thread_count_for(n))
    for (std::size_t i = 0; i < n; ++i) {
      particles_.force[i] = particles_.mass[i] * uniform_acceleration_;
      particles_.torque[i].setZero();
    }
  }
  forces_cleared_ = false;
  tally_ = ContactStepTally{};
  for (Effect* effect : pair_force_effects_) effect->prepare_pairs(particles_, time_);
  contacts_->compute(particles_, search_, walls_, dt, measure_energy, tally_, sleep_ ? sleep_->asleep() : nullptr,
                     sleep_ ? sleep_->awake().size() : particles_.size());
  for (Effect* effect : pair_force_effects_) effect->add_pair_forces(particles_, time_, dt);
  contact_dissipation_ += tally_.dissipation;
  if (measure_energy) last_elastic_ = tally_.elastic_energy;
  dropped_wall_contacts_ += tally_.dropped_wall_contacts;
  const ActiveBalls balls = active_balls();
  for (Effect* effect : body_force_effects_) effect->add_body_forces(particles_, balls);
  for (Effect* effect : force_modifier_effects_) effect->modify_forces(particles_, balls, dt);
}

// The two half-steps work on the columns as plain arrays of doubles (three
// per ball), in helpers whose __restrict parameters let the compiler keep the
// pointers in registers (an OpenMP region alone loses that); the arithmetic
// is that of the Eigen expressions v += (dt/2 / m) F, in the same order, so
// results are bit for bit the same. The first half-step also does the
// neighbour lists' displacement test and resets force (to the uniform body
// forces m a, gravity's) and torque for the next force computation (one
// pass, not four). Each thread takes one
// contiguous block of balls; the flags and the finiteness sum do not depend
// on the order they are combined in.
namespace {
static_assert(sizeof(Vector3) == 3 * sizeof(double), "Vector3 columns are read as plain arrays of doubles");
double* components(std::vector<Vector3>& column) { return column.empty() ? nullptr : column.front().data(); }
const double* components(const std::vector<Vector3>& column) { return column.empty() ? nullptr : column.front().data(); }

// What a thread's block of balls tells after a half-step: the box around
// its positions (for the domain test), the largest squared displacement
// since the neighbour lists were built, and sums of the new coordinates and
// velocities, finite exactly when every term is (short of overflow beyond
// 1e308). Running minima, maxima and sums, not per-ball branches, keep the
// loops short.
struct HalfStepFlags {
  double low[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, high[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  double largest_displacement_squared = 0.0;
  double sum[3] = {0.0, 0.0, 0.0};
  bool finite() const { return std::isfinite(sum[0] + sum[1] + sum[2]); }
  void merge(const HalfStepFlags& other) {  // the flags of both ranges (the sums finite exactly when both are)
    for (int c = 0; c < 3; ++c) {
      low[c] = std::min(low[c], other.low[c]);
      high[c] = std::max(high[c], other.high[c]);
      sum[c] += other.sum[c];
    }
    largest_displacement_squared = std::max(largest_displacement_squared, other.largest_displacement_squared);
  }
};

// Balls a chunk of the first half-step has when several threads share it (claim_for_writing):
// 128 balls' five written columns are 15 kB, 240 cache lines, well inside the 48 kB L1 cache.
constexpr std::size_t claimed_chunk_balls = 128;
// The largest block of balls whose lines are claimed: 25,000 balls a thread (the 50,000-ball slope)
// gained 2 % from the claims, 100,000 (the 200,000-ball block, whose columns no cache holds) lost
// 7 % (bench/RESULTS.md, issue 8, session 14).
constexpr std::size_t claimed_block_limit_balls = 32768;

// This thread's block of the n balls (or listed balls): the partition the loops over balls share.
std::pair<std::size_t, std::size_t> thread_block(std::size_t n) {
  return ball_block(n, static_cast<std::size_t>(omp_get_thread_num()), static_cast<std::size_t>(omp_get_num_threads()));
}

// Listed: the balls are listed[begin, end) (the awake ones, when balls
// sleep), and force and torque are left for compute_forces to clear (the
// sleepers' too); otherwise the balls begin..end-1.
// Accelerated: force is reset to m a (the uniform body forces, as gravity's) instead of zero.
// Bounds: the box around the positions is found (the domain test; without it the box stays empty).
template <bool Displacement, bool Listed, bool Accelerated, bool Bounds>
HalfStepFlags kick_drift_clear(std::size_t begin, std::size_t end, double half, double dt, double* __restrict x,
                               double* __restrict v, double* __restrict w, double* __restrict f, double* __restrict t,
                               const double* __restrict inverse_mass, const double* __restrict inverse_inertia,
                               const double* __restrict x0, const std::int32_t* __restrict listed = nullptr,
                               const double* __restrict mass = nullptr, const double* __restrict acceleration = nullptr) {
  HalfStepFlags flags;
  for (std::size_t m = begin; m < end; ++m) {
    const std::size_t i = Listed ? static_cast<std::size_t>(listed[m]) : m;
    const double a = half * inverse_mass[i], b = half * inverse_inertia[i];
    const std::size_t o = 3 * i;
    double displacement_squared = 0.0;
    for (std::size_t c = 0; c < 3; ++c) {
      const double velocity = v[o + c] + a * f[o + c];
      const double spin = w[o + c] + b * t[o + c];
      const double position = x[o + c] + dt * velocity;
      v[o + c] = velocity;
      w[o + c] = spin;
      x[o + c] = position;
      if constexpr (!Listed) {
        f[o + c] = Accelerated ? mass[i] * acceleration[c] : 0.0;
        t[o + c] = 0.0;
      }
      if constexpr (Bounds) {
        flags.low[c] = std::min(flags.low[c], position);
        flags.high[c] = std::max(flags.high[c], position);
      }
      flags.sum[c] += position + spin;
      if constexpr (Displacement) displacement_squared += (position - x0[o + c]) * (position - x0[o + c]);
    }
    if constexpr (Displacement) flags.largest_displacement_squared = std::max(flags.largest_displacement_squared, displacement_squared);
  }
  return flags;
}

// Claims for writing the cache lines of column[begin, end) (doubles), by storing back the value of
// the first double of each line, before the first half-step's kernel writes them, when several
// threads share the step. Measured on the two-thread slope benchmark, claimed for a whole block at
// once: the kernel then took 0.87 and 0.92 s of the two threads' time instead of 1.24 and 1.96 s,
// and the claims 0.21 and 0.29 s (bench/RESULTS.md, issue 8, session 14); on one thread the
// kernel is no faster after them. The likely reason, not established: these are stores to
// distinct lines, many of them waiting for their lines at once, where the kernel's own stores (15
// doubles a ball, in five columns) wait on few lines at a time. A software prefetch for writing
// in the kernel did not help. The stored values are unchanged, and so are the results
// (tests/dem/test_verification_free_fall.cpp).
void claim_for_writing(double* column, std::size_t begin, std::size_t end) {
  constexpr std::size_t line = 64;  // bytes
  const auto address = reinterpret_cast<std::uintptr_t>(column + begin);
  const std::size_t first = begin + (line - address % line) % line / sizeof(double);  // the first double that begins a line
  for (std::size_t k = first; k < end; k += line / sizeof(double)) {
    volatile double* cell = column + k;
    *cell = *cell;
  }
}

// Calls body(std::bool_constant<value>{}): a run-time flag made a template argument.
template <class Body>
auto with_flag(bool value, Body body) {
  return value ? body(std::true_type{}) : body(std::false_type{});
}

template <bool Listed = false>
double kick(std::size_t begin, std::size_t end, double half, double* __restrict v, double* __restrict w,
            const double* __restrict f, const double* __restrict t, const double* __restrict inverse_mass,
            const double* __restrict inverse_inertia, const std::int32_t* __restrict listed = nullptr) {
  double sum[3] = {0.0, 0.0, 0.0};  // finite exactly when every velocity and spin is (positions: first half-step)
  for (std::size_t m = begin; m < end; ++m) {
    const std::size_t i = Listed ? static_cast<std::size_t>(listed[m]) : m;
    const double a = half * inverse_mass[i], b = half * inverse_inertia[i];
    const std::size_t o = 3 * i;
    for (std::size_t c = 0; c < 3; ++c) {
      const double velocity = v[o + c] + a * f[o + c];
      const double spin = w[o + c] + b * t[o + c];
      v[o + c] = velocity;
      w[o + c] = spin;
      sum[c] += velocity + spin;
    }
  }
  return sum[0] + sum[1] + sum[2];
}
}  // namespace

bool Simulation::first_half_step() {
  const std::size_t n = particles_.size();
  const double half = 0.5 * dt_, dt = dt_;
  const Box* domain = settings_.domain ? &*settings_.domain : nullptr;
  const std::vector<Vector3>& reference = search_.reference_positions();
  const bool check_moved = reference.size() == n;
  const double limit_squared = 0.25 * search_.skin() * search_.skin();
  double* x = components(particles_.position);
  double* v = components(particles_.velocity);
  double* w = components(particles_.spin);
  double* f = components(particles_.force);
  double* t = components(particles_.torque);
  const double* x0 = check_moved ? components(reference) : nullptr;
  const double* inverse_mass = particles_.inverse_mass.data();
  const double* inverse_inertia = particles_.inverse_inertia.data();
  const bool accelerated = accelerated_;
  const double* mass = particles_.mass.data();
  const double* acceleration = uniform_acceleration_.data();
  double low[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, high[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  double largest = 0.0;
  bool finite = true;
  const std::int32_t* listed = sleep_ ? sleep_->awake().data() : nullptr;
  const std::size_t count = sleep_ ? sleep_->awake().size() : n;
  // The domain test, only when a ball can have left the domain without moving half the skin
  // (otherwise this step rebuilds the lists, which removes it): most steps skip the box.
  const bool bounds = domain != nullptr && (domain_near_ || !check_moved);
#pragma omp parallel num_threads(thread_count_for(count))
  {
    const std::pair<std::size_t, std::size_t> block = thread_block(count);
    // With several threads, the block goes by chunks, each chunk's lines claimed just before the
    // kernel writes them (while they stay in the L1 cache: claimed for the whole block at once,
    // the 200,000-ball block's columns were fetched twice). Listed (awake) balls lie scattered.
    const bool claiming = !listed && omp_get_num_threads() > 1 && block.second - block.first <= claimed_block_limit_balls;
    const std::size_t chunk = claiming ? claimed_chunk_balls : std::max<std::size_t>(block.second - block.first, 1);
    HalfStepFlags flags;
    for (std::size_t begin = block.first; begin < block.second; begin += chunk) {
      const std::size_t end = std::min(block.second, begin + chunk);
      if (claiming)
        for (double* column : {x, v, w, f, t}) claim_for_writing(column, 3 * begin, 3 * end);
      flags.merge(with_flag(check_moved, [&](auto displacement) {
        return with_flag(bounds, [&](auto bounded) {
          if (listed) return kick_drift_clear<displacement, true, false, bounded>(begin, end, half, dt, x, v, w, f, t, inverse_mass, inverse_inertia, x0, listed);
          return with_flag(accelerated, [&](auto with_acceleration) {
            return kick_drift_clear<displacement, false, with_acceleration, bounded>(begin, end, half, dt, x, v, w, f, t, inverse_mass,
                                                                                    inverse_inertia, x0, nullptr, mass, acceleration);
          });
        });
      }));
    }
#pragma omp critical(talus_half_step)
    {
      for (int c = 0; c < 3; ++c) {
        low[c] = std::min(low[c], flags.low[c]);
        high[c] = std::max(high[c], flags.high[c]);
      }
      largest = std::max(largest, flags.largest_displacement_squared);
      finite = finite && flags.finite();
    }
  }
  // Before the removal of balls outside the domain (a NaN position is outside every box) and
  // before the contacts pass it to the neighbours: the ball named is the one that went wrong.
  if (!finite) report_non_finite();
  forces_cleared_ = listed == nullptr;
  if (bounds && count > 0)
    for (int c = 0; c < 3; ++c)
      if (!(low[c] >= domain->low[c] && high[c] <= domain->high[c])) rebuild_requested_ = true;
  const bool moved = largest > limit_squared;
  return moved || !check_moved;
}

void Simulation::second_half_step() {
  const std::size_t n = particles_.size();
  const double half = 0.5 * dt_;
  double* v = components(particles_.velocity);
  double* w = components(particles_.spin);
  const double* f = components(particles_.force);
  const double* t = components(particles_.torque);
  const double* inverse_mass = particles_.inverse_mass.data();
  const double* inverse_inertia = particles_.inverse_inertia.data();
  bool finite = true;
  const std::int32_t* listed = sleep_ ? sleep_->awake().data() : nullptr;
  const std::size_t count = sleep_ ? sleep_->awake().size() : n;
#pragma omp parallel reduction(&& : finite) num_threads(thread_count_for(count))
  {
    const auto [begin, end] = thread_block(count);
    finite = std::isfinite(listed ? kick<true>(begin, end, half, v, w, f, t, inverse_mass, inverse_inertia, listed)
                                  : kick(begin, end, half, v, w, f, t, inverse_mass, inverse_inertia));
  }
  if (!finite) report_non_finite();
}

void Simulation::report_non_finite() const {
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (particles_.velocity[i].allFinite() && particles_.spin[i].allFinite() && particles_.position[i].allFinite() &&
        particles_.force[i].allFinite())
      continue;
    std::ostringstream message;
    message << "non-finite state of ball " << particles_.id[i] << " at position (" << particles_.position[i].x() << ", "
            << particles_.position[i].y() << ", " << particles_.position[i].z() << ") m, velocity ("
            << particles_.velocity[i].x() << ", " << particles_.velocity[i].y() << ", " << particles_.velocity[i].z()
            << ") m/s, at t = " << time_ << " s (step " << steps_ << "); the run is stopped";
    throw NumericalError(message.str());
  }
  throw NumericalError("non-finite state at t = " + std::to_string(time_) + " s");
}

void Simulation::step(bool measure_energy) {
  const bool moved = first_half_step();
  time_ += dt_;
  remove_walls_due();
  if (rebuild_requested_ || !pending_removals_.empty() || moved) rebuild();
  compute_forces(dt_, measure_energy);
  second_half_step();
  if (!after_integration_effects_.empty()) {
    const ActiveBalls balls = active_balls();
    for (Effect* effect : after_integration_effects_) effect->after_integration(particles_, *contacts_, balls, dt_);
  }
  ++steps_;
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
  for (std::uint64_t s = 0; s < steps; ++s) step(false);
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
