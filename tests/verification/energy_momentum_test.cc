// Conservation: a frictionless elastic sphere bouncing 100 times keeps its energy (< 0.1 % drift);
// oblique sphere-sphere impacts with friction and rolling resistance conserve linear and angular
// momentum to round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "support/closed_forms.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

TEST(EnergyConservation, HundredElasticBouncesDriftBelowPointOnePercent) {
  const double r = 0.0175, kn = 1e6, g = 9.81;
  const double m = 2600.0 * 4.0 / 3.0 * kPi * r * r * r;
  const double tc = kPi * std::sqrt(m / kn);
  const double dt = tc / 100.0;
  World w(settings(Vec3(0, 0, -g), dt), ContactLawTable(1, frictionless(kn, 0.0)));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  const double drop = 0.01;  // 1 cm above the plane
  const std::uint32_t s = add_sphere(w, Vec3(0, 0, r + drop), r);
  ASSERT_TRUE(w.prepare().ok());

  // Energy read at apexes (velocity through zero), where the half-step velocity is smallest.
  std::vector<double> apex;
  double prev_vz = 0.0;
  const auto energy = [&]() {
    const BodyStore& b = w.bodies();
    const double z = b.position[s].z();
    const double overlap = std::max(0.0, r - z);
    return m * g * z + 0.5 * m * b.velocity[s].squaredNorm() + 0.5 * kn * overlap * overlap;
  };
  const double e0 = energy();
  while (apex.size() < 101) {
    ASSERT_TRUE(w.step().ok());
    const double vz = w.bodies().velocity[s].z();
    if (prev_vz > 0.0 && vz <= 0.0) apex.push_back(energy());
    prev_vz = vz;
  }
  const double drift = std::abs(apex.back() - e0) / e0;
  std::printf("energy after 100 bounces: drift %.2e (limit 1e-3)\n", drift);
  EXPECT_LT(drift, 1e-3);
}

struct Momenta {
  Vec3 linear;
  Vec3 angular;
};
Momenta momenta(const BodyStore& b) {
  Momenta p{Vec3::Zero(), Vec3::Zero()};
  for (std::size_t i = 0; i < b.size(); ++i) {
    p.linear += b.mass[i] * b.velocity[i];
    p.angular += b.position[i].cross(b.mass[i] * b.velocity[i]) +
                 b.inertia_body[i].x() * b.angular_velocity[i];
  }
  return p;
}

TEST(MomentumConservation, ObliqueFrictionalImpactsConserveLinearAndAngularMomentum) {
  ContactParams p;  // paper's law: K_n, K_s, h = 0.8, tan(phi) = 0.466
  p.tangential_damping_ratio = 0.3;
  p.rolling_friction =
      0.05;  // exercise the rolling torque too: it acts in equal and opposite pairs
  for (double offset : {0.2, 0.5, 0.9}) {
    World w(settings(Vec3::Zero(), 1e-6), ContactLawTable(1, p));
    const double ra = 0.015, rb = 0.02;
    add_sphere(w, Vec3(-0.04, offset * (ra + rb), 0.003), ra, Vec3(2.0, 0.0, 0.1), 2600.0,
               Vec3(0, 30, -10));
    add_sphere(w, Vec3(0.0, 0.0, 0.0), rb, Vec3(-0.5, 0.2, 0.0), 2600.0, Vec3(5, 0, 0));
    ASSERT_TRUE(w.prepare().ok());
    const Momenta before = momenta(w.bodies());
    bool touched = false;
    const int steps = 40000;
    for (int i = 0; i < steps; ++i) {
      ASSERT_TRUE(w.step().ok());
      touched |= w.contacts().touching_count() > 0;
    }
    ASSERT_TRUE(touched);
    const Momenta after = momenta(w.bodies());
    const double pl = (after.linear - before.linear).norm() / before.linear.norm();
    const double pa = (after.angular - before.angular).norm() / before.angular.norm();
    std::printf("offset %.1f: |dP|/|P| = %.1e, |dL|/|L| = %.1e\n", offset, pl, pa);
    // round-off: at most one unit of double precision per step, accumulated
    const double roundoff = steps * std::numeric_limits<double>::epsilon();
    EXPECT_LT(pl, roundoff);
    EXPECT_LT(pa, roundoff);
  }
}

}  // namespace
}  // namespace sabodem::testing
