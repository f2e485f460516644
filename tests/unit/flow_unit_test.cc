// The water flow model's pieces against the paper's equations (docs/flow-model.md).
#include <gtest/gtest.h>

#include <cmath>

#include "sabodem/engine/flow/water_flow.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

WaterFlow paper_flow() {
  FlowSettings s;  // U0 2.0 m/s, h0 0.10 m, C_D 0.49
  FlowGeometry g;
  const double th = deg_to_rad(11.4);
  g.down = Vec3(std::sin(th), 0.0, -std::cos(th));
  g.dam_face_x_m = 4.2;
  g.clear_gap_m = 0.07;
  return WaterFlow(s, g, 1);
}

TEST(WaterFlow, ApproachProfileCarriesTheDischarge) {
  const WaterFlow f = paper_flow();
  EXPECT_NEAR(f.surface_velocity(), 2.0 / 0.9, 1e-12);
  // Eq. 11 integrated over the depth gives U0 h0
  double q = 0.0;
  const int n = 1000;
  for (int i = 0; i < n; ++i) q += f.velocity_at(1.0, (i + 0.5) * 0.1 / n) * 0.1 / n;
  EXPECT_NEAR(q, 2.0 * 0.1, 1e-9);
  EXPECT_NEAR(f.velocity_at(1.0, 0.1), 0.8 * f.surface_velocity(), 1e-12);  // at the bed
}

TEST(WaterFlow, TrappingProfileIsTheApproachOneAtTheApproachDepthAndSolvesEq17) {
  const WaterFlow f = paper_flow();
  double ub, a, b;
  f.profile_for(0.1, ub, a, b);  // h' = h0: Eq. 18 is Eq. 11
  EXPECT_NEAR(ub, f.surface_velocity(), 1e-12);
  EXPECT_NEAR(a, 0.8, 1e-12);
  EXPECT_NEAR(b, 1.0, 1e-12);
  f.profile_for(0.26, ub, a, b);
  const double r = 0.1 / 0.26, gamma = a - 0.8;
  EXPECT_NEAR(b, 1.0 - 2.0 * gamma, 1e-12);                // Eq. 16
  EXPECT_NEAR(gamma, (1.0 - r) * (0.8 + b) / 3.0, 1e-12);  // Eq. 17, beta on both sides
  EXPECT_NEAR(ub, r * f.surface_velocity(), 1e-12);        // Eq. 13
}

TEST(WaterFlow, DamDepthFollowsEq12) {
  const WaterFlow f = paper_flow();
  EXPECT_EQ(f.dam_depth_for(0.1), 0.1);
  EXPECT_EQ(f.dam_depth_for(0.2), 0.1);
  EXPECT_NEAR(f.dam_depth_for(0.85), (0.26 - 0.1) / 1.3 * 0.65 + 0.1, 1e-12);
  EXPECT_EQ(f.dam_depth_for(1.5), 0.26);
  EXPECT_EQ(f.dam_depth_for(9.0), 0.26);
  // h_c = cbrt((h0 U)^2 / g)
  EXPECT_NEAR(f.critical_depth(), std::cbrt(std::pow(0.1 * 2.0 / 0.9, 2) / 9.81), 1e-12);
}

TEST(WaterFlow, SubmergedCapGeometry) {
  const double r = 0.02;
  EXPECT_NEAR(submerged_cap_area(r, 2 * r), kPi * r * r, 1e-15);
  EXPECT_NEAR(submerged_cap_area(r, r), 0.5 * kPi * r * r, 1e-15);
  EXPECT_NEAR(submerged_cap_volume(r, 2 * r), 4.0 / 3.0 * kPi * r * r * r, 1e-18);
  EXPECT_NEAR(submerged_cap_volume(r, r), 2.0 / 3.0 * kPi * r * r * r, 1e-18);
  EXPECT_EQ(submerged_cap_area(r, 0.0), 0.0);
}

// The water's force on a sphere 5 cm above the bed (under water) in still water of the approach
// depth on the paper's slope: no drag, only pressure.
Vec3 still_water_force(bool against_gravity, double r) {
  FlowSettings s;
  s.mean_velocity_mps = 0.0;
  s.advancing_front = false;
  s.turbulence = false;
  s.buoyancy_against_gravity = against_gravity;
  FlowGeometry g;
  const double th = deg_to_rad(11.4);
  g.down = Vec3(std::sin(th), 0.0, -std::cos(th));
  g.has_dam = false;
  WaterFlow f(s, g, 1);
  World w(settings(Vec3::Zero(), 1e-6), ContactLawTable());
  add_sphere(w, Vec3(1.0, 0.0, 0.05), r);
  BodyStore& b = w.bodies();
  f.begin_step(b, 0.0, 1e-6, 1);
  f.apply(b, 0.0, 1e-6, 0, b.size(), 0);
  return b.force[0];
}

