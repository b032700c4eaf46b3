// Sleeping balls held together by bonds (dem/sleeping.hpp): bonded balls sleep
// and wake as one group. A quiet ball does not fall asleep while a ball linked
// to it moves; a wake spreads along the bonds through the whole group, so no
// intact bond ever joins a sleeper to an awake ball (a sleeper is not
// integrated: bonded to an awake ball it was an anchor, and the bond could be
// stretched until it broke).
#include "test_bonds_support.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

std::size_t index_of_id(const Particles& p, std::int64_t id) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.id[i] == id) return i;
  FAIL("ball " << id << " not found");
  return 0;
}

// Intact bonds joining a sleeper to an awake ball.
std::size_t mixed_bonds(const Simulation& sim, const BondEffect& bonds) {
  const BallLinks links = bonds.ball_links();
  const std::uint8_t* asleep = sim.sleep_control()->asleep();
  std::size_t mixed = 0;
  for (std::size_t k = 0; k < links.count; ++k)
    mixed += links.holds[k] && asleep[static_cast<std::size_t>(links.first[k])] != asleep[static_cast<std::size_t>(links.second[k])];
  return mixed;
}

}  // namespace

TEST_CASE("Bonded balls fall asleep together and a ball hitting one wakes the whole bonded row", "[dem][sleep][bonds][fast]") {
  // A row of three bonded balls (r = 0.1 m) on a damped floor, and a fourth thrown at its end along
  // the floor at 2 m/s from 2 m away: it arrives after about 1.3 s, long after the row has slept
  // (quiet below 0.01 m/s for 0.2 s), hits ball 2 and pushes the row; ball 0, two bonds away from
  // the hit, must wake with it.
  const double r = 0.1;
  Particles particles;
  for (int k = 0; k < 3; ++k) particles.add(ball({2.0 * r * k, 0, r}, r));
  particles.add(ball({2.0 * r * 2 + 2.0, 0, r}, r, {-2.0, 0, 0}));
  std::vector<Wall> walls{make_plane_wall("floor", Vector3::Zero(), Vector3::UnitZ())};
  ContactSetup setup = linear_setup(1e5, 0.5);
  setup.viscous_damping = true;
  for (auto* family : {&setup.ball_ball, &setup.ball_wall}) family->normal_damping_ratio = family->shear_damping_ratio = 0.3;
  BondSettings bond_settings = contact_bonds(1e5, 1e6, 1e6);  // N/m, N, N: strong enough never to break here
  bond_settings.gap_tolerance = 1e-3;
  SimulationSettings settings;
  settings.time_step = 2e-4;
  settings.skin = 0.02;
  settings.sleep = SleepSettings{0.01, 0.2, 0.02};  // m/s, s, m/s
  Simulation sim(std::move(particles), std::move(walls), setup, effect_list(make_bond_effect(bond_settings), gravity()), settings);
  const BondEffect& bonds = bonds_of(sim);
  REQUIRE(bonds.bond_count() == 2);
  const double row_end_start = sim.particles().position[index_of_id(sim.particles(), 0)].x();
  bool row_slept = false;
  std::size_t worst_mixed = 0;
  double row_end_peak_speed = 0.0;
  for (int s = 0; s < 15000; ++s) {  // 3 s
    sim.step(false);
    worst_mixed = std::max(worst_mixed, mixed_bonds(sim, bonds));
    const std::uint8_t* asleep = sim.sleep_control()->asleep();
    const Particles& p = sim.particles();
    if (sim.time() < 1.0 && asleep[index_of_id(p, 0)] && asleep[index_of_id(p, 1)] && asleep[index_of_id(p, 2)]) row_slept = true;
    row_end_peak_speed = std::max(row_end_peak_speed, p.velocity[index_of_id(p, 0)].norm());
  }
  INFO("wakes " << sim.sleep_control()->wake_count() << ", sleeps " << sim.sleep_control()->sleep_count() << ", peak speed of ball 0 "
                << row_end_peak_speed << " m/s");
  CHECK(row_slept);
  CHECK(worst_mixed == 0);                           // never a sleeper bonded to an awake ball
  CHECK(sim.sleep_control()->wake_count() >= 3);     // the whole row woke
  CHECK(bonds.intact_count() == 2);                  // and moved as one, pushed by the hit
  CHECK(row_end_peak_speed > 0.1);
  CHECK(sim.particles().position[index_of_id(sim.particles(), 0)].x() < row_end_start - 0.01);
}

TEST_CASE("A quiet ball stays awake while a ball bonded to it moves, and sleeps with it once both are quiet", "[dem][sleep][bonds][fast]") {
  // The controller alone, with velocities set by hand: ball 1 moves (0.05 m/s, above the sleep
  // speed), ball 0 is quiet and bonded to it, ball 2 is quiet and free.
  Particles particles;
  for (int k = 0; k < 3; ++k) particles.add(ball({10.0 * k, 0, 0}, 0.1));
  particles.velocity[1] = Vector3(0.05, 0, 0);
  SleepControl control(SleepSettings{0.01, 0.2, 0.02}, particles.size());
  const NeighbourSearch search(0.1);  // never built: no pairs, no contacts
  const std::vector<std::uint8_t> touching;
  const std::int32_t first[] = {0}, second[] = {1};
  std::uint8_t holds[] = {1};
  const BallLinks links{first, second, holds, 1};
  const double dt = 1e-3;
  std::uint64_t step = 0;
  const auto run = [&](double seconds) {
    for (int s = 0; s < static_cast<int>(seconds / dt); ++s) control.update(particles, search, touching, {&links, 1}, dt, ++step);
  };
  run(0.5);
  CHECK(control.asleep()[2] == 1);  // the free quiet ball sleeps
  CHECK(control.asleep()[0] == 0);  // the bonded one waits for its partner
  CHECK(control.asleep()[1] == 0);
  particles.velocity[1].setZero();  // the partner stops: both fall asleep at the same check
  run(0.5);
  CHECK(control.asleep()[0] == 1);
  CHECK(control.asleep()[1] == 1);
  CHECK(control.sleep_count() == 3);
  // A broken bond links nothing: a new quiet ball 0 would sleep alone.
  holds[0] = 0;
  control.wake_all(particles);
  particles.velocity[1] = Vector3(0.05, 0, 0);
  run(0.5);
  CHECK(control.asleep()[0] == 1);
  CHECK(control.asleep()[1] == 0);
}
