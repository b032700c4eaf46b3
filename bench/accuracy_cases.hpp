// The analytic cases of the accuracy–cost study (`talus bench accuracy`,
// issue 8): four one- or two-ball scenes with an exact answer, built with the
// engine's own API like the verification tests of tests/dem/ (whose
// derivations they follow), run with the time step, skin and contact
// parameters of the scene under study, so that the study can show how each
// knob moves their error:
//   - restitution of a ball dropped on a plane and of a head-on ball–ball
//     impact (linear spring-dashpot in full mode, paper Eqs. 5-8):
//     e = exp(-pi beta / sqrt(1 - beta^2)), tests/dem/test_verification_restitution.cpp;
//   - a ball rolling down an incline: a = 5/7 g sin(theta),
//     tests/dem/test_verification_incline.cpp;
//   - rolling resistance by sag on flat ground (paper Eqs. 9-16): stopping
//     distance v0^2 / (2 a), a = 2/7 g c_rr / (r_rr - 0.4 r),
//     tests/dem/test_verification_rolling_resistance.cpp.
// Depends on the engine only (no configuration types): the pipeline fills the
// settings from the resolved scene.
#pragma once

#include <string>
#include <vector>

namespace talus::bench {

// What the cases take from the scene under study (SI units).
struct AnalyticSettings {
  double safety_factor = 0.2;              // time step as a fraction of the critical step
  double skin = 0.1;                       // m, Verlet skin
  double radius = 1.0;                     // m, of every ball
  double density = 2650.0;                 // kg/m³
  double wall_normal_stiffness = 1e8;      // N/m, of the ball–wall contact
  double wall_shear_stiffness = 1e8;       // N/m
  double ball_normal_stiffness = 1e8;      // N/m, of one ball (a contact is two in series)
  double ball_shear_stiffness = 1e8;       // N/m
  double wall_restitution = 0.5;           // e of a ball–wall impact (full dashpot)
  double ball_restitution = 0.5;           // e of a ball–ball impact
  double sag = 0.1;                        // m, rolling resistance by sag; 0: that case is left out
  double incline_degrees = 35.0;           // slope of the rolling case
  double impact_speed = 10.0;              // m/s, of the impacts
  double rolling_speed = 10.0;             // m/s, start of the rolling-resistance case
};

struct AnalyticResult {
  std::string name;         // e.g. "restitution_ball_wall"
  std::string quantity;     // what was measured, with its unit
  double measured = 0.0;
  double exact = 0.0;
  double relative_error = 0.0;  // |measured - exact| / |exact|; NaN when the case failed (e.g. the ball never separated)
  double wall_seconds = 0.0;
  unsigned long long steps = 0;
};

// Runs every case on one thread; each result's relative error is against the
// exact value named in the header comment.
std::vector<AnalyticResult> run_analytic_cases(const AnalyticSettings& settings);

}  // namespace talus::bench
