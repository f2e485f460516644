// Determinism (same scene, same seed: bitwise identical state) and the rolling-resistance model
// (EPSD, Ai et al. 2011): a sphere stays put on a slope with tan(theta) < mu_r and rolls with
// a = 5/7 g (sin(theta) - mu_r cos(theta)) on a steeper one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "sabodem/engine/core/random.h"
#include "support/chute_scene.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

World make_pile(std::uint64_t seed) {
  ContactParams law;
  law.tangential_damping_ratio = 0.2;
  World w(settings(Vec3(1.5, 0.0, -9.7), 0.0), ContactLawTable(1, law));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  w.planes().push_back(Plane::half_space(Vec3(0.3, 0, 0), -Vec3::UnitX()));
  Random rng(seed);
  for (int i = 0; i < 150; ++i) {  // jittered lattice, 6 x 5 x 5, 35 mm apart: no overlaps
    const Vec3 site(0.03 + 0.035 * (i % 6), -0.07 + 0.035 * ((i / 6) % 5), 0.02 + 0.035 * (i / 30));
    add_sphere(w, site + Vec3(rng.uniform(-2e-3, 2e-3), rng.uniform(-2e-3, 2e-3), 0.0),
               rng.uniform(0.01, 0.015),
               Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 0)));
  }
  return w;
}

TEST(Determinism, SameSceneAndSeedGiveBitwiseIdenticalState) {
  World a = make_pile(42), b = make_pile(42), c = make_pile(43);
  for (World* w : {&a, &b, &c}) {
    const Status prepared = w->prepare();
    ASSERT_TRUE(prepared.ok()) << prepared.error().to_string();
    for (int i = 0; i < 20000; ++i) {
      const Status st = w->step();
      ASSERT_TRUE(st.ok()) << st.error().to_string();
    }
  }
  const auto same = [](const std::vector<Vec3>& x, const std::vector<Vec3>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(Vec3)) == 0;
  };
  EXPECT_TRUE(same(a.bodies().position, b.bodies().position));
  EXPECT_TRUE(same(a.bodies().velocity, b.bodies().velocity));
  EXPECT_TRUE(same(a.bodies().angular_velocity, b.bodies().angular_velocity));
  EXPECT_FALSE(same(a.bodies().position, c.bodies().position));  // the seed matters
  EXPECT_GT(a.neighbour_builds(), 5u);                           // histories went through rebuilds
}

double roll_on_slope(double theta_deg, double mu_r, double duration) {
  ContactParams law;
  law.rolling_friction = mu_r;
  law.rolling_damping_ratio = 0.3;
  const double th = deg_to_rad(theta_deg);
  const double dt = 2e-6, r = 0.0175;
  World w(settings(9.81 * Vec3(std::sin(th), 0, -std::cos(th)), dt), ContactLawTable(1, law));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  const double m = 2600.0 * 4.0 / 3.0 * kPi * r * r * r;
  const std::uint32_t s = add_sphere(w, Vec3(0, 0, r - m * 9.81 * std::cos(th) / 1e6), r);
  EXPECT_TRUE(w.prepare().ok());
  while (w.time() < duration) EXPECT_TRUE(w.step().ok());
  return w.bodies().velocity[s].x() / (w.time() - 0.5 * dt);  // mean acceleration
}

TEST(RollingResistance, HoldsBelowThresholdAndDeceleratesAbove) {
  const double mu_r = 0.1;  // threshold slope: tan(theta) = mu_r, 5.71 deg
  const double a_hold = roll_on_slope(4.0, mu_r, 0.3);
  std::printf("4 deg, mu_r 0.1: mean acceleration %.2e m/s^2 (holds)\n", a_hold);
  EXPECT_LT(std::abs(a_hold), 1e-3);
  const double th = deg_to_rad(11.4);
  const double want = 5.0 / 7.0 * 9.81 * (std::sin(th) - mu_r * std::cos(th));
  const double a_roll = roll_on_slope(11.4, mu_r, 0.5);
  std::printf("11.4 deg, mu_r 0.1: acceleration %.4f m/s^2, 5/7 g (sin - mu_r cos) = %.4f\n",
              a_roll, want);
  EXPECT_NEAR(a_roll, want, 0.01 * want);
}

}  // namespace
}  // namespace sabodem::testing

#include "sabodem/engine/scene/case_builder.h"

