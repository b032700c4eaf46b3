// The ball-ball force loop of ComposedContactModel (included by its header), and both force loops
// in one team: parallel over pairs (the touching ones shared out equally), each thread adding into
// its own force buffer (thread 0 into the particles), then summed in a fixed order, so a run is
// reproducible for a given thread count. The ball-wall loop is in
// composed_contact_model_wall_loops.hpp.
#pragma once

namespace talus::dem {

// Ball-ball work is split in two passes so that every thread gets the same
// share of contacts, not just of listed pairs (in a loose flow a fifth of the
// pairs touch, and they bunch: where the block hits the slope). Pass 1, each
// thread over an equal block of the pair list: which pairs touch; the
// touching pairs' indices go to the shared list at the block's own offset.
// Pass 2, after a barrier: the touching pairs, in list order, split equally
// among the threads. Both splits depend only on the pair list and the thread
// count, so a run stays reproducible for a given thread count.

// Pass 1 over the pairs [begin, end): stores which touch (the outcome is
// stored, not branched on: with a fifth of the pairs touching that branch was
// mispredicted often), lists the touching ones in `listed`, clears the
// history of the pairs that stopped touching (rare: predictable), adding what
// their springs held to `released` (J). Returns how many it listed.
template <class Law>
template <bool Excluding>
std::size_t ComposedContactModel<Law>::list_touching_pairs(std::size_t begin, std::size_t end, const Particles& p,
                                                           const std::int32_t* __restrict first, const std::int32_t* __restrict second,
                                                           std::int32_t* __restrict listed, double& released) {
  const Vector3* __restrict position = p.position.data();
  const double* __restrict radius = p.radius.data();
  History* __restrict history = history_.data();
  std::uint8_t* __restrict touching = touching_.data();
  [[maybe_unused]] const std::int32_t* __restrict entry_of_pair = Excluding ? entry_of_pair_.data() : nullptr;
  [[maybe_unused]] const std::uint8_t* __restrict excluded = Excluding ? exclusion_->excluded() : nullptr;
  const auto overlapping = [&](std::size_t k) {
    const auto i = static_cast<std::size_t>(first[k]), j = static_cast<std::size_t>(second[k]);
    const double radius_sum = radius[i] + radius[j];
    return (position[j] - position[i]).squaredNorm() < radius_sum * radius_sum;
  };
  std::size_t listed_count = 0;
  for (std::size_t k = begin; k < end; ++k) {
    bool now;
    if constexpr (Excluding) {  // an intact contact bond carries this pair: no contact (and a fresh one once it breaks)
      const std::int32_t entry = entry_of_pair[k];
      now = !(entry >= 0 && excluded[entry]) && overlapping(k);
    } else {
      now = overlapping(k);
    }
    if (touching[k] && !now) {
      const auto i = static_cast<std::size_t>(first[k]), j = static_cast<std::size_t>(second[k]);
      released += Law::released_energy(history[k], coefficients_.pair(p.material[i], p.material[j]));
      history[k] = History{};
    }
    touching[k] = now;
    listed[listed_count] = static_cast<std::int32_t>(k);
    listed_count += now;
  }
  return listed_count;
}

// How many touching pairs ahead pass 2 asks for the columns of the pair it will evaluate, from how
// many balls on. A pair's two balls lie anywhere in the columns, and once these outgrow the caches
// (about 140 bytes a ball: 28 MB at 200,000 balls against 1 MB of L2 a core and 8 MB of L3 on the
// development machine) each touching pair waited about 200 ns on memory. With the prefetches, on
// two threads, the 200,000-ball block ran about 10 % faster, 50,000 balls 10 %, 10,000 balls 4 %
// (medians of alternate runs); 16 pairs ahead gained less; one thread showed no gain above the
// machine's noise. Below 8,192 balls (1.1 MB of columns) they cost about 1 % on one thread
// (bench/RESULTS.md, issue 8, session 22). The results are the same bit for bit.
inline constexpr std::size_t touching_pair_prefetch_distance = 8;
inline constexpr std::size_t touching_pair_prefetch_minimum_balls = 8192;

// Pass 2 over `count` touching pairs, adding into one thread's force and
// torque columns. A function of its own, flattened (every call inlined), so
// that the contact law compiles to one straight body with the columns'
// pointers in registers; inside the OpenMP region GCC gave up inlining the
// law's small Eigen helpers.
// Marking: `written` marks the buffer units of the balls it adds into (threads 1..; thread 0
// adds into the particles' columns, and its loop is left without the stores).
template <class Law>
template <bool Marking>
[[gnu::flatten]] void ComposedContactModel<Law>::evaluate_touching_pairs(const std::int32_t* __restrict listed, std::size_t count,
                                                                         const Particles& p, const std::int32_t* __restrict first,
                                                                         const std::int32_t* __restrict second, Vector3* __restrict force,
                                                                         Vector3* __restrict torque, std::uint8_t* __restrict written,
                                                                         double dt, bool measure_energy, DissipationTally& local,
                                                                         double& elastic) {
  const Vector3* __restrict position = p.position.data();
  const Vector3* __restrict velocity = p.velocity.data();
  const Vector3* __restrict spin = p.spin.data();
  const double* __restrict radius = p.radius.data();
  const double* __restrict mass = p.mass.data();
  const std::int32_t* __restrict material = p.material.data();
  History* __restrict history = history_.data();
  struct Touching {  // one pair's contact input and levers
    std::size_t k, i, j;
    Vector3 lever_i, lever_j;  // m, from each centre to the contact point
    ContactInput input;
  };
  const auto touching = [&](std::size_t k) {
    const auto i = static_cast<std::size_t>(first[k]), j = static_cast<std::size_t>(second[k]);
    const Vector3 offset = position[j] - position[i];
    const double radius_sum = radius[i] + radius[j];
    const double distance = std::sqrt(offset.squaredNorm());
    const Vector3 normal = offset / distance;
    const double overlap = radius_sum - distance;
    const Vector3 lever_i = (radius[i] - 0.5 * overlap) * normal;
    const Vector3 lever_j = -(radius[j] - 0.5 * overlap) * normal;
    return Touching{k, i, j, lever_i, lever_j,
                    ContactInput{normal, overlap, (velocity[i] + spin[i].cross(lever_i)) - (velocity[j] + spin[j].cross(lever_j)),
                                 spin[i] - spin[j], mass[i] * mass[j] / (mass[i] + mass[j]), radius[i] * radius[j] / radius_sum,
                                 &coefficients_.pair(material[i], material[j])}};
  };
  const auto add = [&](const Touching& c, const ContactOutput& out) {
    force[c.i] += out.force;
    force[c.j] -= out.force;
    torque[c.i] += c.lever_i.cross(out.force) + out.moment;
    torque[c.j] -= c.lever_j.cross(out.force) + out.moment;
    if constexpr (Marking) {
      written[c.i / buffer_unit_balls] = 1;
      written[c.j / buffer_unit_balls] = 1;
    }
  };
  // The columns of the pair `touching_pair_prefetch_distance` places ahead, asked for while the
  // core works on this one: the hardware cannot know which balls the list names next.
  const auto prefetch = [&](std::size_t m) {
    const auto k = static_cast<std::size_t>(listed[m]);
    const auto i = static_cast<std::size_t>(first[k]), j = static_cast<std::size_t>(second[k]);
    for (const std::size_t ball : {i, j}) {
      __builtin_prefetch(position + ball);
      __builtin_prefetch(velocity + ball);
      __builtin_prefetch(spin + ball);
      __builtin_prefetch(radius + ball);
      __builtin_prefetch(mass + ball);
      __builtin_prefetch(force + ball, 1);  // 1: for writing
      __builtin_prefetch(torque + ball, 1);
    }
    __builtin_prefetch(history + k, 1);
  };
  const bool prefetching = p.size() >= touching_pair_prefetch_minimum_balls;
  double elastic_sum = elastic;  // continued: a caller going by blocks gets the one sum of one pass
  // Two contacts at a time: their evaluations are independent (the law reads no force), so the
  // core works on the second while the first waits on its square roots and divisions. The forces
  // and tallies are added in list order, as one at a time would: the same sums, bit for bit.
  std::size_t m = 0;
  for (; m + 1 < count; m += 2) {
    if (prefetching && m + touching_pair_prefetch_distance + 1 < count) {
      prefetch(m + touching_pair_prefetch_distance);
      prefetch(m + touching_pair_prefetch_distance + 1);
    }
    const Touching a = touching(static_cast<std::size_t>(listed[m])), b = touching(static_cast<std::size_t>(listed[m + 1]));
    const ContactOutput out_a = Law::evaluate(a.input, history[a.k], options_, dt, local);
    const ContactOutput out_b = Law::evaluate(b.input, history[b.k], options_, dt, local);
    add(a, out_a);
    add(b, out_b);
    if (measure_energy) {
      elastic_sum += Law::stored_energy(a.input, history[a.k]);
      elastic_sum += Law::stored_energy(b.input, history[b.k]);
    }
  }
  if (m < count) {
    const Touching a = touching(static_cast<std::size_t>(listed[m]));
    add(a, Law::evaluate(a.input, history[a.k], options_, dt, local));
    if (measure_energy) elastic_sum += Law::stored_energy(a.input, history[a.k]);
  }
  elastic = elastic_sum;
}

namespace detail {
// Block `part` of `parts` equal contiguous blocks of [0, total), as schedule(static) makes them:
// the first total % parts blocks take one more.
inline std::pair<std::size_t, std::size_t> equal_block(std::size_t total, std::size_t part, std::size_t parts) {
  const std::size_t base = total / parts, extra = total % parts;
  const std::size_t begin = part * base + std::min(part, extra);
  return {begin, begin + base + (part < extra ? 1 : 0)};
}

}  // namespace detail

// The ball-ball work's shared columns grown for `threads` (no allocation once grown).
template <class Law>
void ComposedContactModel<Law>::prepare_ball_ball(std::size_t n, std::size_t pair_count, int threads) {
  prepare_thread_buffers(n, threads);
  if (touching_list_.size() < pair_count) resize_column(touching_list_, pair_count);  // grows with the list, never shrinks
  if (touching_counts_.size() < static_cast<std::size_t>(threads)) touching_counts_.resize(static_cast<std::size_t>(threads));
  // The buffers of threads 1.. are added into the particles ball by ball at the start of the
  // ball-wall loop over the balls (one pass, not two).
  buffered_threads_ = threads;
}

// This thread's share of the ball-ball contacts, inside a team (prepared for it): pass 1 over its
// block of the pairs, a barrier, then pass 2 over its share of the touching pairs.
template <class Law>
void ComposedContactModel<Law>::ball_ball_share(Particles& p, const NeighbourSearch& search, std::size_t pair_count, double dt,
                                                bool measure_energy, PairLoopSums& sums) {
  const std::int32_t* first = search.pair_first().data();
  const std::int32_t* second = search.pair_second().data();
  const auto thread = static_cast<std::size_t>(omp_get_thread_num()), team = static_cast<std::size_t>(omp_get_num_threads());
  Vector3* force = thread == 0 ? p.force.data() : force_buffers_[thread].data();
  Vector3* torque = thread == 0 ? p.torque.data() : torque_buffers_[thread].data();
  const auto [begin, end] = detail::equal_block(pair_count, thread, team);
  std::int32_t* segment = touching_list_.data() + begin;
  touching_counts_[thread] = exclusion_ ? list_touching_pairs<true>(begin, end, p, first, second, segment, sums.dissipation.spring_release)
                                        : list_touching_pairs<false>(begin, end, p, first, second, segment, sums.dissipation.spring_release);
#pragma omp barrier
  // This thread's share of the touching pairs, numbered across the segments of pass 1 in order.
  std::size_t touching_total = 0;
  for (std::size_t s = 0; s < team; ++s) touching_total += touching_counts_[s];
  const auto [share_begin, share_end] = detail::equal_block(touching_total, thread, team);
  DissipationTally local;
  std::size_t numbered = 0;  // touching pairs in the segments before s
  for (std::size_t s = 0; s < team && numbered < share_end; ++s) {
    const std::size_t count = touching_counts_[s];
    const std::size_t from = std::max(share_begin, numbered), to = std::min(share_end, numbered + count);
    if (from < to) {
      const std::int32_t* listed = touching_list_.data() + detail::equal_block(pair_count, s, team).first + (from - numbered);
      double elastic = 0.0;  // J, this segment's, added as a sum of its own
      if (thread == 0)
        evaluate_touching_pairs<false>(listed, to - from, p, first, second, force, torque, nullptr, dt, measure_energy, local, elastic);
      else
        evaluate_touching_pairs<true>(listed, to - from, p, first, second, force, torque, written_units_[thread].data(), dt, measure_energy,
                                      local, elastic);
      sums.elastic += elastic;
      sums.contacts += to - from;
    }
    numbered += count;
  }
  sums.dissipation += local;
}

// How many listed pairs one thread takes through pass 1 and pass 2 at a time (0: the whole list in
// one pass each). Pass 2 then finds the columns that pass 1 has just read (both balls' positions
// and radii, and the balls of neighbouring pairs) still in the core's caches, instead of reading
// them from memory again once the list has outgrown the caches. The touching pairs are evaluated
// in list order, as by one pass, so the results are the same bit for bit. What it saves is small:
// on the 200,000-ball slope on one thread 0.989 and 0.992 of one pass's cost, measured inside one
// process with each copy of the scene taking both ways in turn (`talus bench slope_pair_blocks`;
// bench/RESULTS.md, issue 8, session 26). Of the sizes tried, 2,048 to 8,192 pairs did best;
// smaller blocks lose pass 2's prefetches at each block's start, larger ones the caches. A
// variable, not a constant, so that tests/dem/test_pair_blocks.cpp and that benchmark can
// compare the blocks with one pass; nothing else writes it.
inline std::size_t one_thread_pair_block = 4096;

// The ball-ball contacts on one thread, without a team: the two passes by blocks of the pair list.
template <class Law>
void ComposedContactModel<Law>::ball_ball_alone(Particles& p, const NeighbourSearch& search, std::size_t pair_count, double dt,
                                                bool measure_energy, PairLoopSums& sums) {
  const std::int32_t* first = search.pair_first().data();
  const std::int32_t* second = search.pair_second().data();
  std::int32_t* listed = touching_list_.data();
  const std::size_t block = one_thread_pair_block == 0 ? std::max<std::size_t>(pair_count, 1) : one_thread_pair_block;
  DissipationTally local;
  for (std::size_t begin = 0; begin < pair_count; begin += block) {
    const std::size_t end = std::min(begin + block, pair_count);
    const std::size_t count = exclusion_ ? list_touching_pairs<true>(begin, end, p, first, second, listed, sums.dissipation.spring_release)
                                         : list_touching_pairs<false>(begin, end, p, first, second, listed, sums.dissipation.spring_release);
    evaluate_touching_pairs<false>(listed, count, p, first, second, p.force.data(), p.torque.data(), nullptr, dt, measure_energy, local,
                                   sums.elastic);
    sums.contacts += count;
  }
  sums.dissipation += local;
}

// Pairs of two sleepers come last in the list and are skipped, except when measuring energy.
template <class Law>
std::size_t ComposedContactModel<Law>::pairs_to_evaluate(const NeighbourSearch& search, bool measure_energy) {
  return measure_energy ? search.pair_count() : search.active_pair_count();
}

template <class Law>
void ComposedContactModel<Law>::compute_ball_ball(Particles& p, const NeighbourSearch& search, double dt, bool measure_energy,
                                                  ContactStepTally& tally) {
  const std::size_t pair_count = pairs_to_evaluate(search, measure_energy);
  const int threads = thread_count_for(pair_count);
  prepare_ball_ball(p.size(), pair_count, threads);
  PairLoopSums sums;
  if (threads == 1) {
    ball_ball_alone(p, search, pair_count, dt, measure_energy, sums);
  } else {
#pragma omp parallel num_threads(threads) reduction(+ : sums)
    ball_ball_share(p, search, pair_count, dt, measure_energy, sums);
  }
  book_ball_ball(sums, tally);
}

template <class Law>
void ComposedContactModel<Law>::book_ball_ball(const PairLoopSums& sums, ContactStepTally& tally) {
  tally.dissipation += sums.dissipation;
  tally.elastic_energy += sums.elastic;
  tally.ball_ball_contacts += sums.contacts;
}

// Both force loops in one team where they would get teams of the same size: the ball-ball share,
// a barrier (the ball-wall blocks add every thread's buffered forces), the ball-wall share. A
// parallel region costs twice a barrier (3.7-4.2 us against 1.6-1.8 us on the development machine:
// bench/RESULTS.md, issue 8, session 19). Each thread does what it does in the two teams, and each
// loop's sums are reduced on their own and booked in the same order, so the results are the same
// bit for bit. A tail (the engine's second half-kick) runs after one more barrier.
template <class Law>
void ComposedContactModel<Law>::compute_in_one_team(Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls, double dt,
                                                    bool measure_energy, ContactStepTally& tally, const std::uint8_t* asleep,
                                                    std::size_t pair_count, int threads, ForceTeamTail* tail) {
  prepare_ball_ball(p.size(), pair_count, threads);
  PairLoopSums pair_sums;
  WallLoopSums wall_sums;
#pragma omp parallel num_threads(threads) reduction(+ : pair_sums, wall_sums)
  {
    ball_ball_share(p, search, pair_count, dt, measure_energy, pair_sums);
#pragma omp barrier
    ball_wall_share(p, search, walls, dt, measure_energy, asleep, wall_sums);
    if (tail != nullptr) {
#pragma omp barrier
      tail->run(static_cast<std::size_t>(omp_get_thread_num()), static_cast<std::size_t>(omp_get_num_threads()));
    }
  }
  book_ball_ball(pair_sums, tally);
  book_ball_wall(wall_sums, tally);
}

}  // namespace talus::dem
