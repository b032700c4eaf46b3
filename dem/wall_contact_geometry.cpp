// Ball-wall contact geometry; see the header for the one-contact-per-patch rule.
#include "dem/wall_contact_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace talus::dem {

TriangleClosestPoint closest_point_on_triangle(const Vector3& p, const Vector3& a, const Vector3& b, const Vector3& c) {
  const Vector3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, TriangleFeature::vertex, 0};
  const Vector3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, TriangleFeature::vertex, 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return {a + (d1 / (d1 - d3)) * ab, TriangleFeature::edge, 0};
  const Vector3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, TriangleFeature::vertex, 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return {a + (d2 / (d2 - d6)) * ac, TriangleFeature::edge, 2};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), TriangleFeature::edge, 1};
  const double denominator = 1.0 / (va + vb + vc);
  return {a + ab * (vb * denominator) + ac * (vc * denominator), TriangleFeature::face, 0};
}

double distance_to_triangle(const MeshGeometry& mesh, std::int32_t triangle, const Vector3& point) {
  const auto t = static_cast<std::size_t>(triangle);
  const auto closest = closest_point_on_triangle(point, mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2));
  return (point - closest.point).norm();
}

bool plane_contact(const PlaneWall& plane, const Vector3& centre, double radius, std::int32_t wall, WallContactGeometry& out) {
  const double distance = (centre - plane.point).dot(plane.normal);
  if (distance >= radius) return false;
  out = {wall, plane.normal, centre - distance * plane.normal, distance};
  return true;
}

namespace {
constexpr double cone_tolerance = 1e-10;  // relative, for the normal-cone tests

bool contains(const std::vector<std::int32_t>& values, std::int32_t value) {
  return std::find(values.begin(), values.end(), value) != values.end();
}

bool has_face_hit(const std::vector<MeshContactScratch::Hit>& hits, std::int32_t triangle) {
  for (const auto& hit : hits)
    if (hit.feature == TriangleFeature::face && hit.triangle == triangle) return true;
  return false;
}

Vector3 direction_or_normal(const Vector3& offset, double distance, const Vector3& fallback) {
  return distance > 0.0 ? Vector3(offset / distance) : fallback;
}

// A contact already emitted for this ball and mesh at the same point with the same normal: on a
// (nearly) flat patch, rounding classifies the closest points of the triangles around a shared
// vertex as face, edge or vertex hits that all pass their cone tests; they are one contact.
bool already_emitted(const std::vector<WallContactGeometry>& out, std::size_t first, const Vector3& point,
                     const Vector3& normal, double radius) {
  for (std::size_t k = first; k < out.size(); ++k)
    if ((out[k].point - point).norm() <= 1e-9 * radius && out[k].normal.dot(normal) > 1.0 - 1e-12) return true;
  return false;
}

// Edge contact valid: no neighbouring face touches, and the centre lies in the edge's normal cone.
bool edge_contact_valid(const MeshGeometry& mesh, const MeshContactScratch& scratch, std::int32_t edge, const Vector3& offset) {
  const auto [first, last] = mesh.edge_triangle_range(edge);
  const double tolerance = cone_tolerance * offset.norm();
  for (std::int32_t k = first; k < last; ++k) {
    const std::int32_t triangle = mesh.edge_triangles()[static_cast<std::size_t>(k)];
    if (has_face_hit(scratch.hits, triangle)) return false;
    for (int side = 0; side < 3; ++side)
      if (mesh.edge_of(static_cast<std::size_t>(triangle), side) == edge &&
          offset.dot(mesh.inward(static_cast<std::size_t>(triangle), side)) > tolerance)
        return false;
  }
  return true;
}

// Vertex contact valid: no incident face or accepted incident edge touches, and the centre is in the vertex's cone.
bool vertex_contact_valid(const MeshGeometry& mesh, const MeshContactScratch& scratch, std::int32_t vertex, const Vector3& offset) {
  const auto [first_triangle, last_triangle] = mesh.vertex_triangle_range(vertex);
  for (std::int32_t k = first_triangle; k < last_triangle; ++k) {
    const std::int32_t triangle = mesh.vertex_triangles()[static_cast<std::size_t>(k)];
    if (has_face_hit(scratch.hits, triangle)) return false;
    for (int side = 0; side < 3; ++side)
      if (contains(scratch.accepted_edges, mesh.edge_of(static_cast<std::size_t>(triangle), side))) {
        const auto& corners = mesh.mesh().triangles[static_cast<std::size_t>(triangle)];
        if (corners[static_cast<std::size_t>(side)] == vertex || corners[static_cast<std::size_t>((side + 1) % 3)] == vertex) return false;
      }
  }
  const Vector3& position = mesh.mesh().vertices[static_cast<std::size_t>(vertex)];
  const auto [first, last] = mesh.vertex_neighbour_range(vertex);
  for (std::int32_t k = first; k < last; ++k) {
    const Vector3 along = mesh.mesh().vertices[static_cast<std::size_t>(mesh.vertex_neighbours()[static_cast<std::size_t>(k)])] - position;
    if (offset.dot(along) > cone_tolerance * offset.norm() * along.norm()) return false;
  }
  return true;
}

// The candidates' triangles come from triangle_of(candidate).
template <class Candidate, class TriangleOf>
void collect_hits(const MeshGeometry& mesh, std::span<const Candidate> candidates, TriangleOf triangle_of, const Vector3& centre,
                  double radius, MeshContactScratch& scratch) {
  scratch.hits.clear();
  const TriangleMesh& m = mesh.mesh();
  // Cheap rejections first, each a lower bound of the distance with a margin far above rounding
  // (1e-12 of the coordinates' size, against errors of a few 1e-16), so that they only skip
  // triangles the exact test below would skip too (the hits, and the run, are the same bit for
  // bit): the bounding sphere (triangles beside the ball), then the plane (triangles of a steeper
  // or lower patch). Most candidates within the skin fail one of them.
  const double reach = radius + 1e-12 * (radius + centre.cwiseAbs().maxCoeff());
  for (const Candidate& candidate : candidates) {
    const std::int32_t triangle = triangle_of(candidate);
    const auto t = static_cast<std::size_t>(triangle);
    const double sphere_reach = reach + mesh.bound_radius(t);
    if ((centre - mesh.bound_centre(t)).squaredNorm() >= sphere_reach * sphere_reach) continue;
    if (std::abs((centre - mesh.bound_centre(t)).dot(mesh.normal(t))) >= reach) continue;
    const auto closest = closest_point_on_triangle(centre, mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2));
    const double distance_squared = (centre - closest.point).squaredNorm();
    if (distance_squared >= radius * radius) continue;
    std::int32_t feature_id = triangle;
    if (closest.feature == TriangleFeature::edge) feature_id = mesh.edge_of(t, closest.index);
    if (closest.feature == TriangleFeature::vertex) feature_id = m.triangles[t][static_cast<std::size_t>(closest.index)];
    scratch.hits.push_back({triangle, feature_id, closest.feature, static_cast<std::int8_t>(closest.index), closest.point,
                            std::sqrt(distance_squared)});
  }
}

