// Statics and stability: a settled pile's floor reaction equals its weight; the integrator's
// measured stability limit matches 2/w0 (sqrt(1+h^2) - h), a step above it stops the run with an
// instability error naming step and time, and the automatic step sits below it by the stated
// fraction.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "sabodem/engine/core/random.h"
#include "support/closed_forms.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

TEST(Statics, SettledPileFloorReactionEqualsWeight) {
  ContactParams law;  // paper's law plus rolling resistance so the pile comes to rest
  law.rolling_friction = 0.1;
  law.tangential_damping_ratio = 0.3;
  World w(settings(Vec3(0, 0, -9.81), 0.0), ContactLawTable(1, law));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  Random rng(7);
  double weight = 0.0;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) {
        const double r = rng.uniform(0.015, 0.02);
        const Vec3 x(0.042 * i + rng.uniform(-1e-3, 1e-3), 0.042 * j + rng.uniform(-1e-3, 1e-3),
                     0.021 + 0.042 * k);
        const std::uint32_t s = add_sphere(w, x, r);
        weight += w.bodies().mass[s] * 9.81;
      }
  ASSERT_TRUE(w.prepare().ok());
  std::printf("pile of %zu spheres, auto dt = %.3g s (%s)\n", w.bodies().size(), w.dt(),
              w.time_step().limited_by.c_str());
  while (w.time() < 3.0) ASSERT_TRUE(w.step().ok());
  const double reaction = w.contact_loads().plane[0].z();
  std::printf("floor reaction %.6f N, weight %.6f N, kinetic energy %.2e J\n", -reaction, weight,
              w.kinetic_energy());
  EXPECT_NEAR(-reaction, weight, 1e-3 * weight);
}

// Sphere resting on a plane, no friction: a single normal oscillator of w0 = sqrt(K_n / m).
// Released a millionth of its sag away from rest, so a growing mode needs ~10^6 before the clipped
// dashpot saturates it.
struct Oscillation {
  Status status;
  double growth;  // largest |overlap - sag| over the last 500 steps / over the first 10
};
Oscillation run_resting_sphere(double dt, double h, int steps, bool allow_above,
                               bool energy_check = true) {
  const double r = 0.0175;
  ContactParams law = frictionless(1e6, h);
  WorldSettings s = settings(Vec3(0, 0, -9.81), dt);
  s.time_step.allow_above_critical = allow_above;
  if (!energy_check) s.stability.energy_budget_factor = 1e300;
  World w(s, ContactLawTable(1, law));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  const double m = 2600.0 * 4.0 / 3.0 * kPi * r * r * r;
  const double sag = m * 9.81 / 1e6;
  const std::uint32_t id = add_sphere(w, Vec3(0, 0, r - (1.0 - 1e-6) * sag), r);
  if (Status st = w.prepare(); !st) return {st, 0.0};
  double early = 0.0, late = 0.0;
  for (int i = 0; i < steps; ++i) {
    if (Status st = w.step(); !st) return {st, 0.0};
    const double a = std::abs(r - w.bodies().position[id].z() - sag);
    if (i < 10) early = std::max(early, a);
    if (i >= steps - 500) late = std::max(late, a);
  }
  return {Status(), late / early};
}

// Linear stability is what the formula states: a small perturbation must not grow. (A large one
// saturates where the clipped dashpot stops pulling, which would hide the instability.)
bool stable(double dt, double h) {
  const Oscillation o = run_resting_sphere(dt, h, 3000, true, /*energy_check=*/false);
  return o.status.ok() && o.growth < 1.5;
}

