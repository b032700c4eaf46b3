// How the step assembles its forces, checked against the plain way of doing
// the same: gravity folded into the force reset (the engine starts each
// force computation from m g) against gravity added as an ordinary body
// force; the ball-ball contacts shared out among threads by touching pairs,
// and the ball-wall loop's blocks of equal work, against one thread. Each
// changes only the order of floating-point sums, so the runs agree to
// rounding, and every contact is evaluated exactly once.
#include "test_hard_support.hpp"

#include "dem/composed_contact_model.hpp"
#include "dem/parallel.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <algorithm>
#include <random>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {
// Gravity the general way: a body-force hook adding m g after the contacts.
class GravityAsBodyForce final : public Effect {
 public:
  std::string name() const override { return "gravity"; }
  unsigned hooks() const override { return hook_body_force; }
  void add_body_forces(Particles& p, const ActiveBalls& balls) override {
    for (std::size_t k = 0; k < balls.count; ++k) p.force[balls[k]] += p.mass[balls[k]] * Vector3(0, 0, -9.81);
  }
  double potential_energy(const Particles& p) const override {
    double energy = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) energy += p.mass[i] * 9.81 * p.position[i].z();
    return energy;
  }
};

// Declares gravity's uniform acceleration and, wrongly, the body-force hook as well.
class AccelerationAndBodyForce final : public Effect {
 public:
  std::string name() const override { return "both"; }
  unsigned hooks() const override { return hook_body_force; }
  std::optional<Vector3> uniform_acceleration() const override { return Vector3(0, 0, -9.81); }
};

// A loose heap of balls dropped into a box with a triangulated floor: ball-ball and ball-wall
// contacts, damping, rolling resistance; optionally with sleeping balls (the listed half-steps).
// Dense: columns of balls 0.88-0.94 m wide 1 m apart, every neighbour within reach from the start.
Simulation heap(std::size_t balls, std::unique_ptr<Effect> gravity_effect, int threads, bool sleeping, bool dense = false,
                std::uint32_t sort_interval = 0) {
  std::mt19937 random(5);
  std::uniform_real_distribution<double> radius(dense ? 0.44 : 0.3, dense ? 0.47 : 0.5), jitter(dense ? -0.02 : -0.1, dense ? 0.02 : 0.1);
  const double spacing = dense ? 1.0 : 1.05;
  Particles particles;
  const int per_side = 12;
  for (std::size_t i = 0; i < balls; ++i) {
    const auto layer = static_cast<double>(i / (per_side * per_side));
    const auto a = static_cast<double>((i / per_side) % per_side), b = static_cast<double>(i % per_side);
    particles.add(ball({0.5 + spacing * a + jitter(random), 0.5 + spacing * b + jitter(random), 0.6 + spacing * layer}, radius(random)));
  }
  const double side = spacing * per_side;
  std::vector<Wall> walls{make_mesh_wall("floor", mixed_diagonal_grid(8, 8, side / 8, 3)),
                          make_plane_wall("x0", {0, 0, 0}, {1, 0, 0}), make_plane_wall("x1", {side, 0, 0}, {-1, 0, 0}),
                          make_plane_wall("y0", {0, 0, 0}, {0, 1, 0}), make_plane_wall("y1", {0, side, 0}, {0, -1, 0})};
  SimulationSettings settings;
  settings.threads = threads;
  settings.skin = 0.2;
  settings.sort_interval = sort_interval;
  if (sleeping) settings.sleep = SleepSettings{0.2, 0.05, 0.3};
  ContactSetup setup = linear_setup(1e7);
  setup.viscous_damping = true;
  setup.ball_ball.normal_damping_ratio = 0.2;
  setup.ball_wall.normal_damping_ratio = 0.2;
  EffectParameters rolling;
  rolling.numbers["sag"] = 0.01;
  return Simulation(std::move(particles), std::move(walls), setup, effects_of(std::move(gravity_effect), make_effect("rolling_resistance", rolling)),
                    settings);
}

double largest_distance(const std::vector<Vector3>& a, const std::vector<Vector3>& b) {
  double largest = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) largest = std::max(largest, (a[i] - b[i]).norm());
  return largest;
}
}  // namespace