// The contacts of the hits collected: every face hit, then the edge and vertex hits whose normal
// cone holds the centre and that no touching face or edge already covers.
void emit_contacts(const MeshGeometry& mesh, const Vector3& centre, double radius, std::int32_t wall,
                   std::vector<WallContactGeometry>& out, MeshContactScratch& scratch) {
  if (scratch.hits.empty()) return;
  scratch.accepted_edges.clear();
  scratch.accepted_vertices.clear();
  const std::size_t first_output = out.size();
  for (const auto& hit : scratch.hits) {  // faces: always, once per point
    if (hit.feature != TriangleFeature::face) continue;
    const Vector3 offset = centre - hit.point;
    const Vector3 face_normal = mesh.normal(static_cast<std::size_t>(hit.triangle));
    const Vector3 normal = offset.dot(face_normal) >= 0.0 ? face_normal : Vector3(-face_normal);
    bool duplicate = false;
    for (std::size_t k = first_output; k < out.size(); ++k)
      duplicate |= (out[k].point - hit.point).norm() <= 1e-9 * radius && out[k].normal.dot(normal) > 1.0 - 1e-12;
    if (!duplicate) out.push_back({wall, normal, hit.point, hit.distance});
  }
  for (const auto& hit : scratch.hits) {  // edges
    if (hit.feature != TriangleFeature::edge || contains(scratch.accepted_edges, hit.feature_id)) continue;
    const Vector3 offset = centre - hit.point;
    if (!edge_contact_valid(mesh, scratch, hit.feature_id, offset)) continue;
    scratch.accepted_edges.push_back(hit.feature_id);
    const Vector3 normal = direction_or_normal(offset, hit.distance, mesh.normal(static_cast<std::size_t>(hit.triangle)));
    if (!already_emitted(out, first_output, hit.point, normal, radius)) out.push_back({wall, normal, hit.point, hit.distance});
  }
  for (const auto& hit : scratch.hits) {  // vertices
    if (hit.feature != TriangleFeature::vertex || contains(scratch.accepted_vertices, hit.feature_id)) continue;
    const Vector3 offset = centre - hit.point;
    if (!vertex_contact_valid(mesh, scratch, hit.feature_id, offset)) continue;
    scratch.accepted_vertices.push_back(hit.feature_id);
    const Vector3 normal = direction_or_normal(offset, hit.distance, mesh.normal(static_cast<std::size_t>(hit.triangle)));
    if (!already_emitted(out, first_output, hit.point, normal, radius)) out.push_back({wall, normal, hit.point, hit.distance});
  }
}

}  // namespace

void mesh_contacts(const MeshGeometry& mesh, std::span<const std::int32_t> candidate_triangles, const Vector3& centre,
                   double radius, std::int32_t wall, std::vector<WallContactGeometry>& out, MeshContactScratch& scratch) {
  collect_hits(mesh, candidate_triangles, [](std::int32_t triangle) { return triangle; }, centre, radius, scratch);
  emit_contacts(mesh, centre, radius, wall, out, scratch);
}

void mesh_contacts(const MeshGeometry& mesh, std::span<const WallCandidate> candidates, const Vector3& centre, double radius,
                   std::int32_t wall, std::vector<WallContactGeometry>& out, MeshContactScratch& scratch) {
  collect_hits(mesh, candidates, [](const WallCandidate& candidate) { return candidate.triangle; }, centre, radius, scratch);
  emit_contacts(mesh, centre, radius, wall, out, scratch);
}

}  // namespace talus::dem
