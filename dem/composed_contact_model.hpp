// The contact model for one composed law: histories of ball-ball contacts
// parallel to the neighbour pair list (remapped by ball ids at each rebuild),
// up to twelve wall contacts per ball matched from step to step by their
// normal, and the two force loops. Included only by contact_registry.cpp,
// where each registered law is instantiated.
#pragma once

#include "dem/contact_evaluation.hpp"
#include "dem/contact_model.hpp"
#include "dem/parallel.hpp"
#include "dem/wall_contact_geometry.hpp"
#include "dem/work_columns.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace talus::dem {

struct ResolvedCoefficients {
  std::size_t material_count = 1;
  std::vector<PairCoefficients> ball_ball;  // material_count^2
  std::vector<PairCoefficients> ball_wall;  // material_count
  const PairCoefficients& pair(std::int32_t a, std::int32_t b) const {
    return ball_ball[static_cast<std::size_t>(a) * material_count + static_cast<std::size_t>(b)];
  }
};
ResolvedCoefficients resolve_coefficients(const ContactSetup& setup);
double critical_time_step_for(const ContactSetup& setup, const ResolvedCoefficients& coefficients, const Particles& particles);

struct PairKey {
  std::int64_t low, high;
  auto operator<=>(const PairKey&) const = default;
};

// What a thread's share of the ball-ball contacts adds up, and of the ball-wall contacts; summed
// over a team by OpenMP reductions, member by member.
struct PairLoopSums {
  DissipationTally dissipation;
  double elastic = 0.0;  // J
  std::size_t contacts = 0;
  PairLoopSums& operator+=(const PairLoopSums& other) {
    dissipation += other.dissipation;
    elastic += other.elastic;
    contacts += other.contacts;
    return *this;
  }
};
#pragma omp declare reduction(+ : PairLoopSums : omp_out += omp_in)
struct WallLoopSums {
  DissipationTally dissipation;
  double elastic = 0.0;  // J
  std::size_t contacts = 0, overflow = 0, dropped = 0;
  WallLoopSums& operator+=(const WallLoopSums& other) {
    dissipation += other.dissipation;
    elastic += other.elastic;
    contacts += other.contacts;
    overflow += other.overflow;
    dropped += other.dropped;
    return *this;
  }
};
#pragma omp declare reduction(+ : WallLoopSums : omp_out += omp_in)

template <class Law>
class ComposedContactModel final : public ContactModel {
  using History = typename Law::History;

 public:
  explicit ComposedContactModel(const ContactSetup& setup)
      : setup_(setup), coefficients_(resolve_coefficients(setup)), options_{setup.dashpot_mode, setup.shear_damping_during_slip} {}

  std::string name() const override {
    return std::string(Law::NormalPart::name) + "+" + Law::TangentialPart::name + (Law::damped ? "+viscous_damping" : "") +
           (Law::rolling ? "+rolling_spring" : "");
  }

  // The touching pairs of the old list, grouped by the lower ball id (ids
  // are small non-negative integers: Particles numbers balls from 0), so
  // that each new pair finds its history among the few contacts of its
  // lower ball: linear in the pair count (a sort and binary searches were
  // a tenth of a run-out's time, at a rebuild every few steps).
  void group_touching_by_lower_id() {
    std::int64_t largest = -1;
    for (std::size_t k = 0; k < touching_.size(); ++k)
      if (touching_[k]) largest = std::max(largest, keys_[k].low);
    fill_column(remap_offsets_, static_cast<std::size_t>(largest + 2), 0);
    for (std::size_t k = 0; k < touching_.size(); ++k)
      if (touching_[k]) ++remap_offsets_[static_cast<std::size_t>(keys_[k].low) + 1];
    for (std::size_t c = 1; c < remap_offsets_.size(); ++c) remap_offsets_[c] += remap_offsets_[c - 1];
    resize_column(remap_entries_, remap_offsets_.empty() ? 0 : static_cast<std::size_t>(remap_offsets_.back()));
    copy_into_column(remap_cursor_, remap_offsets_.begin(), remap_offsets_.end());
    for (std::size_t k = 0; k < touching_.size(); ++k)
      if (touching_[k]) remap_entries_[static_cast<std::size_t>(remap_cursor_[static_cast<std::size_t>(keys_[k].low)]++)] = {keys_[k].high, k};
  }
  // The old list's index of the touching pair with this key, or -1.
  std::int64_t old_touching_pair(const PairKey& key) const {
    if (key.low < 0 || static_cast<std::size_t>(key.low) + 1 >= remap_offsets_.size()) return -1;
    for (std::int32_t e = remap_offsets_[static_cast<std::size_t>(key.low)]; e < remap_offsets_[static_cast<std::size_t>(key.low) + 1]; ++e)
      if (remap_entries_[static_cast<std::size_t>(e)].first == key.high) return static_cast<std::int64_t>(remap_entries_[static_cast<std::size_t>(e)].second);
    return -1;
  }

