// Normal impact, sphere-plane and sphere-sphere, for h in {0, 0.2, 0.5, 0.8}: restitution within
// 1 % and contact duration within 2 % of the closed form of the law as implemented (force clipped
// at zero, Schwager & Poeschel 2007).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/closed_forms.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

constexpr double kKn = 1.0e6;
constexpr double kR = 0.0175;  // a 35 mm gravel
constexpr double kV0 = 1.0;

struct Measured {
  double restitution;
  double duration;
  double w0;
};

// Runs until the bodies have separated; measures the rebound speed and how long a force acted.
Measured run_impact(World& w, std::uint32_t a, std::uint32_t b_or_none, double m_eff, double dt) {
  EXPECT_TRUE(w.prepare().ok());
  int force_steps = 0;
  bool touched = false;
  for (int step = 0; step < 200000; ++step) {
    EXPECT_TRUE(w.step().ok());
    const bool pushing = w.bodies().force[a].squaredNorm() > 0.0;
    if (pushing) {
      ++force_steps;
      touched = true;
    } else if (touched) {
      break;
    }
  }
  const BodyStore& bs = w.bodies();
  double v_rel = 0.0;
  if (b_or_none == UINT32_MAX) {
    v_rel = bs.velocity[a].z();
  } else {
    v_rel = (bs.velocity[a] - bs.velocity[b_or_none]).x();
  }
  return {std::abs(v_rel) / kV0, force_steps * dt, std::sqrt(kKn / m_eff)};
}

class NormalImpact : public ::testing::TestWithParam<double> {};

TEST_P(NormalImpact, SpherePlaneMatchesClippedClosedForm) {
  const double h = GetParam();
  const double m = 2600.0 * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double w0 = std::sqrt(kKn / m);
  const double dt = 2.0 * kPi / w0 / 4000.0;
  World w(settings(Vec3::Zero(), dt), ContactLawTable(1, frictionless(kKn, h)));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  // start just out of contact, moving down at v0
  const std::uint32_t s = add_sphere(w, Vec3(0, 0, kR + 1e-6), kR, Vec3(0, 0, -kV0));
  const Measured got = run_impact(w, s, UINT32_MAX, m, dt);
  const Impact want = h == 0.0 ? Impact{1.0, kPi} : clipped_dashpot_impact(h);
  std::printf("sphere-plane  h=%.1f  e=%.5f (closed form %.5f)  w0*tc=%.4f (%.4f)\n", h,
              got.restitution, want.restitution, got.duration * w0, want.w0_tc);
  EXPECT_NEAR(got.restitution, want.restitution, 0.01 * want.restitution) << "h = " << h;
  EXPECT_NEAR(got.duration * w0, want.w0_tc, 0.02 * want.w0_tc) << "h = " << h;
}

TEST_P(NormalImpact, SphereSphereMatchesClippedClosedForm) {
  const double h = GetParam();
  const double m = 2600.0 * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double m_eff = 0.5 * m;
  const double w0 = std::sqrt(kKn / m_eff);
  const double dt = 2.0 * kPi / w0 / 4000.0;
  World w(settings(Vec3::Zero(), dt), ContactLawTable(1, frictionless(kKn, h)));
  const std::uint32_t a = add_sphere(w, Vec3(-kR - 1e-6, 0, 0), kR, Vec3(0.5 * kV0, 0, 0));
  const std::uint32_t b = add_sphere(w, Vec3(kR + 1e-6, 0, 0), kR, Vec3(-0.5 * kV0, 0, 0));
  const Measured got = run_impact(w, a, b, m_eff, dt);
  const Impact want = h == 0.0 ? Impact{1.0, kPi} : clipped_dashpot_impact(h);
  std::printf("sphere-sphere h=%.1f  e=%.5f (closed form %.5f)  w0*tc=%.4f (%.4f)\n", h,
              got.restitution, want.restitution, got.duration * w0, want.w0_tc);
  EXPECT_NEAR(got.restitution, want.restitution, 0.01 * want.restitution) << "h = " << h;
  EXPECT_NEAR(got.duration * w0, want.w0_tc, 0.02 * want.w0_tc) << "h = " << h;
}

INSTANTIATE_TEST_SUITE_P(DampingRatios, NormalImpact, ::testing::Values(0.0, 0.2, 0.5, 0.8));

// The published numbers the issue quotes, so that the closed form itself is checked.
TEST(ClosedForm, SchwagerPoeschelValues) {
  EXPECT_NEAR(clipped_dashpot_impact(0.2).restitution, 0.5717, 5e-4);
  EXPECT_NEAR(clipped_dashpot_impact(0.5).restitution, 0.2984, 5e-4);
  EXPECT_NEAR(clipped_dashpot_impact(0.8).restitution, 0.1798, 5e-4);
  EXPECT_NEAR(clipped_dashpot_impact(0.2).w0_tc, 2.795, 1e-3);
  EXPECT_NEAR(clipped_dashpot_impact(0.5).w0_tc, 2.418, 1e-3);
  EXPECT_NEAR(clipped_dashpot_impact(0.8).w0_tc, 2.145, 1e-3);
  // at the paper's h = 0.8 the unclipped formula would give 0.015
  EXPECT_NEAR(overlap_release_impact(0.8).restitution, 0.0152, 5e-4);
}

}  // namespace
}  // namespace sabodem::testing
