// Contact parameters as the scene gives them: separate sets for ball-ball
// and ball-wall contacts (the paper found that necessary), per-material
// overrides, and which law parts are on. Viscous damping and the rolling
// spring are parts of the contact law chosen here, composed at compile time.
#pragma once

#include <string>
#include <vector>

namespace talus::dem {

enum class NormalDashpotMode {
  full,        // linear spring-dashpot; total normal force may turn slightly tensile before separation
  no_tension,  // total normal force clipped at zero
};

struct ContactFamilyParameters {
  double normal_stiffness = 1e8;   // N/m. ball-ball: stiffness of one ball (contact = two in series); ball-wall: the contact's
  double shear_stiffness = 1e8;    // N/m, same convention
  double friction = 0.5;           // Coulomb coefficient, |F_s| <= friction * F_n
  double youngs_modulus = 1e10;    // Pa (hertz). ball-wall: the wall's
  double poisson_ratio = 0.25;     // (hertz). ball-wall: the wall's
  double normal_damping_ratio = 0; // critical damping ratio beta_n (paper Eqs. 5-7)
  double shear_damping_ratio = 0;  // beta_s
  double rolling_friction = 0;     // mu_r of the rolling spring, M <= mu_r * R * F_n
};

struct MaterialContactProperties {
  double normal_stiffness = 0;  // N/m, > 0 overrides ball_ball.normal_stiffness for balls of this material
  double shear_stiffness = 0;   // N/m, likewise
  double youngs_modulus = 0;    // Pa, > 0 overrides ball_ball.youngs_modulus (hertz)
  double poisson_ratio = -1;    // >= 0 overrides ball_ball.poisson_ratio (hertz)
};

struct ContactSetup {
  std::string normal_law = "linear";              // see contact_model_registry()
  std::string tangential_law = "coulomb_spring";
  bool viscous_damping = false;
  NormalDashpotMode dashpot_mode = NormalDashpotMode::full;
  bool shear_damping_during_slip = true;
  bool rolling_spring = false;
  ContactFamilyParameters ball_ball, ball_wall;
  std::vector<MaterialContactProperties> materials;  // indexed by Particles::material; may be empty
};

// beta = -ln e / sqrt(pi^2 + ln^2 e): the damping ratio that gives restitution
// e for the linear spring-dashpot in full mode.
double damping_ratio_from_restitution(double restitution);
// e = exp(-pi beta / sqrt(1 - beta^2)), the inverse.
double restitution_from_damping_ratio(double damping_ratio);

}  // namespace talus::dem
