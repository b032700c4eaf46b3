// Where a ball touches a wall: the closest point on a triangle (face, edge or
// vertex region) and the rule that gives one contact per touching patch of a
// mesh. A ball on a finely triangulated plane must feel exactly the force of
// the analytic plane, so a contact at an edge or a vertex is kept only if it
// is the closest point of every triangle around that feature (the direction
// to the ball centre lies in the feature's normal cone) and no neighbouring
// triangle already touches the ball with its face.
#pragma once

#include "dem/walls.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace talus::dem {

enum class TriangleFeature : std::uint8_t { face, edge, vertex };

struct TriangleClosestPoint {
  Vector3 point;
  TriangleFeature feature = TriangleFeature::face;
  int index = 0;  // edge k (corners k, k+1) or corner k
};

// Closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection 5.1.5).
TriangleClosestPoint closest_point_on_triangle(const Vector3& p, const Vector3& a, const Vector3& b, const Vector3& c);

// One geometric contact between a ball and a wall.
struct WallContactGeometry {
  std::int32_t wall = -1;
  Vector3 normal;      // unit, from the wall towards the ball centre
  Vector3 point;       // closest point on the wall, m
  double distance = 0; // from the wall point to the ball centre along normal, m (negative: centre behind a plane)
};

// Scratch space for mesh_contacts, one per thread.
struct MeshContactScratch {
  struct Hit {
    std::int32_t triangle;
    std::int32_t feature_id;  // edge id or vertex id; triangle id for a face
    TriangleFeature feature;
    std::int8_t local_index;
    Vector3 point;
    double distance;
  };
  std::vector<Hit> hits;
  std::vector<std::int32_t> accepted_edges, accepted_vertices;
  // Room for the triangles a ball touches at once on any mesh but a very fine one, so that the
  // first ball to touch a corner of many triangles does not make a step allocate.
  static constexpr std::size_t typical_capacity = 64;
  MeshContactScratch() {
    hits.reserve(typical_capacity);
    accepted_edges.reserve(typical_capacity);
    accepted_vertices.reserve(typical_capacity);
  }
};

// Appends the contacts of a ball (centre, radius) with the candidate triangles of one mesh.
void mesh_contacts(const MeshGeometry& mesh, std::span<const std::int32_t> candidate_triangles, const Vector3& centre,
                   double radius, std::int32_t wall, std::vector<WallContactGeometry>& out, MeshContactScratch& scratch);
// The same with the triangles of the search's candidate records (all of this mesh), read in place.
void mesh_contacts(const MeshGeometry& mesh, std::span<const WallCandidate> candidates, const Vector3& centre, double radius,
                   std::int32_t wall, std::vector<WallContactGeometry>& out, MeshContactScratch& scratch);

// Contact of a ball with a half-space plane, if it touches (distance < radius).
bool plane_contact(const PlaneWall& plane, const Vector3& centre, double radius, std::int32_t wall, WallContactGeometry& out);

// Distance from a point to a triangle of a mesh (used to select candidates).
double distance_to_triangle(const MeshGeometry& mesh, std::int32_t triangle, const Vector3& point);

}  // namespace talus::dem