TEST_CASE("gravity folded into the force reset moves the balls as gravity added after the contacts", "[fast][effects]") {
  ThreadCountGuard guard;
  for (const bool sleeping : {false, true}) {
    Simulation folded = heap(300, gravity(), 1, sleeping);
    Simulation added = heap(300, std::make_unique<GravityAsBodyForce>(), 1, sleeping);
    // 0.3 s: the heap falls, lands and starts to settle (contacts on the floor and between balls).
    for (int block = 0; block < 30; ++block) {
      folded.run_steps(100);
      added.run_steps(100);
      INFO("sleeping " << sleeping << ", after " << folded.step_count() << " steps");
      REQUIRE(folded.last_step_tally().ball_ball_contacts == added.last_step_tally().ball_ball_contacts);
      // Only the order of the force sums differs (m g first, or last): rounding, 1e-16 relative,
      // grown by the collisions; 1e-9 m is far below any physical change and far above that.
      REQUIRE(largest_distance(folded.particles().position, added.particles().position) < 1e-9);
    }
    CHECK(folded.last_step_tally().ball_ball_contacts > 100);
    CHECK(folded.last_step_tally().ball_wall_contacts > 50);
    CHECK(std::abs(folded.energy().potential - added.energy().potential) < 1e-9 * std::abs(added.energy().potential));
  }
}

TEST_CASE("contacts shared out among two to four threads are each evaluated once, as on one thread", "[fast][effects]") {
  ThreadCountGuard guard;
  struct Block {
    std::size_t ball_ball = 0, ball_wall = 0, pairs = 0;
    std::vector<Vector3> positions;
  };
  // One run at a time: the thread count is the process's OpenMP setting, which each Simulation sets.
  const auto run = [](int threads) {
    // 3,000 balls: more than 4,096 listed pairs, so the ball-ball and ball-wall loops run on two threads.
    Simulation sim = heap(3000, gravity(), threads, false, true);
    std::vector<Block> blocks;
    for (int block = 0; block < 8; ++block) {
      sim.run_steps(50);
      blocks.push_back({sim.last_step_tally().ball_ball_contacts, sim.last_step_tally().ball_wall_contacts,
                        sim.neighbour_search().pair_count(), sim.particles().position});
    }
    return blocks;
  };
  // Threads 1.. add into buffers of their own, summed in thread order: three and four as well as two.
  const std::vector<Block> one = run(1);
  for (const int threads : {2, 3, 4}) {
    const std::vector<Block> many = run(threads);
    for (std::size_t block = 0; block < one.size(); ++block) {
      INFO(threads << " threads, after " << 50 * (block + 1) << " steps");
      REQUIRE(many[block].pairs >= minimum_parallel_work);
      REQUIRE(one[block].ball_ball == many[block].ball_ball);
      REQUIRE(one[block].ball_wall == many[block].ball_wall);
      REQUIRE(largest_distance(one[block].positions, many[block].positions) < 1e-9);
    }
  }
  CHECK(one.back().ball_ball > 1000);
}

TEST_CASE("from the prefetch threshold on, the ball-ball loop evaluates each contact once, as on one thread", "[fast][effects]") {
  ThreadCountGuard guard;
  // Enough balls that pass 2 prefetches the columns of the pairs ahead: the path that runs only
  // from the threshold on, here on one and two threads (and under CI's sanitizers).
  const std::size_t balls = touching_pair_prefetch_minimum_balls + 8;
  const auto run = [balls](int threads) {
    Simulation sim = heap(balls, gravity(), threads, false, true);
    sim.run_steps(400);  // the heap lands on the floor and settles into it
    REQUIRE(sim.particles().size() == balls);
    return std::make_pair(sim.last_step_tally().ball_ball_contacts, sim.particles().position);
  };
  const auto [one_contacts, one_positions] = run(1);
  const auto [two_contacts, two_positions] = run(2);
  CHECK(one_contacts > 1000);  // far more touching pairs than the prefetch distance
  REQUIRE(one_contacts == two_contacts);
  // Only the order of each ball's force sums differs between one and two threads: rounding.
  REQUIRE(largest_distance(one_positions, two_positions) < 1e-9);
}

