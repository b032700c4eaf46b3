// The two bond laws and their registry (see bonds.hpp for the physics): the
// contact bond (PFC), which carries a bonded pair's whole interaction until
// it breaks, and the parallel bond (Potyondy & Cundall 2004), a cement disc
// in parallel with the contact carrying force and moment. Both evaluate the
// pair at the contact point as the contact model does (levers r - overlap/2
// along the normal), with incremental shear springs kept in the contact
// plane (paper 2.4's spring, without the slip limit).
#include "dem/bonds.hpp"

#include "dem/contact_law.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace talus::dem {
namespace {

// The geometry and relative motion of a bonded pair (a: first, b: second; normal from a to b).
struct PairKinematics {
  Vector3 normal, lever_a, lever_b, tangential_velocity, relative_spin, point;
  double distance, overlap;  // m; overlap < 0: apart
  double mean_spin_about_normal;  // rad/s
  double approach_velocity;       // of a's contact point towards b's, m/s
};

// The relative velocity of the contact points is taken with the levers along the mid-step normal (between
// last step's, `previous_normal`, updated here, and this one): the half-step velocities are the chords of
// the step, and with the new normal a rigidly spinning pair would show a tangential slip of order
// omega^2 d dt that the shear spring accumulates without bound.
PairKinematics kinematics(const Particles& p, std::size_t a, std::size_t b, Vector3& previous_normal) {
  PairKinematics k;
  const Vector3 offset = p.position[b] - p.position[a];
  k.distance = offset.norm();
  k.normal = offset / k.distance;
  k.overlap = p.radius[a] + p.radius[b] - k.distance;
  k.lever_a = (p.radius[a] - 0.5 * k.overlap) * k.normal;
  k.lever_b = -(p.radius[b] - 0.5 * k.overlap) * k.normal;
  const Vector3 mid = (previous_normal + k.normal).normalized();
  previous_normal = k.normal;
  const Vector3 relative = (p.velocity[a] + p.spin[a].cross((p.radius[a] - 0.5 * k.overlap) * mid)) -
                           (p.velocity[b] - p.spin[b].cross((p.radius[b] - 0.5 * k.overlap) * mid));
  k.approach_velocity = relative.dot(k.normal);
  k.tangential_velocity = relative - k.approach_velocity * k.normal;
  k.relative_spin = p.spin[a] - p.spin[b];
  k.mean_spin_about_normal = 0.5 * (p.spin[a] + p.spin[b]).dot(k.normal);
  k.point = p.position[a] + k.lever_a;
  return k;
}

// Stored tangential vectors turn with the pair: into the new contact plane (rotate_into_plane), and about
// the normal by the pair's mean spin about it over the step (as PFC does), so that a rigidly spinning pair
// keeps its forces and moments (objectivity); their magnitudes are kept.
struct Turn {
  double cosine = 1.0, sine = 0.0;
};

// The turn about the normal over the step; small angles (all but the wildest spins) by their series, exact to
// rounding below 1e-2 rad, instead of the library's cosine and sine.
Turn turn_of(double spin_about_normal, double dt) {
  const double angle = spin_about_normal * dt, squared = angle * angle;
  if (std::abs(angle) < 1e-2) return {1.0 - squared / 2.0 * (1.0 - squared / 12.0), angle * (1.0 - squared / 6.0 * (1.0 - squared / 20.0))};
  return {std::cos(angle), std::sin(angle)};
}

void turn_with_pair(Vector3& value, const PairKinematics& k, const Turn& turn) {
  rotate_into_plane(value, k.normal);
  if (turn.sine != 0.0) value = value * turn.cosine + k.normal.cross(value) * turn.sine;
}

// The forces of a pair on ball a (force and moment; ball b gets the opposite) as an outcome.
BondOutcome outcome_of(const PairKinematics& k, const Vector3& force, const Vector3& moment) {
  BondOutcome o;
  o.force = force;
  o.torque_a = k.lever_a.cross(force) + moment;
  o.torque_b = -(k.lever_b.cross(force) + moment);
  return o;
}

void require_positive(double value, const char* what) {
  if (!(value > 0.0) || !std::isfinite(value)) throw std::invalid_argument(std::string("bonds.") + what + " must be a finite number > 0");
}

// PFC's contact bond: F_n = k_n overlap (tension when apart), shear spring without slip limit.
class ContactBonds final : public BondEffect {
 public:
  explicit ContactBonds(const BondSettings& settings) : BondEffect(settings) {
    require_positive(settings.tensile_strength, "contact.tensile_strength (N)");
    require_positive(settings.shear_strength, "contact.shear_strength (N)");
    require_positive(settings.normal_stiffness, "contact.normal_stiffness (N/m)");
    require_positive(settings.shear_stiffness, "contact.shear_stiffness (N/m)");
  }
  const PairExclusion* pair_exclusion() const override { return this; }