  void on_rebuild(const Particles& particles, const NeighbourSearch& search) override {
    group_touching_by_lower_id();
    const std::size_t n = search.pair_count();
    // Filled into the spare columns of the last rebuild, then swapped: no allocation once grown.
    std::vector<History>& history = spare_history_;
    std::vector<std::uint8_t>& touching = spare_touching_;
    std::vector<std::uint8_t>& lower_first = spare_lower_first_;
    std::vector<PairKey>& keys = spare_keys_;
    resize_column(history, n);
    resize_column(touching, n);
    resize_column(lower_first, n);
    resize_column(keys, n);
    // Each new pair looks up its own history: independent, so in parallel. Every column written
    // here once (they were cleared first, on one thread, and the found pairs written twice).
#pragma omp parallel for schedule(static) num_threads(thread_count_for(n))
    for (std::size_t k = 0; k < n; ++k) {
      const std::int64_t a = particles.id[static_cast<std::size_t>(search.pair_first()[k])];
      const std::int64_t b = particles.id[static_cast<std::size_t>(search.pair_second()[k])];
      keys[k] = {std::min(a, b), std::max(a, b)};
      lower_first[k] = a < b;
      const std::int64_t found = old_touching_pair(keys[k]);
      touching[k] = found >= 0;
      if (found < 0) {
        history[k] = History{};
        continue;
      }
      history[k] = history_[static_cast<std::size_t>(found)];
      if (lower_first_[static_cast<std::size_t>(found)] != lower_first[k]) history[k].flip();
    }
    // Every touching pair of the old list is in the new one (its balls are within reach), except
    // those of removed balls, whose springs on_permute released.
    history_.swap(history);
    touching_.swap(touching);
    lower_first_.swap(lower_first);
    keys_.swap(keys);
    ensure_wall_storage(particles.size());
    lay_out_wall_slots(particles.size(), search);
    if (exclusion_) map_exclusions();
    pairs_numbered_as_balls_ = true;
  }

  void set_pair_exclusion(const PairExclusion* exclusion) override {
    exclusion_ = exclusion;
    exclusion_version_ = exclusion ? exclusion->version() - 1 : 0;  // mapped at the next compute
    entry_of_pair_.clear();
  }
  bool excludes_pairs() const override { return exclusion_ != nullptr; }

