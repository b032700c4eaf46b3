// Cell-grid neighbour lists; see the header. Lists are built per thread and
// joined in thread order, so they are identical for any thread count.
#include "dem/neighbour_search.hpp"

#include "dem/parallel.hpp"
#include "dem/work_columns.hpp"
#include "dem/wall_contact_geometry.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace talus::dem {

NeighbourSearch::NeighbourSearch(double skin) : skin_(skin) {}

bool NeighbourSearch::needs_rebuild(const Particles& particles) const {
  if (reference_positions_.size() != particles.size()) return true;
  const double limit_squared = 0.25 * skin_ * skin_;
  const std::size_t n = particles.size();
  for (std::size_t i = 0; i < n; ++i)
    if ((particles.position[i] - reference_positions_[i]).squaredNorm() > limit_squared) return true;
  return false;
}

void NeighbourSearch::rebuild(const Particles& particles, const std::vector<Wall>& walls, const std::uint8_t* asleep) {
  reference_positions_ = particles.position;
  rebuild_pairs(particles);
  active_pair_count_ = pair_first_.size();
  if (asleep) partition_pairs(asleep);
  rebuild_wall_candidates(particles, walls);
  ++rebuild_count_;
}

void NeighbourSearch::repartition(const std::uint8_t* asleep) {
  partition_pairs(asleep);
  ++repartition_count_;
}

// Stable: the active pairs keep the order (and the summation order) they had. Scratch columns are
// members, so that a partition allocates nothing once they have grown.
void NeighbourSearch::partition_pairs(const std::uint8_t* asleep) {
  const std::size_t n = pair_first_.size();
  resize_column(partition_first_, n);
  resize_column(partition_second_, n);
  std::size_t active = 0, resting = n;
  for (std::size_t k = 0; k < n; ++k)  // active pairs from the front, resting ones from the back (reversed)
    if (!(asleep[pair_first_[k]] && asleep[pair_second_[k]])) {
      partition_first_[active] = pair_first_[k];
      partition_second_[active++] = pair_second_[k];
    } else {
      partition_first_[--resting] = pair_first_[k];
      partition_second_[resting] = pair_second_[k];
    }
  std::reverse(partition_first_.begin() + static_cast<std::ptrdiff_t>(active), partition_first_.end());
  std::reverse(partition_second_.begin() + static_cast<std::ptrdiff_t>(active), partition_second_.end());
  active_pair_count_ = active;
  pair_first_.swap(partition_first_);
  pair_second_.swap(partition_second_);
}

namespace {
struct Grid {
  Vector3 origin;
  double cell_size;
  std::array<std::int64_t, 3> dims;
  std::int64_t cell(const Vector3& p, int axis) const {
    const auto c = static_cast<std::int64_t>(std::floor((p[axis] - origin[axis]) / cell_size));
    return std::clamp<std::int64_t>(c, 0, dims[static_cast<std::size_t>(axis)] - 1);
  }
  std::size_t flat(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return static_cast<std::size_t>((z * dims[1] + y) * dims[0] + x);
  }
};

Grid make_grid(const Particles& particles, double skin) {
  Vector3 low = particles.position.front(), high = low;
  double radius_sum = 0.0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    low = low.cwiseMin(particles.position[i]);
    high = high.cwiseMax(particles.position[i]);
    radius_sum += particles.radius[i];
  }
  Grid grid{low, 2.0 * radius_sum / static_cast<double>(particles.size()) + skin, {1, 1, 1}};
  // At most 32 cells per ball (128 bytes of cell offsets per ball): a run-out spreads its balls
  // over a box of kilometres, mostly empty; with 8 per ball the cells of the Åknes-scale scene grew
  // to 2.3 times the pair reach, and the search examined ten times the balls it needed to.
  const auto max_cells = static_cast<std::int64_t>(32 * particles.size() + 4096);
  for (;;) {
    for (int a = 0; a < 3; ++a)
      grid.dims[static_cast<std::size_t>(a)] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor((high[a] - low[a]) / grid.cell_size)) + 1);
    if (grid.dims[0] * grid.dims[1] * grid.dims[2] <= max_cells) break;
    grid.cell_size *= 1.25;
  }
  return grid;
}
}  // namespace