TEST(WaterFlow, BuoyancyIsHydrostaticNormalToTheBedInUniformFlow) {
  const double r = 0.017, th = deg_to_rad(11.4);
  const Vec3 f = still_water_force(false, r);
  const double v = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(f.z(), 1000.0 * v * 9.81 * std::cos(th), 1e-12);
  EXPECT_NEAR(f.x(), 0.0, 1e-15);  // no push along the bed
}

TEST(WaterFlow, BuoyancyAgainstGravityIsArchimedesInStillWater) {
  const double r = 0.017, th = deg_to_rad(11.4);
  const Vec3 f = still_water_force(true, r);
  const double weight = 1000.0 * 4.0 / 3.0 * kPi * r * r * r * 9.81;
  EXPECT_NEAR(f.x(), -weight * std::sin(th), 1e-12);  // up the slope
  EXPECT_NEAR(f.z(), weight * std::cos(th), 1e-12);
}

// The drag on a boulder at rest in the supercritical approach flow, buoyancy off, under either
// reading of Eq. 19's turbulent component (the same seed: the same factor f).
Vec3 approach_drag(bool along_flow) {
  FlowSettings s;
  s.advancing_front = false;
  s.buoyancy = false;
  s.turbulence_along_flow = along_flow;
  FlowGeometry g;
  g.down = Vec3(std::sin(deg_to_rad(11.4)), 0.0, -std::cos(deg_to_rad(11.4)));
  g.has_dam = false;
  WaterFlow f(s, g, 7);
  World w(settings(Vec3::Zero(), 1e-6), ContactLawTable());
  add_sphere(w, Vec3(1.0, 0.0, 0.05), 0.017);
  BodyStore& b = w.bodies();
  f.begin_step(b, 0.0, 1e-6, 1);
  f.apply(b, 0.0, 1e-6, 0, b.size(), 0);
  return b.force[0];
}

TEST(WaterFlow, TurbulenceAlongTheFlowScalesTheVelocityByOnePlusF) {
  // normal to the bed (ours): u = U_d (1, 0, f), so F_z / F_x = f; along the flow:
  // u = ((1 + f) U_d, 0, 0), so F_z = 0 and F_x is (1 + f)^2 / sqrt(1 + f^2) times ours
  const Vec3 normal = approach_drag(false), along = approach_drag(true);
  ASSERT_GT(normal.x(), 0.0);
  const double f = normal.z() / normal.x();
  EXPECT_LT(f, 0.0);  // Eq. 19's mean is -0.15: this draw too is negative
  EXPECT_GE(f, -0.3);
  EXPECT_EQ(along.z(), 0.0);
  EXPECT_NEAR(along.x() / normal.x(), (1 + f) * (1 + f) / std::sqrt(1 + f * f), 1e-12);
}

TEST(WaterFlow, TrappingProfileAtTheDamDepthUsesHsThroughoutTheDomain) {
  FlowSettings s;
  s.turbulence = false;
  FlowGeometry g;
  g.down = Vec3(std::sin(deg_to_rad(11.4)), 0.0, -std::cos(deg_to_rad(11.4)));
  g.dam_face_x_m = 4.0;
  World w(settings(Vec3::Zero(), 1e-6), ContactLawTable());
  for (int i = 0; i < 60; ++i)  // at rest in front of the dam: Eq. 12 saturates
    add_sphere(w, Vec3(3.6 + 0.006 * i, -0.1 + 0.003 * i, 0.02), 0.017);
  FlowSettings at_dam = s;
  at_dam.trapping_profile_at_dam_depth = true;
  WaterFlow local(s, g, 1), dam(at_dam, g, 1);
  local.begin_step(w.bodies(), 0.0, 1e-6, 1);
  dam.begin_step(w.bodies(), 0.0, 1e-6, 1);
  const double hs = dam.state().damming_depth_m;
  ASSERT_EQ(hs, local.state().damming_depth_m);
  ASSERT_GT(hs, 0.25);
  const double x = 3.75;  // halfway up the trapping domain, shallower than h_s
  ASSERT_LT(dam.depth_at(x), hs - 0.05);
  double ub, a, bt;
  dam.profile_for(hs, ub, a, bt);
  EXPECT_NEAR(dam.velocity_at(x, 0.0), bt * ub, 1e-12);  // Eq. 18 at the surface, with h_s
  local.profile_for(local.depth_at(x), ub, a, bt);
  EXPECT_NEAR(local.velocity_at(x, 0.0), bt * ub, 1e-12);
  EXPECT_GT(local.velocity_at(x, 0.0), dam.velocity_at(x, 0.0));  // shallower: faster
}

}  // namespace
}  // namespace sabodem::testing
