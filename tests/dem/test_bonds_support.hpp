// Shared helpers of the bond tests (test_bonds_*.cpp): the bond effect from
// a few numbers, a test effect that holds balls in place (or only their
// spin), one that loads a ball with a force and torque growing linearly in
// time, and access to the bond state of a running simulation.
#pragma once

#include "dem/bonds.hpp"
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>

#include <numbers>
#include <set>

namespace talus::dem::test {

// Two-ball scenes run on one thread (their steps are microseconds); restores the count.
struct SerialScope {
  ThreadCountGuard guard;
  SerialScope() { omp_set_num_threads(1); }
};

inline BondSettings contact_bonds(double stiffness, double tensile, double shear) {
  BondSettings s;
  s.law = "contact";
  s.normal_stiffness = s.shear_stiffness = stiffness;
  s.tensile_strength = tensile;
  s.shear_strength = shear;
  return s;
}

inline BondSettings parallel_bonds(double stiffness_per_area, double tensile, double cohesion, double multiplier = 1.0) {
  BondSettings s;
  s.law = "parallel";
  s.normal_stiffness = s.shear_stiffness = stiffness_per_area;
  s.tensile_strength = tensile;
  s.shear_strength = cohesion;
  s.radius_multiplier = multiplier;
  return s;
}

inline const BondEffect& bonds_of(const Simulation& sim) {
  const auto* bonds = dynamic_cast<const BondEffect*>(sim.find_effect("bonds"));
  REQUIRE(bonds != nullptr);
  return *bonds;
}

// The bond between the balls with these ids.
inline std::size_t bond_between(const BondEffect& bonds, std::int64_t a, std::int64_t b) {
  const std::int32_t entry = bonds.entry_of(a, b);
  REQUIRE(entry >= 0);
  return static_cast<std::size_t>(entry);
}

// Holds balls (by index; no ball is removed in these tests): fixed ones get no
// velocity, spin, force or torque; spin-fixed ones keep no spin or torque.
class Hold final : public Effect {
 public:
  Hold(std::set<std::size_t> fixed, std::set<std::size_t> spin_fixed) : fixed_(std::move(fixed)), spin_fixed_(std::move(spin_fixed)) {}
  std::string name() const override { return "hold"; }
  unsigned hooks() const override { return hook_force_modifier; }
  void modify_forces(Particles& p, const ActiveBalls&, double) override {
    for (const std::size_t i : fixed_) p.velocity[i] = p.spin[i] = p.force[i] = p.torque[i] = Vector3::Zero();
    for (const std::size_t i : spin_fixed_) p.spin[i] = p.torque[i] = Vector3::Zero();
  }

 private:
  std::set<std::size_t> fixed_, spin_fixed_;
};

// F = t force_rate and T = t torque_rate on one ball (rates in N/s, N m/s).
class Ramp final : public Effect {
 public:
  Ramp(std::size_t ball, const Vector3& force_rate, const Vector3& torque_rate)
      : ball_(ball), force_rate_(force_rate), torque_rate_(torque_rate) {}
  std::string name() const override { return "ramp"; }
  unsigned hooks() const override { return hook_pair_force; }
  void add_pair_forces(Particles& p, double time, double) override {
    p.force[ball_] += time * force_rate_;
    p.torque[ball_] += time * torque_rate_;
  }

 private:
  std::size_t ball_;
  Vector3 force_rate_, torque_rate_;
};

inline std::vector<std::unique_ptr<Effect>> effect_list(std::unique_ptr<Effect> a, std::unique_ptr<Effect> b = nullptr,
                                                        std::unique_ptr<Effect> c = nullptr, std::unique_ptr<Effect> d = nullptr) {
  std::vector<std::unique_ptr<Effect>> effects;
  for (auto* e : {&a, &b, &c, &d})
    if (*e) effects.push_back(std::move(*e));
  return effects;
}

inline double disc_area(double radius) { return std::numbers::pi * radius * radius; }

}  // namespace talus::dem::test