void NeighbourSearch::rebuild_pairs(const Particles& particles) {
  const std::size_t pairs_before = pair_first_.size();  // the work estimate for the thread count
  pair_first_.clear();
  pair_second_.clear();
  const std::size_t n = particles.size();
  if (n < 2) return;
  const Grid grid = make_grid(particles, skin_);
  const std::size_t cell_count = static_cast<std::size_t>(grid.dims[0] * grid.dims[1] * grid.dims[2]);
  std::vector<std::size_t>& ball_cell = ball_cell_;  // a member: no allocation once grown
  resize_column(ball_cell, n);
  fill_column(cell_start_, cell_count + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3& p = particles.position[i];
    ball_cell[i] = grid.flat(grid.cell(p, 0), grid.cell(p, 1), grid.cell(p, 2));
    ++cell_start_[ball_cell[i] + 1];
  }
  for (std::size_t c = 0; c < cell_count; ++c) cell_start_[c + 1] += cell_start_[c];
  fill_column(cell_balls_, n, 0);
  copy_into_column(cell_cursor_, cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_balls_[static_cast<std::size_t>(cell_cursor_[ball_cell[i]]++)] = static_cast<std::int32_t>(i);
  // The balls' positions and radii copied in cell order: the cells x = lo..hi
  // of one (y, z) row are then one contiguous run, read straight through.
  // Pairs come out in the same order as cell by cell, ball by ball.
  resize_column(cell_sorted_, n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto j = static_cast<std::size_t>(cell_balls_[k]);
    const Vector3& q = particles.position[j];
    cell_sorted_[k] = {q.x(), q.y(), q.z(), particles.radius[j]};
  }
  const int threads = thread_count_for(std::max(n, pairs_before));
  thread_firsts_.resize(std::max<std::size_t>(thread_firsts_.size(), static_cast<std::size_t>(threads)));
  thread_seconds_.resize(thread_firsts_.size());
  const std::array<double, 4>* sorted = cell_sorted_.data();
  const std::int32_t* sorted_index = cell_balls_.data();
  const std::int32_t* start = cell_start_.data();
  const double skin = skin_;
  std::uint64_t examined = 0;  // candidate balls looked at: the search's work, linear in n when all is well
#pragma omp parallel num_threads(threads) reduction(+ : examined)
  {
    // The thread's lists as vectors of its own, swapped out of the members (whose storage they keep
    // from rebuild to rebuild): the members' headers share a cache line, and each push_back writing
    // its end pointer there moved the line between the cores (false sharing: on two threads the
    // search ran no faster than on one, bench/RESULTS.md, issue 8, session 7).
    std::vector<std::int32_t> first, second;
    first.swap(thread_firsts_[static_cast<std::size_t>(omp_get_thread_num())]);
    second.swap(thread_seconds_[static_cast<std::size_t>(omp_get_thread_num())]);
    first.clear();
    second.clear();
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      const Vector3& p = particles.position[i];
      const double px = p.x(), py = p.y(), pz = p.z();
      const double ri = particles.radius[i];
      const double reach = 2.0 * ri + skin;  // partners are no larger than ball i
      std::int64_t lo[3], hi[3];
      for (int a = 0; a < 3; ++a) {
        lo[a] = grid.cell(p - Vector3::Constant(reach), a);
        hi[a] = grid.cell(p + Vector3::Constant(reach), a);
      }
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
        for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
          const std::int32_t row_end = start[grid.flat(hi[0], y, z) + 1];
          examined += static_cast<std::uint64_t>(row_end - start[grid.flat(lo[0], y, z)]);
          for (std::int32_t k = start[grid.flat(lo[0], y, z)]; k < row_end; ++k) {
            const std::array<double, 4>& b = sorted[k];
            const double rj = b[3];
            const auto j = static_cast<std::size_t>(sorted_index[k]);
            const double cutoff = ri + rj + skin;
            const double dx = b[0] - px, dy = b[1] - py, dz = b[2] - pz;
            // Ball j no larger than i (ties by index), and within reach: evaluated without branches,
            // since random radii make the first test a coin toss for the branch predictor.
            const bool partner = (rj < ri) | ((rj == ri) & (j > i));
            const bool near = dx * dx + dy * dy + dz * dz < cutoff * cutoff;
            if (!(partner & near)) continue;
            first.push_back(static_cast<std::int32_t>(i));
            second.push_back(static_cast<std::int32_t>(j));
          }
        }
    }
    first.swap(thread_firsts_[static_cast<std::size_t>(omp_get_thread_num())]);
    second.swap(thread_seconds_[static_cast<std::size_t>(omp_get_thread_num())]);
  }
  candidate_checks_ = examined;
  auto& firsts = thread_firsts_;
  auto& seconds = thread_seconds_;
  std::size_t total = 0;
  for (int t = 0; t < threads; ++t) total += firsts[static_cast<std::size_t>(t)].size();
  reserve_with_headroom(pair_first_, total);
  reserve_with_headroom(pair_second_, total);
  for (int t = 0; t < threads; ++t) {
    pair_first_.insert(pair_first_.end(), firsts[static_cast<std::size_t>(t)].begin(), firsts[static_cast<std::size_t>(t)].end());
    pair_second_.insert(pair_second_.end(), seconds[static_cast<std::size_t>(t)].begin(), seconds[static_cast<std::size_t>(t)].end());
  }
}

