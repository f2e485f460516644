// Friction: rolling without slip on the paper's 11.4 deg slope, sliding with spin on a slope
// steeper than tan(theta) = 3.5 mu, oblique impacts in the sliding and sticking regimes, and the
// rolling-resistance model's threshold and deceleration.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/closed_forms.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

constexpr double kR = 0.0175;
constexpr double kG = 9.81;
constexpr double kMu = 0.466;

double sphere_mass(double r) {
  return 2600.0 * 4.0 / 3.0 * kPi * r * r * r;
}

ContactParams paper_law() {
  ContactParams p;  // K_n 1e6, K_s 3.5e5, h 0.8, tan(phi) 0.466, no rolling resistance
  p.tangential_damping_ratio = 0.0;
  return p;
}

struct SlopeRun {
  double t;   // time the velocities refer to (half step)
  double vx;  // down-slope velocity
  double wy;  // spin about the cross-slope axis
};

// A sphere resting on a plane under gravity tilted by theta: down-slope is +x.
SlopeRun run_on_slope(double theta_deg, const ContactParams& law, double duration) {
  const double th = deg_to_rad(theta_deg);
  const double dt = 2e-6;
  World w(settings(kG * Vec3(std::sin(th), 0, -std::cos(th)), dt), ContactLawTable(1, law));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  const double m = sphere_mass(kR);
  const double sag = m * kG * std::cos(th) / law.normal_stiffness;  // static overlap
  const std::uint32_t s = add_sphere(w, Vec3(0, 0, kR - sag), kR);
  EXPECT_TRUE(w.prepare().ok());
  const auto steps = static_cast<int>(std::lround(duration / dt));
  for (int i = 0; i < steps; ++i) EXPECT_TRUE(w.step().ok());
  return {w.time() - 0.5 * dt, w.bodies().velocity[s].x(), w.bodies().angular_velocity[s].y()};
}

TEST(Slope, PaperSlopeRollsWithoutSlip) {
  const double th = deg_to_rad(11.4);
  ASSERT_LT(std::tan(th), 3.5 * kMu);  // the rolling condition
  const SlopeRun r = run_on_slope(11.4, paper_law(), 0.5);
  const double want = 5.0 / 7.0 * kG * std::sin(th) * r.t;
  std::printf("11.4 deg: v = %.5f m/s, (5/7) g sin(theta) t = %.5f, R w = %.5f\n", r.vx, want,
              kR * r.wy);
  EXPECT_NEAR(r.vx, want, 0.005 * want);
  EXPECT_NEAR(kR * r.wy, r.vx, 0.005 * want);  // no slip at the contact point
}

TEST(Slope, SteepSlopeSlidesAndSpinsAsTheorySays) {
  const double theta = 65.0;
  const double th = deg_to_rad(theta);
  ASSERT_GT(std::tan(th), 3.5 * kMu);
  const SlopeRun r = run_on_slope(theta, paper_law(), 0.3);
  const double v_want = kG * (std::sin(th) - kMu * std::cos(th)) * r.t;
  const double w_want = 2.5 * kMu * kG * std::cos(th) / kR * r.t;
  std::printf("65 deg: v = %.5f (theory %.5f), w = %.4f (theory %.4f)\n", r.vx, v_want, r.wy,
              w_want);
  EXPECT_NEAR(r.vx, v_want, 0.005 * v_want);
  EXPECT_NEAR(r.wy, w_want, 0.005 * w_want);
}

struct Rebound {
  double vt;
  double wy;
  double vn;
};

Rebound oblique_on_plane(double vt0, double vn0, double h = 0.8) {
  const double dt = 2e-7;
  ContactParams law = paper_law();
  law.normal_damping_ratio = h;
  World w(settings(Vec3::Zero(), dt), ContactLawTable(1, law));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  const std::uint32_t s = add_sphere(w, Vec3(0, 0, kR + 1e-7), kR, Vec3(vt0, 0, -vn0));
  EXPECT_TRUE(w.prepare().ok());
  bool touched = false;
  for (int i = 0; i < 1000000; ++i) {
    EXPECT_TRUE(w.step().ok());
    const bool t = w.contacts().touching_count() > 0;
    if (touched && !t) break;
    touched |= t;
  }
  const BodyStore& b = w.bodies();
  return {b.velocity[s].x(), b.angular_velocity[s].y(), b.velocity[s].z()};
}

