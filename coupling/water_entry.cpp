// The water_entry and water_forces effects (see water_entry.hpp).
//
// water_entry keeps one flag per ball (a column it owns, following the balls
// through removals and reorderings): a ball is recorded once, at the end of
// the first step in which it meets the entry rule, with the state of that
// moment. The event time is thus late by less than one time step.
//
// water_forces acts on the part of a ball below the level over a wet cell:
//   buoyancy  F_b = -rho_w V f g            (f: submerged volume fraction)
//   drag      F_d = -1/2 rho_w C_d (f pi r²) |v| v
// with V the ball's solid volume (mass / material density, the rock it
// stands for). Buoyancy has the potential rho_w |g| V r I(h), in the energy
// ledger; the drag's work is tallied as dissipated like local damping's.
#include "coupling/water_entry.hpp"

#include "dem/parallel.hpp"
#include "dem/work_columns.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

namespace talus::coupling {

double submerged_fraction(double depth, double radius) {
  const double h = std::clamp(depth, 0.0, 2.0 * radius);
  return h * h * (3.0 * radius - h) / (4.0 * radius * radius * radius);
}

double submerged_fraction_integral(double depth, double radius) {
  if (depth <= 0.0) return 0.0;
  if (depth >= 2.0 * radius) return (depth - radius) / radius;
  const double h = depth, r4 = radius * radius * radius * radius;
  return (radius * h * h * h - 0.25 * h * h * h * h) / (4.0 * r4);
}

namespace {

double solid_volume(const std::vector<double>& densities, const dem::Particles& p, std::size_t i) {
  const auto material = static_cast<std::size_t>(p.material[i]);
  if (material >= densities.size()) throw std::invalid_argument("water entry: no density for material " + std::to_string(material));
  return p.mass[i] / densities[material];
}

void require_body(const std::shared_ptr<const WaterBody>& body, const char* effect) {
  if (!body) throw std::invalid_argument(std::string(effect) + ": no water body");
  if (body->wet.size() != body->grid.cell_count())
    throw std::invalid_argument(std::string(effect) + ": the wet mask does not match the grid");
}

class WaterEntry final : public dem::Effect {
 public:
  explicit WaterEntry(WaterEntrySettings settings) : settings_(std::move(settings)) {
    require_body(settings_.body, "water_entry");
    if (!settings_.record) throw std::invalid_argument("water_entry: no record to write the events to");
  }
  std::string name() const override { return "water_entry"; }
  unsigned hooks() const override { return dem::hook_after_step; }
  std::string removal_reason() const override { return "water"; }
  void check(const dem::Particles& p) const override {
    for (std::size_t i = 0; i < p.size(); ++i) solid_volume(settings_.material_densities, p, i);  // throws for an unknown material
  }

  void after_step(const dem::Particles& p, double time, std::vector<std::int64_t>& removals) override {
    if (entered_.size() != p.size()) entered_.assign(p.size(), 0);  // first step: the column is sized once
    const WaterBody& body = *settings_.body;
    const bool lowest = settings_.rule == EntryRule::lowest_point;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (entered_[i]) continue;
      const double z = lowest ? p.position[i].z() - p.radius[i] : p.position[i].z();
      if (z > body.level || !body.covers(p.position[i].x(), p.position[i].y())) continue;
      entered_[i] = 1;
      settings_.record->events.push_back({time, p.id[i], p.position[i], p.radius[i], p.mass[i],
                                          solid_volume(settings_.material_densities, p, i), p.velocity[i], p.spin[i]});
      if (settings_.remove) removals.push_back(p.id[i]);
    }
  }

  void on_permute(const std::vector<std::int32_t>& kept) override {
    if (entered_.empty()) return;
    dem::gather_column(entered_, kept, spare_entered_);  // no allocation once grown
  }

  // Checkpoints: the per-ball column and the events recorded so far (the record is the run's).
  void save_state(dem::StateArchive& archive, const std::string& prefix) const override {
    archive.put(prefix + "entered", entered_);
    archive.put(prefix + "events", settings_.record->events);
  }
  void restore_state(const dem::StateArchive& archive, const std::string& prefix) override {
    entered_ = archive.get<std::uint8_t>(prefix + "entered");
    settings_.record->events = archive.get<WaterEntryEvent>(prefix + "events");
  }