namespace {
// Appends ball i's wall candidates, in (wall, triangle) order whatever the
// query returned, so that a list made anew equals the kept one in order.
void list_wall_candidates(const Vector3& p, double reach, const std::vector<Wall>& walls, std::vector<std::int32_t>& triangles,
                          std::vector<WallCandidate>& out) {
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    if (!wall.active) continue;
    if (wall.kind == Wall::Kind::plane) {
      if ((p - wall.plane.point).dot(wall.plane.normal) < reach) out.push_back({static_cast<std::int32_t>(w), -1});
      continue;
    }
    triangles.clear();
    wall.mesh->index().query(p - Vector3::Constant(reach), p + Vector3::Constant(reach), triangles);  // once each
    const MeshGeometry& mesh = *wall.mesh;
    const std::size_t first = out.size();
    // Lower bounds of the distance first (bounding sphere, plane; margins far above rounding), the exact distance last.
    const double slack = 1e-12 * (reach + p.cwiseAbs().maxCoeff());
    for (const std::int32_t t : triangles) {
      const auto k = static_cast<std::size_t>(t);
      const double sphere_reach = reach + slack + mesh.bound_radius(k);
      if ((p - mesh.bound_centre(k)).squaredNorm() >= sphere_reach * sphere_reach) continue;
      if (std::abs((p - mesh.bound_centre(k)).dot(mesh.normal(k))) >= reach + slack) continue;
      if (distance_to_triangle(mesh, t, p) < reach) out.push_back({static_cast<std::int32_t>(w), t});
    }
    // The few kept in triangle order (the query's is the cells').
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
              [](const WallCandidate& a, const WallCandidate& b) { return a.triangle < b.triangle; });
  }
}
}  // namespace

void NeighbourSearch::rebuild_wall_candidates(const Particles& particles, const std::vector<Wall>& walls) {
  const std::size_t n = particles.size();
  bool walls_changed = wall_active_.size() != walls.size();
  wall_active_.resize(walls.size());
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const std::uint8_t active = walls[w].active ? 1 : 0;
    walls_changed = walls_changed || wall_active_[w] != active;
    wall_active_[w] = active;
  }
  const bool list_all = wall_reference_.size() != n || wall_offsets_.size() != n + 1 || walls_changed || wall_skin_ != skin_;
  if (list_all) fill_column(wall_reference_, n, Vector3(Vector3::Zero()));
  wall_skin_ = skin_;
  const double limit_squared = 0.25 * skin_ * skin_;
  const int threads = thread_count_for(std::max(n, wall_candidates_.size()));
  // Each thread's candidates and triangle scratch, and the offsets, in members kept from the last
  // rebuild: no allocation once they have grown.
  std::vector<WallListingScratch>& per_thread = thread_wall_listings_;
  if (per_thread.size() < static_cast<std::size_t>(threads)) per_thread.resize(static_cast<std::size_t>(threads));
  for (WallListingScratch& scratch : per_thread) scratch.candidates.clear();  // a team smaller than asked for leaves none stale
  std::vector<std::int32_t>& counts = spare_wall_offsets_;
  fill_column(counts, n + 1, 0);
  std::size_t listed = 0;
