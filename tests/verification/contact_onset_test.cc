// Contact onset within the step (ContactParams::onset, linear_spring_dashpot.h). A 36 mm sphere
// closing at 1.7 m/s on another sphere (head-on), a plane and a fixed 15 mm column, at the
// automatic step (0.2 of the single-contact stability limit), for 16 touch phases (the start gap
// offset by sixteenths of v0 dt) and h in {0, 0.2, 0.5, 0.8}: with ContactOnset::kExact,
// restitution, contact time and peak force within 1 % of the closed form of the clipped law
// (Schwager & Poeschel 2007) at every phase; with kStep (the default) the spread over the phases
// at h = 0.8 is documented (> 5 %). The energy budget with kExact: elastic bounces under gravity
// and an elastic gas keep their energy, a damped pile never gains any.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sabodem/engine/core/random.h"
#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/engine/scene/case_settings.h"
#include "support/closed_forms.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

constexpr double kR = 0.018;    // a 36 mm sphere
constexpr double kRc = 0.0075;  // a 15 mm column
constexpr double kKn = 1.0e6;
constexpr double kV0 = 1.7;
constexpr int kPhases = 16;
const double kMass = 2600.0 * 4.0 / 3.0 * kPi * kR * kR * kR;

enum class Geometry { kSphereSphere, kSpherePlane, kSphereCylinder };
const char* name(Geometry g) {
  switch (g) {
    case Geometry::kSphereSphere:
      return "sphere-sphere  ";
    case Geometry::kSpherePlane:
      return "sphere-plane   ";
    case Geometry::kSphereCylinder:
      return "sphere-cylinder";
  }
  return "";
}
double m_eff(Geometry g) {
  return g == Geometry::kSphereSphere ? 0.5 * kMass : kMass;
}

ContactParams law(double h, ContactOnset onset) {
  ContactParams p = frictionless(kKn, h);
  p.onset = onset;
  return p;
}

// The pair `gap` apart along the line of the impact, closing at kV0; returns the moving sphere.
std::uint32_t build(World& w, Geometry g, double gap) {
  switch (g) {
    case Geometry::kSphereSphere:
      add_sphere(w, Vec3(kR + 0.5 * gap, 0, 0), kR, Vec3(-0.5 * kV0, 0, 0));
      return add_sphere(w, Vec3(-kR - 0.5 * gap, 0, 0), kR, Vec3(0.5 * kV0, 0, 0));
    case Geometry::kSpherePlane:
      w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
      return add_sphere(w, Vec3(0, 0, kR + gap), kR, Vec3(0, 0, -kV0));
    case Geometry::kSphereCylinder:
      add_cylinder(w, Vec3::Zero(), Vec3::UnitZ(), kRc, 0.1, /*fixed=*/true);
      return add_sphere(w, Vec3(-kR - kRc - gap, 0, 0), kR, Vec3(kV0, 0, 0));
  }
  return 0;
}

// Overlap and its rate of the impact's pair (the moving sphere is the last body).
struct Normal {
  double overlap, rate;
};
Normal normal_state(const World& w, Geometry g) {
  const BodyStore& b = w.bodies();
  const std::size_t s = b.size() - 1;
  switch (g) {
    case Geometry::kSphereSphere:
      return {2.0 * kR - (b.position[0].x() - b.position[s].x()),
              b.velocity[s].x() - b.velocity[0].x()};
    case Geometry::kSpherePlane:
      return {kR - b.position[s].z(), -b.velocity[s].z()};
    case Geometry::kSphereCylinder:
      return {kR + kRc + b.position[s].x(), b.velocity[s].x()};
  }
  return {0.0, 0.0};
}

// The automatic step of the scene (0.2 of its contacts' stability limit).
double automatic_step(Geometry g, double h) {
  WorldSettings s = settings(Vec3::Zero(), 0.0);
  World w(s, ContactLawTable(1, law(h, ContactOnset::kStep)));
  build(w, g, 0.01);
  EXPECT_TRUE(w.prepare().ok());
  return w.dt();
}

