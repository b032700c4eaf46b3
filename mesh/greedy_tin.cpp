// Greedy-insertion TIN (Garland and Heckbert 1995, "Fast polygonal
// approximation of terrains and height fields") on a CGAL constrained
// Delaunay triangulation with Projection_traits_xy_3: the triangulation is
// Delaunay in (x, y) and carries each vertex's elevation as z.
//
// Points are placed in the grid's integer index space (x = column, y = -row),
// so every predicate is exact on the same integers as the scan in
// grid_triangles.hpp, cells in a row or a column are exactly collinear, and no
// sliver triangle can appear; the world coordinates are put back when the
// mesh is built. The domain boundary (edges between valid cell centres that
// border a nodata quad or the raster edge, merged into straight runs) is
// inserted as constraints, so no triangle spans a nodata area. Constraints
// never cross (they meet only at cell centres), and a greedy point may split
// one; neither needs a constructed point, hence the intersection tag.
//
// Lazy updates: every face carries an id and its worst cell. Inserting a point
// in 2D never deletes a face; CGAL splits and flips faces in place, and every
// face it creates or changes ends up incident to the new vertex. So after an
// insertion exactly the faces around the new vertex get new ids (their old
// ids die) and are rescanned; heap entries of dead ids are skipped when
// popped. The invariant "live ids == faces" is checked after every insertion.
#include "mesh/greedy_tin.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Projection_traits_xy_3.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <queue>
#include <stdexcept>

namespace talus::mesh::detail {
namespace {

struct FaceInfo {
  std::int64_t id = -1;           // index into the live-id tables, -1 = none yet
  std::int32_t worst_cell = -1;   // cell index of the largest error inside, -1 = none
  bool in_domain = false;
};

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Traits = CGAL::Projection_traits_xy_3<Kernel>;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<std::int32_t, Traits>;
using InfoFaceBase = CGAL::Triangulation_face_base_with_info_2<FaceInfo, Traits>;
using FaceBase = CGAL::Constrained_triangulation_face_base_2<Traits, InfoFaceBase>;
using DataStructure = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Triangulation =
    CGAL::Constrained_Delaunay_triangulation_2<Traits, DataStructure, CGAL::No_constraint_intersection_requiring_constructions_tag>;
using FaceHandle = Triangulation::Face_handle;
using VertexHandle = Triangulation::Vertex_handle;
using Point = Traits::Point_2;  // a Kernel::Point_3

struct HeapEntry {
  double error = 0.0;  // m
  std::int64_t face_id = -1;
  bool operator<(const HeapEntry& other) const { return error < other.error; }
};

class GreedyInserter {
 public:
  GreedyInserter(const dem::HeightGrid& grid, const RasterDomain& domain, const GreedyTinSettings& settings)
      : grid_(grid), domain_(domain), settings_(settings), is_vertex_(grid.cell_count(), 0) {}

  GreedyTin run();

 private:
  Point cell_point(std::int32_t cell) const {
    const std::int64_t column = cell % grid_.width, row = cell / grid_.width;
    return Point(static_cast<double>(column), -static_cast<double>(row),
                 grid_.elevations[static_cast<std::size_t>(cell)]);
  }
  VertexHandle insert_cell(std::int32_t cell, FaceHandle hint);
  void insert_boundary();
  void insert_kept_cells();
  bool face_in_domain(FaceHandle face) const;
  void register_face(FaceHandle face);
  void rescan_around(VertexHandle vertex);
  void check_face_ids() const;
  std::vector<CellTriangle> domain_triangles() const;

  const dem::HeightGrid& grid_;
  const RasterDomain& domain_;
  const GreedyTinSettings& settings_;
  Triangulation triangulation_;
  std::vector<std::uint8_t> is_vertex_;     // per cell
  std::vector<FaceHandle> face_by_id_;
  std::vector<std::uint8_t> id_alive_;
  std::int64_t alive_count_ = 0;
  std::priority_queue<HeapEntry> heap_;     // only entries with error > tolerance
};

VertexHandle GreedyInserter::insert_cell(std::int32_t cell, FaceHandle hint) {
  const VertexHandle vertex = triangulation_.insert(cell_point(cell), hint);
  vertex->info() = cell;
  is_vertex_[static_cast<std::size_t>(cell)] = 1;
  return vertex;
}

// Boundary edges join neighbouring cell centres and separate a domain quad
// from a non-domain quad (or the outside). Straight runs of them, broken at
// every vertex with more than two boundary edges, become constraints.
void GreedyInserter::insert_boundary() {
  const int width = grid_.width, height = grid_.height;
  const auto horizontal = [&](int column, int row) {  // edge (column, row)-(column + 1, row)
    return domain_.quad(column, row - 1) != domain_.quad(column, row);
  };
  const auto vertical = [&](int column, int row) {  // edge (column, row)-(column, row + 1)
    return domain_.quad(column - 1, row) != domain_.quad(column, row);
  };
  const auto degree = [&](int column, int row) {
    return (column > 0 && horizontal(column - 1, row)) + (column < width - 1 && horizontal(column, row)) +
           (row > 0 && vertical(column, row - 1)) + (row < height - 1 && vertical(column, row));
  };
  const auto constrain = [&](int column_a, int row_a, int column_b, int row_b) {
    const VertexHandle a = insert_cell(static_cast<std::int32_t>(grid_.index(column_a, row_a)), FaceHandle());
    const VertexHandle b = insert_cell(static_cast<std::int32_t>(grid_.index(column_b, row_b)), a->face());
    triangulation_.insert_constraint(a, b);
  };
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width - 1;) {
      if (!horizontal(column, row)) { ++column; continue; }
      int end = column + 1;
      while (end < width - 1 && horizontal(end, row) && degree(end, row) == 2) ++end;
      constrain(column, row, end, row);
      column = end;
    }
  }
  for (int column = 0; column < width; ++column) {
    for (int row = 0; row < height - 1;) {
      if (!vertical(column, row)) { ++row; continue; }
      int end = row + 1;
      while (end < height - 1 && vertical(column, end) && degree(column, end) == 2) ++end;
      constrain(column, row, column, end);
      row = end;
    }
  }
}