#pragma omp parallel num_threads(threads) reduction(+ : listed)
  {
    // The thread's vectors swapped onto its own stack while it fills them: their headers side by
    // side in per_thread would share a cache line between the threads (as above).
    WallListingScratch& mine = per_thread[static_cast<std::size_t>(omp_get_thread_num())];
    std::vector<WallCandidate> out;
    std::vector<std::int32_t> triangles;
    out.swap(mine.candidates);
    triangles.swap(mine.triangles);
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      const Vector3& p = particles.position[i];
      const std::size_t before = out.size();
      if (list_all || (p - wall_reference_[i]).squaredNorm() > limit_squared) {
        list_wall_candidates(p, particles.radius[i] + skin_, walls, triangles, out);
        wall_reference_[i] = p;
        ++listed;
      } else {
        const auto kept = wall_candidates(i);
        out.insert(out.end(), kept.begin(), kept.end());
      }
      counts[i + 1] = static_cast<std::int32_t>(out.size() - before);
    }
    mine.candidates.swap(out);
    mine.triangles.swap(triangles);
  }
  wall_listings_ = listed;
  for (std::size_t i = 0; i < n; ++i) counts[i + 1] += counts[i];
  wall_offsets_.swap(counts);
  wall_candidates_.clear();
  reserve_with_headroom(wall_candidates_, static_cast<std::size_t>(wall_offsets_[n]));
  for (int t = 0; t < threads; ++t) {
    const std::vector<WallCandidate>& chunk = per_thread[static_cast<std::size_t>(t)].candidates;
    wall_candidates_.insert(wall_candidates_.end(), chunk.begin(), chunk.end());
  }
}

void NeighbourSearch::on_permute(const std::vector<std::int32_t>& kept) {
  if (wall_offsets_.size() != wall_reference_.size() + 1) return;  // never listed: the next rebuild lists every ball
  std::vector<std::int32_t>& offsets = spare_wall_offsets_;  // rebuild_wall_candidates' spare, free between rebuilds
  std::vector<WallCandidate>& candidates = spare_wall_candidates_;
  resize_column(offsets, kept.size() + 1);
  offsets[0] = 0;
  candidates.clear();
  reserve_with_headroom(candidates, wall_candidates_.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const auto list = wall_candidates(static_cast<std::size_t>(kept[i]));
    candidates.insert(candidates.end(), list.begin(), list.end());
    offsets[i + 1] = static_cast<std::int32_t>(candidates.size());
  }
  gather_column(wall_reference_, kept, spare_wall_reference_);
  wall_offsets_.swap(offsets);
  wall_candidates_.swap(candidates);
}

void NeighbourSearch::save_state(StateArchive& archive) const {
  archive.put_value("search/skin", skin_);
  archive.put("search/reference_positions", reference_positions_);
  archive.put("search/pair_first", pair_first_);
  archive.put("search/pair_second", pair_second_);
  archive.put_value("search/active_pair_count", static_cast<std::uint64_t>(active_pair_count_));
  archive.put("search/wall_offsets", wall_offsets_);
  archive.put("search/wall_candidates", wall_candidates_);
  archive.put("search/wall_reference", wall_reference_);
  archive.put("search/wall_active", wall_active_);
  archive.put_value("search/wall_skin", wall_skin_);
  archive.put_value("search/rebuild_count", rebuild_count_);
}

void NeighbourSearch::restore_state(const StateArchive& archive) {
  skin_ = archive.get_value<double>("search/skin");
  reference_positions_ = archive.get<Vector3>("search/reference_positions");
  pair_first_ = archive.get<std::int32_t>("search/pair_first");
  pair_second_ = archive.get<std::int32_t>("search/pair_second");
  active_pair_count_ = static_cast<std::size_t>(archive.get_value<std::uint64_t>("search/active_pair_count"));
  wall_offsets_ = archive.get<std::int32_t>("search/wall_offsets");
  wall_candidates_ = archive.get<WallCandidate>("search/wall_candidates");
  wall_reference_ = archive.get<Vector3>("search/wall_reference");
  wall_active_ = archive.get<std::uint8_t>("search/wall_active");
  wall_skin_ = archive.get_value<double>("search/wall_skin");
  rebuild_count_ = archive.get_value<std::uint64_t>("search/rebuild_count");
}

}  // namespace talus::dem
