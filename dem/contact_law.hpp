// The contact law, composed at compile time from parts (as MercuryDPM's
// Interaction<Normal, Friction, ...>): a normal law (linear or Hertz), a
// tangential law (none, incremental Coulomb spring, Mindlin no-slip), the
// viscous dashpots (paper Eqs. 5-7) and the rolling spring, each either
// present or an empty part that compiles away. One function evaluates a
// contact for ball-ball and ball-wall alike.
#pragma once

#include "dem/contact_setup.hpp"
#include "dem/particles.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace talus::dem {

// Coefficients of one contact family resolved for a material pair.
struct PairCoefficients {
  double normal_stiffness = 0;  // N/m, linear contact stiffness
  double shear_stiffness = 0;   // N/m
  double friction = 0;
  double normal_damping_ratio = 0, shear_damping_ratio = 0;
  double rolling_friction = 0;
  double effective_youngs = 0;  // E*, Pa (hertz)
  double effective_shear = 0;   // G*, Pa (mindlin)
  // Linear dashpots per root of the effective mass, 2 beta sqrt(k) in kg^(1/2)/s (paper Eq. 7,
  // C = 2 beta sqrt(m k) = this x sqrt(m)): set by resolve_coefficients, so that a contact takes
  // one square root, of m, for both dashpots instead of one per dashpot.
  double normal_dashpot_per_root_mass = 0;
  double shear_dashpot_per_root_mass = 0;
  // The Hertz and Mindlin dashpots per root of m* a (a: ContactInput::contact_radius), whose
  // stiffnesses are 2 E* a and 8 G* a: 2 beta_n sqrt(2 E*) and 2 beta_s sqrt(8 G*), in
  // kg^(1/2) m^(-1/2) / s, so that C = this x sqrt(m* a) (times Tsuji's sqrt(5/6) under a Hertz
  // contact) and both dashpots of a Hertz-Mindlin contact share one square root.
  double hertz_dashpot_per_root_mass_radius = 0;
  double mindlin_dashpot_per_root_mass_radius = 0;
  double half_shear_compliance = 0;  // 1 / (2 k_s), m/N: a linear shear spring's energy |F|^2 / (2 k_s) as one product
};

struct ContactInput {
  Vector3 normal;              // unit, from ball i towards the other body
  double overlap;              // m, > 0
  Vector3 relative_velocity;   // of i's contact point relative to the other body's, m/s
  Vector3 relative_spin;       // omega_i - omega_other, rad/s
  double effective_mass;       // kg: m1 m2 / (m1 + m2), or m for a wall
  double effective_radius;     // m: r1 r2 / (r1 + r2), or r for a wall
  const PairCoefficients* coefficients;
  // sqrt(R* delta), m: the Hertz contact radius, on which the Hertz and Mindlin parts' forces and
  // stiffnesses all depend. Set by ComposedLaw's entry points for a law with such a part (one
  // square root a contact instead of five); 0 otherwise.
  double contact_radius = 0.0;
};

// The square roots a contact's dashpots take (paper Eq. 7, C = 2 beta sqrt(m* k)), each computed
// only when a part of the law needs it (ComposedLaw): sqrt(m*) for a constant stiffness, sqrt(m* a)
// for one proportional to the contact radius a (Hertz, Mindlin).
struct DashpotRoots {
  double mass = 0.0;         // sqrt(m*), kg^(1/2)
  double mass_radius = 0.0;  // sqrt(m* a), kg^(1/2) m^(1/2)
};

// sqrt(5/6): Tsuji et al.'s (1992) factor on the Hertz contact's dashpots, as in LIGGGHTS.
inline constexpr double tsuji_dashpot_factor = 0.91287092917527685576;

struct ContactOutput {
  Vector3 force;           // on ball i, N
  Vector3 moment;          // rolling moment on ball i (not from force x lever), N m
  double normal_force;     // total normal force, N (may be < 0 in full dashpot mode)
};