  // The bond replaces the pair's contact: the stiffer of the two springs sets the step, sqrt(m/k), sqrt(I/(k_s r^2)).
  double limit_time_step(double contact_step, const Particles& p) const override {
    double step = contact_step;
    for (std::size_t i = 0; i < p.size(); ++i) {
      step = std::min(step, std::sqrt(p.mass[i] / settings_.normal_stiffness));
      step = std::min(step, std::sqrt(0.4 * p.mass[i] / settings_.shear_stiffness));
    }
    return step;
  }

 protected:
  BondOutcome evaluate(std::size_t bond, const Particles& p, double dt) override {
    const auto a = static_cast<std::size_t>(index_a_[bond]), b = static_cast<std::size_t>(index_b_[bond]);
    const PairKinematics k = kinematics(p, a, b, previous_normal_[bond]);
    const double normal = settings_.normal_stiffness * k.overlap;
    Vector3& shear = shear_force_[bond];
    turn_with_pair(shear, k, turn_of(k.mean_spin_about_normal, dt));
    shear -= settings_.shear_stiffness * k.tangential_velocity * dt;
    normal_force_[bond] = normal;
    if (normal > -settings_.tensile_strength && shear.norm() < settings_.shear_strength)
      return outcome_of(k, shear - normal * k.normal, Vector3::Zero());
    // Broken in compression: the contact's spring takes over the normal part (from the next step; this one the bond's).
    BondOutcome o = outcome_of(k, normal > 0.0 ? Vector3(-normal * k.normal) : Vector3::Zero(), Vector3::Zero());
    o.broken = static_cast<std::int8_t>(normal <= -settings_.tensile_strength ? BreakMode::tension : BreakMode::shear);
    o.point = k.point;
    o.kept = normal > 0.0 ? normal * normal / (2.0 * settings_.normal_stiffness) : 0.0;
    // The work the dropped forces miss (F . v dt / 2): the shear, and the normal force when in tension.
    double work = shear.dot(k.tangential_velocity) * dt;
    if (normal <= 0.0) work -= normal * k.approach_velocity * dt;
    o.half_step_work = 0.5 * work;
    return o;
  }

  void initialise_bond(std::size_t, const Particles&, double) override {}
  double bond_energy(std::size_t bond) const override {
    const double normal = normal_force_[bond];
    return normal * normal / (2.0 * settings_.normal_stiffness) + shear_force_[bond].squaredNorm() / (2.0 * settings_.shear_stiffness);
  }
};

// Potyondy & Cundall (2004), Eqs. 4-7: a disc of radius R, area A, moments I, J,
// with normal and shear stiffness per area, stress-free when made.
class ParallelBonds final : public BondEffect {
 public:
  explicit ParallelBonds(const BondSettings& settings) : BondEffect(settings) {
    require_positive(settings.tensile_strength, "parallel.tensile_strength (Pa)");
    require_positive(settings.shear_strength, "parallel.cohesive_strength (Pa)");
    require_positive(settings.normal_stiffness, "parallel.normal_stiffness (Pa/m)");
    require_positive(settings.shear_stiffness, "parallel.shear_stiffness (Pa/m)");
    require_positive(settings.radius_multiplier, "parallel.radius_multiplier");
  }

  // In parallel with the contact: the stable steps combine as 1/dt^2 = 1/dt_contact^2 + 1/dt_bond^2, with the
  // largest disc a ball can have (R = multiplier x its radius): translation sqrt(m / (kn A)), rotation
  // sqrt(I_ball / (ks A r^2 + kn I_disc)).
  double limit_time_step(double contact_step, const Particles& p) const override {
    double bond_step = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double r = p.radius[i], disc = settings_.radius_multiplier * r;
      const double area = std::numbers::pi * disc * disc, inertia = 0.25 * std::numbers::pi * std::pow(disc, 4);
      bond_step = std::min(bond_step, std::sqrt(p.mass[i] / (settings_.normal_stiffness * area)));
      const double ball_inertia = 0.4 * p.mass[i] * r * r;
      bond_step = std::min(bond_step, std::sqrt(ball_inertia / (settings_.shear_stiffness * area * r * r + settings_.normal_stiffness * inertia)));
    }
    if (!std::isfinite(bond_step)) return contact_step;
    if (!std::isfinite(contact_step)) return bond_step;
    return 1.0 / std::sqrt(1.0 / (contact_step * contact_step) + 1.0 / (bond_step * bond_step));
  }

