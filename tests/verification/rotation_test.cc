// Torque-free rotation of a cylinder spinning about a tilted axis (a symmetric top): the body axis
// precesses about the fixed angular momentum L at Omega = |L| / I_transverse. Quaternion method:
// precession rate within 1 %, |L| within 0.1 %, orientation orthonormal to 1e-12 over 1e5 steps.
// The paper's posture-matrix method on the same case: its drift is measured and the bound it
// achieves is asserted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/scenes.h"

namespace sabodem::testing {
namespace {

struct Precession {
  double rate;          // measured rad/s
  double expected;      // |L| / I_t
  double momentum_err;  // max | |L(t)| - |L0| | / |L0|
  double momentum_dir;  // max angle between L(t) and L0 [rad]
  double ortho_err;     // max |R^T R - I|
};

Precession spin(RotationMethod method, int steps, double dt) {
  WorldSettings s = settings(Vec3::Zero(), dt);
  s.rotation = method;
  World w(s, ContactLawTable(1, frictionless()));
  const double r = 0.0075, h = 0.05;  // a 15 mm x 100 mm steel rod
  const std::uint32_t c = add_cylinder(w, Vec3::Zero(), Vec3::UnitX(), r, h, false);
  BodyStore& b = w.bodies();
  b.angular_velocity[c] = Vec3(60.0, 0.0, 12.0);  // spin about the axis plus a tilt
  EXPECT_TRUE(w.prepare().ok());
  const auto momentum = [&]() {
    const Mat3& rot = b.rotation[c];
    return Vec3(rot * b.inertia_body[c].cwiseProduct(rot.transpose() * b.angular_velocity[c]));
  };
  const Vec3 l0 = momentum();
  const Vec3 lhat = l0.normalized();
  const Vec3 e1 = any_orthogonal(lhat), e2 = lhat.cross(e1);
  const auto angle = [&]() {
    const Vec3 a = b.rotation[c].col(0);
    return std::atan2(a.dot(e2), a.dot(e1));
  };
  Precession out{};
  out.expected = l0.norm() / b.inertia_body[c].y();
  double phase = angle(), unwrapped = 0.0;
  for (int i = 0; i < steps; ++i) {
    const Status st = w.step();
    if (!st) {
      ADD_FAILURE() << st.error().message;
      break;
    }
    const double a = angle();
    double d = a - phase;
    d -= 2.0 * kPi * std::nearbyint(d / (2.0 * kPi));
    unwrapped += d;
    phase = a;
    const Vec3 l = momentum();
    out.momentum_err = std::max(out.momentum_err, std::abs(l.norm() - l0.norm()) / l0.norm());
    out.momentum_dir =
        std::max(out.momentum_dir, std::acos(std::min(1.0, l.normalized().dot(lhat))));
    const Mat3& rot = b.rotation[c];
    out.ortho_err =
        std::max(out.ortho_err, (rot.transpose() * rot - Mat3::Identity()).cwiseAbs().maxCoeff());
  }
  out.rate = unwrapped / w.time();
  return out;
}

TEST(FreePrecession, QuaternionMethodMatchesClosedForm) {
  const Precession p = spin(RotationMethod::kQuaternion, 100000, 1e-5);
  std::printf(
      "quaternion: precession %.5f rad/s (closed form %.5f), |L| err %.2e, L dir %.2e rad, "
      "orthonormality %.2e\n",
      p.rate, p.expected, p.momentum_err, p.momentum_dir, p.ortho_err);
  EXPECT_NEAR(p.rate, p.expected, 0.01 * p.expected);
  EXPECT_LT(p.momentum_err, 1e-3);
  EXPECT_LT(p.momentum_dir, 1e-3);
  EXPECT_LT(p.ortho_err, 1e-12);
}

TEST(FreePrecession, PostureMatrixMethodDriftIsBounded) {
  const Precession p = spin(RotationMethod::kPostureMatrix, 100000, 1e-5);
  std::printf(
      "posture matrix: precession %.5f rad/s (closed form %.5f), |L| err %.2e, L dir %.2e "
      "rad, orthonormality %.2e\n",
      p.rate, p.expected, p.momentum_err, p.momentum_dir, p.ortho_err);
  // What the first-order, non-orthogonalising update achieves on this case over 1e5 steps of
  // 6e-4 rad (measured 3.5e-3 and 7.3e-4; bounds with a factor 2 of headroom). The momentum error
  // is only apparent: L itself is integrated exactly, but read through a non-orthonormal frame.
  EXPECT_NEAR(p.rate, p.expected, 0.01 * p.expected);
  EXPECT_LT(p.momentum_err, 7e-3);
  EXPECT_LT(p.ortho_err, 1.5e-3);
  EXPECT_GT(p.ortho_err, 1e-6);  // it does drift: this is not the quaternion path
}

}  // namespace
}  // namespace sabodem::testing