  // The wall contacts follow their balls, each ball keeping slots for its contacts only, until
  // the rebuild that follows every permutation lays the slots out from the new candidates.
  void on_permute(const std::vector<std::int32_t>& kept, const Particles& particles, const NeighbourSearch& search) override {
    std::vector<std::uint8_t>& kept_flags = kept_flags_;
    fill_column(kept_flags, particles.size(), std::uint8_t{0});
    for (const std::int32_t old : kept) kept_flags[static_cast<std::size_t>(old)] = 1;
    // The pair list numbers the balls as they are only until the first permutation after a rebuild
    // (a rebuild removes balls, then may sort them: the sort keeps every ball).
    if (pairs_numbered_as_balls_) release_pairs_of_removed_balls(kept_flags, particles, search);
    pairs_numbered_as_balls_ = false;
    // The new table in columns of its own, then swapped: no allocation once grown. Not in
    // lay_out_wall_slots' spares: the table would then return to its own buffers after a sort,
    // which cost 10 % on two threads (bench/RESULTS.md, issue 8, session 13).
    std::vector<std::uint8_t>& count = permuted_wall_count_;
    std::vector<std::int32_t>& first_slot = permuted_wall_first_slot_;
    std::vector<WallContactRecord>& records = permuted_wall_records_;
    std::vector<History>& history = permuted_wall_history_;
    fill_column(count, kept.size(), std::uint8_t{0});
    resize_column(first_slot, kept.size() + 1);
    records.clear();
    history.clear();
    reserve_with_headroom(records, walls_.records.size());
    reserve_with_headroom(history, walls_.records.size());
    for (std::size_t i = 0; i < kept.size(); ++i) {
      const auto old = static_cast<std::size_t>(kept[i]);
      first_slot[i] = static_cast<std::int32_t>(records.size());
      if (old >= walls_.count.size()) continue;
      const std::size_t contacts = walls_.count[old];
      const auto from = static_cast<std::ptrdiff_t>(walls_.first_slot[old]);
      count[i] = static_cast<std::uint8_t>(contacts);
      records.insert(records.end(), walls_.records.begin() + from, walls_.records.begin() + from + static_cast<std::ptrdiff_t>(contacts));
      history.insert(history.end(), wall_history_.begin() + from, wall_history_.begin() + from + static_cast<std::ptrdiff_t>(contacts));
    }
    first_slot[kept.size()] = static_cast<std::int32_t>(records.size());
    for (std::size_t old = 0; old < kept_flags.size() && old < walls_.count.size(); ++old)  // the wall contacts of removed balls end
      if (!kept_flags[old])
        for (std::size_t s = 0; s < walls_.count[old]; ++s)
          pending_release_ += removed_wall_contact_energy(static_cast<std::size_t>(walls_.first_slot[old]) + s, old, particles);
    walls_.count.swap(count);
    walls_.first_slot.swap(first_slot);
    walls_.records.swap(records);
    wall_history_.swap(history);
    walls_.reachable.clear();  // listed again by the rebuild that follows
    walls_.reachable_listed = false;
  }

  bool compute(Particles& particles, const NeighbourSearch& search, const std::vector<Wall>& walls, double dt,
               bool measure_energy, ContactStepTally& tally, const std::uint8_t* asleep, std::size_t awake_count,
               ForceTeamTail* tail) override {
    ensure_wall_storage(particles.size());
    if (!walls_.reachable_listed) lay_out_wall_slots(particles.size(), search);  // after a restore
    if (exclusion_ && (exclusion_->version() != exclusion_version_ || entry_of_pair_.size() != keys_.size())) map_exclusions();
    tally.dissipation.spring_release += pending_release_;  // from the rebuild, removals or a wall's removal before this step's forces
    pending_release_ = 0.0;
    const bool skip_sleepers = asleep != nullptr && !measure_energy;
    const std::uint8_t* skipped = skip_sleepers ? asleep : nullptr;
    const std::size_t active_balls = skip_sleepers ? awake_count : particles.size();
    const std::size_t pair_count = pairs_to_evaluate(search, measure_energy);
    if (const int threads = thread_count_for(pair_count); threads > 1 && threads == ball_wall_thread_count(particles, search, active_balls)) {
      const bool with_tail = tail != nullptr && tail->begin(threads);
      compute_in_one_team(particles, search, walls, dt, measure_energy, tally, skipped, pair_count, threads, with_tail ? tail : nullptr);
      return with_tail;
    }
    compute_ball_ball(particles, search, dt, measure_energy, tally);
    return compute_ball_wall(particles, search, walls, dt, measure_energy, tally, skipped, active_balls, tail);
  }
  const std::vector<std::uint8_t>& pair_touching() const override { return touching_; }

  const WallContactTable& wall_contacts() const override { return walls_; }

