// Multi-sphere grains (bonds/grain_bonds.h): a grain of bonded spheres must move as one rigid
// body. Checked here: members set turning without spin settle into turning as one rigid body,
// keeping the length and the angular momentum; a dumbbell lying along a slope on which a sphere
// rolls stays put, while one lying across it rolls as a rigid body would; and the stability bound
// the time step takes for the bonds is never above the bisected true limit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sabodem/engine/core/random.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

constexpr double kG = 9.81;
constexpr double kR = 0.0125;  // member radius

std::uint32_t add_member(World& w, const Vec3& x, int k, const Vec3& v = Vec3::Zero(),
                         const Vec3& spin = Vec3::Zero()) {
  BodyDesc d;
  d.kind = BodyKind::kBoulder;
  d.position = x;
  d.velocity = v;
  d.angular_velocity = spin;
  d.radius = kR;
  d.density = 2600.0;
  d.grain_member = k;
  return w.bodies().add(d).value();
}

// Members at `offsets` around `centre`, every pair bonded, moving rigidly with v and w.
std::vector<std::uint32_t> add_grain(World& w, const Vec3& centre, const std::vector<Vec3>& offsets,
                                     const Vec3& v = Vec3::Zero(),
                                     const Vec3& spin = Vec3::Zero()) {
  std::vector<std::uint32_t> ids;
  for (std::size_t k = 0; k < offsets.size(); ++k)
    ids.push_back(
        add_member(w, centre + offsets[k], static_cast<int>(k), v + spin.cross(offsets[k]), spin));
  for (std::size_t a = 0; a < ids.size(); ++a)
    for (std::size_t b = a + 1; b < ids.size(); ++b) EXPECT_TRUE(w.bond(ids[a], ids[b]).ok());
  return ids;
}

std::vector<Vec3> dumbbell(const Vec3& axis) {
  return {-0.5 * kR * axis, 0.5 * kR * axis};  // aspect ratio 1.5: centres one radius apart
}

// of spheres; velocities are at the half step, which errs by (w dt)^2 / 8 here
Vec3 angular_momentum(const World& w) {
  const BodyStore& b = w.bodies();
  Vec3 l = Vec3::Zero();
  for (std::size_t i = 0; i < b.size(); ++i)
    l += b.mass[i] * b.position[i].cross(b.velocity[i]) +
         b.inertia_body[i].x() * b.angular_velocity[i];
  return l;
}

// Its members start turning about the grain's centre without spinning: the bonds must bring
// their spins to the grain's rate, and the grain then turns as one body of the angular momentum
// it started with, I w = 2 m (l/2)^2 w0 with I = 2 m (l/2)^2 + 2 (0.4 m r^2).
TEST(Grain, ADumbbellSettlesIntoTurningAsOneRigidBody) {
  const double dt = 2e-6, w0 = 20.0;
  World w(settings(Vec3::Zero(), dt), ContactLawTable(1, frictionless()));
  const std::vector<Vec3> at = dumbbell(Vec3::UnitX());
  std::vector<std::uint32_t> ids;
  for (int k = 0; k < 2; ++k) ids.push_back(add_member(w, at[k], k, Vec3(0, 0, w0).cross(at[k])));
  ASSERT_TRUE(w.bond(ids[0], ids[1]).ok());
  ASSERT_TRUE(w.prepare().ok());
  const Vec3 l0 = angular_momentum(w);
  for (int i = 0; i < 100000; ++i) ASSERT_TRUE(w.step().ok());  // 0.2 s
  const BodyStore& b = w.bodies();
  const double orbit = 2.0 * 0.25 * kR * kR, spin = 2.0 * 0.4 * kR * kR;  // per unit member mass
  const double want = w0 * orbit / (orbit + spin);
  const Vec3 d = b.position[ids[1]] - b.position[ids[0]];
  const Vec3 dv = b.velocity[ids[1]] - b.velocity[ids[0]];
  const double rate = d.cross(dv).z() / d.squaredNorm();  // the line of centres' turning rate
  std::printf(
      "rigid rate %.4f rad/s: line of centres %.4f, spins %.4f %.4f; length %.8f m (rest "
      "%.8f)\n",
      want, rate, b.angular_velocity[ids[0]].z(), b.angular_velocity[ids[1]].z(), d.norm(), kR);
  EXPECT_NEAR(rate, want, 1e-3 * want);
  for (std::uint32_t i : ids) EXPECT_NEAR(b.angular_velocity[i].z(), want, 1e-3 * want);
  EXPECT_NEAR(d.norm(), kR, 1e-4 * kR);
  EXPECT_LT((angular_momentum(w) - l0).norm(), 1e-8 * l0.norm());
}

struct SlopeResult {
  double v = 0.0;     // mean down-slope velocity of the members
  double t = 0.0;     // the time it refers to
  double lift = 0.0;  // largest height change of a member
};

