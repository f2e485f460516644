// Unit tests of engine pieces with exact expectations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "sabodem/engine/broad_phase/neighbour_grid.h"
#include "sabodem/engine/core/random.h"
#include "sabodem/engine/integrate/posture_matrix.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;

PairSet brute_force(const BodyStore& b, const Periodicity& per, double skin) {
  PairSet out;
  for (std::uint32_t i = 0; i < b.size(); ++i)
    for (std::uint32_t j = i + 1; j < b.size(); ++j) {
      if (b.shape[i] == Shape::kCylinder && b.shape[j] == Shape::kCylinder) continue;
      const double reach =
          NeighbourGrid::bounding_radius(b, i) + NeighbourGrid::bounding_radius(b, j) + skin;
      if (per.min_image(b.position[i] - b.position[j]).norm() < reach) out.insert({i, j});
    }
  return out;
}

PairSet listed(const ContactCache& c) {
  PairSet out;
  for (PairKind kind : {PairKind::kBoulderBoulder, PairKind::kBoulderCylinder})
    c.for_each_list(kind, [&](const auto& l) {
      for (std::size_t p = 0; p < l.size(); ++p)
        out.insert({std::min(l.a[p], l.b[p]), std::max(l.a[p], l.b[p])});
    });
  return out;
}

TEST(NeighbourGrid, FindsExactlyTheBruteForcePairs) {
  for (bool periodic : {false, true}) {
    World w(settings(Vec3::Zero(), 1e-5), ContactLawTable());
    Random rng(3);
    // a few fixed cylinders (structure first), then spheres of mixed sizes
    for (int k = 0; k < 5; ++k)
      add_cylinder(w, Vec3(rng.uniform(0, 0.5), rng.uniform(0, 0.2), rng.uniform(0, 0.2)),
                   Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 1.0), 0.0075, 0.03, false);
    for (int k = 0; k < 600; ++k)
      add_sphere(w, Vec3(rng.uniform(0, 0.5), rng.uniform(0, 0.2), rng.uniform(0, 0.2)),
                 rng.uniform(0.005, 0.02));
    Periodicity per;
    if (periodic) per.length_x = 0.5;
    NeighbourGrid grid(BroadPhaseSettings{0.004});
    ContactCache cache;
    // the build sorts the boulders by cell: the brute force runs on the store as it left it
    ASSERT_TRUE(grid.build(w.bodies(), {}, per, ContactLawTable(), cache).ok());
    EXPECT_EQ(listed(cache), brute_force(w.bodies(), per, 0.004)) << "periodic " << periodic;
    EXPECT_EQ(listed(cache).size(),
              cache.size(PairKind::kBoulderBoulder) + cache.size(PairKind::kBoulderCylinder))
        << "no pair listed twice";
    // boulder pairs come from their lower index, grouped by it in ascending order
    const auto& ss = cache.set<LinearSpringDashpot>()[PairKind::kBoulderBoulder];
    for (std::size_t p = 0; p < ss.size(); ++p) {
      EXPECT_LT(ss.a[p], ss.b[p]);
      if (p > 0) {
        EXPECT_LE(ss.a[p - 1], ss.a[p]);
      }
    }
  }
}

TEST(ContactCache, HistorySurvivesRebuildAndRemoval) {
  ContactParams law;
  WorldSettings s = settings(Vec3(0, 0, -9.81), 1e-5);
  s.remove_outside = true;
  s.domain.lo = Vec3(-1, -1, -1);
  s.domain.hi = Vec3(1, 1, 1);
  World w(s, ContactLawTable(1, law));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  const std::uint32_t a = add_sphere(w, Vec3(0, 0, 0.0175), 0.0175, Vec3(0.3, 0, 0));
  add_sphere(w, Vec3(0.5, 0, 0.5), 0.0175, Vec3(5, 0, 0));  // will fly out of the domain
  const std::uint32_t id_a = w.bodies().id[a];
  ASSERT_TRUE(w.prepare().ok());
  for (int i = 0; i < 3000; ++i) ASSERT_TRUE(w.step().ok());
  const auto shear_of_a = [&]() {
    const auto& l = w.contacts().set<LinearSpringDashpot>()[PairKind::kBoulderPlane];
    for (std::size_t p = 0; p < l.size(); ++p)
      if (w.bodies().id[l.a[p]] == id_a && l.touching[p]) return l.history[p].shear;
    return Vec3(Vec3::Zero());
  };
  const Vec3 before = shear_of_a();
  ASSERT_GT(before.norm(), 0.0);
  // step until the second sphere has left and been removed (a rebuild happened)
  const std::size_t builds = w.neighbour_builds();
  while (w.removed_downstream() == 0) ASSERT_TRUE(w.step().ok());
  EXPECT_GT(w.neighbour_builds(), builds);
  EXPECT_EQ(w.bodies().size(), 1u);
  // the history is still there and has evolved continuously (same order of magnitude)
  const Vec3 after = shear_of_a();
  EXPECT_GT(after.norm(), 0.1 * before.norm());
}

TEST(PostureMatrix, SingleAxisIncrementIsAnExactRotation) {
  const Mat3 a =
      Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())).toRotationMatrix().transpose();
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 du = Vec3::Zero();
    du[axis] = 0.01;
    const Mat3 got = posture_matrix_update(a, du);
    // rows are the body axes turned by the world-frame rotation du
    const Mat3 turn = quat_from_rotation_vector(du).toRotationMatrix();
    const Mat3 want = (turn * a.transpose()).transpose();
    EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-14) << "axis " << axis;
  }
}

TEST(BodyStore, RejectsBadDescriptionsNamingTheField) {
  BodyStore b;
  BodyDesc d;
  d.radius = -0.01;
  auto r = b.add(d);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "radius");
  d.radius = 0.01;
  d.density = std::nan("");
  r = b.add(d);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().field, "density");
  d.density = 2600;
  d.position = Vec3(0, std::numeric_limits<double>::infinity(), 0);
  EXPECT_FALSE(b.add(d).ok());
  d.position = Vec3::Zero();
  ASSERT_TRUE(b.add(d).ok());
  BodyDesc s;  // structure after a boulder: refused, it would break spring indices on removal
  s.kind = BodyKind::kStructure;
  s.radius = 0.01;
  EXPECT_FALSE(b.add(s).ok());
}

TEST(ContactParams, ValidationNamesTheField) {
  ContactParams p;
  p.friction = -1;
  const Status s = p.validate("contact.boulder_boulder.");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().field, "contact.boulder_boulder.friction");
  EXPECT_NE(s.error().message.find("got -1"), std::string::npos);
}

TEST(Random, SameSeedSameSequenceAndSaneMoments) {
  Random a(11), b(11);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.normal(1.0, 2.0);
    ASSERT_EQ(x, b.normal(1.0, 2.0));
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.0, 0.02);
  EXPECT_NEAR(sd, 2.0, 0.02);
  for (int i = 0; i < 1000; ++i) {
    const double t = a.truncated_normal(0.0, 1.0, -0.5, 0.3);
    EXPECT_GE(t, -0.5);
    EXPECT_LE(t, 0.3);
  }
}

}  // namespace
}  // namespace sabodem::testing