namespace sabodem::testing {
namespace {

// The state as bytes in id order (the broad phase reorders boulders; ids never change).
std::vector<Vec3> state_of(const BodyStore& b) {
  std::vector<Vec3> s;
  for (std::uint32_t id = 0, found = 0; found < b.size(); ++id) {
    const std::uint32_t i = b.index_of(id);
    if (i == UINT32_MAX) continue;
    ++found;
    for (const Vec3* v : {&b.position[i], &b.velocity[i], &b.angular_velocity[i]}) s.push_back(*v);
  }
  return s;
}

bool bitwise_equal(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

constexpr int kThreadCounts[] = {1, 2, 3, 8};

// Every thread owns a slab of boulders and the structure's loop runs beside them: the state
// after any step must be exactly what one thread gives (contact/pair_partition.h).
TEST(Determinism, AnyThreadCountGivesTheSameStateAsOne_SmallFlumeWithDam) {
  CaseSettings c = paper_flume_case();
  c.flume.length_m = 1.4;
  c.flume.wall_height_m = 0.4;
  c.dam.upstream_face_x_m = 1.0;
  c.dam.column_elements = 4;
  c.dam.beam_elements = 1;
  c.boulders.count = 60;
  c.boulders.release_distance_m = 0.4;
  c.boulders.initial_velocity_mps = 2.0;
  c.flow.advancing_front = false;  // water everywhere: the flow acts on all bodies
  std::vector<std::vector<Vec3>> states;
  for (int threads : kThreadCounts) {
    c.numerics.threads = threads;
    auto scene = build_case(c);
    ASSERT_TRUE(scene.ok()) << scene.error().to_string();
    World& w = *scene->world;
    ASSERT_EQ(w.threads(), threads);
    ASSERT_GT(w.time_step().inner_steps, 1) << "multi-rate";
    while (w.time() < 0.4) ASSERT_TRUE(w.step().ok());  // the boulders reach the dam
    EXPECT_GT(w.sample().structure_contacts + w.removed_downstream(), 0u);
    states.push_back(state_of(w.bodies()));
  }
  for (std::size_t k = 1; k < states.size(); ++k)
    EXPECT_TRUE(bitwise_equal(states[0], states[k])) << kThreadCounts[k] << " threads";
}

// The peer benchmark's chute (a packed bed on a periodic floor) and the paper's case as shipped
// (the gravel fed through the inlet, the hung dam, the water), 10 000 steps each.
TEST(Determinism, AnyThreadCountGivesTheSameStateAsOne_ChuteAndPaperCase) {
  std::vector<std::vector<Vec3>> chute;
  for (int threads : kThreadCounts) {
    auto w = bench::make_chute_world(1000, 7, threads);
    ASSERT_TRUE(w.ok()) << w.error().to_string();
    ASSERT_TRUE(w->prepare().ok());
    ASSERT_EQ(w->threads(), threads);
    for (int i = 0; i < 10000; ++i) ASSERT_TRUE(w->step().ok());
    if (threads > 1) {
      EXPECT_GT(w->crossing_fraction(), 0.0) << "pairs cross the threads' slabs";
    }
    chute.push_back(state_of(w->bodies()));
  }
  for (std::size_t k = 1; k < chute.size(); ++k)
    EXPECT_TRUE(bitwise_equal(chute[0], chute[k])) << "chute, " << kThreadCounts[k] << " threads";

  CaseSettings c = paper_flume_case();  // cases/flume-1-40.json
  c.boulders.supply_duration_s = 6.0;
  c.boulders.initial_velocity_mps = 2.0;
  c.flow.deposit_drag_factor = 0.1;
  for (PairContact* p :
       {&c.contact.boulder_boulder, &c.contact.boulder_wall, &c.contact.boulder_dam})
    p->of<LinearSpringDashpot>().rolling_friction = 0.25;
  c.output.end_time_s = 8.0;
  std::vector<std::vector<Vec3>> flume;
  for (int threads : kThreadCounts) {
    c.numerics.threads = threads;
    auto scene = build_case(c);
    ASSERT_TRUE(scene.ok()) << scene.error().to_string();
    for (int i = 0; i < 10000; ++i) ASSERT_TRUE(scene->world->step().ok());
    flume.push_back(state_of(scene->world->bodies()));
  }
  for (std::size_t k = 1; k < flume.size(); ++k)
    EXPECT_TRUE(bitwise_equal(flume[0], flume[k]))
        << "paper's case, " << kThreadCounts[k] << " threads";
}

}  // namespace
}  // namespace sabodem::testing