struct Measured {
  double restitution;  // over the closed form's
  double duration;     // over the closed form's
  double peak;         // over the closed form's
};

// One impact at step dt, the touch `phase` (in [0, 1)) of a step after a step boundary.
// Contact time: from the touch (t = gap / v0, free flight before) to the release, where the
// outgoing free flight's law force K delta + c delta' is zero (delta = -c delta' / K).
Measured impact(Geometry g, double h, ContactOnset onset, double dt, double phase) {
  World w(settings(Vec3::Zero(), dt), ContactLawTable(1, law(h, onset)));
  const double gap = (3.0 + phase) * kV0 * dt;
  build(w, g, gap);
  EXPECT_TRUE(w.prepare().ok());
  bool touched = false;
  double peak = 0.0;
  for (int step = 0; step < 100000; ++step) {
    EXPECT_TRUE(w.step().ok());
    const bool touching = w.contacts().touching_count() > 0;
    peak = std::max(peak, w.peak_normal_force());
    touched |= touching;
    if (touched && !touching) break;
  }
  EXPECT_TRUE(touched);
  const Normal n = normal_state(w, g);
  const double m = m_eff(g), w0 = std::sqrt(kKn / m), c = 2.0 * h * std::sqrt(m * kKn);
  const double release = w.time() + (-c * n.rate / kKn - n.overlap) / n.rate;
  const double duration = release - gap / kV0;
  const Impact want = h == 0.0 ? Impact{1.0, kPi} : clipped_dashpot_impact(h);
  return {-n.rate / kV0 / want.restitution, duration * w0 / want.w0_tc,
          peak / (m * kV0 * w0 * clipped_dashpot_peak_force(h))};
}

// The worst errors over the phases (measured / closed form - 1).
struct Spread {
  double e_lo = 1e9, e_hi = -1e9, t_lo = 1e9, t_hi = -1e9, f_lo = 1e9, f_hi = -1e9;
  void add(const Measured& m) {
    e_lo = std::min(e_lo, m.restitution - 1.0);
    e_hi = std::max(e_hi, m.restitution - 1.0);
    t_lo = std::min(t_lo, m.duration - 1.0);
    t_hi = std::max(t_hi, m.duration - 1.0);
    f_lo = std::min(f_lo, m.peak - 1.0);
    f_hi = std::max(f_hi, m.peak - 1.0);
  }
  double worst() const { return std::max({-e_lo, e_hi, -t_lo, t_hi, -f_lo, f_hi}); }
};

Spread scan(Geometry g, double h, ContactOnset onset) {
  const double dt = automatic_step(g, h);
  Spread s;
  for (int i = 0; i < kPhases; ++i)
    s.add(impact(g, h, onset, dt, static_cast<double>(i) / kPhases));
  std::printf("%s %s h=%.1f w0*dt=%.3f: e %+.2e..%+.2e  tc %+.2e..%+.2e  peak %+.2e..%+.2e\n",
              onset == ContactOnset::kExact ? "exact" : "step ", name(g), h,
              dt * std::sqrt(kKn / m_eff(g)), s.e_lo, s.e_hi, s.t_lo, s.t_hi, s.f_lo, s.f_hi);
  return s;
}

constexpr Geometry kGeometries[] = {Geometry::kSphereSphere, Geometry::kSpherePlane,
                                    Geometry::kSphereCylinder};
constexpr double kDampingRatios[] = {0.0, 0.2, 0.5, 0.8};

TEST(ContactOnset, ExactMatchesClosedFormAtEveryTouchPhase) {
  for (Geometry g : kGeometries) {
    for (double h : kDampingRatios) {
      const Spread s = scan(g, h, ContactOnset::kExact);
      EXPECT_LT(s.worst(), 0.01) << name(g) << " h = " << h;
    }
  }
}