 protected:
  BondOutcome evaluate(std::size_t bond, const Particles& p, double dt) override {
    const auto a = static_cast<std::size_t>(index_a_[bond]), b = static_cast<std::size_t>(index_b_[bond]);
    const PairKinematics k = kinematics(p, a, b, previous_normal_[bond]);
    const double radius = disc_radius_[bond];
    const double area = std::numbers::pi * radius * radius, inertia = 0.25 * area * radius * radius, polar = 2.0 * inertia;
    const double normal = settings_.normal_stiffness * area * (reference_distance_[bond] - k.distance);
    Vector3& shear = shear_force_[bond];
    Vector3& twist = twisting_moment_[bond];
    Vector3& bend = bending_moment_[bond];
    const Turn turn = turn_of(k.mean_spin_about_normal, dt);
    turn_with_pair(shear, k, turn);
    turn_with_pair(bend, k, turn);
    const double twist_magnitude = twist.norm();  // along the new normal, keeping its magnitude and sense
    twist = (twist.dot(k.normal) >= 0.0 ? twist_magnitude : -twist_magnitude) * k.normal;
    const Vector3 twist_rate = k.relative_spin.dot(k.normal) * k.normal;
    shear -= settings_.shear_stiffness * area * k.tangential_velocity * dt;
    twist -= settings_.shear_stiffness * polar * twist_rate * dt;
    bend -= settings_.normal_stiffness * inertia * (k.relative_spin - twist_rate) * dt;
    normal_force_[bond] = normal;
    const double axial = -normal / area, bending = bend.norm() * radius / inertia;
    const double shear_stress = shear.norm() / area + twist.norm() * radius / polar;
    const bool tensile_failure = axial + bending >= settings_.tensile_strength;
    if (!tensile_failure && shear_stress < settings_.shear_strength) return outcome_of(k, shear - normal * k.normal, twist + bend);
    BondOutcome o;  // broken: it carries nothing from now on
    o.broken = static_cast<std::int8_t>(tensile_failure ? (bending > axial ? BreakMode::bending : BreakMode::tension) : BreakMode::shear);
    o.point = k.point;
    o.half_step_work = 0.5 * (shear.dot(k.tangential_velocity) - normal * k.approach_velocity + (twist + bend).dot(k.relative_spin)) * dt;
    return o;
  }

  void initialise_bond(std::size_t bond, const Particles& p, double distance) override {
    const auto a = static_cast<std::size_t>(index_a_[bond]), b = static_cast<std::size_t>(index_b_[bond]);
    disc_radius_.push_back(settings_.radius_multiplier * std::min(p.radius[a], p.radius[b]));
    reference_distance_.push_back(distance);
    twisting_moment_.push_back(Vector3::Zero());
    bending_moment_.push_back(Vector3::Zero());
  }
  double bond_energy(std::size_t bond) const override {
    const double radius = disc_radius_[bond];
    const double area = std::numbers::pi * radius * radius, inertia = 0.25 * area * radius * radius;
    const double kn = settings_.normal_stiffness, ks = settings_.shear_stiffness;
    return normal_force_[bond] * normal_force_[bond] / (2.0 * kn * area) + shear_force_[bond].squaredNorm() / (2.0 * ks * area) +
           twisting_moment_[bond].squaredNorm() / (2.0 * ks * 2.0 * inertia) + bending_moment_[bond].squaredNorm() / (2.0 * kn * inertia);
  }
};

}  // namespace

const std::vector<BondLawEntry>& bond_law_registry() {
  static const std::vector<BondLawEntry> registry = {
      {"contact", "PFC's contact bond: normal spring in tension and compression and shear spring, strengths in N",
       [](const BondSettings& s) -> std::unique_ptr<BondEffect> { return std::make_unique<ContactBonds>(s); }},
      {"parallel", "Potyondy & Cundall's parallel bond: cement disc carrying force and moment, strengths in Pa",
       [](const BondSettings& s) -> std::unique_ptr<BondEffect> { return std::make_unique<ParallelBonds>(s); }},
  };
  return registry;
}

std::vector<std::string> bond_law_names() {
  std::vector<std::string> names;
  for (const auto& entry : bond_law_registry()) names.push_back(entry.name);
  return names;
}

std::unique_ptr<Effect> make_bond_effect(const BondSettings& settings) {
  for (const auto& entry : bond_law_registry())
    if (entry.name == settings.law) {
      auto effect = entry.make(settings);
      count_effect_construction("bonds");
      return effect;
    }
  std::string valid;
  for (const auto& name : bond_law_names()) valid += (valid.empty() ? "" : ", ") + name;
  throw std::invalid_argument("unknown bond law '" + settings.law + "'; valid: " + valid);
}

}  // namespace talus::dem
