// The balls' state as a structure of arrays: one contiguous column per
// quantity, so the hot loops stream through memory. Optional per-ball data
// belongs to the effect or contact model that needs it, not here.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace talus::dem {

using Vector3 = Eigen::Vector3d;

struct BallDefinition {
  Vector3 position = Vector3::Zero();  // m
  Vector3 velocity = Vector3::Zero();  // m/s
  Vector3 spin = Vector3::Zero();      // angular velocity, rad/s
  double radius = 1.0;                 // m
  double density = 2650.0;             // kg/m^3
  std::int32_t material = 0;           // index into the contact setup's materials
};

struct Particles {
  std::vector<std::int64_t> id;        // stable identity: survives removal and reordering
  std::vector<Vector3> position;       // m
  std::vector<Vector3> velocity;       // m/s
  std::vector<Vector3> spin;           // rad/s
  std::vector<Vector3> force;          // N
  std::vector<Vector3> torque;         // N m
  std::vector<double> radius;          // m
  std::vector<double> mass;            // kg
  std::vector<double> inverse_mass;    // 1/kg
  std::vector<double> inverse_inertia; // 1/(kg m^2), sphere: I = 2/5 m r^2
  std::vector<std::int32_t> material;

  std::size_t size() const { return id.size(); }
  bool empty() const { return id.empty(); }

  // Appends a ball; m = rho 4/3 pi r^3, I = 2/5 m r^2. Returns its index.
  std::size_t add(const BallDefinition& ball);

  // One spare column of each type that permute gathers into (kept by the caller between calls,
  // so that a permutation allocates nothing once they have grown).
  struct ColumnSpares {
    std::vector<std::int64_t> ids;
    std::vector<Vector3> vectors;
    std::vector<double> scalars;
    std::vector<std::int32_t> materials;
  };

  // Keeps the balls at the given old indices, in that order (used to drop
  // removed balls and to sort balls spatially).
  void permute(const std::vector<std::int32_t>& kept_old_indices, ColumnSpares& spares);

  // The indices ordered by id (outputs list balls so, whatever the order in memory).
  std::vector<std::size_t> indices_by_id() const;

  double max_radius() const;
  double min_radius() const;

 private:
  std::int64_t next_id_ = 0;
};

double sphere_mass(double radius, double density);

// Pairs of balls held together (intact bonds): a sleeping ball's linked partners sleep and wake
// with it (dem/sleeping.hpp). The balls' current indices, and a flag per link (nullptr: every
// link holds).
struct BallLinks {
  const std::int32_t* first = nullptr;
  const std::int32_t* second = nullptr;
  const std::uint8_t* holds = nullptr;
  std::size_t count = 0;
};

}  // namespace talus::dem
