// Registry of the composed contact laws: every valid combination of normal
// law, tangential law, viscous damping and rolling spring is instantiated
// here once, and chosen by name from the scene. Also resolves the scene's
// parameters into per-material-pair coefficients and the critical time step.
#include "dem/composed_contact_model.hpp"

#include <cmath>
#include <numbers>
#include <set>

namespace talus::dem {

double damping_ratio_from_restitution(double restitution) {
  if (!(restitution > 0.0 && restitution <= 1.0)) throw std::invalid_argument("restitution must be in (0, 1]");
  const double log_e = std::log(restitution);
  return -log_e / std::sqrt(std::numbers::pi * std::numbers::pi + log_e * log_e);
}

double restitution_from_damping_ratio(double beta) {
  if (!(beta >= 0.0 && beta < 1.0)) throw std::invalid_argument("damping ratio must be in [0, 1)");
  return std::exp(-std::numbers::pi * beta / std::sqrt(1.0 - beta * beta));
}

namespace {
double series(double a, double b) { return a * b / (a + b); }

struct MaterialElastic {
  double normal_stiffness, shear_stiffness, youngs_modulus, poisson_ratio;
};

MaterialElastic material_elastic(const ContactSetup& setup, std::size_t m) {
  MaterialElastic e{setup.ball_ball.normal_stiffness, setup.ball_ball.shear_stiffness, setup.ball_ball.youngs_modulus,
                    setup.ball_ball.poisson_ratio};
  if (m < setup.materials.size()) {
    const auto& o = setup.materials[m];
    if (o.normal_stiffness > 0) e.normal_stiffness = o.normal_stiffness;
    if (o.shear_stiffness > 0) e.shear_stiffness = o.shear_stiffness;
    if (o.youngs_modulus > 0) e.youngs_modulus = o.youngs_modulus;
    if (o.poisson_ratio >= 0) e.poisson_ratio = o.poisson_ratio;
  }
  return e;
}

double shear_modulus(double youngs, double poisson) { return youngs / (2.0 * (1.0 + poisson)); }

PairCoefficients family_coefficients(const ContactFamilyParameters& family) {
  PairCoefficients c;
  c.friction = family.friction;
  c.normal_damping_ratio = family.normal_damping_ratio;
  c.shear_damping_ratio = family.shear_damping_ratio;
  c.rolling_friction = family.rolling_friction;
  return c;
}
}  // namespace

ResolvedCoefficients resolve_coefficients(const ContactSetup& setup) {
  ResolvedCoefficients r;
  r.material_count = std::max<std::size_t>(1, setup.materials.size());
  const std::size_t M = r.material_count;
  r.ball_ball.resize(M * M);
  r.ball_wall.resize(M);
  for (std::size_t a = 0; a < M; ++a) {
    const MaterialElastic ea = material_elastic(setup, a);
    for (std::size_t b = 0; b < M; ++b) {
      const MaterialElastic eb = material_elastic(setup, b);
      PairCoefficients c = family_coefficients(setup.ball_ball);
      c.normal_stiffness = series(ea.normal_stiffness, eb.normal_stiffness);  // two balls in series
      c.shear_stiffness = series(ea.shear_stiffness, eb.shear_stiffness);
      c.effective_youngs = 1.0 / ((1 - ea.poisson_ratio * ea.poisson_ratio) / ea.youngs_modulus +
                                  (1 - eb.poisson_ratio * eb.poisson_ratio) / eb.youngs_modulus);
      c.effective_shear = 1.0 / ((2 - ea.poisson_ratio) / shear_modulus(ea.youngs_modulus, ea.poisson_ratio) +
                                 (2 - eb.poisson_ratio) / shear_modulus(eb.youngs_modulus, eb.poisson_ratio));
      r.ball_ball[a * M + b] = c;
    }
    PairCoefficients w = family_coefficients(setup.ball_wall);
    w.normal_stiffness = setup.ball_wall.normal_stiffness;
    w.shear_stiffness = setup.ball_wall.shear_stiffness;
    const double ew = setup.ball_wall.youngs_modulus, nw = setup.ball_wall.poisson_ratio;
    w.effective_youngs = 1.0 / ((1 - ea.poisson_ratio * ea.poisson_ratio) / ea.youngs_modulus + (1 - nw * nw) / ew);
    w.effective_shear = 1.0 / ((2 - ea.poisson_ratio) / shear_modulus(ea.youngs_modulus, ea.poisson_ratio) +
                               (2 - nw) / shear_modulus(ew, nw));
    r.ball_wall[a] = w;
  }
  for (auto* family : {&r.ball_ball, &r.ball_wall})
    for (PairCoefficients& c : *family) {
      c.normal_dashpot_per_root_mass = 2.0 * c.normal_damping_ratio * std::sqrt(c.normal_stiffness);
      c.shear_dashpot_per_root_mass = 2.0 * c.shear_damping_ratio * std::sqrt(c.shear_stiffness);
      c.hertz_dashpot_per_root_mass_radius = 2.0 * c.normal_damping_ratio * std::sqrt(2.0 * c.effective_youngs);
      c.mindlin_dashpot_per_root_mass_radius = 2.0 * c.shear_damping_ratio * std::sqrt(8.0 * c.effective_shear);
      c.half_shear_compliance = c.shear_stiffness > 0.0 ? 0.5 / c.shear_stiffness : 0.0;
    }
  return r;
}

double critical_time_step_for(const ContactSetup& setup, const ResolvedCoefficients& coefficients, const Particles& particles) {
  double step = std::numeric_limits<double>::infinity();
  const bool hertz = setup.normal_law == "hertz";
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const auto m = static_cast<std::size_t>(particles.material[i]) % coefficients.material_count;
    const double mass = particles.mass[i];
    if (hertz) {  // Rayleigh step: pi r sqrt(rho / G) / (0.1631 nu + 0.8766)
      const MaterialElastic e = material_elastic(setup, m);
      const double density = mass / (4.0 / 3.0 * std::numbers::pi * std::pow(particles.radius[i], 3));
      const double g = shear_modulus(e.youngs_modulus, e.poisson_ratio);
      step = std::min(step, std::numbers::pi * particles.radius[i] * std::sqrt(density / g) / (0.1631 * e.poisson_ratio + 0.8766));
      continue;
    }
    // PFC: sqrt(m / k) for translation and sqrt(I / (k r^2)) = sqrt(0.4 m / k) for rotation,
    // with k the stiffest spring the ball can meet: its own (ball-ball) or the wall contact's.
    const MaterialElastic e = material_elastic(setup, m);
    const double normal = std::max(e.normal_stiffness, coefficients.ball_wall[m].normal_stiffness);
    double shear = 0.0;
    if (setup.tangential_law != "none") shear = std::max(e.shear_stiffness, coefficients.ball_wall[m].shear_stiffness);
    step = std::min(step, std::sqrt(mass / normal));
    if (shear > 0.0) step = std::min(step, std::sqrt(0.4 * mass / shear));
  }
  return step;
}

