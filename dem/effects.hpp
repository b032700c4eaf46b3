// Whole-step effects (gravity, local damping, rolling resistance by sag; later
// bonds and water entry), chosen by the scene by name from a registry and
// built once into the step. An effect declares the hooks it needs; the step
// visits only the effects registered for each hook, so an effect that is off
// is never constructed and costs nothing.
#pragma once

#include "dem/contact_model.hpp"
#include "dem/particles.hpp"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace talus::dem {

enum EffectHook : unsigned {
  hook_body_force = 1u,        // adds forces after the contacts (gravity)
  hook_force_modifier = 2u,    // changes the summed forces before the second half-kick (local damping)
  hook_after_integration = 4u, // changes velocities after the step's integration (rolling resistance by sag)
  hook_pair_force = 8u,        // forces between given pairs of balls, next to the contacts (bonds)
};

class Effect {
 public:
  virtual ~Effect() = default;
  virtual std::string name() const = 0;
  virtual unsigned hooks() const = 0;
  virtual void add_body_forces(Particles&) {}
  virtual void modify_forces(Particles&, double /*dt*/) {}
  virtual void after_integration(Particles&, const ContactModel&, double /*dt*/) {}
  // hook_pair_force: before the contacts of a force computation at `time` (s), e.g. to create bonds,
  // then after them, adding the pairs' forces (dt = 0: the forces at the start, no increment).
  virtual void prepare_pairs(const Particles&, double /*time*/) {}
  virtual void add_pair_forces(Particles&, double /*time*/, double /*dt*/) {}
  // Pairs whose contact the contact model must skip (an intact contact bond carries them), or nullptr.
  virtual const PairExclusion* pair_exclusion() const { return nullptr; }
  // The stable step with this effect's springs, given the contacts' step (s).
  virtual double limit_time_step(double contact_step, const Particles&) const { return contact_step; }
  virtual double elastic_energy(const Particles&) const { return 0.0; }  // J stored in the effect's springs
  // The energy ledger's name for dissipated_energy().
  virtual std::string dissipation_name() const { return name(); }
  // Throws std::invalid_argument when the balls violate the effect's constraints.
  virtual void check(const Particles&) const {}
  virtual double dissipated_energy() const { return 0.0; }       // J, cumulative
  virtual double potential_energy(const Particles&) const { return 0.0; }  // J
  // Before particles.permute(kept): effect-owned per-ball columns follow the balls.
  virtual void on_permute(const std::vector<std::int32_t>& /*kept_old_indices*/) {}
};

// Parameters of one effect as the scene gives them.
struct EffectParameters {
  std::map<std::string, double> numbers;
  std::map<std::string, Vector3> vectors;
  double number(const std::string& key) const;
  Vector3 vector(const std::string& key) const;
};

struct EffectEntry {
  std::string name;
  std::string description;
  std::function<std::unique_ptr<Effect>(const EffectParameters&)> make;
};

const std::vector<EffectEntry>& effect_registry();
std::vector<std::string> effect_names();
// Throws std::invalid_argument listing the valid names.
std::unique_ptr<Effect> make_effect(const std::string& name, const EffectParameters& parameters);
// How many effects of that name were constructed in this process (proves "off means never built").
long effect_construction_count(const std::string& name);
// Counts one construction of an effect built outside effect_registry() (the bond laws, dem/bonds.hpp).
void count_effect_construction(const std::string& name);

}  // namespace talus::dem
