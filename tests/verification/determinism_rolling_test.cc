// Determinism (same scene, same seed: bitwise identical state) and the rolling-resistance model
// (EPSD, Ai et al. 2011): a sphere stays put on a slope with tan(theta) < mu_r and rolls with
// a = 5/7 g (sin(theta) - mu_r cos(theta)) on a steeper one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "engine/core/random.h"
#include "tests/support/scenes.h"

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

#include "engine/scene/case_builder.h"

namespace sabodem::testing {
namespace {

// The structure and the boulders step on two threads at once: the state after every step must be
// exactly what one thread gives.
TEST(Determinism, TwoThreadsGiveTheSameStateAsOne) {
  CaseSettings c = paper_flume_case();
  c.flume.length_m = 1.4;
  c.flume.wall_height_m = 0.4;
  c.dam.upstream_face_x_m = 1.0;
  c.dam.column_elements = 4;
  c.dam.beam_elements = 1;
  c.boulders.count = 60;
  c.boulders.release_distance_m = 0.4;
  c.boulders.initial_velocity_mps = 2.0;
  c.flow.advancing_front = false;  // water everywhere: the flow acts on both halves
  std::vector<std::vector<Vec3>> states;
  for (int threads : {1, 2}) {
    c.numerics.threads = threads;
    auto scene = build_case(c);
    ASSERT_TRUE(scene.ok()) << scene.error().to_string();
    World& w = *scene->world;
    for (int i = 0; i < 60000; ++i) ASSERT_TRUE(w.step().ok());  // the boulders reach the dam
    EXPECT_GT(w.sample().structure_contacts + w.removed_downstream(), 0u);
    std::vector<Vec3> s = w.bodies().position;
    s.insert(s.end(), w.bodies().velocity.begin(), w.bodies().velocity.end());
    s.insert(s.end(), w.bodies().angular_velocity.begin(), w.bodies().angular_velocity.end());
    states.push_back(s);
  }
  ASSERT_EQ(states[0].size(), states[1].size());
  EXPECT_EQ(std::memcmp(states[0].data(), states[1].data(), states[0].size() * sizeof(Vec3)), 0);
}

}  // namespace
}  // namespace sabodem::testing
