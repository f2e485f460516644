// The third law (engine/contact/linear_unclipped.h): a law is its file pair and one line of the
// registry (contact_laws.h), and the generic pair loops then run it against planes, spheres and
// cylinders. The unclipped linear dashpot is the textbook damped oscillator: a head-on impact
// rebounds with e = exp(-pi h / sqrt(1 - h^2)) after pi / (w0 sqrt(1 - h^2)), to 0.2 % at 2000
// steps a period (the step's first-order error at the touch and the release); the clipped law
// of the same h rebounds 25 % faster, so the kernel that ran is the third law's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sabodem/engine/contact/linear_unclipped.h"
#include "sabodem/engine/contact/pair_contact.h"
#include "support/closed_forms.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

constexpr double kKn = 1.0e6;
constexpr double kR = 0.0175;
constexpr double kV0 = 1.0;
constexpr double kH = 0.3;

LinearUnclippedParams law() {
  LinearUnclippedParams p;
  p.normal_stiffness = kKn;
  p.tangential_stiffness = 0.0;
  p.damping_ratio = kH;
  p.friction = 0.0;
  return p;
}

struct Rebound {
  double restitution, w0_tc;
};

// Runs `w` until the pair has separated: the rebound speed over the impact speed, and the time a
// force acted (pushing or, at the end, pulling) times w0.
Rebound impact(World& w, std::uint32_t a, std::uint32_t b, const Vec3& n, double w0, double dt) {
  EXPECT_TRUE(w.prepare().ok());
  int steps = 0;
  bool touched = false;
  for (int i = 0; i < 100000; ++i) {
    EXPECT_TRUE(w.step().ok());
    if (w.bodies().force[a].squaredNorm() > 0.0) {
      ++steps;
      touched = true;
    } else if (touched) {
      break;
    }
  }
  const BodyStore& s = w.bodies();
  const Vec3 v = b == UINT32_MAX ? s.velocity[a] : Vec3(s.velocity[a] - s.velocity[b]);
  return {v.dot(n) / kV0, steps * dt * w0};
}

void expect_closed_form(const Rebound& got, const char* pair) {
  const double wd = std::sqrt(1.0 - kH * kH);
  const double e = std::exp(-kPi * kH / wd), w0_tc = kPi / wd;
  std::printf("%-14s e = %.5f (closed form %.5f)  w0 tc = %.4f (%.4f)\n", pair, got.restitution, e,
              got.w0_tc, w0_tc);
  EXPECT_NEAR(got.restitution, e, 0.002 * e) << pair;
  EXPECT_NEAR(got.w0_tc, w0_tc, 0.002 * w0_tc) << pair;
  EXPECT_GT(clipped_dashpot_impact(kH).restitution, 1.2 * e);  // the other kernel would show
}

TEST(UnclippedLaw, IsTheRegistrysThirdLawAndNoCaseFilesName) {
  EXPECT_EQ(kLawCount, 3u);
  EXPECT_EQ(law_index<LinearUnclipped>(), 2u);
  EXPECT_EQ(find_law("LINEAR_UNCLIPPED"), std::optional<std::size_t>(2));
  const LawFieldInfo* h = find_law_field("damping_ratio");
  ASSERT_NE(h, nullptr);
  EXPECT_EQ(h->laws.size(), 2u);  // the linear law's and this one's
  // its own range: underdamped only (the closed forms need h < 1)
  PairContact p;
  p.use<LinearUnclipped>();
  p.of<LinearUnclipped>().damping_ratio = 1.0;
  const auto errors = p.check(LawContext{}, "contact.all.");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors.front().field, "contact.all.damping_ratio");
  EXPECT_FALSE(p.check(LawContext{ContactOnset::kExact}, "contact.all.").empty());
}

TEST(UnclippedLaw, ASphereOnAPlaneReboundsAsTheDampedOscillator) {
  const double m = 2600.0 * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double w0 = std::sqrt(kKn / m);
  const double dt = 2.0 * kPi / w0 / 2000.0;
  World w(settings(Vec3::Zero(), dt), ContactLawTable(1, law()));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  const std::uint32_t s = add_sphere(w, Vec3(0, 0, kR + 1e-6), kR, Vec3(0, 0, -kV0));
  expect_closed_form(impact(w, s, UINT32_MAX, Vec3::UnitZ(), w0, dt), "sphere-plane");
}

TEST(UnclippedLaw, TwoSpheresReboundAsTheDampedOscillator) {
  const double m = 2600.0 * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double w0 = std::sqrt(kKn / (0.5 * m));
  const double dt = 2.0 * kPi / w0 / 2000.0;
  World w(settings(Vec3::Zero(), dt), ContactLawTable(1, law()));
  const std::uint32_t a = add_sphere(w, Vec3(-kR - 1e-6, 0, 0), kR, Vec3(0.5 * kV0, 0, 0));
  const std::uint32_t b = add_sphere(w, Vec3(kR + 1e-6, 0, 0), kR, Vec3(-0.5 * kV0, 0, 0));
  expect_closed_form(impact(w, a, b, -Vec3::UnitX(), w0, dt), "sphere-sphere");
}

TEST(UnclippedLaw, ASphereOnAFixedColumnReboundsAsTheDampedOscillator) {
  const double m = 2600.0 * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double w0 = std::sqrt(kKn / m);
  const double dt = 2.0 * kPi / w0 / 2000.0;
  World w(settings(Vec3::Zero(), dt), ContactLawTable(1, law()));
  add_cylinder(w, Vec3::Zero(), Vec3::UnitZ(), 0.0075, 0.2, true);
  const std::uint32_t s = add_sphere(w, Vec3(-(0.0075 + kR + 1e-6), 0, 0), kR, Vec3(kV0, 0, 0));
  expect_closed_form(impact(w, s, UINT32_MAX, -Vec3::UnitX(), w0, dt), "sphere-column");
}

}  // namespace
}  // namespace sabodem::testing