// The default scheme's error depends on where in the step the touch falls: documented here, so
// that the problem kExact solves is visible (and a change to kStep shows).
TEST(ContactOnset, StepSchemeDependsOnTheTouchPhase) {
  for (Geometry g : kGeometries) {
    for (double h : kDampingRatios) {
      const Spread s = scan(g, h, ContactOnset::kStep);
      if (h == 0.8) {
        EXPECT_GT(s.e_hi - s.e_lo, 0.05) << name(g);
      }
    }
  }
}

TEST(ContactOnset, DefaultIsTheStepSchemeAndACaseSetsEveryPair) {
  EXPECT_EQ(ContactParams{}.onset, ContactOnset::kStep);
  EXPECT_EQ(paper_contact_law().onset, ContactOnset::kStep);
  EXPECT_EQ(CaseSettings{}.numerics.contact_onset, ContactOnset::kStep);
  for (ContactOnset onset : {ContactOnset::kStep, ContactOnset::kExact}) {
    CaseSettings c = paper_flume_case();
    c.has_dam = false;
    c.flow.enabled = false;
    c.flume.length_m = 1.0;
    c.boulders.count = 30;
    c.boulders.release_distance_m = 0.5;
    c.numerics.threads = 1;
    c.numerics.contact_onset = onset;
    auto scene = build_case(c);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    const ContactLawTable& laws = scene->world->laws();
    for (int a : {kBoulderMaterial, kWallMaterial, kDamMaterial})
      EXPECT_EQ(laws.params<LinearSpringDashpot>(laws.slot(kBoulderMaterial, a)).onset, onset);
    RunOptions o;
    o.end_time_s = 0.05;
    EXPECT_TRUE(scene->world->run(o, nullptr).ok());
  }
}

// A sphere resting on a plane under gravity: the static overlap is the law's, m g / K_n.
TEST(ContactOnset, ExactKeepsTheStaticOverlap) {
  for (double h : {0.2, 0.8}) {
    World w(settings(Vec3(0, 0, -9.81), 0.0), ContactLawTable(1, law(h, ContactOnset::kExact)));
    w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
    const std::uint32_t s = add_sphere(w, Vec3(0, 0, kR + 1e-3), kR);
    ASSERT_TRUE(w.prepare().ok());
    for (int i = 0; i < 40000; ++i) ASSERT_TRUE(w.step().ok());
    const double overlap = kR - w.bodies().position[s].z();
    const double want = kMass * 9.81 / kKn;
    std::printf("h=%.1f resting overlap %.6e m (m g / K %.6e m)\n", h, overlap, want);
    EXPECT_NEAR(overlap, want, 1e-6 * want);
  }
}

// The elastic bounce series of energy_momentum_test.cc (a sphere dropped 1 cm on a plane under
// gravity, energy at 100 apexes), at tc/100 and at the automatic step, both schemes.
double bounce_drift(ContactOnset onset, double dt) {
  const double r = 0.0175, g = 9.81;
  const double m = 2600.0 * 4.0 / 3.0 * kPi * r * r * r;
  World w(settings(Vec3(0, 0, -g), dt), ContactLawTable(1, law(0.0, onset)));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  const std::uint32_t s = add_sphere(w, Vec3(0, 0, r + 0.01), r);
  EXPECT_TRUE(w.prepare().ok());
  std::vector<double> apex;
  double prev_vz = 0.0;
  const auto energy = [&]() {
    const BodyStore& b = w.bodies();
    const double z = b.position[s].z();
    const double overlap = std::max(0.0, r - z);
    return m * g * z + 0.5 * m * b.velocity[s].squaredNorm() + 0.5 * kKn * overlap * overlap;
  };
  const double e0 = energy();
  while (apex.size() < 101) {
    EXPECT_TRUE(w.step().ok());
    const double vz = w.bodies().velocity[s].z();
    if (prev_vz > 0.0 && vz <= 0.0) apex.push_back(energy());
    prev_vz = vz;
  }
  const double drift = std::abs(apex.back() - e0) / e0;
  std::printf("%s dt %.3e s: energy after 100 bounces: drift %.2e\n",
              onset == ContactOnset::kExact ? "exact" : "step ", w.dt(), drift);
  return drift;
}