 private:
  WaterEntrySettings settings_;
  std::vector<std::uint8_t> entered_;  // per ball: already recorded
  std::vector<std::uint8_t> spare_entered_;  // on_permute's, swapped with entered_
};

class WaterForces final : public dem::Effect {
 public:
  explicit WaterForces(WaterForcesSettings settings) : settings_(std::move(settings)) {
    require_body(settings_.body, "water_forces");
    if (!(settings_.water_density > 0.0)) throw std::invalid_argument("water_forces: water density must be > 0 kg/m³");
    if (!(settings_.drag_coefficient >= 0.0)) throw std::invalid_argument("water_forces: drag coefficient must be >= 0");
  }
  std::string name() const override { return "water_forces"; }
  unsigned hooks() const override { return dem::hook_body_force | dem::hook_force_modifier; }
  void check(const dem::Particles& p) const override {
    for (std::size_t i = 0; i < p.size(); ++i) solid_volume(settings_.material_densities, p, i);
  }

  // Buoyancy, after the contacts.
  void add_body_forces(dem::Particles& p, const dem::ActiveBalls& balls) override {
    const dem::Vector3 weight_per_volume = settings_.water_density * settings_.gravity;  // N/m³
#pragma omp parallel for schedule(static) num_threads(dem::thread_count_for(balls.count))
    for (std::size_t k = 0; k < balls.count; ++k) {
      const std::size_t i = balls[k];
      const double fraction = fraction_under(p, i);
      if (fraction > 0.0) p.force[i] -= fraction * solid_volume(settings_.material_densities, p, i) * weight_per_volume;
    }
  }

  // Drag, with the ball's half-step velocity; its work as in local damping (trapezoid rule).
  void modify_forces(dem::Particles& p, const dem::ActiveBalls& balls, double dt) override {
    const double coefficient = 0.5 * settings_.water_density * settings_.drag_coefficient * std::numbers::pi;  // kg/m³
    double dissipated = 0.0;
#pragma omp parallel for schedule(static) reduction(+ : dissipated) num_threads(dem::thread_count_for(balls.count))
    for (std::size_t k = 0; k < balls.count; ++k) {
      const std::size_t i = balls[k];
      const double fraction = fraction_under(p, i);
      if (fraction <= 0.0) continue;
      const dem::Vector3& v = p.velocity[i];
      const dem::Vector3 drag = -coefficient * fraction * p.radius[i] * p.radius[i] * v.norm() * v;  // N
      p.force[i] += drag;
      dissipated -= drag.dot(v + 0.5 * dt * p.inverse_mass[i] * p.force[i]) * dt;
    }
    dissipated_ += dissipated;
  }

  double dissipated_energy() const override { return dissipated_; }
  void save_state(dem::StateArchive& archive, const std::string& prefix) const override { archive.put_value(prefix + "dissipated", dissipated_); }
  void restore_state(const dem::StateArchive& archive, const std::string& prefix) override {
    dissipated_ = archive.get_value<double>(prefix + "dissipated");
  }

  double potential_energy(const dem::Particles& p) const override {
    double energy = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!settings_.body->covers(p.position[i].x(), p.position[i].y())) continue;
      const double depth = settings_.body->level - (p.position[i].z() - p.radius[i]);
      if (depth <= 0.0) continue;
      energy -= settings_.water_density * settings_.gravity.z() * solid_volume(settings_.material_densities, p, i) * p.radius[i] *
                submerged_fraction_integral(depth, p.radius[i]);
    }
    return energy;
  }

 private:
  double fraction_under(const dem::Particles& p, std::size_t i) const {
    const double depth = settings_.body->level - (p.position[i].z() - p.radius[i]);  // m, of the lowest point
    if (depth <= 0.0 || !settings_.body->covers(p.position[i].x(), p.position[i].y())) return 0.0;
    return submerged_fraction(depth, p.radius[i]);
  }

  WaterForcesSettings settings_;
  double dissipated_ = 0.0;  // J, work of the drag
};

}  // namespace

std::unique_ptr<dem::Effect> make_water_entry(WaterEntrySettings settings) { return std::make_unique<WaterEntry>(std::move(settings)); }
std::unique_ptr<dem::Effect> make_water_forces(WaterForcesSettings settings) { return std::make_unique<WaterForces>(std::move(settings)); }

void register_coupling_effects() {
  static std::once_flag once;
  std::call_once(once, [] {
    dem::register_effect({"water_entry",
                          "records each ball's entry into the water body (centre or lowest point below the level) and "
                          "removes it, or lets it continue (coupling/, issue 5)",
                          [](const dem::EffectParameters& e) { return make_water_entry(e.object<WaterEntrySettings>("settings")); }});
    dem::register_effect({"water_forces",
                          "buoyancy rho_w V g and quadratic drag 1/2 rho_w C_d A |v| v under the water level (coupling/)",
                          [](const dem::EffectParameters& e) { return make_water_forces(e.object<WaterForcesSettings>("settings")); }});
  });
}

}  // namespace talus::coupling