// Rigid-body theory: sliding throughout, the friction impulse is mu (1+e) m v_n, which takes
// vt' = vt - mu (1+e) vn and gives the spin 5/2 mu (1+e) vn / R.
TEST(ObliqueImpact, SlidingRegimeMatchesRigidBodyTheory) {
  for (double h : {0.0, 0.2}) {
    const double e = h == 0.0 ? 1.0 : clipped_dashpot_impact(h).restitution;
    const double vn0 = 1.0, vt0 = 20.0;
    ASSERT_GT(vt0 / vn0, 3.5 * kMu * (1.0 + e));  // slides throughout the contact
    const Rebound r = oblique_on_plane(vt0, vn0, h);
    const double dvt_want = kMu * (1.0 + e) * vn0;
    const double w_want = 2.5 * dvt_want / kR;
    std::printf("sliding h=%.1f: vt' = %.5f (theory %.5f), w' = %.4f (theory %.4f), vn' = %.5f\n",
                h, r.vt, vt0 - dvt_want, r.wy, w_want, r.vn);
    // the tangential velocity change is the quantity friction decides; compare it, not vt' itself
    EXPECT_NEAR(vt0 - r.vt, dvt_want, 0.02 * dvt_want);
    EXPECT_NEAR(r.wy, w_want, 0.02 * w_want);
    EXPECT_NEAR(r.vn, e * vn0, 0.01 * e * vn0);
  }
}

// At the paper's h = 0.8 the dashpot makes the normal force jump to c vn at first touch while the
// tangential spring starts from zero: the contact sticks until K_s xi reaches mu F_n, which costs
// friction impulse. The loss shrinks as vt/vn grows (the spring loads faster): measured 21 % at
// vt/vn = 5, 6.5 % at 20, 2.7 % at 50 (docs/contact-law.md). This pins that behaviour.
TEST(ObliqueImpact, PaperDampingDelaysSlipByTangentialCompliance) {
  const double e = clipped_dashpot_impact(0.8).restitution;
  double previous = 0.0;
  for (double ratio : {5.0, 20.0, 50.0}) {
    const Rebound r = oblique_on_plane(ratio, 1.0, 0.8);
    const double fraction = (ratio - r.vt) / (kMu * (1.0 + e));
    std::printf("h=0.8 vt/vn=%.0f: friction impulse = %.4f of mu Jn\n", ratio, fraction);
    EXPECT_GT(fraction, previous);
    EXPECT_LT(fraction, 1.0 + 1e-9);
    previous = fraction;
  }
  EXPECT_GT(previous, 0.97);
}

TEST(ObliqueImpact, StickingRegimeIsDetected) {
  const double e = clipped_dashpot_impact(0.8).restitution;
  const double vn0 = 1.0, vt0 = 0.5;
  ASSERT_LT(vt0 / vn0, 3.5 * kMu * (1.0 + e));  // friction can stop the contact point
  const Rebound r = oblique_on_plane(vt0, vn0);
  // Had it slid throughout, it would leave with the sliding values; sticking must give less
  // tangential loss than that and bring the contact point (v - R w) close to rest.
  const double vt_sliding = vt0 - kMu * (1.0 + e) * vn0;
  const double slip = r.vt - kR * r.wy;
  std::printf(
      "sticking: vt' = %.5f (rigid rolling 5/7 vt0 = %.5f; sliding formula %.5f), "
      "contact-point slip %.5f\n",
      r.vt, 5.0 / 7.0 * vt0, vt_sliding, slip);
  EXPECT_GT(r.vt, vt_sliding + 0.1 * vt0);
  EXPECT_LT(std::abs(slip), 0.25 * vt0);
}

}  // namespace
}  // namespace sabodem::testing