TEST(ContactOnset, ExactElasticBouncesKeepTheirEnergy) {
  const double m = 2600.0 * 4.0 / 3.0 * kPi * 0.0175 * 0.0175 * 0.0175;
  const double tc = kPi * std::sqrt(m / kKn);
  bounce_drift(ContactOnset::kStep, 0.0);
  EXPECT_LT(bounce_drift(ContactOnset::kExact, tc / 100.0), 1e-4);
  EXPECT_LT(bounce_drift(ContactOnset::kExact, 0.0), 1e-2);  // automatic: 8 steps a contact
}

// Spheres in a closed box of planes, kinetic energy + stored elastic energy (+ potential energy),
// tracked every step: an elastic frictionless gas keeps it, a damped frictional pile under
// gravity only loses it; the World's own budget check (energy runaway) never fires.
struct BoxRun {
  double drift;     // (E_end - E_0) / E_0
  double max_gain;  // max over steps (E - E_0) / E_0
};
BoxRun box(const ContactParams& p, const Vec3& gravity, double seconds) {
  World w(settings(gravity, 0.0), ContactLawTable(1, p));
  const double side = 0.2;
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  w.planes().push_back(Plane::half_space(Vec3(0, 0, side), -Vec3::UnitZ()));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitX()));
  w.planes().push_back(Plane::half_space(Vec3(side, 0, 0), -Vec3::UnitX()));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitY()));
  w.planes().push_back(Plane::half_space(Vec3(0, side, 0), -Vec3::UnitY()));
  Random rng(7);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 3; ++k) {
        const Vec3 x(0.03 + 0.045 * i, 0.03 + 0.045 * j, 0.03 + 0.045 * k);
        const Vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        add_sphere(w, x, kR * (0.8 + 0.2 * rng.uniform(0, 1)), v);
      }
  EXPECT_TRUE(w.prepare().ok());
  const auto energy = [&]() {
    double e = w.contact_energy();
    const BodyStore& b = w.bodies();
    for (std::size_t i = 0; i < b.size(); ++i)
      e += b.kinetic_energy(i) - b.mass[i] * gravity.dot(b.position[i]);
    return e;
  };
  const double e0 = energy();
  double gain = 0.0;
  const auto steps = static_cast<int>(seconds / w.dt());
  for (int i = 0; i < steps; ++i) {
    const Status st = w.step();
    EXPECT_TRUE(st.ok()) << st.error().message;
    if (!st.ok()) break;
    gain = std::max(gain, (energy() - e0) / e0);
  }
  return {(energy() - e0) / e0, gain};
}

TEST(ContactOnset, ExactEnergyBudgetClosesInABox) {
  for (ContactOnset onset : {ContactOnset::kStep, ContactOnset::kExact}) {
    const char* tag = onset == ContactOnset::kExact ? "exact" : "step ";
    const BoxRun gas = box(law(0.0, onset), Vec3::Zero(), 1.0);
    std::printf("%s elastic gas, 48 spheres, 1 s: drift %+.2e, largest gain %.2e\n", tag, gas.drift,
                gas.max_gain);
    ContactParams damped = paper_contact_law();
    damped.onset = onset;
    const BoxRun pile = box(damped, Vec3(0, 0, -9.81), 1.0);
    std::printf("%s damped pile (paper law), 1 s: energy %+.2e of the start, largest gain %.2e\n",
                tag, pile.drift, pile.max_gain);
    if (onset == ContactOnset::kExact) {
      // 48 spheres over 1 s are chaotic: the drift is a few 1e-3 either way (the default's too)
      EXPECT_LT(std::abs(gas.drift), 1e-2);
      // the kinetic energy is of half-step velocities: between collisions it is exact, within
      // them it may read high by the step's share of the contact's work (the default: 2.5 %)
      EXPECT_LT(gas.max_gain, 0.05);
      EXPECT_LT(pile.max_gain, 1e-3);
      EXPECT_LT(pile.drift, -0.5);  // it has settled: most of the energy is gone
    }
  }
}

}  // namespace
}  // namespace sabodem::testing
