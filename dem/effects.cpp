// The registered whole-step effects of the engine.
#include "dem/effects.hpp"

#include "dem/parallel.hpp"
#include "dem/work_columns.hpp"

#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <stdexcept>

namespace talus::dem {

double EffectParameters::number(const std::string& key) const {
  const auto it = numbers.find(key);
  if (it == numbers.end()) throw std::invalid_argument("effect parameter '" + key + "' is missing");
  return it->second;
}

Vector3 EffectParameters::vector(const std::string& key) const {
  const auto it = vectors.find(key);
  if (it == vectors.end()) throw std::invalid_argument("effect parameter '" + key + "' is missing");
  return it->second;
}

namespace {

// Gravity as a body force, F = m g; potential energy -m g.x. A uniform
// acceleration: the engine starts every force computation from m g.
class Gravity final : public Effect {
 public:
  explicit Gravity(const Vector3& acceleration) : acceleration_(acceleration) {}
  std::string name() const override { return "gravity"; }
  unsigned hooks() const override { return 0; }  // no per-ball pass: the engine starts each force sum from m g
  std::optional<Vector3> uniform_acceleration() const override { return acceleration_; }
  double potential_energy(const Particles& p) const override {
    double energy = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) energy -= p.mass[i] * acceleration_.dot(p.position[i]);
    return energy;
  }

 private:
  Vector3 acceleration_;  // m/s^2
};

// Paper Eq. 3: F_d = -alpha |F| sign(v) per degree of freedom (Cundall 1987).
class LocalDamping final : public Effect {
 public:
  explicit LocalDamping(double coefficient) : coefficient_(coefficient) {
    if (!(coefficient >= 0.0 && coefficient < 1.0)) throw std::invalid_argument("local_damping.coefficient must be in [0, 1)");
  }
  std::string name() const override { return "local_damping"; }
  unsigned hooks() const override { return hook_force_modifier; }
  void modify_forces(Particles& p, const ActiveBalls& balls, double dt) override {
    double dissipated = 0.0;
#pragma omp parallel for schedule(static) reduction(+ : dissipated) num_threads(thread_count_for(balls.count))
    for (std::size_t k = 0; k < balls.count; ++k) {
      const std::size_t i = balls[k];
      for (int a = 0; a < 3; ++a) {
        const double f = opposing(coefficient_ * std::abs(p.force[i][a]), p.velocity[i][a]);
        const double t = opposing(coefficient_ * std::abs(p.torque[i][a]), p.spin[i][a]);
        p.force[i][a] += f;
        p.torque[i][a] += t;
        // Its work in velocity Verlet (trapezoid rule): f acts over this drift, at the half-step
        // velocity, and over the next, at that velocity plus dt F / m with F the damped total.
        dissipated -= (f * (p.velocity[i][a] + 0.5 * dt * p.inverse_mass[i] * p.force[i][a]) +
                       t * (p.spin[i][a] + 0.5 * dt * p.inverse_inertia[i] * p.torque[i][a])) * dt;
      }
    }
    dissipated_ += dissipated;
  }
  double dissipated_energy() const override { return dissipated_; }
  void save_state(StateArchive& archive, const std::string& prefix) const override { archive.put_value(prefix + "dissipated", dissipated_); }
  void restore_state(const StateArchive& archive, const std::string& prefix) override {
    dissipated_ = archive.get_value<double>(prefix + "dissipated");
  }