// spring_release: what a damped contact's tangential spring held when the contact ended (the
// balls parted, a ball or a wall was removed). Capping spring and dashpot together (as LIGGGHTS
// does) leaves c |v_t| - mu F_n in the spring of a fast slide, and that energy, dropped with the
// contact's history, was missing from the ledger (4 % of the demo's energy).
// stiffness_change: the no-slip Mindlin spring's stiffness k_t = 8 G* sqrt(R* delta), and with it
// every rolling spring's k_r = k_t R*^2 under a Hertz contact, changes with the overlap while the
// spring holds its displacement (Mindlin) or moment: the stored energy k_t |s|^2 / 2 (|M|^2 / (2 k_r))
// then changes by what no force pays for, the normal force having no k_t'(delta) |s|^2 / 2 term (as
// in LIGGGHTS). Signed: positive when the springs lose energy so (the overlap shrinking under a
// loaded spring), negative when they gain it; zero for the linear laws. Booked here while the
// spring sticks; while it slides, the Coulomb limit sets the spring and this change is part of
// slip (rolling_slip), which keeps both columns finite as a damped Hertz contact parts mid-slide
// (there the two parts grow without bound, in opposite senses, as dt goes to 0). Left out of the
// ledger, two Hertz balls parting mid-slide left nine tenths of their kinetic energy unbooked.
struct DissipationTally {
  double normal_damping = 0, shear_damping = 0, slip = 0, rolling_slip = 0, spring_release = 0;  // J
  double stiffness_change = 0;                                                                 // J, signed
  DissipationTally& operator+=(const DissipationTally& other) {
    normal_damping += other.normal_damping;
    shear_damping += other.shear_damping;
    slip += other.slip;
    rolling_slip += other.rolling_slip;
    spring_release += other.spring_release;
    stiffness_change += other.stiffness_change;
    return *this;
  }
};
#pragma omp declare reduction(+ : DissipationTally : omp_out += omp_in)

struct EmptyState {
  void flip() {}
  bool operator==(const EmptyState&) const = default;
};
struct VectorState {
  Vector3 value = Vector3::Zero();
  void flip() { value = -value; }
};

// ---- normal parts ----------------------------------------------------------
struct LinearNormal {
  static constexpr const char* name = "linear";
  static constexpr bool uses_contact_radius = false;
  static double elastic_force(const ContactInput& c) { return c.coefficients->normal_stiffness * c.overlap; }
  static double stiffness(const ContactInput& c) { return c.coefficients->normal_stiffness; }
  // Paper Eq. 7: C = 2 beta sqrt(m k), as (2 beta sqrt(k)) sqrt(m) with the bracket resolved once.
  static double dashpot(const ContactInput& c, const DashpotRoots& roots) { return c.coefficients->normal_dashpot_per_root_mass * roots.mass; }
  static double elastic_energy(const ContactInput& c) { return 0.5 * c.coefficients->normal_stiffness * c.overlap * c.overlap; }
};

struct HertzNormal {
  static constexpr const char* name = "hertz";
  static constexpr bool uses_contact_radius = true;
  // F = 4/3 E* sqrt(R*) delta^(3/2) (Hertz 1882), written as 4/3 E* a delta with a = sqrt(R* delta)
  // (ContactInput::contact_radius): std::pow took a fifth of a Hertz pile's time.
  static double elastic_force(const ContactInput& c) {
    assert(c.contact_radius > 0.0);
    return 4.0 / 3.0 * c.coefficients->effective_youngs * c.contact_radius * c.overlap;
  }
  // Tangent stiffness S_n = 2 E* sqrt(R* delta).
  static double stiffness(const ContactInput& c) {
    assert(c.contact_radius > 0.0);
    return 2.0 * c.coefficients->effective_youngs * c.contact_radius;
  }
  // Tsuji et al. (1992) dashpot as in LIGGGHTS: C = 2 sqrt(5/6) beta sqrt(S_n m*), as
  // sqrt(5/6) (2 beta sqrt(2 E*)) sqrt(m* a) with the bracket resolved once.
  static double dashpot(const ContactInput& c, const DashpotRoots& roots) {
    return tsuji_dashpot_factor * c.coefficients->hertz_dashpot_per_root_mass_radius * roots.mass_radius;
  }
  static double elastic_energy(const ContactInput& c) { return 0.4 * elastic_force(c) * c.overlap; }
};

// ---- tangential parts ------------------------------------------------------
struct NoTangential {
  static constexpr const char* name = "none";
  using State = EmptyState;
  static constexpr bool enabled = false;
  static constexpr bool uses_contact_radius = false;
  static constexpr bool stiffness_varies = false;
};

