// Whole-step effects (gravity, local damping, rolling resistance by sag; later
// bonds and water entry), chosen by the scene by name from a registry and
// built once into the step. An effect declares the hooks it needs; the step
// visits only the effects registered for each hook, so an effect that is off
// is never constructed and costs nothing. Stages outside dem (coupling/)
// register their own entries with register_effect, so the registry lists
// every effect a scene may name while dem/ knows none of them.
#pragma once

#include "dem/contact_model.hpp"
#include "dem/particles.hpp"
#include "dem/state_archive.hpp"

#include <any>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::dem {

enum EffectHook : unsigned {
  hook_body_force = 1u,        // adds forces after the contacts (buoyancy and drag; gravity declares a uniform acceleration instead)
  hook_force_modifier = 2u,    // changes the summed forces before the second half-kick (local damping)
  hook_after_integration = 4u, // changes velocities after the step's integration (rolling resistance by sag)
  hook_after_step = 8u,        // sees the finished step and may ask for balls to be removed (water entry)
  hook_pair_force = 16u,       // forces between given pairs of balls, next to the contacts (bonds)
};

// The balls a per-ball hook works on: all of them or, when balls sleep, the
// awake ones. A sleeper is not integrated, and waking clears its force and
// torque, so what a hook would add to a sleeper is never used; skipping
// them is what lets deposited mass cost nothing (dem/sleeping.hpp).
struct ActiveBalls {
  const std::int32_t* listed = nullptr;  // ball indices; nullptr: the balls 0 .. count - 1
  std::size_t count = 0;
  std::size_t operator[](std::size_t k) const { return listed ? static_cast<std::size_t>(listed[k]) : k; }
};

class Effect {
 public:
  virtual ~Effect() = default;
  virtual std::string name() const = 0;
  virtual unsigned hooks() const = 0;
  virtual void add_body_forces(Particles&, const ActiveBalls&) {}
  // A body force m a with one acceleration a (m/s^2) for every ball, as gravity's: the engine then
  // starts each force computation from m a instead of zero, in the pass that clears the forces,
  // and does not call add_body_forces (a pass over the balls less). Such an effect must not also
  // declare hook_body_force: the Simulation refuses it.
  virtual std::optional<Vector3> uniform_acceleration() const { return std::nullopt; }
  virtual void modify_forces(Particles&, const ActiveBalls&, double /*dt*/) {}
  virtual void after_integration(Particles&, const ContactModel&, const ActiveBalls&, double /*dt*/) {}
  // The balls after_integration reads and changes, ascending, when it works on a list of them and
  // on nothing else of the others (rolling resistance: the balls that can reach a wall); nullptr:
  // any ball. With a list, run_steps can leave the other balls' second half-kick to the next step.
  // The list stays valid until the next force computation.
  virtual const std::vector<std::int32_t>* after_integration_balls(const ContactModel&) const { return nullptr; }
  // after_integration as a loop over balls that the engine can run inside the team of its second
  // half-kick, each thread on its own ball block right after its kicks: a parallel region a step
  // less (on the development machine's two cores a region costs about 3.7 us, a barrier 1.7 us,
  // a step of 2,000 balls about 80 us: bench/RESULTS.md, issue 8, session 19). An effect that can
  // returns the balls it will visit from begin_after_integration (on one thread, before the team
  // starts, which may be the contact model's team: then after the contact model laid out its
  // wall-contact table and before any force, ForceTeamTail; it may prepare its own columns but
  // changes no ball and reads no force), the same balls in the same order
  // as after_integration would visit; the engine then calls after_integration_range on each thread
  // with the entries [begin, end) of that list in the thread's ball block (listed_ball_block, or
  // ball_block for the balls 0 .. count - 1), and end_after_integration with the sum, in thread
  // order, of what the calls returned. after_integration_range may read and change only the
  // visited balls of its range. std::nullopt: after_integration is called as before.
  virtual std::optional<ActiveBalls> begin_after_integration(Particles&, const ContactModel&, const ActiveBalls&) { return std::nullopt; }
  virtual double after_integration_range(Particles&, const ContactModel&, const ActiveBalls& /*visited*/, std::size_t /*begin*/,
                                         std::size_t /*end*/, double /*dt*/) {
    return 0.0;
  }
  virtual void end_after_integration(double /*summed*/) {}
  // At the end of the step (time in s): ids appended to `removals` are removed
  // at once, recorded as RemovedBall with removal_reason().
  virtual void after_step(const Particles&, double /*time*/, std::vector<std::int64_t>& /*removals*/) {}
  virtual std::string removal_reason() const { return name(); }
  // hook_pair_force: before the contacts of a force computation at `time` (s), e.g. to create bonds,
  // then after them, adding the pairs' forces (dt = 0: the forces at the start, no increment).
  virtual void prepare_pairs(const Particles&, double /*time*/) {}
  virtual void add_pair_forces(Particles&, double /*time*/, double /*dt*/) {}
  // Pairs whose contact the contact model must skip (an intact contact bond carries them), or nullptr.
  virtual const PairExclusion* pair_exclusion() const { return nullptr; }
  // Pairs of balls this effect holds together (bonds), which sleep and wake together.
  virtual BallLinks ball_links() const { return {}; }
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
  // Checkpoints: an effect with state (tallies, per-ball columns) stores all
  // of it under entries starting with `prefix`, and reads it back.
  virtual void save_state(StateArchive&, const std::string& /*prefix*/) const {}
  virtual void restore_state(const StateArchive&, const std::string& /*prefix*/) {}
};

// Parameters of one effect as the scene gives them. `objects` carries data
// that is not a number or vector (a water body, a recorder shared with the
// caller), for effects registered outside dem; object<T> throws when the key
// is missing or holds another type.
struct EffectParameters {
  std::map<std::string, double> numbers;
  std::map<std::string, Vector3> vectors;
  std::map<std::string, std::any> objects;
  double number(const std::string& key) const;
  Vector3 vector(const std::string& key) const;
  template <class T>
  const T& object(const std::string& key) const {
    const auto it = objects.find(key);
    const T* value = it == objects.end() ? nullptr : std::any_cast<T>(&it->second);
    if (!value) throw std::invalid_argument("effect parameter '" + key + "' is missing or of the wrong type");
    return *value;
  }
};

struct EffectEntry {
  std::string name;
  std::string description;
  std::function<std::unique_ptr<Effect>(const EffectParameters&)> make;
};

// The engine's own effects, then those registered from outside, in order.
const std::vector<EffectEntry>& effect_registry();
// Adds an entry (its constructions are counted like the engine's own); throws
// std::invalid_argument when the name is taken. Call before running scenes:
// registration is not meant to race with make_effect.
void register_effect(EffectEntry entry);
std::vector<std::string> effect_names();
// Throws std::invalid_argument listing the valid names.
std::unique_ptr<Effect> make_effect(const std::string& name, const EffectParameters& parameters);
// How many effects of that name were constructed in this process (proves "off means never built").
long effect_construction_count(const std::string& name);
// Counts one construction of an effect built outside effect_registry() (the bond laws, dem/bonds.hpp).
void count_effect_construction(const std::string& name);

}  // namespace talus::dem
