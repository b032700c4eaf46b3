// Bonds between balls, so that a released rock mass starts as blocks that
// break up during the run-out (paper 3.1: bonds of 1 GN shear and tensile
// strength at the contact points). An effect like the others: a scene
// without bonds never constructs it, and nothing of bonds is allocated or
// visited (the contact loop has no bond check at all then). The bond state
// (pairs, forces, moments, intact flags, reference data) is this effect's own
// columns. Two laws from a registry (bond_law_registry()):
//
//  - "contact": PFC's contact bond. While intact it carries the pair's whole
//    interaction: a normal spring in tension and compression,
//    F_n = k_n (r_a + r_b - d), and a shear spring without slip limit; the
//    contact model skips the pair meanwhile (PairExclusion, a per-pair check
//    compiled only into the loop used when bonds exist). This design, rather
//    than PFC's "the contact law allows tension while bonded", keeps the
//    contact laws (linear and Hertz, damped or not) untouched and lets the
//    bond have its own stiffness, so a bonded pair is never counted twice.
//    It breaks when the tension reaches the tensile strength or |F_s| the
//    shear strength (N); afterwards the pair is an ordinary frictional
//    contact whose history starts afresh.
//  - "parallel": Potyondy & Cundall's (2004) parallel bond, a cement disc of
//    radius R = multiplier x min(r_a, r_b) in parallel with the contact (the
//    contact acts as usual). Stress-free when made; carries normal and shear
//    force and twisting and bending moment, with stiffnesses per area
//    (Pa/m); breaks on the beam-theory maxima
//      sigma = -F_n / A + |M_b| R / I >= tensile strength  (tension or bending),
//      tau   = |F_s| / A + |M_t| R / J >= cohesive strength (shear),
//    A = pi R^2, I = pi R^4 / 4, J = pi R^4 / 2 (F_n compression positive).
//
// Bonds are made once, at the release (the first force computation at or
// after release_time), at every ball-ball pair with a surface gap within the
// tolerance, optionally only inside given polygons (both centres inside the
// same one) and never across a joint plane. Breakage is recorded (time,
// balls, contact point, mode) with the intact count over time. The springs'
// stored energy is elastic energy in the ledger; what a bond holds when it
// breaks is dissipated as "bond_breakage" (for a contact bond broken in
// compression, all but the normal compression, which the contact's spring
// takes over: exact when the bond's normal stiffness is the contact's), with
// the half step of work its dropped forces no longer do (see break_bond).
// An intact bond whose ball is removed (water entry, the domain) is neither
// broken nor intact any more: it is counted as removed with its balls, and
// its energy is in the ledger's removed energy, with theirs.
#pragma once

#include "dem/effects.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace talus::dem {

struct BondPolygon {
  std::vector<Eigen::Vector2d> vertices;  // x, y in m, at least three, either orientation
  bool contains(const Vector3& point) const;  // by x and y (even-odd rule)
};

struct JointPlane {
  Vector3 point = Vector3::Zero();    // m
  Vector3 normal = Vector3::UnitZ();  // non-zero; normalised on construction
};

struct BondSettings {
  std::string law = "contact";         // see bond_law_names()
  double release_time = 0.0;           // s
  double gap_tolerance = 0.0;          // m, largest surface gap of a bonded pair (overlaps always bond)
  std::vector<BondPolygon> polygons;   // empty: everywhere
  std::vector<JointPlane> joints;
  double tensile_strength = 0.0;       // contact: N; parallel: Pa
  double shear_strength = 0.0;         // contact: N; parallel: cohesive strength, Pa
  double normal_stiffness = 0.0;       // contact: N/m of the bonded pair; parallel: Pa/m
  double shear_stiffness = 0.0;        // likewise
  double radius_multiplier = 1.0;      // parallel: disc radius / min ball radius
};

enum class BreakMode { tension, shear, bending };
const char* break_mode_name(BreakMode mode);

struct BondBreak {
  double time;            // s
  std::int64_t ball_a, ball_b;
  Vector3 position;       // contact point, m
  BreakMode mode;
};

struct IntactCount {
  double time;            // s
  std::size_t intact;
};

// What evaluating one bond gives: computed for all bonds in parallel, applied
// to the balls in bond order (so a run is the same for any thread count).
struct BondOutcome {
  Vector3 force = Vector3::Zero();                                 // on ball a, N (ball b: the opposite)
  Vector3 torque_a = Vector3::Zero(), torque_b = Vector3::Zero();  // N m
  Vector3 point = Vector3::Zero();                                 // contact point, m (when broken)
  double kept = 0.0, half_step_work = 0.0;                         // J, see break_bond (when broken)
  std::int8_t broken = -1;                                         // the BreakMode when it broke now, else -1
};

