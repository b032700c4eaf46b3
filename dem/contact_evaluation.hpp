// Evaluation of one contact by a composed law: normal force with optional
// dashpot (paper Eqs. 5-7, both PFC dashpot modes), tangential spring with
// Coulomb slip (paper 2.4), optional rolling spring (PFC rrlinear). Every
// joule the law removes is tallied by mechanism: the normal dashpot, the
// shear dashpot while the contact sticks, slip (all of the tangential work
// while it slides), rolling slip, and what the overlap-dependent stiffnesses
// of Hertz contacts do to the springs' stored energy (stiffness_change).
#pragma once

#include "dem/contact_law.hpp"

#include <type_traits>

namespace talus::dem {

template <class Normal, class Tangential, bool Damped, bool Rolling>
struct ComposedLaw {
  using NormalPart = Normal;
  using TangentialPart = Tangential;
  static constexpr bool damped = Damped;
  static constexpr bool rolling = Rolling;

  // The dashpot forces a damped contact applied at the last step, for the ledger: velocity
  // Verlet moves the balls over a step under the mean of the step's old and new forces, and a
  // dashpot's work tallied with its new force alone is off by c dt / 4 |v|^2 each time a contact
  // speeds up or slows down (9 % of the energy of a damped sliding sphere).
  struct LedgerState {
    Vector3 shear_dashpot = Vector3::Zero();  // on ball i, N
    double normal_dashpot = 0.0;              // N, along the normal (repulsive positive)
    void flip() { shear_dashpot = -shear_dashpot; }
  };
  // The rolling spring's stiffness k_r = k_t R*^2 follows the overlap when k_t does (Mindlin's, or
  // Hertz's normal stiffness when there is no tangential part): its state then keeps the last k_r,
  // for the stiffness_change tally.
  static constexpr bool rolling_stiffness_varies =
      Rolling && (std::is_same_v<Tangential, MindlinTangential> || (!Tangential::enabled && std::is_same_v<Normal, HertzNormal>));
  struct RollingState {
    Vector3 value = Vector3::Zero();  // rolling moment on ball i, N m
    double stiffness = 0.0;           // k_r at the last evaluation, N m / rad
    void flip() { value = -value; }
  };
  struct History {
    typename Tangential::State tangential{};
    std::conditional_t<Rolling, std::conditional_t<rolling_stiffness_varies, RollingState, VectorState>, EmptyState> rolling_moment{};
    std::conditional_t<Damped, LedgerState, EmptyState> ledger{};
    void flip() {
      tangential.flip();
      rolling_moment.flip();
      ledger.flip();
    }
  };

  // What the contact's springs hold when its history is dropped (the contact ended), J: the
  // tangential spring of a damped contact. Undamped, the Coulomb limit mu F_n holds the spring
  // down as the normal force vanishes at separation, and so it does the rolling spring's.
  static double released_energy(const History& h, const PairCoefficients& coefficients) {
    if constexpr (Damped && Tangential::enabled) return Tangential::released_energy(h.tangential, coefficients);
    else return 0.0;
  }

  // What the contact's tangential and rolling springs hold as they stand, at their last
  // stiffnesses, J (any law): with the normal spring's energy, what a removal that ends the
  // contact takes from the ledger's elastic energy.
  static double held_spring_energy(const History& h, const PairCoefficients& coefficients, double effective_radius) {
    double energy = 0.0;
    if constexpr (Tangential::enabled) energy += Tangential::released_energy(h.tangential, coefficients);
    if constexpr (Rolling) {
      double stiffness = 0.0;  // k_r, N m / rad
      if constexpr (rolling_stiffness_varies) stiffness = h.rolling_moment.stiffness;
      else stiffness = (Tangential::enabled ? coefficients.shear_stiffness : coefficients.normal_stiffness) * effective_radius * effective_radius;
      if (stiffness > 0.0) energy += h.rolling_moment.value.squaredNorm() / (2.0 * stiffness);
    }
    return energy;
  }

  static double tangential_stiffness(const ContactInput& c) {
    if constexpr (Tangential::enabled) return Tangential::stiffness(c);
    else return Normal::stiffness(c);
  }

  // Paper Eq. 7 for the shear dashpot, C = 2 beta sqrt(m* k_t), with Tsuji's sqrt(5/6) under a
  // Hertz contact; the brackets resolved per material pair (PairCoefficients).
  static double shear_dashpot(const ContactInput& c, const DashpotRoots& roots) {
    constexpr double factor = std::is_same_v<Normal, HertzNormal> ? tsuji_dashpot_factor : 1.0;
    static_assert(std::is_same_v<Tangential, CoulombSpring> || std::is_same_v<Tangential, MindlinTangential>,
                  "a new tangential part needs its dashpot here");
    if constexpr (std::is_same_v<Tangential, CoulombSpring>) return factor * c.coefficients->shear_dashpot_per_root_mass * roots.mass;
    else return factor * c.coefficients->mindlin_dashpot_per_root_mass_radius * roots.mass_radius;
  }