  void forget_wall(std::int32_t wall, const Particles& particles) override {
    for (std::size_t i = 0; i < walls_.count.size(); ++i) {
      const auto first = static_cast<std::size_t>(walls_.first_slot[i]);
      std::size_t kept = 0;
      for (std::size_t s = first; s < first + walls_.count[i]; ++s) {
        if (walls_.records[s].wall == wall) {
          pending_release_ += removed_wall_contact_energy(s, i, particles);
          continue;
        }
        walls_.records[first + kept] = walls_.records[s];
        wall_history_[first + kept] = wall_history_[s];
        ++kept;
      }
      walls_.count[i] = static_cast<std::uint8_t>(kept);
    }
  }

  std::vector<int> contact_counts(const Particles& particles, const NeighbourSearch& search) const override {
    std::vector<int> counts(particles.size(), 0);
    for (std::size_t k = 0; k < touching_.size() && k < search.pair_count(); ++k)
      if (touching_[k]) {
        ++counts[static_cast<std::size_t>(search.pair_first()[k])];
        ++counts[static_cast<std::size_t>(search.pair_second()[k])];
      }
    for (std::size_t i = 0; i < counts.size() && i < walls_.count.size(); ++i) counts[i] += walls_.count[i];
    return counts;
  }

  double critical_time_step(const Particles& particles) const override {
    return critical_time_step_for(setup_, coefficients_, particles);
  }
  void save_state(StateArchive& archive) const override {
    archive.put("contacts/pair_history", history_);
    archive.put("contacts/pair_touching", touching_);
    archive.put("contacts/pair_lower_first", lower_first_);
    archive.put("contacts/pair_keys", keys_);
    archive.put("contacts/wall_count", walls_.count);
    archive.put("contacts/wall_first_slot", walls_.first_slot);
    archive.put("contacts/wall_records", walls_.records);
    archive.put("contacts/wall_history", wall_history_);
    archive.put_value("contacts/pending_release", pending_release_);  // balls removed after the last step's forces
  }
  void restore_state(const StateArchive& archive) override {
    history_ = archive.get<History>("contacts/pair_history");
    touching_ = archive.get<std::uint8_t>("contacts/pair_touching");
    lower_first_ = archive.get<std::uint8_t>("contacts/pair_lower_first");
    keys_ = archive.get<PairKey>("contacts/pair_keys");
    walls_.count = archive.get<std::uint8_t>("contacts/wall_count");
    walls_.first_slot = archive.get<std::int32_t>("contacts/wall_first_slot");
    walls_.records = archive.get<WallContactRecord>("contacts/wall_records");
    wall_history_ = archive.get<History>("contacts/wall_history");
    pending_release_ = archive.get_value<double>("contacts/pending_release");
    if (walls_.first_slot.size() != walls_.count.size() + 1 ||
        (!walls_.first_slot.empty() && static_cast<std::size_t>(walls_.first_slot.back()) != walls_.records.size()) ||
        wall_history_.size() != walls_.records.size())
      throw std::runtime_error("checkpoint's wall-contact table is inconsistent (written by another version?)");
    walls_.reachable_listed = false;  // listed from the restored candidates and contacts at the next compute
    buffered_threads_ = 1;
    pairs_numbered_as_balls_ = true;  // the search's restored pairs index the restored balls
  }

 private:
  // The touching pairs of the current list with a ball not kept: their contacts end.
  void release_pairs_of_removed_balls(const std::vector<std::uint8_t>& kept_flags, const Particles& particles, const NeighbourSearch& search) {
    const std::size_t pairs = std::min(touching_.size(), search.pair_count());
    for (std::size_t k = 0; k < pairs; ++k) {
      if (!touching_[k]) continue;
      const auto i = static_cast<std::size_t>(search.pair_first()[k]), j = static_cast<std::size_t>(search.pair_second()[k]);
      if (kept_flags[i] && kept_flags[j]) continue;
      const double distance = (particles.position[j] - particles.position[i]).norm();
      const double radius_sum = particles.radius[i] + particles.radius[j];
      pending_release_ += removed_contact_energy(history_[k], coefficients_.pair(particles.material[i], particles.material[j]),
                                                 radius_sum - distance, particles.radius[i] * particles.radius[j] / radius_sum);
    }
  }

