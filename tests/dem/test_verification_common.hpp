// Shared helpers of the verification tests (test_verification_*.cpp): the
// engine against analytic solutions (free fall, linear and Hertz impacts,
// rolling and sliding, oblique impacts, rolling resistance by sag, energy).
#pragma once

#include "dem/contact_setup.hpp"
#include "dem/effects.hpp"
#include "dem/particles.hpp"
#include "dem/simulation.hpp"
#include "dem/walls.hpp"

#include <omp.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <numbers>
#include <utility>
#include <vector>

namespace talus::dem::verification {

inline constexpr double pi = std::numbers::pi;

// One- and two-ball scenes run on one thread: their steps are a few
// microseconds, and OpenMP barriers on a loaded machine would dominate
// (measured: 100x slower with 2 threads under load). Restores the count.
class SerialScope {
 public:
  SerialScope() : saved_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~SerialScope() { omp_set_num_threads(saved_); }
  SerialScope(const SerialScope&) = delete;
  SerialScope& operator=(const SerialScope&) = delete;

 private:
  int saved_;
};

inline BallDefinition ball(const Vector3& position, const Vector3& velocity, double radius, double density = 2650.0,
                           const Vector3& spin = Vector3::Zero()) {
  BallDefinition b;
  b.position = position;
  b.velocity = velocity;
  b.spin = spin;
  b.radius = radius;
  b.density = density;
  return b;
}

inline std::unique_ptr<Effect> gravity(const Vector3& acceleration) {
  EffectParameters g;
  g.vectors["acceleration"] = acceleration;
  return make_effect("gravity", g);
}

inline std::unique_ptr<Effect> rolling_resistance(double sag) {
  EffectParameters r;
  r.numbers["sag"] = sag;
  return make_effect("rolling_resistance", r);
}

inline std::vector<std::unique_ptr<Effect>> effects_of(std::unique_ptr<Effect> a = nullptr, std::unique_ptr<Effect> b = nullptr) {
  std::vector<std::unique_ptr<Effect>> out;
  if (a) out.push_back(std::move(a));
  if (b) out.push_back(std::move(b));
  return out;
}

inline double relative_error(double measured, double expected) { return std::abs(measured - expected) / std::abs(expected); }

// One impact followed step by step. `overlap` is the geometric overlap of the
// contact (< 0 while apart), `approach` the normal velocity of approach
// (> 0 towards the contact), `force` the contact's normal force now.
struct ImpactRecord {
  bool separated = false;
  double approach_in = 0, approach_out = 0;  // m/s, approach velocity before and after (out < 0: rebound)
  double restitution = 0;                    // -approach_out / approach_in
  double start = 0, end = 0;                 // s, overlap zero crossings, interpolated linearly
  double duration = 0;                       // s
  double peak_overlap = 0;                   // m
  double peak_force = 0;                     // N
  std::uint64_t steps = 0;
};

struct ImpactProbe {
  std::function<double(const Simulation&)> overlap, approach, force;
};

inline ImpactRecord run_impact(Simulation& sim, const ImpactProbe& probe, std::uint64_t max_steps) {
  ImpactRecord r;
  r.approach_in = probe.approach(sim);
  bool touched = false;
  double previous_overlap = probe.overlap(sim), previous_time = sim.time();
  // After separation the ball flies freely; a few more steps confirm it.
  std::uint64_t after = 0;
  for (std::uint64_t s = 0; s < max_steps; ++s) {
    sim.step();
    ++r.steps;
    const double overlap = probe.overlap(sim), time = sim.time();
    if (!touched && overlap > 0.0) {
      touched = true;
      r.start = previous_time + (time - previous_time) * (0.0 - previous_overlap) / (overlap - previous_overlap);
    }
    if (touched) {
      r.peak_overlap = std::max(r.peak_overlap, overlap);
      r.peak_force = std::max(r.peak_force, probe.force(sim));
      if (overlap <= 0.0 && previous_overlap > 0.0 && !r.separated) {
        r.separated = true;
        r.end = previous_time + (time - previous_time) * (0.0 - previous_overlap) / (overlap - previous_overlap);
      }
    }
    if (r.separated && ++after > 3) break;
    previous_overlap = overlap;
    previous_time = time;
  }
  r.approach_out = probe.approach(sim);
  r.restitution = -r.approach_out / r.approach_in;
  r.duration = r.end - r.start;
  return r;
}

// Ball 0 against wall 0, a plane whose normal points to the ball.
inline ImpactProbe ball_plane_probe(const Vector3& normal) {
  ImpactProbe p;
  p.overlap = [normal](const Simulation& s) {
    const Wall& w = s.walls()[0];
    return s.particles().radius[0] - (s.particles().position[0] - w.plane.point).dot(normal);
  };
  p.approach = [normal](const Simulation& s) { return -s.particles().velocity[0].dot(normal); };
  p.force = [](const Simulation& s) {
    const auto& table = s.contact_model().wall_contacts();
    return table.count[0] > 0 ? table.contacts_of(0)[0].normal_force : 0.0;
  };
  return p;
}

// Balls 0 and 1: the normal force is read off ball 1's summed force (no other loads).
inline ImpactProbe ball_ball_probe() {
  ImpactProbe p;
  p.overlap = [](const Simulation& s) {
    const auto& q = s.particles();
    return q.radius[0] + q.radius[1] - (q.position[1] - q.position[0]).norm();
  };
  p.approach = [](const Simulation& s) {
    const auto& q = s.particles();
    const Vector3 n = (q.position[1] - q.position[0]).normalized();
    return (q.velocity[0] - q.velocity[1]).dot(n);
  };
  p.force = [](const Simulation& s) {
    const auto& q = s.particles();
    const Vector3 n = (q.position[1] - q.position[0]).normalized();
    return q.force[1].dot(n);
  };
  return p;
}

}  // namespace talus::dem::verification