  // Which roots the dashpots take: sqrt(m*) for a constant stiffness, sqrt(m* a) for one that
  // grows with the contact radius (DashpotRoots).
  static constexpr bool needs_root_mass = !Normal::uses_contact_radius || (Tangential::enabled && !Tangential::uses_contact_radius);
  static DashpotRoots dashpot_roots(const ContactInput& c) {
    DashpotRoots roots;
    if constexpr (Damped && needs_root_mass) roots.mass = std::sqrt(c.effective_mass);
    if constexpr (Damped && uses_contact_radius) roots.mass_radius = std::sqrt(c.effective_mass * c.contact_radius);
    return roots;
  }

  static double normal_force(const ContactInput& c, History& h, double approach_speed, const DashpotRoots& roots, const DampingOptions& options,
                             double dt, DissipationTally& tally) {
    const double elastic = Normal::elastic_force(c);
    if constexpr (!Damped) return elastic;
    else {
      double damping = Normal::dashpot(c, roots) * approach_speed;
      if (options.mode == NormalDashpotMode::no_tension && elastic + damping < 0.0) damping = -elastic;
      tally.normal_damping += 0.5 * (h.ledger.normal_dashpot + damping) * approach_speed * dt;  // the step's mean force
      h.ledger.normal_dashpot = damping;
      return elastic + damping;
    }
  }

  static Vector3 tangential_force(const ContactInput& c, History& h, const Vector3& tangential_velocity, double normal,
                                  const DashpotRoots& roots, const DampingOptions& options, double dt, DissipationTally& tally) {
    if constexpr (!Tangential::enabled) return Vector3::Zero();
    else {
      rotate_into_plane(h.tangential.value, c.normal);
      // Mindlin's stiffness follows the overlap: its last force and energy, for the slip tally.
      [[maybe_unused]] Vector3 held_force = Vector3::Zero();
      [[maybe_unused]] double held_energy = 0.0;
      if constexpr (Tangential::stiffness_varies) {
        held_force = Tangential::held_force(h.tangential);
        held_energy = Tangential::held_energy(h.tangential);
      }
      double stiffness_change = 0.0;  // J, what the new k_t took from the spring (Mindlin's), when it sticks
      const Vector3 spring = Tangential::spring_force(h.tangential, c, tangential_velocity, dt, stiffness_change);
      Vector3 dashpot = Vector3::Zero();
      if constexpr (Damped) dashpot = -shear_dashpot(c, roots) * tangential_velocity;
      const double limit = c.coefficients->friction * std::max(normal, 0.0);
      Vector3 total = spring + dashpot;
      // Squared norms compared: the square root is taken only when the contact slips (it was the
      // longest wait of the ball-ball loop: the branch hung on it).
      if (total.squaredNorm() > limit * limit) {  // slip: |F_s| = mu F_n
        if (!options.shear_damping_during_slip) dashpot.setZero();
        const Vector3 along = options.shear_damping_during_slip ? total : spring;
        const double along_norm = along.norm();
        total = along_norm > 0.0 ? Vector3(limit / along_norm * along) : Vector3::Zero();
        const Vector3 new_spring = total - dashpot;
        // Slip work, all of it friction: what the spring's midpoint force did over the step, less
        // the change of its stored energy (old_spring is last step's force, so this is exact; the
        // stored energy of the trial force less that of new_spring would overcount by about
        // k |v_t dt|^2 / 2 a step, all of the tally when mu = 0), and the dashpot's work with the
        // step's mean dashpot force: a sliding contact's whole tangential force is friction, the
        // dashpot's part included when the limit caps their sum (as LIGGGHTS does). Booked as shear
        // damping, c |v_t|^2 dt exceeded the capped force's work once c |v_t| > mu F_n (a fast
        // slide), and the spring's share ran negative.
        const double k = Tangential::stiffness(c);
        if constexpr (Tangential::stiffness_varies) {  // the same, with the spring's last force and energy at its last k_t
          tally.slip -= 0.5 * (held_force + new_spring).dot(tangential_velocity) * dt + (new_spring.squaredNorm() / (2.0 * k) - held_energy);
        } else {
          const Vector3 old_spring = spring + k * dt * tangential_velocity;  // before this step's increment
          tally.slip += (spring - new_spring).dot(old_spring + new_spring) / (2.0 * k);
        }
        if constexpr (Damped) {
          tally.slip -= 0.5 * (h.ledger.shear_dashpot + dashpot).dot(tangential_velocity) * dt;  // the step's mean force
          h.ledger.shear_dashpot = dashpot;
        }
        Tangential::set_spring_force(h.tangential, c, new_spring);
        return total;
      }
      if constexpr (Damped) {
        tally.shear_damping -= 0.5 * (h.ledger.shear_dashpot + dashpot).dot(tangential_velocity) * dt;
        h.ledger.shear_dashpot = dashpot;
      }
      if constexpr (Tangential::stiffness_varies) tally.stiffness_change += stiffness_change;
      return total;
    }
  }