namespace {
template <class Normal, class Tangential, bool Damped, bool Rolling>
ContactModelEntry entry() {
  return {Normal::name, Tangential::name, Damped, Rolling, [](const ContactSetup& setup) -> std::unique_ptr<ContactModel> {
            return std::make_unique<ComposedContactModel<ComposedLaw<Normal, Tangential, Damped, Rolling>>>(setup);
          }};
}

template <class Normal, class Tangential>
void add_variants(std::vector<ContactModelEntry>& registry) {
  registry.push_back(entry<Normal, Tangential, false, false>());
  registry.push_back(entry<Normal, Tangential, true, false>());
  registry.push_back(entry<Normal, Tangential, false, true>());
  registry.push_back(entry<Normal, Tangential, true, true>());
}
}  // namespace

const std::vector<ContactModelEntry>& contact_model_registry() {
  static const std::vector<ContactModelEntry> registry = [] {
    std::vector<ContactModelEntry> r;
#ifdef TALUS_MINIMAL_ENGINE  // bench/: only the undamped linear law, to price switched-off parts
    r.push_back(entry<LinearNormal, NoTangential, false, false>());
#else
    add_variants<LinearNormal, CoulombSpring>(r);
    add_variants<LinearNormal, NoTangential>(r);
    add_variants<HertzNormal, MindlinTangential>(r);
    add_variants<HertzNormal, NoTangential>(r);
#endif
    return r;
  }();
  return registry;
}

std::vector<std::string> normal_law_names() {
  std::set<std::string> names;
  for (const auto& e : contact_model_registry()) names.insert(e.normal_law);
  return {names.begin(), names.end()};
}

std::vector<std::string> tangential_law_names(const std::string& normal_law) {
  std::set<std::string> names;
  for (const auto& e : contact_model_registry())
    if (e.normal_law == normal_law) names.insert(e.tangential_law);
  return {names.begin(), names.end()};
}

namespace {
std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}
}  // namespace

std::unique_ptr<ContactModel> make_contact_model(const ContactSetup& setup) {
  for (const auto& e : contact_model_registry())
    if (e.normal_law == setup.normal_law && e.tangential_law == setup.tangential_law && e.viscous_damping == setup.viscous_damping &&
        e.rolling_spring == setup.rolling_spring)
      return e.make(setup);
  const auto normals = normal_law_names();
  if (std::find(normals.begin(), normals.end(), setup.normal_law) == normals.end())
    throw std::invalid_argument("unknown normal contact law '" + setup.normal_law + "'; valid: " + joined(normals));
  throw std::invalid_argument("tangential law '" + setup.tangential_law + "' cannot be combined with normal law '" +
                              setup.normal_law + "'; valid: " + joined(tangential_law_names(setup.normal_law)));
}

}  // namespace talus::dem