TEST(Stability, MeasuredCriticalStepMatchesCentralDifferenceLimit) {
  const double r = 0.0175;
  const double m = 2600.0 * 4.0 / 3.0 * kPi * r * r * r;
  const double w0 = std::sqrt(1e6 / m);
  for (double h : {0.0, 0.2, 0.8}) {
    const double theory = central_difference_limit(w0, h);
    double lo = 0.5 * theory, hi = 2.0 * theory;
    for (int it = 0; it < 14; ++it) {
      const double mid = 0.5 * (lo + hi);
      (stable(mid, h) ? lo : hi) = mid;
    }
    const double measured = 0.5 * (lo + hi);
    std::printf("h=%.1f: measured critical step %.4e s, 2/w0 (sqrt(1+h^2)-h) = %.4e s (%.2f %%)\n",
                h, measured, theory, 100.0 * (measured / theory - 1.0));
    EXPECT_NEAR(measured, theory, 0.10 * theory);
    // and the default run (energy check on) is not stopped below the limit's 0.7
    EXPECT_TRUE(run_resting_sphere(0.7 * theory, h, 4000, true).status.ok());

    // 1.5 x above: the run stops with an instability error that names the step and the time
    const Status above = run_resting_sphere(1.5 * measured, h, 4000, true).status;
    ASSERT_FALSE(above.ok());
    EXPECT_EQ(above.error().code, ErrorCode::kInstability);
    EXPECT_NE(above.error().message.find("at step "), std::string::npos);
    EXPECT_NE(above.error().message.find("(t = "), std::string::npos);
    std::printf("  at 1.5 x: %s\n", above.error().message.c_str());

    // without the study flag the case is refused before it starts, naming the field
    const Status refused = run_resting_sphere(1.5 * measured, h, 1, false).status;
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().code, ErrorCode::kInvalidArgument);
    EXPECT_EQ(refused.error().field, "numerics.time_step_s");

    // the automatic step is the stated fraction of the limit, below the measured one
    World w(settings(Vec3(0, 0, -9.81), 0.0), ContactLawTable(1, frictionless(1e6, h)));
    w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
    add_sphere(w, Vec3(0, 0, r), r);
    ASSERT_TRUE(w.prepare().ok());
    EXPECT_NEAR(w.dt(), w.settings().time_step.contact_fraction * theory, 1e-9 * theory);
    EXPECT_LT(w.dt(), measured);
  }
}

// A law that keeps a sphere stuck on the plane: friction, and with rolling_factor > 0 rolling
// friction, never cap the springs.
ContactParams stuck_law(double kn, double ks, double ht, double rolling_factor = 0.0) {
  ContactParams law = frictionless(kn, 0.0);
  law.tangential_stiffness = ks;
  law.tangential_damping_ratio = ht;
  law.friction = 100.0;
  if (rolling_factor > 0.0) {
    law.rolling_friction = 100.0;
    law.rolling_stiffness_factor = rolling_factor;
  }
  return law;
}

// The engine's own limit for a 35 mm sphere on a plane under `law` (what the automatic step is a
// fraction of), and which mode sets it.
double engine_limit(const ContactParams& law, std::string& by) {
  World w(settings(Vec3(0, 0, -9.81), 0.0), ContactLawTable(1, law));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  add_sphere(w, Vec3(0, 0, 0.0175), 0.0175);
  EXPECT_TRUE(w.prepare().ok());
  by = w.time_step().limited_by;
  return w.dt() / w.settings().time_step.contact_fraction;
}

// A 35 mm sphere resting on a plane at its static overlap under `law`, kicked with v and spin,
// stepped at dt even above the limit (only the growth under study may stop it); null if the
// world does not prepare.
std::unique_ptr<World> resting_sphere(double dt, const ContactParams& law, const Vec3& v,
                                      const Vec3& spin, std::uint32_t& id) {
  const double r = 0.0175;
  WorldSettings s = settings(Vec3(0, 0, -9.81), dt);
  s.time_step.allow_above_critical = true;
  s.stability.energy_budget_factor = 1e300;
  auto w = std::make_unique<World>(s, ContactLawTable(1, law));
  w->planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  const double m = 2600.0 * 4.0 / 3.0 * kPi * r * r * r;
  id = add_sphere(*w, Vec3(0, 0, r - m * 9.81 / law.normal_stiffness), r, v, 2600.0, spin);
  if (!w->prepare().ok()) return nullptr;
  return w;
}

// The tangential mode of a sphere stuck on a plane: the contact point's slip xi obeys
// m_t xi'' + c_t xi' + K_s xi = 0 with 1/m_t = 1/m + r^2/I (the sphere rolls as it slips), so
// w_t^2 = K_s (1/m + r^2/I), and the dashpot c_t = 2 h_t sqrt(m K_s) (the law's definition of
// its tangential damping ratio h_t, on the pair's mass) damps that mode with the ratio
// h_t sqrt(m / m_t) = h_t sqrt(3.5), not h_t.
double tangential_growth(double dt, double kn, double ks, double ht) {
  std::uint32_t id = 0;
  const auto world = resting_sphere(dt, stuck_law(kn, ks, ht), Vec3(1e-9, 0, 0), Vec3::Zero(), id);
  if (!world) return HUGE_VAL;
  World& w = *world;
  double early = 0.0, late = 0.0;
  const int steps = 3000;
  for (int i = 0; i < steps; ++i) {
    if (!w.step().ok()) return HUGE_VAL;
    const double a = std::abs(w.bodies().velocity[id].x());
    if (i < 10) early = std::max(early, a);
    if (i >= steps - 500) late = std::max(late, a);
  }
  return late / early;
}