 private:
  // -magnitude sign(v) (magnitude >= 0), the damping force of a component moving at v: the same
  // bits as -magnitude * sign(v) with sign(v) in {1, -1, 0} (-0.0 where v is ±0 or NaN), made from
  // v's bits instead of from branches: in a settling heap the velocities' signs are random, and
  // the branches on them were mispredicted often. The packing's damping fell from 8.3 % to 6.2 %
  // of its samples, its end state the same to the last bit (bench/RESULTS.md, issue 8, session 25).
  static double opposing(double magnitude, double v) {
    constexpr std::uint64_t sign_bit = std::uint64_t{1} << 63;
    const auto bits = std::bit_cast<std::uint64_t>(v);
    const bool moving = (bits << 1) != 0 && v == v;                  // neither ±0 nor NaN
    const std::uint64_t keep = std::uint64_t{0} - std::uint64_t{moving};  // all ones when moving
    const std::uint64_t damping = std::bit_cast<std::uint64_t>(magnitude) | ((bits & sign_bit) ^ sign_bit);
    return std::bit_cast<double>((damping & keep) | (sign_bit & ~keep));
  }
  double coefficient_;
  double dissipated_ = 0.0;
};

// Paper Eqs. 9-16: rolling resistance by sag u_rr. After the step's
// integration, each ball rolling on a wall loses
//   d_omega = (N / m) c_rr dt / (r (r_rr - 2/5 r)),  c_rr = sqrt(2 r u - u^2), r_rr = r - u,
// from the rolling part of its spin (spin less its component along the
// contact normal), never reversing it. On flat ground N = m g: Eq. 14.
class RollingResistanceBySag final : public Effect {
 public:
  explicit RollingResistanceBySag(double sag) : sag_(sag) {
    if (!(sag >= 0.0)) throw std::invalid_argument("rolling_resistance.sag must be >= 0");
  }
  std::string name() const override { return "rolling_resistance"; }
  unsigned hooks() const override { return hook_after_integration; }
  void check(const Particles& p) const override {
    if (!p.empty() && !(sag_ < 0.6 * p.min_radius()))
      throw std::invalid_argument("rolling_resistance.sag = " + std::to_string(sag_) +
                                  " m must be below 0.6 x the smallest ball radius (" + std::to_string(0.6 * p.min_radius()) +
                                  " m): Eq. 14 of Poisel & Preh needs r_rr - 2/5 r > 0");
  }
  void after_integration(Particles& p, const ContactModel& contacts, const ActiveBalls& balls, double dt) override {
    const ActiveBalls visited = *begin_after_integration(p, contacts, balls);
    double dissipated = 0.0;
    // A team as for a loop over all the balls, each thread visiting the listed balls of its own ball
    // block: the spins stay in the cache of the core whose half-steps work on them. (Split by the
    // list, or on one thread when the list is short, the other core's first half-step took 1.4
    // times as long, fetching the spins back: bench/RESULTS.md, issue 8, session 7.) The engine
    // runs the same split inside its second half-kick's team where it can (Effect).
    const int threads = thread_count_for(p.size());
#pragma omp parallel reduction(+ : dissipated) num_threads(threads)
    {
      const auto thread = static_cast<std::size_t>(omp_get_thread_num()), team = static_cast<std::size_t>(omp_get_num_threads());
      const auto [begin, end] = block_of_visited_balls(visited.listed, visited.count, p.size(), thread, team);
      dissipated = after_integration_range(p, contacts, visited, begin, end, dt);
    }
    end_after_integration(dissipated);
  }
  // Only the balls that can reach a wall, when the table lists them (a superset of the awake balls
  // with wall contacts: a sleeper's spin is zero, and this leaves it so), or the awake balls when
  // they are fewer (once most of the mass sleeps on the wall: the others have no wall contact).
  // Either way the same balls change, in the same order.
  std::optional<ActiveBalls> begin_after_integration(Particles& p, const ContactModel& contacts, const ActiveBalls& balls) override {
    const WallContactTable& table = contacts.wall_contacts();
    if (spin_loss_per_force_.size() != p.size()) compute_spin_loss_per_force(p);
    const bool visit_reachable = table.reachable_listed && !(balls.listed && balls.count < table.reachable.size());
    return visit_reachable ? ActiveBalls{table.reachable.data(), table.reachable.size()} : balls;
  }
  double after_integration_range(Particles& p, const ContactModel& contacts, const ActiveBalls& visited, std::size_t begin,
                                 std::size_t end, double dt) override {
    return slow_spins(p, contacts.wall_contacts(), visited, begin, end, dt);
  }
  void end_after_integration(double summed) override { dissipated_ += summed; }
  const std::vector<std::int32_t>* after_integration_balls(const ContactModel& contacts) const override {
    const WallContactTable& table = contacts.wall_contacts();
    return table.reachable_listed ? &table.reachable : nullptr;
  }
  // The column follows its balls; after a restore (or in a new run) it is computed from the radii.
  void on_permute(const std::vector<std::int32_t>& kept) override {
    if (spin_loss_per_force_.empty()) return;
    gather_column(spin_loss_per_force_, kept, spare_spin_loss_per_force_);
  }
  double dissipated_energy() const override { return dissipated_; }
  void save_state(StateArchive& archive, const std::string& prefix) const override { archive.put_value(prefix + "dissipated", dissipated_); }
  void restore_state(const StateArchive& archive, const std::string& prefix) override {
    dissipated_ = archive.get_value<double>(prefix + "dissipated");
    spin_loss_per_force_.clear();  // the balls may be others now: computed again from their radii
  }