// Incremental shear force (PFC's linear model): rotated with the contact
// plane, incremented by -k_s v_t dt, limited by Coulomb slip (paper 2.4).
struct CoulombSpring {
  static constexpr const char* name = "coulomb_spring";
  using State = VectorState;  // shear force on ball i, N
  static constexpr bool enabled = true;
  static constexpr bool uses_contact_radius = false;
  static double stiffness(const ContactInput& c) { return c.coefficients->shear_stiffness; }
  static constexpr bool stiffness_varies = false;
  static Vector3 spring_force(State& s, const ContactInput& c, const Vector3& tangential_velocity, double dt, double& /*stiffness_change*/) {
    s.value -= stiffness(c) * tangential_velocity * dt;
    return s.value;
  }
  static void set_spring_force(State& s, const ContactInput&, const Vector3& force) { s.value = force; }
  static double energy(const State& s, const ContactInput& c) { return s.value.squaredNorm() / (2.0 * stiffness(c)); }
  static double energy_of_force(const Vector3& f, const ContactInput& c) { return f.squaredNorm() / (2.0 * stiffness(c)); }
  // What the spring holds, from its state alone (when its contact ends).
  static double released_energy(const State& s, const PairCoefficients& coefficients) {
    return s.value.squaredNorm() * coefficients.half_shear_compliance;
  }
};

// Mindlin no-slip tangential stiffness k_t = 8 G* sqrt(R* delta), acting on
// the accumulated tangential displacement (as LIGGGHTS' tangential history).
struct MindlinTangential {
  static constexpr const char* name = "mindlin";
  struct State {
    Vector3 value = Vector3::Zero();  // tangential displacement of i relative to the other body, m
    double stiffness = 0.0;           // k_t at the last evaluation, N/m: the spring's energy when its contact ends
    void flip() { value = -value; }
  };
  static constexpr bool enabled = true;
  static constexpr bool uses_contact_radius = true;
  // k_t = 8 G* sqrt(R* delta) (ContactInput::contact_radius).
  static double stiffness(const ContactInput& c) {
    assert(c.contact_radius > 0.0);
    return 8.0 * c.coefficients->effective_shear * c.contact_radius;
  }
  static constexpr bool stiffness_varies = true;
  // stiffness_change, J: what the step's change of k_t took from the spring's energy beyond the
  // work of the step's mean force, -(F_old + F_new) . v_t dt / 2 - (E_new - E_old) with
  // F = -k_t s and E = k_t |s|^2 / 2, which is (k_old - k_new) s_old . s_new / 2 while the spring
  // sticks (nothing at a new contact, whose displacement is zero).
  static Vector3 spring_force(State& s, const ContactInput& c, const Vector3& tangential_velocity, double dt, double& stiffness_change) {
    const double k = stiffness(c);
    const Vector3 held = s.value;
    s.value += tangential_velocity * dt;
    stiffness_change = 0.5 * (s.stiffness - k) * held.dot(s.value);
    s.stiffness = k;
    return -k * s.value;
  }
  // The force and energy the spring holds as it stands (at its last stiffness).
  static Vector3 held_force(const State& s) { return -s.stiffness * s.value; }
  static double held_energy(const State& s) { return 0.5 * s.stiffness * s.value.squaredNorm(); }
  static void set_spring_force(State& s, const ContactInput& c, const Vector3& force) { s.value = -force / stiffness(c); }
  static double released_energy(const State& s, const PairCoefficients&) { return held_energy(s); }  // when its contact ends
  static double energy(const State& s, const ContactInput& c) { return 0.5 * stiffness(c) * s.value.squaredNorm(); }
  static double energy_of_force(const Vector3& f, const ContactInput& c) { return f.squaredNorm() / (2.0 * stiffness(c)); }
};

struct DampingOptions {
  NormalDashpotMode mode = NormalDashpotMode::full;
  bool shear_damping_during_slip = true;
};

// Keeps a stored tangential vector in the current contact plane, with its magnitude.
inline void rotate_into_plane(Vector3& value, const Vector3& normal) {
  const double magnitude_squared = value.squaredNorm();
  if (magnitude_squared == 0.0) return;
  value -= value.dot(normal) * normal;
  const double projected_squared = value.squaredNorm();
  if (projected_squared > 0.0) value *= std::sqrt(magnitude_squared / projected_squared);
}

}  // namespace talus::dem
