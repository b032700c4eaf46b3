// The contact model of a run: one object, built once from the scene's
// contact setup by name through the registry, that owns the contact histories
// (shear springs, rolling springs) of ball-ball and ball-wall contacts and
// computes all contact forces of a step. The law is a compile-time
// composition (contact_law.hpp); the virtual call happens once per step.
#pragma once

#include "dem/contact_law.hpp"
#include "dem/contact_setup.hpp"
#include "dem/neighbour_search.hpp"
#include "dem/particles.hpp"
#include "dem/state_archive.hpp"
#include "dem/walls.hpp"

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace talus::dem {

// A ball's contacts with walls, visible to whole-step effects such as rolling
// resistance by sag. At most `capacity` per ball: beyond it the deepest are
// kept and the shallow rest left out (counted); a deep one left out is an error.
struct WallContactRecord {
  Vector3 normal = Vector3::UnitZ();  // unit, from the wall towards the ball centre
  double normal_force = 0;            // N
  std::int32_t wall = -1;
  Vector3 point = Vector3::Zero();    // closest point on the wall, m (tells a ball gone into a mesh sheet from another face)
};

struct WallContactTable {
  static constexpr int capacity = 12;  // a ball in a concave fan of a coarse TIN touches every face of it (7 seen in the demo at 10 m tolerance)
  // Ball i's slots are records[first_slot[i], first_slot[i + 1]), its contacts now the first
  // count[i] of them. Laid out anew from the search's wall candidates at every neighbour rebuild:
  // a ball gets one slot per wall candidate (a candidate triangle or plane gives at most one
  // contact), at most `capacity`, and at least its current contacts, so a ball far from every wall
  // holds none and the slots of the balls near one lie together (a fixed `capacity` slots a ball
  // made this table most of a large run's memory, 1 kB a ball).
  std::vector<std::uint8_t> count;         // per ball
  std::vector<std::int32_t> first_slot;    // per ball, and one past the last ball's slots: n + 1 entries
  std::vector<WallContactRecord> records;  // slots
  // The balls that can touch a wall before the next neighbour rebuild, ascending: those with wall
  // candidates or wall contacts at the last rebuild (a ball gains wall contacts only from its
  // candidates, and walls do not move), which are the balls with slots. The loops over wall contacts
  // visit these, not every ball.
  std::vector<std::int32_t> reachable;
  bool reachable_listed = false;  // `reachable` and the slots are current (false after a permutation or a restore, until the next compute)

  std::span<const WallContactRecord> contacts_of(std::size_t ball) const {
    return {records.data() + first_slot[ball], count[ball]};
  }
  std::size_t slots_of(std::size_t ball) const { return static_cast<std::size_t>(first_slot[ball + 1] - first_slot[ball]); }
};

// Ball pairs whose whole interaction something else carries (intact contact
// bonds, dem/bonds.hpp): the contact model skips them while they are marked.
// A scene without such an effect never sets one, and the contact loop then
// has no check at all (a separate instantiation of the loop).
class PairExclusion {
 public:
  virtual ~PairExclusion() = default;
  // The entry of the pair of balls with these ids (either order), or -1.
  virtual std::int32_t entry_of(std::int64_t id_a, std::int64_t id_b) const = 0;
  // Per entry: nonzero while the pair's contact is to be skipped.
  virtual const std::uint8_t* excluded() const = 0;
  // Changes whenever entries are added, dropped or renumbered.
  virtual std::uint64_t version() const = 0;
};

struct ContactStepTally {
  DissipationTally dissipation;  // J, this step
  double elastic_energy = 0;     // J, stored in all springs now (only when asked)
  std::size_t ball_ball_contacts = 0, ball_wall_contacts = 0;
  std::size_t dropped_wall_contacts = 0;  // shallow wall contacts beyond a ball's capacity, left out
};

// Work that runs in the force computation's own team once every force is complete, where that team
// is the size the work would get on its own (the engine's second half-kick and the effects that
// run in it): one team a step instead of two (a parallel region costs about twice a barrier).
class ForceTeamTail {
 public:
  virtual ~ForceTeamTail() = default;
  // On one thread, before the tail's team starts and after what the force computation lays out
  // first (the wall-contact table's slots and reachable balls): whether the tail runs in a team of
  // `threads`; if so, it is made ready for it. It must read no force: where the ball-ball loop runs
  // in a team of its own, its forces are already summed when this is called; elsewhere none is.
  virtual bool begin(int threads) = 0;
  // On each thread of the team, after a barrier that follows the last force.
  virtual void run(std::size_t thread, std::size_t team) = 0;
};

class ContactModel {
 public:
  virtual ~ContactModel() = default;
  virtual std::string name() const = 0;
  // Lists remapped after the neighbour search rebuilt them (histories follow ball ids).
  virtual void on_rebuild(const Particles& particles, const NeighbourSearch& search) = 0;
  // Before particles.permute(kept) and search.on_permute(kept): per-ball data follows the balls, and
  // the contacts of the balls left out end (their springs' energy is released at the next compute).
  virtual void on_permute(const std::vector<std::int32_t>& kept_old_indices, const Particles& particles, const NeighbourSearch& search) = 0;
  // Adds contact forces and torques to particles.force / torque. With
  // `asleep` (per ball, dem/sleeping.hpp) the pairs of two sleepers (after
  // search.active_pair_count()) and the wall contacts of sleepers are
  // skipped, except when measuring energy (the frozen springs' energy is
  // then tallied; evaluating them changes nothing, their balls do not move).
  // awake_count: balls awake, with `asleep` (sets the thread count). With a tail, runs it in its
  // own team where it can (ForceTeamTail) and returns whether it did.
  virtual bool compute(Particles& particles, const NeighbourSearch& search, const std::vector<Wall>& walls, double dt,
                       bool measure_energy, ContactStepTally& tally, const std::uint8_t* asleep = nullptr,
                       std::size_t awake_count = 0, ForceTeamTail* tail = nullptr) = 0;
  // Per pair of the neighbour list: 1 while the two balls touch.
  virtual const std::vector<std::uint8_t>& pair_touching() const = 0;
  virtual const WallContactTable& wall_contacts() const = 0;
  virtual void forget_wall(std::int32_t wall, const Particles& particles) = 0;  // the wall's contacts end
  // Number of current contacts of each ball (ball-ball and ball-wall).
  virtual std::vector<int> contact_counts(const Particles& particles, const NeighbourSearch& search) const = 0;
  // Pairs to skip (nullptr: none); the object outlives the model's use of it.
  virtual void set_pair_exclusion(const PairExclusion* exclusion) = 0;
  virtual bool excludes_pairs() const = 0;
  // PFC's estimate: min over balls and contact families of sqrt(m/k), rotation included (Hertz: Rayleigh step).
  virtual double critical_time_step(const Particles& particles) const = 0;
  // Checkpoints: every history and wall-contact record, under entries starting with "contacts/".
  virtual void save_state(StateArchive& archive) const = 0;
  virtual void restore_state(const StateArchive& archive) = 0;
};

struct ContactModelEntry {
  std::string normal_law;
  std::string tangential_law;
  bool viscous_damping;
  bool rolling_spring;
  std::function<std::unique_ptr<ContactModel>(const ContactSetup&)> make;
};

// Every composed law that can be chosen; tests loop over it.
const std::vector<ContactModelEntry>& contact_model_registry();
// Throws std::invalid_argument listing the valid normal/tangential names.
std::unique_ptr<ContactModel> make_contact_model(const ContactSetup& setup);
std::vector<std::string> normal_law_names();
std::vector<std::string> tangential_law_names(const std::string& normal_law);

}  // namespace talus::dem
