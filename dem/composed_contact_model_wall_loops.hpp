// The ball-wall force loop of ComposedContactModel (included by its header):
// parallel over blocks of balls of equal work, each ball's buffered ball-ball
// forces added, its wall contacts found, matched to last step's and evaluated;
// on one thread only over the balls that can reach a wall
// (WallContactTable::reachable).
#pragma once

namespace talus::dem {

namespace detail {
// The ball-wall loop's work, counted as one unit per ball (its buffered forces summed, its lists
// looked at) plus this many per wall candidate (a triangle's closest point, the contact law when
// it touches). Chosen by profiling the two threads of the slope benchmark (bench/RESULTS.md,
// issue 8, session 5): at 2 their times in this loop differed by 11 %, at 1, 4 and 8 by 21, 53
// and 41 % (one profile each: a guide, not a fit).
inline constexpr std::size_t wall_candidate_work = 2;

// The first ball of block `part` of `parts` contiguous blocks of equal work, from the candidates'
// offsets (offsets[i]: the candidates of the balls before i, offsets[n] all of them): the smallest
// i with i + wall_candidate_work * offsets[i] at least part / parts of the whole. Depends only on
// the lists, so a thread's balls are the same on every run.
inline std::size_t balanced_ball_block_start(const std::int32_t* offsets, std::size_t n, std::size_t part, std::size_t parts) {
  const auto work_before = [offsets](std::size_t i) { return i + wall_candidate_work * static_cast<std::size_t>(offsets[i]); };
  const std::size_t target = work_before(n) / parts * part + work_before(n) % parts * part / parts;
  std::size_t low = 0, high = n;  // work_before(high) >= target holds throughout
  while (low < high) {
    const std::size_t middle = low + (high - low) / 2;
    if (work_before(middle) >= target) high = middle;
    else low = middle + 1;
  }
  return low;
}
}  // namespace detail

template <class Law>
void ComposedContactModel<Law>::wall_contacts_of_ball(std::size_t i, const Particles& p, const NeighbourSearch& search,
                                                      const std::vector<Wall>& walls, std::vector<WallContactGeometry>& geometry,
                                                      MeshContactScratch& scratch) const {
  geometry.clear();
  const auto candidates = search.wall_candidates(i);
  std::size_t k = 0;
  while (k < candidates.size()) {
    const std::int32_t wall_index = candidates[k].wall;
    const Wall& wall = walls[static_cast<std::size_t>(wall_index)];
    std::size_t end = k + 1;
    while (end < candidates.size() && candidates[end].wall == wall_index) ++end;
    if (wall.active) {
      if (wall.kind == Wall::Kind::plane) {
        WallContactGeometry g;
        if (plane_contact(wall.plane, p.position[i], p.radius[i], wall_index, g)) geometry.push_back(g);
      } else {
        mesh_contacts(*wall.mesh, candidates.subspan(k, end - k), p.position[i], p.radius[i], wall_index, geometry, scratch);
      }
    }
    k = end;
  }
}

// One ball's wall contacts: found, matched with last step's, evaluated.
// Flattened like evaluate_touching_pairs (every inline call expanded into it).
template <class Law>
[[gnu::flatten]] void ComposedContactModel<Law>::ball_wall_contacts(std::size_t i, Particles& p, const NeighbourSearch& search,
                                                                    const std::vector<Wall>& walls, double dt, bool measure_energy,
                                                                    WallScratch& work, WallLoopSums& sums) {
  constexpr auto K = static_cast<std::size_t>(WallContactTable::capacity);
  std::vector<WallContactGeometry>& geometry = work.geometry;
  MeshContactScratch& scratch = work.scratch;
  std::array<WallContactRecord, K>& records = work.records;
  std::array<History, K>& histories = work.histories;
  const std::size_t old_count = walls_.count[i];
  const auto first = static_cast<std::size_t>(walls_.first_slot[i]);  // the ball's slots: first, first + 1, ...
  wall_contacts_of_ball(i, p, search, walls, geometry, scratch);
  if (geometry.size() > K) {
    // More patches than a ball has slots (12): a ball resting in a concave fan of a TIN touches
    // every face of it by a millimetre. The deepest K are kept (the order by depth is stable, so
    // runs stay reproducible) and the shallow rest left out and counted; a left-out contact deeper
    // than 5 % of the radius means a degenerate mesh or a ball gone into it, and stops the run.
    std::stable_sort(geometry.begin(), geometry.end(), [](const WallContactGeometry& a, const WallContactGeometry& b) { return a.distance < b.distance; });
    if (p.radius[i] - geometry[K].distance > 0.05 * p.radius[i]) ++sums.overflow;
    sums.dropped += geometry.size() - K;
  }
  const std::size_t new_count = std::min(geometry.size(), K);
  // At most one contact per candidate, and the ball has a slot per candidate (up to K).
  if (new_count > walls_.slots_of(i)) throw std::logic_error("wall-contact table: a ball has more contacts than slots");
  std::uint32_t used = 0;  // old slots already matched
  for (std::size_t g = 0; g < new_count; ++g) {
    WallContactGeometry& contact = geometry[g];
    const bool is_mesh = walls[static_cast<std::size_t>(contact.wall)].kind == Wall::Kind::mesh;
    // Match with last step's contact of the same wall whose normal is closest (within 60 degrees).
    int match = -1;
    double best = 0.5;
    for (std::size_t s = 0; s < old_count; ++s) {
      const WallContactRecord& old = walls_.records[first + s];
      if (old.wall != contact.wall || (used >> s) & 1u) continue;
      double alignment = old.normal.dot(contact.normal);
      // A mesh normal turned over is the same patch only if the centre went behind the old contact's
      // tangent plane (the ball is inside the sheet); otherwise it is another face, as across an acute V.
      if (alignment < 0.0 && is_mesh && (p.position[i] - old.point).dot(old.normal) <= 1e-9 * p.radius[i]) alignment = -alignment;
      if (alignment > best) {
        best = alignment;
        match = static_cast<int>(s);
      }
    }
    histories[g] = History{};
    if (match >= 0) {
      used |= 1u << match;
      histories[g] = wall_history_[first + static_cast<std::size_t>(match)];
      // A ball is pushed back to the side it came from: never through a mesh.
      if (is_mesh && walls_.records[first + static_cast<std::size_t>(match)].normal.dot(contact.normal) < 0.0) {
        contact.normal = -contact.normal;
        contact.distance = -contact.distance;
      }
    }
    const double overlap = p.radius[i] - contact.distance;
    const Vector3 lever = -std::max(contact.distance, 0.0) * contact.normal;
    const ContactInput input{-contact.normal,
                             overlap,
                             p.velocity[i] + p.spin[i].cross(lever),
                             p.spin[i],
                             p.mass[i],
                             p.radius[i],
                             &coefficients_.ball_wall[static_cast<std::size_t>(p.material[i])]};
    const ContactOutput out = Law::evaluate(input, histories[g], options_, dt, sums.dissipation);
    p.force[i] += out.force;
    p.torque[i] += lever.cross(out.force) + out.moment;
    records[g] = {contact.normal, out.normal_force, contact.wall, contact.point};
    if (measure_energy) sums.elastic += Law::stored_energy(input, histories[g]);
  }
  for (std::size_t s = 0; s < old_count; ++s)  // last step's contacts that ended: their springs' energy is released
    if (!((used >> s) & 1u))
      sums.dissipation.spring_release += Law::released_energy(wall_history_[first + s], coefficients_.ball_wall[static_cast<std::size_t>(p.material[i])]);
  for (std::size_t g = 0; g < new_count; ++g) {
    walls_.records[first + g] = records[g];
    wall_history_[first + g] = histories[g];
  }
  walls_.count[i] = static_cast<std::uint8_t>(new_count);
  sums.contacts += new_count;
}

// The loops fetch the wall records and histories of a ball a few places ahead while they work on
// the current one (they lie together, but the hardware does not know which balls come next).
template <class Law>
void ComposedContactModel<Law>::prefetch_wall_slots(std::size_t i) const {
  const auto first = static_cast<std::size_t>(walls_.first_slot[i]);
  __builtin_prefetch(walls_.records.data() + first);
  __builtin_prefetch(wall_history_.data() + first);
}

// Ball i's wall contacts, unless it has no slots (neither wall candidates nor wall contacts to
// keep), or sleeps (a sleeper's wall contacts stay as they are): the one per-ball body of both
// ball-wall loops.
template <class Law>
void ComposedContactModel<Law>::ball_wall_if_any(std::size_t i, Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls,
                                                 double dt, bool measure_energy, const std::uint8_t* asleep, WallScratch& work,
                                                 WallLoopSums& sums) {
  if (walls_.slots_of(i) == 0) return;
  if (asleep != nullptr && asleep[i]) return;
  ball_wall_contacts(i, p, search, walls, dt, measure_energy, work, sums);
}

// Ball-wall contacts on one thread when there are no buffered ball-ball forces to add: only the
// balls that can reach a wall (WallContactTable::reachable), in ascending order as in the blocks.
template <class Law>
void ComposedContactModel<Law>::ball_wall_of_reachable(Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls,
                                                       double dt, bool measure_energy, const std::uint8_t* asleep,
                                                       WallLoopSums& sums) {
  thread_local WallScratch work;  // kept from step to step: no allocation once warm
  const std::int32_t* reachable = walls_.reachable.data();
  const std::size_t count = walls_.reachable.size();
  for (std::size_t k = 0; k < count; ++k) {
    constexpr std::size_t ahead = 8;
    if (k + ahead < count) prefetch_wall_slots(static_cast<std::size_t>(reachable[k + ahead]));
    ball_wall_if_any(static_cast<std::size_t>(reachable[k]), p, search, walls, dt, measure_energy, asleep, work, sums);
  }
}

// Ball-wall contacts, this thread's share inside a team: one of contiguous blocks of equal work, each ball's
// buffered ball-ball forces (threads 1..) added first. A block goes by chunks of 64 balls: the
// buffers of the chunk summed in a loop of their own (short and branch-free), then the wall
// contacts of the chunk's balls that can reach a wall, while the chunk's forces are in the L1
// cache. (Looking at every ball for wall slots, as this loop first did, cost 3 % of the slope
// benchmark's time on two threads: bench/RESULTS.md, issue 8, session 14.) A buffer's units of 64
// balls that no contact of its thread wrote are skipped: in a loose flow most of them (summing
// them all streamed four columns of every ball through the memory each step, 10 % of the
// 200,000-ball block's time: bench/RESULTS.md, issue 8, session 16).
template <class Law>
void ComposedContactModel<Law>::ball_wall_share(Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls, double dt,
                                                bool measure_energy, const std::uint8_t* asleep, WallLoopSums& local) {
  constexpr std::size_t chunk_balls = 64;
  const std::size_t n = p.size();
  thread_local WallScratch work;  // kept from step to step: no allocation once warm
  const auto buffered = static_cast<std::size_t>(buffered_threads_);
  // Contiguous blocks, close to the half-steps' and the effects' equal blocks, so that each
  // thread mostly works on the balls whose columns are in its own core's cache, but of equal
  // work: the balls near a wall are bunched (the lowest layers of the block), and equal blocks
  // of balls left one thread waiting for the other. (Chunks dealt round robin, tried first to
  // spread the wall-touching balls, moved half the columns between the cores every step:
  // 2 threads ran the slope at 1.04x one thread instead of 1.4x.)
  const auto thread = static_cast<std::size_t>(omp_get_thread_num()), team = static_cast<std::size_t>(omp_get_num_threads());
  auto [block_begin, block_end] = detail::equal_block(n, thread, team);  // before the first listing of wall candidates
  if (const auto& offsets = search.wall_candidate_offsets(); offsets.size() == n + 1 && team > 1) {
    block_begin = detail::balanced_ball_block_start(offsets.data(), n, thread, team);
    block_end = detail::balanced_ball_block_start(offsets.data(), n, thread + 1, team);
  }
  // The balls that can reach a wall, ascending (the table lists them at every compute): from the block's first on.
  const std::int32_t* reachable = walls_.reachable.data();
  const std::size_t reachable_count = walls_.reachable.size();
  std::size_t next = static_cast<std::size_t>(std::lower_bound(reachable, reachable + reachable_count, static_cast<std::int32_t>(block_begin)) - reachable);
  for (std::size_t chunk = block_begin; chunk < block_end; chunk += chunk_balls) {
    const std::size_t chunk_end = std::min(chunk + chunk_balls, block_end);
    for (std::size_t t = 1; t < buffered; ++t) {  // ball-ball forces of the other threads, in thread order
      const std::uint8_t* written = written_units_[t].data();
      for (std::size_t unit = chunk / buffer_unit_balls; unit * buffer_unit_balls < chunk_end; ++unit) {
        if (!written[unit]) continue;  // all zero: adding it would change nothing
        const std::size_t from = std::max(chunk, unit * buffer_unit_balls), to = std::min(chunk_end, (unit + 1) * buffer_unit_balls);
        for (std::size_t i = from; i < to; ++i) {
          Vector3& f = force_buffers_[t][i];
          Vector3& m = torque_buffers_[t][i];
          p.force[i] += f;
          p.torque[i] += m;
          f.setZero();
          m.setZero();
        }
      }
    }
    for (; next < reachable_count && static_cast<std::size_t>(reachable[next]) < chunk_end; ++next) {
      constexpr std::size_t ahead = 8;
      if (next + ahead < reachable_count) prefetch_wall_slots(static_cast<std::size_t>(reachable[next + ahead]));
      ball_wall_if_any(static_cast<std::size_t>(reachable[next]), p, search, walls, dt, measure_energy, asleep, work, local);
    }
  }
}

// Ball-wall contacts by a team of `threads`, each thread on its share; the sums reduced. A tail
// (the engine's second half-kick) runs in the team after a barrier.
template <class Law>
void ComposedContactModel<Law>::ball_wall_in_blocks(Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls,
                                                    double dt, bool measure_energy, const std::uint8_t* asleep, int threads,
                                                    WallLoopSums& sums, ForceTeamTail* tail) {
#pragma omp parallel reduction(+ : sums) num_threads(threads)
  {
    ball_wall_share(p, search, walls, dt, measure_energy, asleep, sums);
    if (tail != nullptr) {
#pragma omp barrier
      tail->run(static_cast<std::size_t>(omp_get_thread_num()), static_cast<std::size_t>(omp_get_num_threads()));
    }
  }
}

template <class Law>
bool ComposedContactModel<Law>::compute_ball_wall(Particles& p, const NeighbourSearch& search, const std::vector<Wall>& walls,
                                                  double dt, bool measure_energy, ContactStepTally& tally,
                                                  const std::uint8_t* asleep, std::size_t active_balls, ForceTeamTail* tail) {
  const int threads = ball_wall_thread_count(p, search, active_balls);
  const bool with_tail = threads > 1 && tail != nullptr && tail->begin(threads);
  WallLoopSums sums;
  if (threads == 1 && buffered_threads_ <= 1) ball_wall_of_reachable(p, search, walls, dt, measure_energy, asleep, sums);
  else ball_wall_in_blocks(p, search, walls, dt, measure_energy, asleep, threads, sums, with_tail ? tail : nullptr);
  book_ball_wall(sums, tally);
  return with_tail;
}

// The ball-wall team as large as the work calls for: the balls (their buffered forces are summed
// there) or their wall candidates, whichever are more (the awake ones' share when balls sleep): a
// few thousand balls with many candidates each are worth two threads.
template <class Law>
int ComposedContactModel<Law>::ball_wall_thread_count(const Particles& p, const NeighbourSearch& search, std::size_t active_balls) {
  const std::size_t n = p.size();
  const std::size_t work = std::max(active_balls, n == 0 ? 0 : search.wall_candidate_count() * active_balls / n);
  return thread_count_for(work);
}

// The ball-wall loop's sums into the step's tally (the buffers now added); too many wall patches stop the run.
template <class Law>
void ComposedContactModel<Law>::book_ball_wall(const WallLoopSums& sums, ContactStepTally& tally) {
  constexpr auto K = static_cast<std::size_t>(WallContactTable::capacity);
  buffered_threads_ = 1;
  if (sums.overflow > 0)
    throw std::runtime_error(std::to_string(sums.overflow) + " ball(s) touch more than " + std::to_string(K) +
                             " wall patches at once, the ones beyond the " + std::to_string(K) +
                             " deepest by more than 5 % of the radius; the wall mesh is degenerate or a ball is far inside it");
  tally.dissipation += sums.dissipation;
  tally.elastic_energy += sums.elastic;
  tally.ball_wall_contacts += sums.contacts;
  tally.dropped_wall_contacts += sums.dropped;
}

}  // namespace talus::dem