 private:
  // Eq. 14's constants of each ball, c_rr / (m r (r_rr - 2/5 r)) in 1/(N s) (the spin lost per
  // newton of normal force and second), from its radius and mass: an optional column that only
  // this effect allocates.
  void compute_spin_loss_per_force(const Particles& p) {
    spin_loss_per_force_.resize(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double r = p.radius[i];
      const double c_rr = std::sqrt(2.0 * r * sag_ - sag_ * sag_);
      const double lever = r * ((r - sag_) - 0.4 * r);
      spin_loss_per_force_[i] = p.inverse_mass[i] * c_rr / lever;
    }
  }
  // Eq. 14 of Poisel & Preh for the visited balls [begin, end): each wall contact pressing with
  // normal force N takes N c_rr / (m r (r_rr - 2/5 r)) dt off the rolling part of the spin (never
  // more than all of it). Returns the rotational energy taken, J.
  double slow_spins(Particles& p, const WallContactTable& table, const ActiveBalls& visited, std::size_t begin, std::size_t end,
                    double dt) const {
    const double* __restrict loss_per_force = spin_loss_per_force_.data();
    double dissipated = 0.0;
    for (std::size_t k = begin; k < end; ++k) {
      // Fetch the records of a ball a few places ahead while this one is worked on.
      constexpr std::size_t ahead = 8;
      if (k + ahead < end && table.count[visited[k + ahead]] != 0) __builtin_prefetch(table.records.data() + table.first_slot[visited[k + ahead]]);
      const std::size_t i = visited[k];
      if (table.count[i] == 0) continue;
      const double before = p.spin[i].squaredNorm();
      for (const WallContactRecord& contact : table.contacts_of(i)) {
        if (contact.normal_force <= 0.0) continue;
        const double decrement = contact.normal_force * loss_per_force[i] * dt;
        const Vector3 rolling = p.spin[i] - p.spin[i].dot(contact.normal) * contact.normal;
        const double magnitude = rolling.norm();
        if (magnitude == 0.0) continue;
        p.spin[i] -= rolling * (std::min(decrement, magnitude) / magnitude);
      }
      dissipated += 0.5 / p.inverse_inertia[i] * (before - p.spin[i].squaredNorm());
    }
    return dissipated;
  }
  double sag_;  // m
  double dissipated_ = 0.0;
  std::vector<double> spin_loss_per_force_;  // 1/(N s), per ball
  std::vector<double> spare_spin_loss_per_force_;  // on_permute's, swapped with it
};

std::mutex counts_mutex;
std::map<std::string, long>& construction_counts() {
  static std::map<std::string, long> counts;
  return counts;
}

}  // namespace

template <class Make>
EffectEntry counted(std::string name, std::string description, Make make) {
  return {name, std::move(description), [name, make](const EffectParameters& parameters) -> std::unique_ptr<Effect> {
            auto effect = make(parameters);
            count_effect_construction(name);
            return effect;
          }};
}

namespace {

std::mutex registry_mutex;

std::vector<EffectEntry>& registry_entries() {
  static std::vector<EffectEntry> registry = {
      counted("gravity", "body force m g (acceleration, m/s^2)",
              [](const EffectParameters& e) { return std::make_unique<Gravity>(e.vector("acceleration")); }),
#ifndef TALUS_MINIMAL_ENGINE  // bench/: gravity only, to price switched-off effects
      counted("local_damping", "Cundall's local damping, paper Eq. 3 (coefficient alpha); for settling, off in run-out",
              [](const EffectParameters& e) { return std::make_unique<LocalDamping>(e.number("coefficient")); }),
      counted("rolling_resistance", "rolling resistance by sag on walls, paper Eqs. 9-16 (sag u_rr, m)",
              [](const EffectParameters& e) { return std::make_unique<RollingResistanceBySag>(e.number("sag")); }),
#endif
  };
  return registry;
}

}  // namespace

const std::vector<EffectEntry>& effect_registry() { return registry_entries(); }

void register_effect(EffectEntry entry) {
  std::lock_guard lock(registry_mutex);
  for (const auto& existing : registry_entries())
    if (existing.name == entry.name) throw std::invalid_argument("effect '" + entry.name + "' is already registered");
  registry_entries().push_back(counted(entry.name, std::move(entry.description), std::move(entry.make)));
}

std::vector<std::string> effect_names() {
  std::vector<std::string> names;
  for (const auto& e : effect_registry()) names.push_back(e.name);
  return names;
}

std::unique_ptr<Effect> make_effect(const std::string& name, const EffectParameters& parameters) {
  for (const auto& e : effect_registry())
    if (e.name == name) return e.make(parameters);
  std::string valid;
  for (const auto& n : effect_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown effect '" + name + "'; valid: " + valid);
}

void count_effect_construction(const std::string& name) {
  std::lock_guard lock(counts_mutex);
  ++construction_counts()[name];
}

long effect_construction_count(const std::string& name) {
  std::lock_guard lock(counts_mutex);
  const auto it = construction_counts().find(name);
  return it == construction_counts().end() ? 0 : it->second;
}

}  // namespace talus::dem