  static Vector3 rolling_moment(const ContactInput& c, History& h, double normal, double dt, DissipationTally& tally) {
    if constexpr (!Rolling) return Vector3::Zero();
    else {
      Vector3& moment = h.rolling_moment.value;
      rotate_into_plane(moment, c.normal);
      const Vector3 rolling_spin = c.relative_spin - c.relative_spin.dot(c.normal) * c.normal;
      const double stiffness = tangential_stiffness(c) * c.effective_radius * c.effective_radius;  // k_r = k_s R^2
      double stiffness_change = 0.0;  // J: the new stiffness under the stored moment, as for Mindlin's spring
      if constexpr (rolling_stiffness_varies) {
        const double last = h.rolling_moment.stiffness;
        if (last > 0.0) stiffness_change = 0.5 * moment.squaredNorm() * (1.0 / last - 1.0 / stiffness);
        h.rolling_moment.stiffness = stiffness;
      }
      moment -= stiffness * rolling_spin * dt;
      const double limit = c.coefficients->rolling_friction * c.effective_radius * std::max(normal, 0.0);
      const double magnitude_squared = moment.squaredNorm();
      if (magnitude_squared > limit * limit) {  // slip work as for the shear spring: midpoint moment, less the stored change
        const Vector3 old_moment = moment + stiffness * rolling_spin * dt;
        const double magnitude = std::sqrt(magnitude_squared);
        const Vector3 new_moment = magnitude > 0.0 ? Vector3(limit / magnitude * moment) : Vector3::Zero();
        tally.rolling_slip += (moment - new_moment).dot(old_moment + new_moment) / (2.0 * stiffness);
        if constexpr (rolling_stiffness_varies) tally.rolling_slip += stiffness_change;  // slipping, the limit sets the moment
        moment = new_moment;
      } else if constexpr (rolling_stiffness_varies) {
        tally.stiffness_change += stiffness_change;
      }
      return moment;
    }
  }

  // The Hertz and Mindlin parts read sqrt(R* delta) from the input: computed here, once a contact.
  static constexpr bool uses_contact_radius = Normal::uses_contact_radius || Tangential::uses_contact_radius;
  static ContactInput with_contact_radius(const ContactInput& c) {
    ContactInput prepared = c;
    prepared.contact_radius = std::sqrt(c.effective_radius * c.overlap);
    return prepared;
  }

  static ContactOutput evaluate(const ContactInput& c, History& h, const DampingOptions& options, double dt,
                                DissipationTally& tally) {
    if constexpr (uses_contact_radius) return evaluate_prepared(with_contact_radius(c), h, options, dt, tally);
    else return evaluate_prepared(c, h, options, dt, tally);
  }

  static double stored_energy(const ContactInput& c, const History& h) {
    if constexpr (uses_contact_radius) return stored_energy_prepared(with_contact_radius(c), h);
    else return stored_energy_prepared(c, h);
  }

  // The normal spring's energy alone, J (what a removal that ends the contact takes with it).
  static double normal_spring_energy(const ContactInput& c) {
    if constexpr (uses_contact_radius) return Normal::elastic_energy(with_contact_radius(c));
    else return Normal::elastic_energy(c);
  }

 private:
  static ContactOutput evaluate_prepared(const ContactInput& c, History& h, const DampingOptions& options, double dt,
                                         DissipationTally& tally) {
    const double approach_speed = c.relative_velocity.dot(c.normal);
    const DashpotRoots roots = dashpot_roots(c);  // for both dashpots
    const double normal = normal_force(c, h, approach_speed, roots, options, dt, tally);
    const Vector3 tangential_velocity = c.relative_velocity - approach_speed * c.normal;
    const Vector3 tangential = tangential_force(c, h, tangential_velocity, normal, roots, options, dt, tally);
    return {tangential - normal * c.normal, rolling_moment(c, h, normal, dt, tally), normal};
  }

  static double stored_energy_prepared(const ContactInput& c, const History& h) {
    double energy = Normal::elastic_energy(c);
    if constexpr (Tangential::enabled) energy += Tangential::energy(h.tangential, c);
    if constexpr (Rolling) {
      const double stiffness = tangential_stiffness(c) * c.effective_radius * c.effective_radius;
      energy += h.rolling_moment.value.squaredNorm() / (2.0 * stiffness);
    }
    return energy;
  }
};

}  // namespace talus::dem
