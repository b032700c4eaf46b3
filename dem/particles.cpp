// Ball construction and reordering for the structure-of-arrays state.
#include "dem/particles.hpp"

#include "dem/work_columns.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace talus::dem {

double sphere_mass(double radius, double density) {
  return density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}

std::size_t Particles::add(const BallDefinition& ball) {
  if (!(ball.radius > 0.0) || !std::isfinite(ball.radius)) {
    throw std::invalid_argument("ball radius must be a positive finite number");
  }
  if (!(ball.density > 0.0) || !std::isfinite(ball.density)) {
    throw std::invalid_argument("ball density must be a positive finite number");
  }
  const double m = sphere_mass(ball.radius, ball.density);
  id.push_back(next_id_++);
  position.push_back(ball.position);
  velocity.push_back(ball.velocity);
  spin.push_back(ball.spin);
  force.push_back(Vector3::Zero());
  torque.push_back(Vector3::Zero());
  radius.push_back(ball.radius);
  mass.push_back(m);
  inverse_mass.push_back(1.0 / m);
  inverse_inertia.push_back(1.0 / (0.4 * m * ball.radius * ball.radius));
  material.push_back(ball.material);
  return id.size() - 1;
}

void Particles::permute(const std::vector<std::int32_t>& kept, ColumnSpares& spares) {
  gather_column(id, kept, spares.ids);
  for (auto* column : {&position, &velocity, &spin, &force, &torque}) gather_column(*column, kept, spares.vectors);
  for (auto* column : {&radius, &mass, &inverse_mass, &inverse_inertia}) gather_column(*column, kept, spares.scalars);
  gather_column(material, kept, spares.materials);
}

double Particles::max_radius() const {
  return radius.empty() ? 0.0 : *std::max_element(radius.begin(), radius.end());
}

double Particles::min_radius() const {
  return radius.empty() ? 0.0 : *std::min_element(radius.begin(), radius.end());
}

std::vector<std::size_t> Particles::indices_by_id() const {
  std::vector<std::size_t> order(size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return id[a] < id[b]; });
  return order;
}

}  // namespace talus::dem