void GreedyInserter::insert_kept_cells() {
  if (settings_.keep_cells == nullptr) return;
  FaceHandle hint;
  for (std::size_t cell = 0; cell < grid_.cell_count(); ++cell) {
    if ((*settings_.keep_cells)[cell] == 0 || domain_.cells[cell] == 0 || is_vertex_[cell] != 0) continue;
    hint = insert_cell(static_cast<std::int32_t>(cell), hint)->face();
  }
}

// Every triangle lies wholly inside or wholly outside the domain (its
// boundary is constrained), so the quad under the centroid decides. The
// centroid is taken in index space: sums of integers, exact.
bool GreedyInserter::face_in_domain(FaceHandle face) const {
  if (triangulation_.is_infinite(face)) return false;
  std::int64_t column_sum = 0, row_sum = 0;
  for (int corner = 0; corner < 3; ++corner) {
    const std::int64_t cell = face->vertex(corner)->info();
    column_sum += cell % grid_.width;
    row_sum += cell / grid_.width;
  }
  return domain_.quad(scan_detail::floor_divide(column_sum, 3), scan_detail::floor_divide(row_sum, 3));
}

void GreedyInserter::register_face(FaceHandle face) {
  FaceInfo& info = face->info();
  info.id = static_cast<std::int64_t>(face_by_id_.size());
  face_by_id_.push_back(face);
  id_alive_.push_back(1);
  ++alive_count_;
  info.in_domain = face_in_domain(face);
  info.worst_cell = -1;
  if (!info.in_domain) return;
  double worst_error = 0.0;  // m
  const CellTriangle corners = {face->vertex(0)->info(), face->vertex(1)->info(), face->vertex(2)->info()};
  scan_triangle(grid_, corners, [&](std::int32_t cell, double interpolated) {
    if (is_vertex_[static_cast<std::size_t>(cell)] != 0) return;
    const double error = std::abs(grid_.elevations[static_cast<std::size_t>(cell)] - interpolated);
    if (error > worst_error) {
      worst_error = error;
      info.worst_cell = cell;
    }
  });
  if (worst_error > settings_.tolerance) heap_.push({worst_error, info.id});
}

void GreedyInserter::rescan_around(VertexHandle vertex) {
  const auto first = triangulation_.incident_faces(vertex);
  auto face = first;
  do {
    const std::int64_t old_id = face->info().id;
    if (old_id >= 0 && id_alive_[static_cast<std::size_t>(old_id)] != 0) {
      id_alive_[static_cast<std::size_t>(old_id)] = 0;
      --alive_count_;
    }
    register_face(face);
  } while (++face != first);
}

void GreedyInserter::check_face_ids() const {
  if (alive_count_ != static_cast<std::int64_t>(triangulation_.tds().number_of_faces())) {
    throw std::logic_error("greedy TIN: a face changed away from the new vertex; lazy updates are unsound");
  }
}

std::vector<CellTriangle> GreedyInserter::domain_triangles() const {
  std::vector<CellTriangle> triangles;
  for (const FaceHandle face : triangulation_.finite_face_handles()) {
    if (!face->info().in_domain) continue;
    triangles.push_back({face->vertex(0)->info(), face->vertex(1)->info(), face->vertex(2)->info()});
  }
  return triangles;
}

GreedyTin GreedyInserter::run() {
  GreedyTin result;
  insert_boundary();
  insert_kept_cells();
  for (const FaceHandle face : triangulation_.all_face_handles()) register_face(face);
  while (!heap_.empty()) {
    const HeapEntry entry = heap_.top();
    heap_.pop();
    if (id_alive_[static_cast<std::size_t>(entry.face_id)] == 0) continue;
    // All faces, infinite ones included: an upper bound on the triangles that
    // costs O(1) (Triangulation_2::number_of_faces walks the convex hull).
    if (alive_count_ + 2 > settings_.max_triangle_count) {
      result.tolerance_met = false;
      break;
    }
    const FaceHandle face = face_by_id_[static_cast<std::size_t>(entry.face_id)];
    rescan_around(insert_cell(face->info().worst_cell, face));
    check_face_ids();
    ++result.inserted_point_count;
  }
  result.triangles = domain_triangles();
  return result;
}

}  // namespace

GreedyTin greedy_tin(const dem::HeightGrid& grid, const RasterDomain& domain, const GreedyTinSettings& settings) {
  if (!(settings.tolerance > 0.0)) throw std::invalid_argument("greedy TIN: the tolerance must be > 0 m");
  GreedyInserter inserter(grid, domain, settings);
  return inserter.run();
}

}  // namespace talus::mesh::detail