// State and records common to the bond laws; the law classes (bond_laws.cpp)
// evaluate the forces. Tests and the pipeline read it through
// Simulation::find_effect("bonds").
class BondEffect : public Effect, public PairExclusion {
 public:
  explicit BondEffect(const BondSettings& settings);
  std::string name() const override { return "bonds"; }
  unsigned hooks() const override { return hook_pair_force; }
  std::string dissipation_name() const override { return "bond_breakage"; }
  double dissipated_energy() const override { return dissipated_; }
  // Checkpoints: every bond column, the break record and the intact series.
  void save_state(StateArchive& archive, const std::string& prefix) const override;
  void restore_state(const StateArchive& archive, const std::string& prefix) override;
  void prepare_pairs(const Particles& particles, double time) override;
  void on_permute(const std::vector<std::int32_t>& kept_old_indices) override;
  void add_pair_forces(Particles& particles, double time, double dt) final;
  double elastic_energy(const Particles&) const override;

  std::int32_t entry_of(std::int64_t id_a, std::int64_t id_b) const override;
  const std::uint8_t* excluded() const override { return intact_.data(); }
  BallLinks ball_links() const override { return {index_a_.data(), index_b_.data(), intact_.data(), index_a_.size()}; }
  std::uint64_t version() const override { return version_; }

  const BondSettings& settings() const { return settings_; }
  bool created() const { return created_; }
  std::size_t bond_count() const { return id_a_.size(); }
  std::size_t intact_count() const { return intact_count_; }
  std::size_t initial_count() const { return initial_count_; }
  // Intact bonds that left with a removed ball: initial = intact + breaks + removed with balls.
  std::size_t removed_with_balls() const { return removed_with_balls_; }
  bool intact(std::size_t bond) const { return intact_[bond] != 0; }
  std::int64_t ball_a(std::size_t bond) const { return id_a_[bond]; }
  std::int64_t ball_b(std::size_t bond) const { return id_b_[bond]; }
  double normal_force(std::size_t bond) const { return normal_force_[bond]; }  // N, compression positive
  const Vector3& shear_force(std::size_t bond) const { return shear_force_[bond]; }  // on ball a, N
  Vector3 twisting_moment(std::size_t bond) const;  // on ball a, N m (parallel bonds; zero otherwise)
  Vector3 bending_moment(std::size_t bond) const;
  const std::vector<BondBreak>& breaks() const { return breaks_; }
  const std::vector<IntactCount>& intact_series() const { return intact_series_; }

 protected:
  // One intact bond's forces now (updating its own columns only: called in parallel).
  virtual BondOutcome evaluate(std::size_t bond, const Particles& particles, double dt) = 0;
  // Reference data of a new bond (after the common columns were appended).
  virtual void initialise_bond(std::size_t bond, const Particles& particles, double distance) = 0;
  // Energy held by one bond's springs, from its stored forces and moments (J).
  virtual double bond_energy(std::size_t bond) const = 0;
  // Marks bond `bond` broken at `time`; its stored energy less `kept` (J), plus `half_step_work` (J), is
  // dissipated. The forces a bond stops carrying acted over only half of the step that broke it in velocity
  // Verlet, so the balls keep -(F . d) / 2 of kinetic energy the spring would have taken (d: the step's
  // relative displacement): half_step_work = (F . d) / 2 books it.
  void break_bond(std::size_t bond, double time, const Vector3& point, BreakMode mode, double kept, double half_step_work);

  BondSettings settings_;
  // One entry per bond, in creation order (compacted when balls are removed).
  std::vector<std::int64_t> id_a_, id_b_;
  std::vector<std::int32_t> index_a_, index_b_;  // the balls' current indices
  std::vector<std::uint8_t> intact_;
  std::vector<double> normal_force_;             // N, compression positive
  std::vector<Vector3> shear_force_;             // on ball a, N
  std::vector<Vector3> previous_normal_;         // unit, a to b, at the last evaluation
  std::vector<double> disc_radius_, reference_distance_;  // parallel bonds only, m
  std::vector<Vector3> twisting_moment_, bending_moment_; // parallel bonds only, on ball a, N m
  double last_time_ = 0.0;

 private:
  void record_intact(double time);  // after a step with breaks: one more point of the intact series

  bool selected(const Particles& particles, std::size_t a, std::size_t b) const;
  void rebuild_lookup();

  std::vector<std::pair<std::pair<std::int64_t, std::int64_t>, std::int32_t>> lookup_;  // (low id, high id) -> bond
  std::vector<std::int32_t> new_index_;  // on_permute's: each old ball index's new one, -1 for a removed ball
  std::vector<BondBreak> breaks_;
  std::vector<IntactCount> intact_series_;
  std::vector<BondOutcome> outcomes_;  // scratch of add_pair_forces, one per bond
  std::size_t intact_count_ = 0, initial_count_ = 0, removed_with_balls_ = 0;
  std::uint64_t version_ = 0;
  double dissipated_ = 0.0;  // J
  bool created_ = false;
};

struct BondLawEntry {
  std::string name;
  std::string description;
  std::function<std::unique_ptr<BondEffect>(const BondSettings&)> make;
};

const std::vector<BondLawEntry>& bond_law_registry();
std::vector<std::string> bond_law_names();
// The bond effect of settings.law; throws std::invalid_argument listing the
// valid law names, or naming the parameter out of range. Counted as "bonds".
std::unique_ptr<Effect> make_bond_effect(const BondSettings& settings);

}  // namespace talus::dem
