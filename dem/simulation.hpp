// The run-out engine: balls, walls, one contact model and the list of
// whole-step effects, advanced by velocity Verlet (symplectic; exact for
// free fall, no damping in free flight, paper 2.1). Owns the neighbour
// search, the removal of balls that leave the domain or that an after-step
// effect asks to remove (water entry), wall removal at the release time, the
// NaN guard, the energy ledger and, when the scene asks for it, the
// sleeping of balls at rest (dem/sleeping.hpp).
#pragma once

#include "dem/contact_model.hpp"
#include "dem/effects.hpp"
#include "dem/neighbour_search.hpp"
#include "dem/sleeping.hpp"

#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::dem {

// Non-finite numbers met in the state; the message names ball, position and time.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Box {
  Vector3 low, high;  // m
  bool contains(const Vector3& p) const { return (p.array() >= low.array()).all() && (p.array() <= high.array()).all(); }
};

struct SimulationSettings {
  double time_step = 0.0;     // s; 0: safety_factor x critical step
  double safety_factor = 0.2; // fraction of the critical step
  double skin = 0.1;          // m, Verlet skin of the neighbour lists
  std::optional<Box> domain;  // balls leaving it are removed and recorded
  int threads = 0;            // 0: OpenMP's default
  std::optional<SleepSettings> sleep;  // balls at rest sleep (dem/sleeping.hpp); absent: never
  // Spatial sorting (dem/spatial_order.hpp): the balls are put in Morton order at every
  // sort_interval-th neighbour rebuild, the first included; 0: never (indices then stay as given,
  // but for removals). Ids, not indices, name a ball across steps either way.
  std::uint32_t sort_interval = 0;
  // run_steps does each step's second half-kick inside the next step's first half-step (where
  // nothing reads the velocities between them) from this many balls on. It saves a pass over the
  // columns, which pays only once they outgrow the caches: on the development machine (8 MB of
  // L3, about 140 bytes a ball) 10 % faster at 200,000 balls, the same at 50,000, 1-3 % slower at
  // 10,000, where the second pass is cheap and the balls an after-integration effect lists are
  // kicked apart (bench/RESULTS.md, issue 8, session 16). The results are the same bit for bit.
  std::size_t fused_half_kick_minimum_balls = 65536;
  // The second half-kick (and the after-integration effects that can join it) runs in the contact
  // model's team after its forces, where no effect adds forces after the contacts and the teams
  // would be the same size: a parallel region a step less (bench/RESULTS.md, issue 8, session 20).
  // In run_steps, below fused_half_kick_minimum_balls, the next step's first half-step follows it
  // in that team where nothing reads the state between the two steps (one region a step, not two:
  // bench/RESULTS.md, issue 8, session 21). false: each in a team of its own. The results are the
  // same bit for bit either way.
  bool kick_in_force_team = true;
};

struct RemovedBall {
  std::int64_t id;
  double time;                // s
  Vector3 position, velocity; // m, m/s
  double radius, mass;        // m, kg
  std::string reason;
};

struct EnergyReport {
  double time = 0;
  double kinetic_translation = 0, kinetic_rotation = 0, potential = 0, elastic = 0;  // J
  std::map<std::string, double> dissipated;  // J, cumulative, by mechanism
  double removed = 0;                        // J carried away by removed balls (kinetic + potential)
  double total() const;                      // everything above: conserved up to integration error
};

class Simulation {
 public:
  Simulation(Particles particles, std::vector<Wall> walls, const ContactSetup& contact_setup,
             std::vector<std::unique_ptr<Effect>> effects, const SimulationSettings& settings);

  // One step; with measure_energy the springs' stored energy is tallied too.
  void step(bool measure_energy = false);
  // `steps` steps, the same as as many calls of step() bit for bit, but where nothing reads the
  // velocities between two of them (no sleeping balls, no after-step effect, after-integration
  // effects only that work on a list of balls) each step's second half-kick is done inside the
  // next step's first half-step: one pass over the balls' columns instead of two (from
  // SimulationSettings::fused_half_kick_minimum_balls balls on). Below that, where nothing reads
  // the state between two steps (no sleeping balls, no after-step effect), the next step's first
  // half-step follows the second half-kick in the contact model's team (kick_in_force_team).
  void run_steps(std::uint64_t steps);

