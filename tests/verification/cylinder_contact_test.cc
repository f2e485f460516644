// Sphere-cylinder contact: rolling off a horizontal cylinder to the side the sphere was offset to,
// one force on a free end cap, and one force at a joint of two cylinders (collinear and at a right
// angle), never two.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/scenes.h"

namespace sabodem::testing {
namespace {

constexpr double kR = 0.0175;   // sphere
constexpr double kRc = 0.0075;  // 15 mm column
constexpr double kKn = 1e6;

TEST(SphereOnCylinder, RollsOffOnTheSideItWasOffsetTo) {
  for (double offset : {+5e-4, -5e-4}) {
    ContactParams law;  // paper's law
    World w(settings(Vec3(0, 0, -9.81), 2e-6), ContactLawTable(1, law));
    add_cylinder(w, Vec3::Zero(), Vec3::UnitY(), kRc, 0.1, /*fixed=*/true);
    const std::uint32_t s = add_sphere(w, Vec3(offset, 0, kRc + kR + 1e-4), kR);
    ASSERT_TRUE(w.prepare().ok());
    for (int i = 0; i < 200000; ++i) ASSERT_TRUE(w.step().ok());  // 0.4 s
    const Vec3 x = w.bodies().position[s];
    std::printf("offset %+.4f m -> x = %+.4f m, z = %.4f m after 0.4 s\n", offset, x.x(), x.z());
    EXPECT_GT(x.x() * offset, 0.0);        // the side it was offset to
    EXPECT_GT(std::abs(x.x()), kR + kRc);  // and beyond the cylinder
    EXPECT_LT(x.z(), 0.0);                 // below the axis: it has fallen off
  }
}

// One step from rest with a known overlap: the force must be exactly K_n * overlap (the dashpot
// sees zero velocity), whatever features of however many cylinders are nearby.
struct OneStep {
  double force;
  std::size_t contacts;
};
OneStep press(World& w, std::uint32_t sphere) {
  EXPECT_TRUE(w.prepare().ok());
  EXPECT_TRUE(w.step().ok());
  return {w.bodies().force[sphere].norm(), w.contacts().touching_count()};
}

TEST(SphereOnCylinder, FreeEndCapGivesOneForce) {
  World w(settings(Vec3::Zero(), 1e-7), ContactLawTable(1, frictionless(kKn)));
  add_cylinder(w, Vec3::Zero(), Vec3::UnitZ(), kRc, 0.05, true);
  const double overlap = 1e-4;
  // centre over the cap (within the cap radius), pressing on the flat face
  const std::uint32_t s = add_sphere(w, Vec3(0.004, 0.002, 0.05 + kR - overlap), kR);
  const OneStep r = press(w, s);
  EXPECT_EQ(r.contacts, 1u);
  EXPECT_NEAR(r.force, kKn * overlap, 1e-9 * kKn * overlap);
  EXPECT_NEAR(w.bodies().force[s].normalized().z(), 1.0, 1e-12);  // the cap's normal
}

// Two collinear cylinders meeting at a node at x = 0. Along the joint the sphere must feel one
// force equal to K_n times its overlap with the union of the two (a smooth capsule chain).
TEST(SphereOnCylinder, CollinearJointGivesOneForceAlongTheJoint) {
  const double h = 0.03;
  const double overlap = 2e-4;
  for (double x : {-0.002, -1e-4, 0.0, 1e-4, 0.002}) {
    World w(settings(Vec3::Zero(), 1e-7), ContactLawTable(1, frictionless(kKn)));
    const std::uint32_t a = add_cylinder(w, Vec3(-h, 0, 0), Vec3::UnitX(), kRc, h, true);
    const std::uint32_t b = add_cylinder(w, Vec3(h, 0, 0), Vec3::UnitX(), kRc, h, true);
    w.bodies().node_end[a] = 0;
    w.bodies().node_start[b] = 0;
    const std::uint32_t s = add_sphere(w, Vec3(x, 0, kRc + kR - overlap), kR);
    const OneStep r = press(w, s);
    EXPECT_EQ(r.contacts, 1u) << "x = " << x;
    EXPECT_NEAR(r.force, kKn * overlap, 1e-9 * kKn * overlap) << "x = " << x;
  }
}

// Two cylinders meeting at a right angle (an L in the horizontal plane). On the outside of the
// corner the sphere touches the rounded node alone: one force. In the inside corner it touches
// both mantles: two contacts, which is physical (it is wedged between two members).
TEST(SphereOnCylinder, RightAngleJointOutsideCornerGivesOneForce) {
  const double h = 0.03;
  const double overlap = 2e-4;
  World w(settings(Vec3::Zero(), 1e-7), ContactLawTable(1, frictionless(kKn)));
  const std::uint32_t a = add_cylinder(w, Vec3(-h, 0, 0), Vec3::UnitX(), kRc, h, true);
  const std::uint32_t c = add_cylinder(w, Vec3(0, h, 0), Vec3::UnitY(), kRc, h, true);
  w.bodies().node_end[a] = 0;
  w.bodies().node_start[c] = 0;
  const Vec3 dir = Vec3(1, -1, 0.5).normalized();  // outside the corner, above
  const std::uint32_t s = add_sphere(w, dir * (kRc + kR - overlap), kR);
  const OneStep r = press(w, s);
  EXPECT_EQ(r.contacts, 1u);
  EXPECT_NEAR(r.force, kKn * overlap, 1e-9 * kKn * overlap);
  EXPECT_NEAR(w.bodies().force[s].normalized().dot(dir), 1.0, 1e-12);
}

TEST(SphereOnCylinder, RightAngleJointInsideCornerTouchesBothMembers) {
  const double h = 0.03;
  World w(settings(Vec3::Zero(), 1e-7), ContactLawTable(1, frictionless(kKn)));
  const std::uint32_t a = add_cylinder(w, Vec3(-h, 0, 0), Vec3::UnitX(), kRc, h, true);
  const std::uint32_t c = add_cylinder(w, Vec3(0, h, 0), Vec3::UnitY(), kRc, h, true);
  w.bodies().node_end[a] = 0;
  w.bodies().node_start[c] = 0;
  const double d = (kRc + kR) - 1e-4;  // 0.1 mm into each mantle
  const std::uint32_t s = add_sphere(w, Vec3(-d, d, 0), kR);
  const OneStep r = press(w, s);
  EXPECT_EQ(r.contacts, 2u);
  EXPECT_NEAR(r.force, std::sqrt(2.0) * kKn * 1e-4, 1e-6 * kKn * 1e-4);
}

}  // namespace
}  // namespace sabodem::testing