  // What a contact's springs hold when a removal ends it (a ball or a wall leaves while they
  // touch), J: the normal spring's energy at the present overlap (between the step's drift and
  // its forces; none if the bodies have parted since), and what the tangential and rolling springs
  // hold, undamped ones too. Booked as spring_release: with the damped tangential spring's alone,
  // a ball removed from a pressed Hertz pair left 1.3e-3 of the kinetic energy out, whatever dt.
  static double removed_contact_energy(const History& history, const PairCoefficients& coefficients, double overlap,
                                       double effective_radius) {
    double energy = Law::held_spring_energy(history, coefficients, effective_radius);
    if (overlap > 0.0) {
      const ContactInput input{Vector3::UnitZ(), overlap, Vector3::Zero(), Vector3::Zero(), 0.0, effective_radius, &coefficients};
      energy += Law::normal_spring_energy(input);
    }
    return energy;
  }
  // The same for ball i's wall contact in slot s (the record's closest point and normal give the overlap).
  double removed_wall_contact_energy(std::size_t slot, std::size_t i, const Particles& particles) const {
    const WallContactRecord& record = walls_.records[slot];
    const double overlap = particles.radius[i] - (particles.position[i] - record.point).dot(record.normal);
    return removed_contact_energy(wall_history_[slot], coefficients_.ball_wall[static_cast<std::size_t>(particles.material[i])], overlap,
                                  particles.radius[i]);
  }

  // A new ball count (the first rebuild): no contacts and no slots yet.
  void ensure_wall_storage(std::size_t n) {
    if (walls_.count.size() == n && walls_.first_slot.size() == n + 1) return;
    walls_.count.assign(n, 0);
    walls_.first_slot.assign(n + 1, 0);
    walls_.records.clear();
    wall_history_.clear();
  }