// A dumbbell resting on a plane under gravity tilted by theta (down-slope +x), its axis `axis`.
SlopeResult on_slope(const Vec3& axis, double duration) {
  const double th = deg_to_rad(11.4), dt = 4e-6;
  ContactParams law;  // the paper's: K_n 1e6, K_s 3.5e5, h 0.8, tan(phi) 0.466, no rolling friction
  World w(settings(kG * Vec3(std::sin(th), 0, -std::cos(th)), dt), ContactLawTable(1, law));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  const auto ids = add_grain(w, Vec3(0, 0, kR - 1e-6), dumbbell(axis));
  EXPECT_TRUE(w.prepare().ok());
  const auto steps = static_cast<int>(std::lround(duration / dt));
  SlopeResult r;
  for (int i = 0; i < steps; ++i) {
    EXPECT_TRUE(w.step().ok());
    for (std::uint32_t k : ids)
      r.lift = std::max(r.lift, std::abs(w.bodies().position[k].z() - kR));
  }
  for (std::uint32_t k : ids) r.v += 0.5 * w.bodies().velocity[k].x();
  r.t = w.time() - 0.5 * dt;
  return r;
}

TEST(Grain, ADumbbellAlongTheSlopeStaysWhereASphereRolls) {
  const double th = deg_to_rad(11.4);
  const SlopeResult r = on_slope(Vec3::UnitX(), 0.5);
  const double sphere = 5.0 / 7.0 * kG * std::sin(th) * r.t;  // a lone sphere rolls at this
  std::printf("along the slope: v = %.2e m/s after %.2f s (a sphere: %.3f m/s), lift %.2e m\n", r.v,
              r.t, sphere, r.lift);
  // it cannot roll without lifting a member off the bed, and tan 11.4 deg < mu: it sticks
  EXPECT_LT(std::abs(r.v), 1e-3 * sphere);
  EXPECT_LT(r.lift, 0.01 * kR);
}

TEST(Grain, ADumbbellAcrossTheSlopeRollsAsARigidBody) {
  const double th = deg_to_rad(11.4);
  const SlopeResult r = on_slope(Vec3::UnitY(), 0.3);
  // about its own axis the dumbbell's inertia is its members' (2 x 0.4 m r^2): the sphere's law
  const double want = 5.0 / 7.0 * kG * std::sin(th) * r.t;
  std::printf("across the slope: v = %.5f m/s, rigid rolling %.5f m/s\n", r.v, want);
  EXPECT_NEAR(r.v, want, 0.005 * want);
}

// Bisects the step above which a free tetrahedral grain, its members kicked apart at random,
// blows up within a few thousand steps.
double measured_limit(const GrainBondSettings& bonds, double guess) {
  auto stable = [&](double dt) {
    WorldSettings s = settings(Vec3::Zero(), dt);
    s.time_step.allow_above_critical = true;
    s.grain_bonds = bonds;
    World w(s, ContactLawTable(1, frictionless()));
    const double h = kR / (2.0 * std::sqrt(2.0));  // edge kR: aspect ratio 1.5
    const auto ids = add_grain(w, Vec3::Zero(),
                               {Vec3(h, h, h), Vec3(h, -h, -h), Vec3(-h, h, -h), Vec3(-h, -h, h)});
    Random rng(7);
    for (std::uint32_t i : ids)
      for (int k = 0; k < 3; ++k) {
        w.bodies().velocity[i][k] = rng.uniform(-1e-3, 1e-3);
        w.bodies().angular_velocity[i][k] = rng.uniform(-0.1, 0.1);
      }
    if (!w.prepare().ok()) return false;
    double e0 = 0.0, e = 0.0;
    for (std::uint32_t i : ids) e0 += w.bodies().kinetic_energy(i);
    for (int n = 0; n < 4000; ++n)
      if (!w.step().ok()) return false;
    for (std::uint32_t i : ids) e += w.bodies().kinetic_energy(i);
    return e < 10.0 * e0;
  };
  double lo = 0.5 * guess, hi = 20.0 * guess;
  EXPECT_TRUE(stable(lo));
  EXPECT_FALSE(stable(hi));
  for (int k = 0; k < 24; ++k) {
    const double mid = std::sqrt(lo * hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return lo;
}

TEST(Grain, TheBondsBoundIsNeverAboveTheTrueLimit) {
  const double m = 2600.0 * 4.0 / 3.0 * kPi * kR * kR * kR, i = 0.4 * m * kR * kR;
  for (double zeta : {0.0, 0.3, 1.0}) {
    const GrainBondSettings s{1e6, zeta};
    const double bound = GrainBonds(s).critical_step(m, i, kR, kR, 3);
    const double limit = measured_limit(s, bound);
    std::printf("damping %.1f: bound %.4e s, measured limit %.4e s (%.2f x)\n", zeta, bound, limit,
                limit / bound);
    EXPECT_LE(bound, limit);
    // and not so far below it that the step is wasted: within a factor of 3
    EXPECT_GT(bound, limit / 3.0);
  }
}

}  // namespace
}  // namespace sabodem::testing