TEST_CASE("the ball-wall loop's blocks are contiguous, cover every ball once and carry equal work", "[fast][effects]") {
  // Candidates bunched at the start, as in a block whose lowest layers touch the slope.
  std::vector<std::int32_t> offsets{0};
  for (std::size_t i = 0; i < 10000; ++i) offsets.push_back(offsets.back() + (i < 2000 ? 6 : 0));
  const std::size_t n = 10000, weight = detail::wall_candidate_work;
  const auto work = [&](std::size_t begin, std::size_t end) {
    return (end - begin) + weight * static_cast<std::size_t>(offsets[end] - offsets[begin]);
  };
  for (const std::size_t parts : {1u, 2u, 3u, 7u}) {
    INFO(parts << " blocks");
    CHECK(detail::balanced_ball_block_start(offsets.data(), n, 0, parts) == 0);
    CHECK(detail::balanced_ball_block_start(offsets.data(), n, parts, parts) == n);
    for (std::size_t part = 0; part < parts; ++part) {
      const std::size_t begin = detail::balanced_ball_block_start(offsets.data(), n, part, parts);
      const std::size_t end = detail::balanced_ball_block_start(offsets.data(), n, part + 1, parts);
      REQUIRE(begin <= end);
      // Each block's work is its share to within one ball's work (1 + 6 x weight).
      const double share = static_cast<double>(work(0, n)) / static_cast<double>(parts);
      CHECK(std::abs(static_cast<double>(work(begin, end)) - share) <= 1.0 + 6.0 * static_cast<double>(weight));
    }
  }
  // Two blocks: the first holds far fewer balls than half, since its balls carry the candidates.
  CHECK(detail::balanced_ball_block_start(offsets.data(), n, 1, 2) < 5000);
}

TEST_CASE("a listed loop's thread blocks hold the listed balls of each thread's ball block, in order, each once", "[fast][effects]") {
  // The rolling-resistance loop over the balls on a wall: each thread must visit exactly the listed
  // balls of its own block of the half-steps, so that the spins stay in its core's cache.
  std::mt19937 random(11);
  for (const std::size_t balls : {1u, 5u, 1000u, 10362u}) {
    std::vector<std::int32_t> listed;
    std::bernoulli_distribution chosen(0.1);
    for (std::size_t i = 0; i < balls; ++i)
      if (chosen(random) || i == 0 || i + 1 == balls) listed.push_back(static_cast<std::int32_t>(i));
    for (const std::size_t threads : {1u, 2u, 3u, 8u}) {
      INFO(balls << " balls, " << listed.size() << " listed, " << threads << " threads");
      std::size_t next = 0;  // the blocks follow one another: together the whole list, each entry once
      for (std::size_t thread = 0; thread < threads; ++thread) {
        const auto [begin, end] = listed_ball_block(listed.data(), listed.size(), balls, thread, threads);
        const auto [low, high] = ball_block(balls, thread, threads);
        REQUIRE(begin == next);
        REQUIRE(begin <= end);
        for (std::size_t k = begin; k < end; ++k) {
          CHECK(static_cast<std::size_t>(listed[k]) >= low);
          CHECK(static_cast<std::size_t>(listed[k]) < high);
        }
        next = end;
      }
      CHECK(next == listed.size());
    }
  }
}

TEST_CASE("the wall-contact loops visit the balls that can reach a wall: every ball with candidates or contacts", "[fast][effects]") {
  ThreadCountGuard guard;
  // One thread: the ball-wall loop and rolling resistance then run over this list alone, so a ball
  // missing from it would lose its wall contacts (the run above, against two threads, would part).
  Simulation sim = heap(1000, gravity(), 1, false);
  std::size_t largest_reach = 0;
  for (int block = 0; block < 20; ++block) {
    sim.run_steps(25);
    const WallContactTable& table = sim.contact_model().wall_contacts();
    const NeighbourSearch& search = sim.neighbour_search();
    INFO("after " << sim.step_count() << " steps");
    REQUIRE(table.reachable_listed);
    REQUIRE(std::is_sorted(table.reachable.begin(), table.reachable.end()));
    // Listed at the last rebuild (a ball that lost its candidates then may still be on it, until
    // the next); a ball gains contacts only from its candidates, kept until the next rebuild.
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      if (!search.wall_candidates(i).empty() || table.count[i] != 0) {
        INFO("ball " << i << ": " << search.wall_candidates(i).size() << " candidates, " << int{table.count[i]} << " contacts");
        REQUIRE(std::binary_search(table.reachable.begin(), table.reachable.end(), static_cast<std::int32_t>(i)));
      }
    largest_reach = std::max(largest_reach, table.reachable.size());
  }
  CHECK(sim.last_step_tally().ball_wall_contacts > 50);
  CHECK(largest_reach < sim.particles().size() / 2);  // the upper layers reach no wall: the loops skip them
}

