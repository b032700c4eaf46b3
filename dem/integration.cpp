// The two half-steps of the engine's velocity Verlet step (dem/simulation.cpp has the step):
//   v += dt/2 F/m, omega += dt/2 T/I, x += dt v  (first; it also resets the forces);
//   v += dt/2 F/m, omega += dt/2 T/I             (second, after the forces).
// Between two steps of run_steps where nothing reads the velocities, the second half-kick of
// one step is done inside the next step's first half-step (one pass over the balls' columns, not
// two): the same operations in the same order, so the same results bit for bit.
#include "dem/simulation.hpp"

#include "dem/parallel.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <type_traits>
#include <utility>

namespace talus::dem {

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

// Listed: the balls are listed[begin, end) (the awake ones, when balls
// sleep), and force and torque are left for compute_forces to clear (the
// sleepers' too); otherwise the balls begin..end-1.
// Accelerated: force is reset to m a (the uniform body forces, as gravity's) instead of zero.
// Bounds: the box around the positions is found (the domain test; without it the box stays empty).
// Kicked: the last step's second half-kick first, v += dt/2 F/m and omega += dt/2 T/I with the
// same force and torque (they are the forces at the step's start), rounded as its own pass would,
// except for the balls of the ascending list `kicked` (from kicked[next] on; next is advanced),
// whose second half-kick is done.
template <bool Displacement, bool Listed, bool Accelerated, bool Bounds, bool Kicked = false>
HalfStepFlags kick_drift_clear(std::size_t begin, std::size_t end, double half, double dt, double* __restrict x,
                               double* __restrict v, double* __restrict w, double* __restrict f, double* __restrict t,
                               const double* __restrict inverse_mass, const double* __restrict inverse_inertia,
                               const double* __restrict x0, const std::int32_t* __restrict listed = nullptr,
                               const double* __restrict mass = nullptr, const double* __restrict acceleration = nullptr,
                               const std::int32_t* __restrict kicked = nullptr, std::size_t kicked_count = 0,
                               std::size_t* next = nullptr) {
  HalfStepFlags flags;
  [[maybe_unused]] std::size_t next_kicked = Kicked ? *next : 0;
  for (std::size_t m = begin; m < end; ++m) {
    const std::size_t i = Listed ? static_cast<std::size_t>(listed[m]) : m;
    const double a = half * inverse_mass[i], b = half * inverse_inertia[i];
    const std::size_t o = 3 * i;
    double displacement_squared = 0.0;
    [[maybe_unused]] bool done = false;  // this ball's second half-kick was done
    if constexpr (Kicked) {
      done = next_kicked < kicked_count && static_cast<std::size_t>(kicked[next_kicked]) == i;
      next_kicked += done;
    }
    for (std::size_t c = 0; c < 3; ++c) {
      const double kicked_velocity = Kicked && !done ? v[o + c] + a * f[o + c] : v[o + c];
      const double kicked_spin = Kicked && !done ? w[o + c] + b * t[o + c] : w[o + c];
      const double velocity = kicked_velocity + a * f[o + c];
      const double spin = kicked_spin + b * t[o + c];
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
  if constexpr (Kicked) *next = next_kicked;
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
  const FirstHalfStepPlan plan = plan_first_half_step();
  HalfStepOutcome outcome;
#pragma omp parallel num_threads(plan.threads)
  {
    const HalfStepOutcome share = first_half_step_share(plan, static_cast<std::size_t>(omp_get_thread_num()),
                                                        static_cast<std::size_t>(omp_get_num_threads()));
#pragma omp critical(talus_half_step)
    outcome.combine(share);
  }
  return finish_first_half_step(plan, outcome);
}

void Simulation::HalfStepOutcome::combine(const HalfStepOutcome& other) {
  for (int c = 0; c < 3; ++c) {
    low[c] = std::min(low[c], other.low[c]);
    high[c] = std::max(high[c], other.high[c]);
  }
  largest_displacement_squared = std::max(largest_displacement_squared, other.largest_displacement_squared);
  finite = finite && other.finite;
}

Simulation::FirstHalfStepPlan Simulation::plan_first_half_step() {
  FirstHalfStepPlan plan;
  plan.listed = sleep_ ? sleep_->awake().data() : nullptr;
  plan.count = sleep_ ? sleep_->awake().size() : particles_.size();
  plan.check_moved = search_.reference_positions().size() == particles_.size();
  // The domain test, only when a ball can have left the domain without moving half the skin
  // (otherwise this step rebuilds the lists, which removes it): most steps skip the box.
  plan.bounds = settings_.domain && (domain_near_ || !plan.check_moved);
  // The last step's second half-kick, when it was left to this pass (never with sleeping balls),
  // except for the balls it already kicked (ascending): their after-integration effects ran.
  plan.pending = kick_pending_;
  plan.kicked = plan.pending && kicked_ ? kicked_->data() : nullptr;
  plan.kicked_count = plan.pending && kicked_ ? kicked_->size() : 0;
  kick_pending_ = false;
  plan.threads = thread_count_for(plan.count);
  return plan;
}

// One thread's block of the first half-step: the kernel on it, with the pending half-kick or
// without it, by chunks whose lines are claimed first where several threads share the step.
Simulation::HalfStepOutcome Simulation::first_half_step_share(const FirstHalfStepPlan& plan, std::size_t thread, std::size_t team) {
  const double half = 0.5 * dt_, dt = dt_;
  double* x = components(particles_.position);
  double* v = components(particles_.velocity);
  double* w = components(particles_.spin);
  double* f = components(particles_.force);
  double* t = components(particles_.torque);
  const double* x0 = plan.check_moved ? components(search_.reference_positions()) : nullptr;
  const double* inverse_mass = particles_.inverse_mass.data();
  const double* inverse_inertia = particles_.inverse_inertia.data();
  const double* mass = particles_.mass.data();
  const double* acceleration = uniform_acceleration_.data();
  const std::int32_t* listed = plan.listed;
  // The kernel on the balls [begin, end); `next`: the first entry of `kicked` not before `begin`.
  const auto kernel = [&](std::size_t begin, std::size_t end, std::size_t& next) {
    return with_flag(plan.check_moved, [&](auto displacement) {
      return with_flag(plan.bounds, [&](auto bounded) {
        if (listed) return kick_drift_clear<displacement, true, false, bounded>(begin, end, half, dt, x, v, w, f, t, inverse_mass, inverse_inertia, x0, listed);
        return with_flag(accelerated_, [&](auto with_acceleration) {
          return with_flag(plan.pending, [&](auto with_kick) {
            return kick_drift_clear<displacement, false, with_acceleration, bounded, with_kick>(
                begin, end, half, dt, x, v, w, f, t, inverse_mass, inverse_inertia, x0, nullptr, mass, acceleration, plan.kicked,
                plan.kicked_count, &next);
          });
        });
      });
    });
  };
  const std::pair<std::size_t, std::size_t> block = ball_block(plan.count, thread, team);
  // With several threads, the block goes by chunks, each chunk's lines claimed just before the
  // kernel writes them (while they stay in the L1 cache: claimed for the whole block at once,
  // the 200,000-ball block's columns were fetched twice). Listed (awake) balls lie scattered.
  const bool claiming = !listed && team > 1 && block.second - block.first <= claimed_block_limit_balls;
  const std::size_t chunk = claiming ? claimed_chunk_balls : std::max<std::size_t>(block.second - block.first, 1);
  const std::int32_t* kicked = plan.kicked;
  std::size_t next_kicked =
      static_cast<std::size_t>(std::lower_bound(kicked, kicked + plan.kicked_count, static_cast<std::int64_t>(block.first)) - kicked);
  HalfStepFlags flags;
  for (std::size_t begin = block.first; begin < block.second; begin += chunk) {
    const std::size_t end = std::min(block.second, begin + chunk);
    if (claiming)
      for (double* column : {x, v, w, f, t}) claim_for_writing(column, 3 * begin, 3 * end);
    flags.merge(kernel(begin, end, next_kicked));
  }
  HalfStepOutcome outcome;
  for (int c = 0; c < 3; ++c) {
    outcome.low[c] = flags.low[c];
    outcome.high[c] = flags.high[c];
  }
  outcome.largest_displacement_squared = flags.largest_displacement_squared;
  outcome.finite = flags.finite();
  return outcome;
}

// After the team: a non-finite state stops the run, a ball outside the domain asks for a rebuild;
// true when some ball moved more than half the skin since the last rebuild (or none was built).
bool Simulation::finish_first_half_step(const FirstHalfStepPlan& plan, const HalfStepOutcome& outcome) {
  // Before the removal of balls outside the domain (a NaN position is outside every box) and
  // before the contacts pass it to the neighbours: the ball named is the one that went wrong.
  if (!outcome.finite) report_non_finite();
  forces_cleared_ = plan.listed == nullptr;
  const Box* domain = settings_.domain ? &*settings_.domain : nullptr;
  if (plan.bounds && plan.count > 0)
    for (int c = 0; c < 3; ++c)
      if (!(outcome.low[c] >= domain->low[c] && outcome.high[c] <= domain->high[c])) rebuild_requested_ = true;
  const double limit_squared = 0.25 * search_.skin() * search_.skin();
  return outcome.largest_displacement_squared > limit_squared || !plan.check_moved;
}

bool Simulation::second_half_step() {
  if (sleep_) return second_half_kick(sleep_->awake().data(), sleep_->awake().size(), false);
  return second_half_kick(nullptr, particles_.size(), false);
}

// The second half-kick of the balls 0 .. count - 1, or of listed[0 .. count - 1] (ascending): split
// into equal blocks of the list (the awake balls) or, by_ball_block, by the threads' ball blocks
// (an effect's listed balls, each thread on those of its own block, where the after-integration
// effects that work on them will visit them). The after-integration effects run in the same team
// when each can (Effect::begin_after_integration) and the team is the one they would get (a loop
// over all the balls): each thread on the balls of its own ball block after its kicks, once every
// kick is done where the kicks were split by the list instead. Returns whether they ran; the same
// balls change in the same order as when run after the kick, bit for bit.
bool Simulation::second_half_kick(const std::int32_t* listed, std::size_t count, bool by_ball_block) {
  const KickPlan plan = plan_second_half_kick(listed, count, by_ball_block);
  bool finite = true;
#pragma omp parallel reduction(&& : finite) num_threads(plan.threads)
  finite = second_half_kick_share(plan, static_cast<std::size_t>(omp_get_thread_num()), static_cast<std::size_t>(omp_get_num_threads()));
  return finish_second_half_kick(plan, finite);
}

Simulation::KickPlan Simulation::plan_second_half_kick(const std::int32_t* listed, std::size_t count, bool by_ball_block) {
  KickPlan plan{listed, count, by_ball_block};
  plan.threads = thread_count_for(by_ball_block ? particles_.size() : count);
  plan.effects = plan.threads == thread_count_for(particles_.size()) ? begin_effects_in_kick_team(plan.threads) : 0;
  plan.wait_for_kicks = plan.effects > 0 && listed != nullptr && !by_ball_block;  // kicks split by the list, not by ball blocks
  return plan;
}

// One thread's kicks (and its ranges of the effects that run in the team); false when a velocity or
// spin it kicked is not finite.
bool Simulation::second_half_kick_share(const KickPlan& plan, std::size_t thread, std::size_t team) {
  const std::size_t n = particles_.size();
  const double half = 0.5 * dt_;
  double* v = components(particles_.velocity);
  double* w = components(particles_.spin);
  const double* f = components(particles_.force);
  const double* t = components(particles_.torque);
  const double* inverse_mass = particles_.inverse_mass.data();
  const double* inverse_inertia = particles_.inverse_inertia.data();
  const auto [begin, end] = plan.by_ball_block ? listed_ball_block(plan.listed, plan.count, n, thread, team)
                                               : ball_block(plan.count, thread, team);
  const bool finite = std::isfinite(plan.listed ? kick<true>(begin, end, half, v, w, f, t, inverse_mass, inverse_inertia, plan.listed)
                                                : kick(begin, end, half, v, w, f, t, inverse_mass, inverse_inertia));
  if (plan.wait_for_kicks) {
#pragma omp barrier
  }
  for (std::size_t e = 0; e < plan.effects; ++e) {
    const ActiveBalls& visited = effect_visits_[e];
    const auto [first, last] = block_of_visited_balls(visited.listed, visited.count, n, thread, team);
    effect_sums_[e * static_cast<std::size_t>(plan.threads) + thread] =
        after_integration_effects_[e]->after_integration_range(particles_, *contacts_, visited, first, last, dt_);
  }
  return finite;
}

// After the team: a non-finite state stops the run; the effects' sums, in thread order. Returns
// whether the after-integration effects ran in the team (or there are none).
bool Simulation::finish_second_half_kick(const KickPlan& plan, bool finite) {
  if (!finite) report_non_finite();
  if (plan.effects > 0) ++totals_.effects_in_kick_team;
  const auto threads = static_cast<std::size_t>(plan.threads);
  for (std::size_t e = 0; e < plan.effects; ++e) {
    double summed = 0.0;  // in thread order, as an OpenMP reduction into 0 on one or two threads
    for (std::size_t thread = 0; thread < threads; ++thread) summed += effect_sums_[e * threads + thread];
    after_integration_effects_[e]->end_after_integration(summed);
  }
  return plan.effects > 0 || after_integration_effects_.empty();
}

// The second half-kick of the active balls in the force computation's team, where the contact
// model starts one team for all its loops of the size the kick would get on its own.
bool Simulation::KickInForceTeam::begin(int threads) {
  Simulation& s = simulation_;
  plan_ = s.sleep_ ? s.plan_second_half_kick(s.sleep_->awake().data(), s.sleep_->awake().size(), false)
                   : s.plan_second_half_kick(nullptr, s.particles_.size(), false);
  if (plan_.threads != threads) return false;
  s.kick_finite_.assign(static_cast<std::size_t>(threads), 1);  // a thread the team does not get kicks nothing
  // The next first half-step only where every after-integration effect runs in the team: each
  // thread's effects change only the balls of its own block, which its half-step then moves.
  // (No sleeping: the kick and the half-step split the same balls, 0 .. n - 1, into the same blocks.)
  s.first_half_step_done_.reset();
  if (next_first_half_step_ && plan_.effects == s.after_integration_effects_.size()) {
    const FirstHalfStepPlan next = s.plan_first_half_step();
    if (next.threads == threads && next.listed == nullptr && !next.pending) {
      s.first_half_step_done_ = next;
      s.first_half_step_outcomes_.assign(static_cast<std::size_t>(threads), HalfStepOutcome{});
    }
  }
  return true;
}

void Simulation::KickInForceTeam::run(std::size_t thread, std::size_t team) {
  Simulation& s = simulation_;
  const bool finite = s.second_half_kick_share(plan_, thread, team);
  s.kick_finite_[thread] = finite;
  // A block whose kick went wrong is not moved on, so that report_non_finite names the ball as it
  // was after the kick; its outcome stays finite, as the kick's finish reports first.
  if (s.first_half_step_done_ && finite) s.first_half_step_outcomes_[thread] = s.first_half_step_share(*s.first_half_step_done_, thread, team);
}

bool Simulation::KickInForceTeam::finish() {
  const auto& flags = simulation_.kick_finite_;
  return simulation_.finish_second_half_kick(plan_, std::all_of(flags.begin(), flags.end(), [](std::uint8_t f) { return f != 0; }));
}

// The after-integration effects' visited balls for a kick team of `threads`, or 0 when some
// effect cannot run inside the team (then none does).
std::size_t Simulation::begin_effects_in_kick_team(int threads) {
  const ActiveBalls balls = active_balls();
  effect_visits_.clear();
  for (Effect* effect : after_integration_effects_) {
    const std::optional<ActiveBalls> visited = effect->begin_after_integration(particles_, *contacts_, balls);
    if (!visited) return 0;
    effect_visits_.push_back(*visited);
  }
  // A thread the team does not get (OpenMP may give fewer than asked) adds nothing.
  effect_sums_.assign(effect_visits_.size() * static_cast<std::size_t>(threads), 0.0);
  return effect_visits_.size();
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


}  // namespace talus::dem