TEST(Stability, TheTangentialModesLimitCountsTheDampingOnItsOwnMass) {
  const double r = 0.0175, kn = 1e6, ks = 3.5e5;
  const double m = 2600.0 * 4.0 / 3.0 * kPi * r * r * r;
  const double wt = std::sqrt(ks * 3.5 / m);
  for (double ht : {0.0, 0.3, 0.8}) {
    const double theory = central_difference_limit(wt, ht * std::sqrt(3.5));
    double lo = 0.3 * theory, hi = 3.0 * theory;
    for (int it = 0; it < 14; ++it) {
      const double mid = 0.5 * (lo + hi);
      (tangential_growth(mid, kn, ks, ht) < 1.5 ? lo : hi) = mid;
    }
    const double measured = 0.5 * (lo + hi);
    std::string by;
    const double engine = engine_limit(stuck_law(kn, ks, ht), by);
    std::printf(
        "h_t=%.1f: measured tangential limit %.4e s, 2/w_t (sqrt(1+h^2)-h) with "
        "h = h_t sqrt(3.5): %.4e s (%.2f %%); the engine's limit %.4e s (%s)\n",
        ht, measured, theory, 100.0 * (measured / theory - 1.0), engine, by.c_str());
    EXPECT_NEAR(measured, theory, 0.10 * theory);
    EXPECT_LE(engine, 1.02 * measured);  // the engine's limit is not above the real one
  }
}

// The same sphere stuck on the plane with a rolling spring (EPSD, k_r = f K_s r^2) as well: its
// slip x and turn theta form one system, K = [[K_s, K_s r], [K_s r, K_s r^2 + k_r]] over
// M = diag(m, I), whose top mode is stiffer than the tangential mode alone. Unstable: the spin
// after a small kick grows a thousandfold within 4000 steps (long before the friction caps it,
// which would bound it again).
bool rolling_blows_up(double dt, double ks, double factor, double ht) {
  const double kick = 1e-6;
  std::uint32_t id = 0;
  const auto world =
      resting_sphere(dt, stuck_law(1e6, ks, ht, factor), Vec3::Zero(), Vec3(0, kick, 0), id);
  if (!world) return true;
  World& w = *world;
  for (int i = 0; i < 4000; ++i) {
    if (!w.step().ok()) return true;
    if (std::abs(w.bodies().angular_velocity[id].y()) > 1e3 * kick) return true;
  }
  return false;
}

TEST(Stability, TheRollingSpringJoinsTheTangentialModesLimit) {
  const double r = 0.0175, ks = 3.5e5;
  const double m = 2600.0 * 4.0 / 3.0 * kPi * r * r * r, inertia = 0.4 * m * r * r;
  for (double factor : {1.0, 4.0}) {
    for (double ht : {0.0, 0.8}) {
      // the top mode of the two-degree system, undamped
      const double a = ks / m, c = ks * r * r / inertia, d = c + factor * ks * r * r / inertia;
      const double w2 = 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + a * c);
      const double guess = central_difference_limit(std::sqrt(w2), 0.0);
      double lo = 0.05 * guess, hi = 3.0 * guess;
      ASSERT_FALSE(rolling_blows_up(lo, ks, factor, ht));
      ASSERT_TRUE(rolling_blows_up(hi, ks, factor, ht));
      for (int it = 0; it < 16; ++it) {
        const double mid = 0.5 * (lo + hi);
        (rolling_blows_up(mid, ks, factor, ht) ? hi : lo) = mid;
      }
      const double measured = 0.5 * (lo + hi);
      std::string by;
      const double engine = engine_limit(stuck_law(1e6, ks, ht, factor), by);
      std::printf(
          "f=%.0f h_t=%.1f: measured limit %.4e s, undamped two-mode %.4e s; the "
          "engine's %.4e s (%s)\n",
          factor, ht, measured, guess, engine, by.c_str());
      EXPECT_LE(engine, 1.02 * measured);  // the engine's limit is not above the real one
      EXPECT_GE(engine, 0.98 * measured);  // nor below it: it is the exact two-mode limit
      if (ht == 0.0) {
        EXPECT_NEAR(measured, guess, 0.02 * guess);  // the closed form, undamped
      }
    }
  }
}

}  // namespace
}  // namespace sabodem::testing