TEST_CASE("the wall-contact table gives a ball a slot per wall candidate and none far from the walls", "[fast][effects]") {
  ThreadCountGuard guard;
  constexpr auto K = static_cast<std::size_t>(WallContactTable::capacity);
  // Sorted at every rebuild as well: the slots follow their balls through the permutations, also
  // those of a rebuild that removes balls and then sorts the rest.
  for (const std::uint32_t sort_interval : {0u, 1u}) {
    Simulation sim = heap(1000, gravity(), 2, false, false, sort_interval);
    std::size_t most_slots = 0, most_contacts = 0;
    for (int block = 0; block < 20; ++block) {
      if (block == 16) {
        std::vector<std::int64_t> ids;
        for (std::int64_t id = 0; id < 1000; id += 7) ids.push_back(id);  // the lowest layers among them, on the floor
        sim.remove_balls(ids, "test");
      }
      sim.run_steps(25);
      const WallContactTable& table = sim.contact_model().wall_contacts();
      const NeighbourSearch& search = sim.neighbour_search();
      const std::size_t n = sim.particles().size();
      INFO("sort interval " << sort_interval << ", after " << sim.step_count() << " steps");
      REQUIRE(table.count.size() == n);
      REQUIRE(table.first_slot.size() == n + 1);
      REQUIRE(static_cast<std::size_t>(table.first_slot.back()) == table.records.size());
      REQUIRE(std::is_sorted(table.first_slot.begin(), table.first_slot.end()));
      std::size_t contacts = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t candidates = search.wall_candidates(i).size(), slots = table.slots_of(i);
        INFO("ball " << i << ": " << candidates << " candidates, " << slots << " slots, " << int{table.count[i]} << " contacts");
        REQUIRE(table.count[i] <= slots);
        REQUIRE(slots <= K);
        REQUIRE(slots >= std::min(K, candidates));  // one contact per candidate at most: room for all
        REQUIRE((slots > 0) == std::binary_search(table.reachable.begin(), table.reachable.end(), static_cast<std::int32_t>(i)));
        for (const WallContactRecord& contact : table.contacts_of(i)) {
          REQUIRE(contact.wall >= 0);
          REQUIRE(static_cast<std::size_t>(contact.wall) < sim.walls().size());
          REQUIRE(std::abs(contact.normal.norm() - 1.0) < 1e-12);
        }
        contacts += table.count[i];
      }
      CHECK(contacts == sim.last_step_tally().ball_wall_contacts);
      most_slots = std::max(most_slots, table.records.size());
      most_contacts = std::max(most_contacts, contacts);
    }
    CHECK(most_contacts > 50);
    // The upper layers reach no wall and hold no slots: far less than capacity slots a ball.
    CHECK(most_slots * 4 < sim.particles().size() * K);
  }
}

TEST_CASE("an effect with a uniform acceleration and a body-force hook is refused, not half run", "[fast][effects]") {
  ThreadCountGuard guard;
  // The engine folds a uniform acceleration into the force reset and never calls that effect's
  // add_body_forces: declaring both would silently drop one of them.
  REQUIRE_THROWS_WITH(heap(10, std::make_unique<AccelerationAndBodyForce>(), 1, false),
                      Catch::Matchers::ContainsSubstring("'both' declares both a uniform acceleration and a body-force hook"));
  CHECK(gravity()->hooks() == 0u);  // gravity itself has no per-ball pass
}