  // The slots of WallContactTable laid out from the search's wall candidates and the current wall
  // contacts (which keep their slots and order), and WallContactTable::reachable listed: the balls
  // with slots. Filled into the spare columns of the last layout, then swapped.
  void lay_out_wall_slots(std::size_t n, const NeighbourSearch& search) {
    constexpr auto K = static_cast<std::size_t>(WallContactTable::capacity);
    const bool listed = search.wall_candidate_offsets().size() == n + 1;  // candidates listed (a search with walls)
    std::vector<std::int32_t>& first_slot = spare_wall_first_slot_;
    resize_column(first_slot, n + 1);
    walls_.reachable.clear();
    std::size_t slots = 0;
    for (std::size_t i = 0; i < n; ++i) {
      first_slot[i] = static_cast<std::int32_t>(slots);
      const std::size_t candidates = listed ? search.wall_candidates(i).size() : 0;
      const std::size_t capacity = std::min(K, std::max(candidates, static_cast<std::size_t>(walls_.count[i])));
      if (capacity > 0) walls_.reachable.push_back(static_cast<std::int32_t>(i));
      slots += capacity;
    }
    if (slots > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
      throw std::length_error("wall-contact table: more than 2^31 slots");
    first_slot[n] = static_cast<std::int32_t>(slots);
    std::vector<WallContactRecord>& records = spare_wall_records_;
    std::vector<History>& history = spare_wall_history_;
    resize_column(records, slots);
    resize_column(history, slots);
    for (const std::int32_t ball : walls_.reachable) {
      const auto i = static_cast<std::size_t>(ball);
      const auto from = static_cast<std::ptrdiff_t>(walls_.first_slot[i]), to = static_cast<std::ptrdiff_t>(first_slot[i]);
      std::copy_n(walls_.records.begin() + from, walls_.count[i], records.begin() + to);
      std::copy_n(wall_history_.begin() + from, walls_.count[i], history.begin() + to);
    }
    walls_.first_slot.swap(first_slot);
    walls_.records.swap(records);
    wall_history_.swap(history);
    walls_.reachable_listed = true;
  }

  // The buffers of threads 1.. are all zero between steps (the sum in
  // ball_wall_in_blocks clears what it adds), so they are only resized; their
  // written-unit flags are cleared for this step's marks.
  void prepare_thread_buffers(std::size_t n, int threads) {
    if (force_buffers_.size() < static_cast<std::size_t>(threads)) {
      force_buffers_.resize(static_cast<std::size_t>(threads));
      torque_buffers_.resize(static_cast<std::size_t>(threads));
      written_units_.resize(static_cast<std::size_t>(threads));
    }
    for (auto t = static_cast<std::size_t>(1); t < static_cast<std::size_t>(threads); ++t) {  // thread 0 adds into the particles' columns
      std::vector<std::uint8_t>& written = written_units_[t];
      if (written.size() != buffer_units(n)) written.assign(buffer_units(n), 0);
      else std::fill(written.begin(), written.end(), std::uint8_t{0});
      if (force_buffers_[t].size() != n) force_buffers_[t].assign(n, Vector3::Zero());
      if (torque_buffers_[t].size() != n) torque_buffers_[t].assign(n, Vector3::Zero());
    }
  }
  // The buffers are marked written by units of 64 balls (ball i in unit i / 64), so that the sum
  // in ball_wall_in_blocks skips the units no contact of that thread wrote (the buffers' zeros).
  static constexpr std::size_t buffer_unit_balls = 64;
  static std::size_t buffer_units(std::size_t n) { return (n + buffer_unit_balls - 1) / buffer_unit_balls; }

  // The exclusion's entry of each listed pair (-1: none), after a rebuild or a change of the entries.
  void map_exclusions() {
    entry_of_pair_.resize(keys_.size());
    for (std::size_t k = 0; k < keys_.size(); ++k) entry_of_pair_[k] = exclusion_->entry_of(keys_[k].low, keys_[k].high);
    exclusion_version_ = exclusion_->version();
  }

  static std::size_t pairs_to_evaluate(const NeighbourSearch& search, bool measure_energy);
  void prepare_ball_ball(std::size_t n, std::size_t pair_count, int threads);
  void ball_ball_share(Particles& p, const NeighbourSearch& search, std::size_t pair_count, double dt, bool measure_energy,
                       PairLoopSums& sums);
  void ball_ball_alone(Particles& p, const NeighbourSearch& search, std::size_t pair_count, double dt, bool measure_energy,
                       PairLoopSums& sums);
  void compute_ball_ball(Particles& p, const NeighbourSearch& search, double dt, bool measure_energy, ContactStepTally& tally);
  static void book_ball_ball(const PairLoopSums& sums, ContactStepTally& tally);
  template <bool Excluding>
  std::size_t list_touching_pairs(std::size_t begin, std::size_t end, const Particles& p, const std::int32_t* __restrict first,
                                  const std::int32_t* __restrict second, std::int32_t* __restrict listed, double& released);
  template <bool Marking>
  void evaluate_touching_pairs(const std::int32_t* __restrict listed, std::size_t count, const Particles& p,
                               const std::int32_t* __restrict first, const std::int32_t* __restrict second, Vector3* __restrict force,
                               Vector3* __restrict torque, std::uint8_t* __restrict written, double dt, bool measure_energy,
                               DissipationTally& local, double& elastic);
  bool compute_ball_wall(Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls, double dt,
                         bool measure_energy, ContactStepTally& tally, const std::uint8_t* asleep, std::size_t active_balls,
                         ForceTeamTail* tail);  // returns whether the tail ran
  struct WallScratch {  // per thread
    WallScratch() { geometry.reserve(MeshContactScratch::typical_capacity); }  // no allocation at a ball's first many-contact step
    std::vector<WallContactGeometry> geometry;
    MeshContactScratch scratch;
    std::array<WallContactRecord, WallContactTable::capacity> records;
    std::array<History, WallContactTable::capacity> histories;
  };
  void ball_wall_of_reachable(Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls, double dt,
                              bool measure_energy, const std::uint8_t* asleep, WallLoopSums& sums);
  void ball_wall_in_blocks(Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls, double dt,
                           bool measure_energy, const std::uint8_t* asleep, int threads, WallLoopSums& sums, ForceTeamTail* tail);
  void ball_wall_share(Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls, double dt, bool measure_energy,
                       const std::uint8_t* asleep, WallLoopSums& local);
  static int ball_wall_thread_count(const Particles& p, const NeighbourSearch& search, std::size_t active_balls);
  void book_ball_wall(const WallLoopSums& sums, ContactStepTally& tally);
  void compute_in_one_team(Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls, double dt, bool measure_energy,
                           ContactStepTally& tally, const std::uint8_t* asleep, std::size_t pair_count, int threads,
                           ForceTeamTail* tail);
  void prefetch_wall_slots(std::size_t i) const;
  void ball_wall_if_any(std::size_t i, Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls, double dt,
                        bool measure_energy, const std::uint8_t* asleep, WallScratch& work, WallLoopSums& sums);
  void ball_wall_contacts(std::size_t i, Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls, double dt,
                          bool measure_energy, WallScratch& work, WallLoopSums& sums);
  void wall_contacts_of_ball(std::size_t i, const Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls,
                             std::vector<WallContactGeometry>& geometry, MeshContactScratch& scratch) const;

  ContactSetup setup_;
  ResolvedCoefficients coefficients_;
  DampingOptions options_;
  std::vector<History> history_;
  std::vector<std::uint8_t> touching_, lower_first_;
  std::vector<PairKey> keys_;
  std::vector<History> spare_history_;  // on_rebuild's new columns, swapped with the four above
  std::vector<std::uint8_t> spare_touching_, spare_lower_first_;
  std::vector<PairKey> spare_keys_;
  std::vector<std::int32_t> remap_offsets_, remap_cursor_;                  // on_rebuild's grouping, kept to reuse the memory
  std::vector<std::pair<std::int64_t, std::size_t>> remap_entries_;         // (higher id, old pair index)
  double pending_release_ = 0.0;  // J released by contacts that ended outside the force loops, booked at the next compute
  bool pairs_numbered_as_balls_ = true;  // no permutation since the last on_rebuild: the search's pairs index the balls
  WallContactTable walls_;
  std::vector<History> wall_history_;  // parallel to walls_.records
  std::vector<std::int32_t> spare_wall_first_slot_;  // lay_out_wall_slots' new columns, swapped with the three above
  std::vector<WallContactRecord> spare_wall_records_;
  std::vector<History> spare_wall_history_;
  std::vector<std::uint8_t> permuted_wall_count_;  // on_permute's new table, swapped with the four of walls_
  std::vector<std::int32_t> permuted_wall_first_slot_;
  std::vector<WallContactRecord> permuted_wall_records_;
  std::vector<History> permuted_wall_history_;
  std::vector<std::uint8_t> kept_flags_;        // on_permute's: 1 for the balls kept
  std::vector<std::vector<Vector3>> force_buffers_, torque_buffers_;
  std::vector<std::vector<std::uint8_t>> written_units_;  // per thread 1..: 1 where its buffers hold a contact's force this step
  std::vector<std::int32_t> touching_list_;   // compute_ball_ball's touching pairs, per thread segment; kept: no allocation once grown
  std::vector<std::size_t> touching_counts_;  // touching pairs in each thread's segment
  int buffered_threads_ = 1;  // threads whose ball-ball buffers compute_ball_wall still has to add
  const PairExclusion* exclusion_ = nullptr;  // set only when the scene has contact bonds
  std::uint64_t exclusion_version_ = 0;
  std::vector<std::int32_t> entry_of_pair_;   // parallel to keys_, only with an exclusion
};

}  // namespace talus::dem

#include "dem/composed_contact_model_loops.hpp"
#include "dem/composed_contact_model_wall_loops.hpp"
