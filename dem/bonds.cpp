// What the bond laws share: making the bonds at the release (gap tolerance,
// polygons, joint planes), following the balls when some are removed, the
// pair look-up the contact model uses to skip intact contact bonds, and the
// breakage records. The laws' forces are in bond_laws.cpp.
#include "dem/bonds.hpp"

#include "dem/neighbour_search.hpp"
#include "dem/parallel.hpp"
#include "dem/work_columns.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace talus::dem {

const char* break_mode_name(BreakMode mode) {
  switch (mode) {
    case BreakMode::tension: return "tension";
    case BreakMode::shear: return "shear";
    case BreakMode::bending: return "bending";
  }
  return "?";
}

bool BondPolygon::contains(const Vector3& point) const {
  bool inside = false;
  const std::size_t n = vertices.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = vertices[i];
    const Eigen::Vector2d& b = vertices[j];
    if ((a.y() > point.y()) != (b.y() > point.y()) &&
        point.x() < (b.x() - a.x()) * (point.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

BondEffect::BondEffect(const BondSettings& settings) : settings_(settings) {
  if (!(settings_.gap_tolerance >= 0.0) || !std::isfinite(settings_.gap_tolerance))
    throw std::invalid_argument("bonds.gap_tolerance must be a finite number >= 0 m");
  if (!std::isfinite(settings_.release_time) || settings_.release_time < 0.0)
    throw std::invalid_argument("bonds.release_time must be a finite number >= 0 s");
  for (const BondPolygon& polygon : settings_.polygons)
    if (polygon.vertices.size() < 3) throw std::invalid_argument("a bond polygon needs at least 3 vertices");
  for (JointPlane& joint : settings_.joints) {
    const double length = joint.normal.norm();
    if (!(length > 0.0) || !std::isfinite(length)) throw std::invalid_argument("a joint plane's normal must be non-zero");
    joint.normal /= length;
  }
}

bool BondEffect::selected(const Particles& p, std::size_t a, std::size_t b) const {
  const Vector3& x = p.position[a];
  const Vector3& y = p.position[b];
  if (!settings_.polygons.empty()) {
    const bool same_polygon = std::any_of(settings_.polygons.begin(), settings_.polygons.end(),
                                          [&](const BondPolygon& polygon) { return polygon.contains(x) && polygon.contains(y); });
    if (!same_polygon) return false;
  }
  for (const JointPlane& joint : settings_.joints) {
    const double side_a = (x - joint.point).dot(joint.normal), side_b = (y - joint.point).dot(joint.normal);
    if ((side_a > 0.0 && side_b < 0.0) || (side_a < 0.0 && side_b > 0.0)) return false;  // across the joint
  }
  return true;
}

// Once, at the release: every pair within the gap tolerance that the polygons and joints allow.
void BondEffect::prepare_pairs(const Particles& p, double time) {
  if (created_ || time < settings_.release_time) return;
  created_ = true;
  last_time_ = time;
  NeighbourSearch search(settings_.gap_tolerance + 4e-9 * std::max(p.max_radius(), 1e-300));
  if (p.size() >= 2) search.rebuild(p, {});
  for (std::size_t k = 0; k < search.pair_count(); ++k) {
    auto a = static_cast<std::size_t>(search.pair_first()[k]), b = static_cast<std::size_t>(search.pair_second()[k]);
    if (p.id[a] > p.id[b]) std::swap(a, b);
    const double distance = (p.position[b] - p.position[a]).norm(), radius_sum = p.radius[a] + p.radius[b];
    // Balls placed touching are apart by rounding (1e-16 relative): 1e-9 of the radii counts as touching.
    if (distance - radius_sum > settings_.gap_tolerance + 1e-9 * radius_sum || !selected(p, a, b)) continue;
    id_a_.push_back(p.id[a]);
    id_b_.push_back(p.id[b]);
    index_a_.push_back(static_cast<std::int32_t>(a));
    index_b_.push_back(static_cast<std::int32_t>(b));
    intact_.push_back(1);
    normal_force_.push_back(0.0);
    shear_force_.push_back(Vector3::Zero());
    previous_normal_.push_back((p.position[b] - p.position[a]) / distance);
    initialise_bond(id_a_.size() - 1, p, distance);
  }
  intact_count_ = initial_count_ = id_a_.size();
  intact_series_.push_back({time, intact_count_});
  rebuild_lookup();
}

void BondEffect::rebuild_lookup() {
  lookup_.clear();
  lookup_.reserve(id_a_.size());
  for (std::size_t k = 0; k < id_a_.size(); ++k)
    lookup_.push_back({{std::min(id_a_[k], id_b_[k]), std::max(id_a_[k], id_b_[k])}, static_cast<std::int32_t>(k)});
  std::sort(lookup_.begin(), lookup_.end());
  ++version_;
}

std::int32_t BondEffect::entry_of(std::int64_t id_a, std::int64_t id_b) const {
  const std::pair<std::int64_t, std::int64_t> key{std::min(id_a, id_b), std::max(id_a, id_b)};
  const auto found = std::lower_bound(lookup_.begin(), lookup_.end(), key, [](const auto& entry, const auto& k) { return entry.first < k; });
  return found != lookup_.end() && found->first == key ? found->second : -1;
}

// Bonds of removed balls go with them (their energy counted as released at breakage).
void BondEffect::on_permute(const std::vector<std::int32_t>& kept) {
  if (id_a_.empty()) return;
  std::int32_t largest = 0;
  for (std::size_t k = 0; k < index_a_.size(); ++k) largest = std::max({largest, index_a_[k], index_b_[k]});
  for (const std::int32_t old : kept) largest = std::max(largest, old);
  std::vector<std::int32_t>& new_index = new_index_;
  fill_column(new_index, static_cast<std::size_t>(largest) + 1, -1);
  for (std::size_t i = 0; i < kept.size(); ++i) new_index[static_cast<std::size_t>(kept[i])] = static_cast<std::int32_t>(i);
  const bool parallel = !disc_radius_.empty();
  std::size_t out = 0;
  for (std::size_t k = 0; k < id_a_.size(); ++k) {
    const std::int32_t a = new_index[static_cast<std::size_t>(index_a_[k])], b = new_index[static_cast<std::size_t>(index_b_[k])];
    if (a < 0 || b < 0) {  // its energy leaves with its balls: booked by the Simulation as removed
      if (intact_[k]) {
        --intact_count_;
        ++removed_with_balls_;
      }
      continue;
    }
    id_a_[out] = id_a_[k], id_b_[out] = id_b_[k], index_a_[out] = a, index_b_[out] = b, intact_[out] = intact_[k];
    normal_force_[out] = normal_force_[k], shear_force_[out] = shear_force_[k], previous_normal_[out] = previous_normal_[k];
    if (parallel) {
      disc_radius_[out] = disc_radius_[k], reference_distance_[out] = reference_distance_[k];
      twisting_moment_[out] = twisting_moment_[k], bending_moment_[out] = bending_moment_[k];
    }
    ++out;
  }
  if (out == id_a_.size()) return;
  for (auto* column : {&id_a_, &id_b_}) column->resize(out);
  for (auto* column : {&index_a_, &index_b_}) column->resize(out);
  intact_.resize(out);
  normal_force_.resize(out);
  shear_force_.resize(out);
  previous_normal_.resize(out);
  if (parallel) {
    disc_radius_.resize(out), reference_distance_.resize(out), twisting_moment_.resize(out), bending_moment_.resize(out);
  }
  rebuild_lookup();
  intact_series_.push_back({last_time_, intact_count_});
}

void BondEffect::break_bond(std::size_t bond, double time, const Vector3& point, BreakMode mode, double kept, double half_step_work) {
  dissipated_ += bond_energy(bond) - kept + half_step_work;
  intact_[bond] = 0;
  --intact_count_;
  breaks_.push_back({time, id_a_[bond], id_b_[bond], point, mode});
}

// Every intact bond evaluated (in parallel: each touches only its own columns), then the forces added and
// the breaks recorded in bond order.
void BondEffect::add_pair_forces(Particles& p, double time, double dt) {
  last_time_ = time;
  const std::size_t n = intact_.size();
  outcomes_.resize(n);
#pragma omp parallel for schedule(static) num_threads(thread_count_for(n))
  for (std::size_t bond = 0; bond < n; ++bond)
    if (intact_[bond]) outcomes_[bond] = evaluate(bond, p, dt);
  bool broke = false;
  for (std::size_t bond = 0; bond < n; ++bond) {
    if (!intact_[bond]) continue;
    const BondOutcome& o = outcomes_[bond];
    const auto a = static_cast<std::size_t>(index_a_[bond]), b = static_cast<std::size_t>(index_b_[bond]);
    p.force[a] += o.force;
    p.force[b] -= o.force;
    p.torque[a] += o.torque_a;
    p.torque[b] += o.torque_b;
    if (o.broken < 0) continue;
    break_bond(bond, time, o.point, static_cast<BreakMode>(o.broken), o.kept, o.half_step_work);
    broke = true;
  }
  if (broke) record_intact(time);
}

void BondEffect::record_intact(double time) {
  if (intact_series_.empty() || intact_series_.back().intact != intact_count_) intact_series_.push_back({time, intact_count_});
}

double BondEffect::elastic_energy(const Particles&) const {
  double energy = 0.0;
  for (std::size_t k = 0; k < intact_.size(); ++k)
    if (intact_[k]) energy += bond_energy(k);
  return energy;
}

Vector3 BondEffect::twisting_moment(std::size_t bond) const {
  return twisting_moment_.empty() ? Vector3::Zero() : twisting_moment_[bond];
}

Vector3 BondEffect::bending_moment(std::size_t bond) const {
  return bending_moment_.empty() ? Vector3::Zero() : bending_moment_[bond];
}

void BondEffect::save_state(StateArchive& archive, const std::string& prefix) const {
  archive.put(prefix + "id_a", id_a_);
  archive.put(prefix + "id_b", id_b_);
  archive.put(prefix + "index_a", index_a_);
  archive.put(prefix + "index_b", index_b_);
  archive.put(prefix + "intact", intact_);
  archive.put(prefix + "normal_force", normal_force_);
  archive.put(prefix + "shear_force", shear_force_);
  archive.put(prefix + "previous_normal", previous_normal_);
  archive.put(prefix + "disc_radius", disc_radius_);
  archive.put(prefix + "reference_distance", reference_distance_);
  archive.put(prefix + "twisting_moment", twisting_moment_);
  archive.put(prefix + "bending_moment", bending_moment_);
  archive.put_value(prefix + "last_time", last_time_);
  archive.put(prefix + "breaks", breaks_);
  archive.put(prefix + "intact_series", intact_series_);
  archive.put_value(prefix + "intact_count", static_cast<std::uint64_t>(intact_count_));
  archive.put_value(prefix + "initial_count", static_cast<std::uint64_t>(initial_count_));
  archive.put_value(prefix + "removed_with_balls", static_cast<std::uint64_t>(removed_with_balls_));
  archive.put_value(prefix + "dissipated", dissipated_);
  archive.put_value(prefix + "created", static_cast<std::uint8_t>(created_));
}

void BondEffect::restore_state(const StateArchive& archive, const std::string& prefix) {
  id_a_ = archive.get<std::int64_t>(prefix + "id_a");
  id_b_ = archive.get<std::int64_t>(prefix + "id_b");
  index_a_ = archive.get<std::int32_t>(prefix + "index_a");
  index_b_ = archive.get<std::int32_t>(prefix + "index_b");
  intact_ = archive.get<std::uint8_t>(prefix + "intact");
  normal_force_ = archive.get<double>(prefix + "normal_force");
  shear_force_ = archive.get<Vector3>(prefix + "shear_force");
  previous_normal_ = archive.get<Vector3>(prefix + "previous_normal");
  disc_radius_ = archive.get<double>(prefix + "disc_radius");
  reference_distance_ = archive.get<double>(prefix + "reference_distance");
  twisting_moment_ = archive.get<Vector3>(prefix + "twisting_moment");
  bending_moment_ = archive.get<Vector3>(prefix + "bending_moment");
  last_time_ = archive.get_value<double>(prefix + "last_time");
  breaks_ = archive.get<BondBreak>(prefix + "breaks");
  intact_series_ = archive.get<IntactCount>(prefix + "intact_series");
  intact_count_ = archive.get_value<std::uint64_t>(prefix + "intact_count");
  initial_count_ = archive.get_value<std::uint64_t>(prefix + "initial_count");
  removed_with_balls_ = archive.get_value<std::uint64_t>(prefix + "removed_with_balls");
  dissipated_ = archive.get_value<double>(prefix + "dissipated");
  created_ = archive.get_value<std::uint8_t>(prefix + "created") != 0;
  rebuild_lookup();
  ++version_;  // the contact model's view of the excluded pairs is refreshed
}

}  // namespace talus::dem