  double time() const { return time_; }
  double time_step() const { return dt_; }
  double critical_time_step() const { return critical_dt_; }
  std::uint64_t step_count() const { return steps_; }
  const Particles& particles() const { return particles_; }
  Particles& particles() { return particles_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const std::vector<RemovedBall>& removed_balls() const { return removed_; }
  const ContactModel& contact_model() const { return *contacts_; }
  std::vector<std::string> effect_names() const;
  // The effect of that name, or nullptr (e.g. the bonds, for their records).
  const Effect* find_effect(const std::string& name) const;
  const NeighbourSearch& neighbour_search() const { return search_; }
  std::vector<int> contact_counts() const { return contacts_->contact_counts(particles_, search_); }
  const ContactStepTally& last_step_tally() const { return tally_; }
  // Sums over all the steps run (for benchmarks: the mean contacts of a run_steps call).
  struct StepTotals {
    double particle_steps = 0, ball_ball_contacts = 0, ball_wall_contacts = 0, listed_pairs = 0;
    std::uint64_t fused_half_kicks = 0;  // steps whose second half-kick run_steps left to the next step's first half-step
    std::uint64_t effects_in_kick_team = 0;  // steps whose after-integration effects ran in the second half-kick's team
    std::uint64_t kicks_in_force_team = 0;   // steps whose second half-kick ran in the contact model's team
    std::uint64_t first_half_steps_in_force_team = 0;  // steps whose first half-step ran in the last step's contact team
  };
  const StepTotals& step_totals() const { return totals_; }
  // Wall contacts left out over the run because a ball touched more patches than it has slots for.
  std::uint64_t dropped_wall_contacts() const { return dropped_wall_contacts_; }
  // The sleeping-ball controller, or nullptr when the scene does not ask for sleeping.
  const SleepControl* sleep_control() const { return sleep_.get(); }

  // Energy now; elastic energy is that of the last step run with measure_energy.
  EnergyReport energy() const;
  // Removes the balls with these ids at the next step (recorded with the reason).
  void remove_balls(const std::vector<std::int64_t>& ids, const std::string& reason);
  // The effects of the run, in the order given (for callers that need one back).
  const std::vector<std::unique_ptr<Effect>>& effects() const { return effects_; }
  void remove_wall(std::size_t wall);

  // Checkpoints (dem/simulation_state.cpp): everything the next steps depend
  // on. restore_state expects a Simulation built from the same scene (same
  // walls, contact law and effects, which it checks) and replaces its state;
  // the run then continues bit for bit, for the same thread count.
  void save_state(StateArchive& archive) const;
  void restore_state(const StateArchive& archive);

 private:
  // A second half-kick as planned before its team starts (dem/integration.cpp).
  struct KickPlan {
    const std::int32_t* listed = nullptr;  // the balls kicked, ascending (nullptr: 0 .. count - 1)
    std::size_t count = 0;
    bool by_ball_block = false;  // split by the threads' ball blocks, not by equal blocks of the list
    int threads = 1;             // the team it gets on its own
    std::size_t effects = 0;     // after-integration effects run in its team (0: none, or not all can)
    bool wait_for_kicks = false; // a barrier between the kicks and the effects
  };
  // A first half-step as planned before its team starts (dem/integration.cpp).
  struct FirstHalfStepPlan {
    const std::int32_t* listed = nullptr;  // the awake balls, when balls sleep (nullptr: 0 .. count - 1)
    std::size_t count = 0;
    bool check_moved = false;  // the neighbour lists have reference positions to measure displacements from
    bool bounds = false;       // the box around the positions is found (the domain test)
    bool pending = false;      // the last step's second half-kick is done in the same pass
    const std::int32_t* kicked = nullptr;  // except for these balls (ascending), already kicked
    std::size_t kicked_count = 0;
    int threads = 1;
  };
  // What a thread's share of the first half-step found: the box around its positions, the largest
  // squared displacement since the last rebuild (m^2), and whether its new state is finite.
  struct HalfStepOutcome {
    double low[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, high[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    double largest_displacement_squared = 0.0;
    bool finite = true;
    void combine(const HalfStepOutcome& other);
  };
  // The second half-kick of the active balls run in the force computation's team (ForceTeamTail)
  // and, where run_steps' next step follows and nothing reads the state between the two steps,
  // the next step's first half-step after it, each thread on its own ball block (the balls it has
  // just kicked); made on the stack for each step, so a moved Simulation holds no pointer to itself.
  class KickInForceTeam final : public ForceTeamTail {
   public:
    KickInForceTeam(Simulation& simulation, bool next_first_half_step) : simulation_(simulation), next_first_half_step_(next_first_half_step) {}
    bool begin(int threads) override;
    void run(std::size_t thread, std::size_t team) override;
    bool finish();  // after the team: whether the after-integration effects ran in it (or there are none)

   private:
    Simulation& simulation_;
    bool next_first_half_step_;  // wanted; begin() says whether it runs
    KickPlan plan_;
  };

  // Returns whether the tail ran in the contact model's team.
  bool compute_forces(double dt, bool measure_energy, ForceTeamTail* tail = nullptr);
  void advance(bool measure_energy, bool next_step_follows);  // one step; the second argument: run_steps' next step comes at once
  bool first_half_step();  // true when some ball moved more than half the skin since the last rebuild
  FirstHalfStepPlan plan_first_half_step();
  HalfStepOutcome first_half_step_share(const FirstHalfStepPlan& plan, std::size_t thread, std::size_t team);
  bool finish_first_half_step(const FirstHalfStepPlan& plan, const HalfStepOutcome& outcome);  // first_half_step's result
  bool first_half_step_can_join_kick() const;  // nothing reads the state between this step and the next
  bool finish_first_half_step_done_in_team();
  bool second_half_step();  // true when the after-integration effects ran in its team (or there are none)
  bool defer_second_half_kick();  // true when the step's second half-kick is left to the next first half-step
  // Of those balls alone, with the after-integration effects in the same team where they can
  // (returns whether they ran, dem/integration.cpp).
  bool second_half_kick(const std::int32_t* listed, std::size_t count, bool by_ball_block);
  KickPlan plan_second_half_kick(const std::int32_t* listed, std::size_t count, bool by_ball_block);
  bool second_half_kick_share(const KickPlan& plan, std::size_t thread, std::size_t team);
  bool finish_second_half_kick(const KickPlan& plan, bool finite);
  bool second_half_kick_can_wait() const;  // defer_second_half_kick's conditions, but for its effects' lists
  std::size_t begin_effects_in_kick_team(int threads);
  void run_after_integration_effects();  // each on the active balls, after the kicks, in its own team
  void rebuild();
  void repartition_pairs();  // after sleep or wake events (sleeping only)
  std::span<const BallLinks> ball_links();  // the effects' links (bonds), gathered for the sleep control
  // Reorders the balls (kept: old indices in their new order, fewer when balls are removed) and
  // every per-ball column of the contacts, the search, the sleep control and the effects with them.
  void permute_balls(const std::vector<std::int32_t>& kept);
  // The balls the per-ball effect hooks work on: the awake ones when balls sleep, else all.
  ActiveBalls active_balls() const;
  void remove_walls_due();
  void run_after_step_effects();
  void note_whether_balls_near_domain_faces();
  [[noreturn]] void report_non_finite() const;

  Particles particles_;
  std::vector<Wall> walls_;
  std::unique_ptr<ContactModel> contacts_;
  std::vector<std::unique_ptr<Effect>> effects_;
  std::vector<Effect*> body_force_effects_, force_modifier_effects_, after_integration_effects_, after_step_effects_,
      pair_force_effects_;
  std::vector<ActiveBalls> effect_visits_;  // the after-integration effects' balls, when run in the kick's team
  std::vector<double> effect_sums_;         // and what each thread's range returned, effect by effect
  std::vector<std::uint8_t> kick_finite_;   // per thread of a kick in the force team: 1 when what it kicked is finite
  // The next step's first half-step, when done in this step's contact team: its plan and each
  // thread's outcome, which the next step finishes where it would have run the half-step.
  std::optional<FirstHalfStepPlan> first_half_step_done_;
  std::vector<HalfStepOutcome> first_half_step_outcomes_;
  SimulationSettings settings_;
  NeighbourSearch search_;
  std::unique_ptr<SleepControl> sleep_;  // only when settings_.sleep is given
  std::vector<BallLinks> links_;         // ball_links()' list, kept
  // rebuild()'s work columns, kept between rebuilds (dem/work_columns.hpp): the balls kept, the
  // spatial order and its keys, and the spare columns the balls are permuted through.
  std::vector<std::int32_t> kept_balls_, sorted_balls_;
  std::vector<std::pair<std::uint64_t, std::int32_t>> sort_keys_;
  Particles::ColumnSpares column_spares_;
  double critical_dt_ = 0, dt_ = 0, time_ = 0;
  std::uint64_t steps_ = 0;
  bool rebuild_requested_ = false;
  Vector3 uniform_acceleration_ = Vector3::Zero();  // m/s^2, the sum of the effects' uniform accelerations (gravity)
  bool accelerated_ = false;                         // that sum is not zero: forces start from m a
  bool forces_cleared_ = false;  // first_half_step reset force (to m a) and torque once it had used them
  // A ball may be outside the domain without having moved half the skin since the last rebuild
  // (one lay within half the skin of the domain's faces then): the half-step must bound the positions.
  bool domain_near_ = true;
  std::map<std::int64_t, std::string> pending_removals_;  // id -> reason
  std::vector<RemovedBall> removed_;
  double removed_energy_ = 0;
  ContactStepTally tally_;
  StepTotals totals_;
  // The last step's second half-kick is still to be done, by the next first half-step, for every
  // ball except kicked_'s (an after-integration effect's list, kicked at once; nullptr: none).
  bool kick_pending_ = false;
  const std::vector<std::int32_t>* kicked_ = nullptr;
  DissipationTally contact_dissipation_;
  double last_elastic_ = 0;
  std::uint64_t dropped_wall_contacts_ = 0;
};

}  // namespace talus::dem
