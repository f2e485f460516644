// The Hertz-Mindlin law (hertz_mindlin.h) against closed forms and the Chung & Ooi (2011)
// benchmark impacts (Granular Matter 13:643-656; the same tests as Kratos's DEM benchmarks 1-4):
//  1. elastic normal impact of two identical spheres (glass, limestone): Hertz's contact time,
//     largest overlap and force;
//  2. elastic normal impact of a sphere on a rigid plane, two materials (aluminium and magnesium
//     alloys): the same closed forms;
//  3. normal impact with coefficients of restitution 0.1-0.9: the rebound against the e asked
//     for, through the law's own curve (hertz_impact, an RK4 integration of its equation);
//  4. oblique impact on a plane at a constant speed and incident angles 2-88 deg (aluminium
//     oxide): in gross sliding, the rigid-body impulse answer for rebound velocity and spin; at
//     small angles the rebound's tangential velocity at the contact point reverses (Maw et al.
//     1976's regime), which a law without tangential elasticity cannot give.
// All at the automatic step (0.2 of the law's stability limit), and 1-3 at 16 touch phases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sabodem/engine/contact/hertz_mindlin.h"
#include "support/closed_forms.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

constexpr int kPhases = 16;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Material {
  const char* name;
  double youngs, poisson, density;
};
// Chung & Ooi's materials
constexpr Material kGlass{"glass", 4.8e10, 0.20, 2800.0};
constexpr Material kLimestone{"limestone", 2.0e10, 0.25, 2500.0};
constexpr Material kAluminium{"Al alloy", 7.0e10, 0.33, 2699.0};
constexpr Material kMagnesium{"Mg alloy", 4.0e10, 0.35, 1800.0};
constexpr Material kAlumina{"Al oxide", 3.8e11, 0.23, 4000.0};

HertzMindlinParams law(const Material& a, double e_b, double nu_b, double restitution,
                       double friction = 0.0) {
  HertzMindlinParams p;
  p.effective_modulus = hertz_effective_modulus(a.youngs, a.poisson, e_b, nu_b);
  p.effective_shear_modulus = mindlin_effective_shear_modulus(a.youngs, a.poisson, e_b, nu_b);
  p.set_restitution(restitution);
  p.friction = friction;
  return p;
}

enum class Geometry { kSphereSphere, kSpherePlane };

struct Impact {
  double restitution, contact_time, peak_force, max_overlap;
};

// A head-on impact at closing speed v0 at step dt (0: the automatic step), the touch `phase` of
// a step after a step boundary; the moving sphere is the last body.
Impact run_impact(Geometry g, const Material& m, double r, double v0, const HertzMindlinParams& p,
                  double dt, double phase, double* dt_used) {
  auto build = [&](World& w, double gap) {
    if (g == Geometry::kSphereSphere) {
      add_sphere(w, Vec3(r + 0.5 * gap, 0, 0), r, Vec3(-0.5 * v0, 0, 0), m.density);
      add_sphere(w, Vec3(-r - 0.5 * gap, 0, 0), r, Vec3(0.5 * v0, 0, 0), m.density);
    } else {
      w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
      add_sphere(w, Vec3(0, 0, r + gap), r, Vec3(0, 0, -v0), m.density);
    }
  };
  // the step first (it does not depend on the gap), then the gap set from it
  World w(settings(Vec3::Zero(), dt), ContactLawTable(1, p));
  build(w, 1e-3 * r);
  EXPECT_TRUE(w.prepare().ok());
  const double h = w.dt();
  World run(settings(Vec3::Zero(), h), ContactLawTable(1, p));
  build(run, (3.0 + phase) * v0 * h);
  EXPECT_TRUE(run.prepare().ok());
  if (dt_used != nullptr) *dt_used = h;
  const BodyStore& b = run.bodies();
  const std::size_t s = b.size() - 1;
  auto overlap = [&] {
    return g == Geometry::kSphereSphere ? 2.0 * r - (b.position[0].x() - b.position[s].x())
                                        : r - b.position[s].z();
  };
  auto rate = [&] {
    return g == Geometry::kSphereSphere ? b.velocity[s].x() - b.velocity[0].x()
                                        : -b.velocity[s].z();
  };
  Impact out{0, 0, 0, 0};
  bool touched = false;
  double touch_t = 0.0, last_t = 0.0, last_d = overlap();
  for (int step = 0; step < 10000000; ++step) {
    EXPECT_TRUE(run.step().ok());
    const bool touching = run.contacts().touching_count() > 0;
    const double d = overlap();
    if (!touched && d > 0.0)
      touch_t = last_t + (0.0 - last_d) / (d - last_d) * (run.time() - last_t);
    out.peak_force = std::max(out.peak_force, run.peak_normal_force());
    out.max_overlap = std::max(out.max_overlap, d);
    if (touched && !touching) break;
    touched |= touching;
    last_t = run.time();
    last_d = d;
  }
  EXPECT_TRUE(touched);
  out.restitution = -rate() / v0;
  // the release: where the law's force along the outgoing free flight is zero. In hertz_impact's
  // units the force is x^(3/2) + sqrt(5) beta x^(1/4) u, zero at x = (-sqrt(5) beta u)^(4/5)
  const double mass = m.density * 4.0 / 3.0 * kPi * r * r * r;
  const double m_eff = g == Geometry::kSphereSphere ? 0.5 * mass : mass;
  const double r_eff = g == Geometry::kSphereSphere ? 0.5 * r : r;
  const double k = 4.0 / 3.0 * p.effective_modulus * std::sqrt(r_eff);
  const double d_star = std::pow(m_eff * v0 * v0 / k, 0.4);
  const double u = rate() / v0;
  const double d_release = d_star * std::pow(std::sqrt(5.0) * p.damping_beta * -u, 0.8);
  out.contact_time = run.time() + (d_release - overlap()) / rate() - touch_t;
  return out;
}

// Hertz's closed forms for an impact of closing speed v0 and effective mass m on E*, R.
struct Hertz {
  double d_star, t_star, f_star;  // hertz_impact's units
};
Hertz hertz_units(double m_eff, double r_eff, double e_star, double v0) {
  const double k = 4.0 / 3.0 * e_star * std::sqrt(r_eff);
  const double d = std::pow(m_eff * v0 * v0 / k, 0.4);
  return {d, d / v0, k * std::pow(d, 1.5)};
}

struct Spread {
  double lo = kInf, hi = -kInf;
  void add(double x) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  double worst() const { return std::max(std::abs(lo), std::abs(hi)); }
};

// Tests 1 and 2: an elastic impact at every touch phase against Hertz.
void check_elastic(Geometry g, const Material& m, double r, double v0, double tol) {
  const HertzMindlinParams p =
      g == Geometry::kSphereSphere ? law(m, m.youngs, m.poisson, 1.0) : law(m, kInf, 0.0, 1.0);
  const double mass = m.density * 4.0 / 3.0 * kPi * r * r * r;
  const double m_eff = g == Geometry::kSphereSphere ? 0.5 * mass : mass;
  const double r_eff = g == Geometry::kSphereSphere ? 0.5 * r : r;
  const Hertz u = hertz_units(m_eff, r_eff, p.effective_modulus, v0);
  const HertzImpact want = hertz_impact(0.0);
  Spread e, tc, f, d;
  double dt = 0.0;
  for (int i = 0; i < kPhases; ++i) {
    const Impact got = run_impact(g, m, r, v0, p, 0.0, static_cast<double>(i) / kPhases, &dt);
    e.add(got.restitution - 1.0);
    tc.add(got.contact_time / (want.tau_c * u.t_star) - 1.0);
    f.add(got.peak_force / (want.f_max * u.f_star) - 1.0);
    d.add(got.max_overlap / (want.x_max * u.d_star) - 1.0);
  }
  std::printf(
      "%-15s %s R=%.3g m v0=%.3g m/s dt=%.3g s (t_c/dt=%.0f): t_c %.4g us, F_max %.4g N, d_max "
      "%.4g um; errors e %+.1e..%+.1e t_c %+.1e..%+.1e F %+.1e..%+.1e d %+.1e..%+.1e\n",
      m.name, g == Geometry::kSphereSphere ? "sphere-sphere" : "sphere-plane ", r, v0, dt,
      want.tau_c * u.t_star / dt, want.tau_c * u.t_star * 1e6, want.f_max * u.f_star,
      want.x_max * u.d_star * 1e6, e.lo, e.hi, tc.lo, tc.hi, f.lo, f.hi, d.lo, d.hi);
  EXPECT_LT(e.worst(), tol) << m.name;
  EXPECT_LT(tc.worst(), tol) << m.name;
  EXPECT_LT(f.worst(), tol) << m.name;
  EXPECT_LT(d.worst(), tol) << m.name;
}

TEST(HertzMindlin, HertzClosedFormsOfTheReferenceCurve) {
  // the integrator the tests compare with, against Hertz's own numbers
  const HertzImpact h = hertz_impact(0.0);
  EXPECT_NEAR(h.x_max, std::pow(1.25, 0.4), 1e-6);
  EXPECT_NEAR(h.tau_c, 2.0 * std::pow(1.25, 0.4) * 1.4716, 2e-4);
  EXPECT_NEAR(h.f_max, std::pow(1.25, 0.6), 1e-6);
  EXPECT_NEAR(h.restitution, 1.0, 1e-6);
}

TEST(HertzMindlin, ChungOoiTest1TwoIdenticalSpheresElastic) {
  check_elastic(Geometry::kSphereSphere, kGlass, 0.010, 10.0, 0.01);
  check_elastic(Geometry::kSphereSphere, kLimestone, 0.010, 10.0, 0.01);
}

TEST(HertzMindlin, ChungOoiTest2SphereOnARigidPlaneTwoMaterials) {
  check_elastic(Geometry::kSpherePlane, kAluminium, 0.10, 0.2, 0.01);
  check_elastic(Geometry::kSpherePlane, kMagnesium, 0.10, 0.2, 0.01);
}

// Test 3: the rebound of a damped impact at every touch phase, against the law's own curve
// (hertz_impact, the tests' own integrator) and the coefficient asked for (the law's beta is set
// to give it; Tsuji's closed form, printed beside it, would not).
TEST(HertzMindlin, ChungOoiTest3RestitutionAtEveryTouchPhase) {
  const Material& m = kAlumina;
  const double r = 0.0025, v0 = 3.9;
  const double mass = m.density * 4.0 / 3.0 * kPi * r * r * r;
  for (double e_in : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    const HertzMindlinParams p = law(m, kInf, 0.0, e_in);
    const HertzImpact want = hertz_impact(p.damping_beta);
    const Hertz u = hertz_units(mass, r, p.effective_modulus, v0);
    Spread e, tc, f;
    for (int i = 0; i < kPhases; ++i) {
      const Impact got = run_impact(Geometry::kSpherePlane, m, r, v0, p, 0.0,
                                    static_cast<double>(i) / kPhases, nullptr);
      e.add(got.restitution / want.restitution - 1.0);
      tc.add(got.contact_time / (want.tau_c * u.t_star) - 1.0);
      f.add(got.peak_force / (want.f_max * u.f_star) - 1.0);
    }
    std::printf(
        "e asked %.1f: beta %.4f, the law's e %.5f (with Tsuji's beta %.4f: %.4f); at the "
        "automatic step e %+.1e..%+.1e t_c %+.1e..%+.1e F %+.1e..%+.1e\n",
        e_in, p.damping_beta, want.restitution, restitution_beta(e_in),
        hertz_impact(restitution_beta(e_in)).restitution, e.lo, e.hi, tc.lo, tc.hi, f.lo, f.hi);
    // stated tolerances (measured: docs/verification.md): the dashpot's force rises as d^(1/4)
    // from the touch, so the error is first order in the step and grows with the damping
    const bool strong = e_in < 0.5;
    EXPECT_LT(e.worst(), strong ? 0.065 : 0.02) << e_in;
    EXPECT_LT(tc.worst(), strong ? 0.05 : 0.02) << e_in;
    EXPECT_LT(f.worst(), strong ? 0.09 : 0.035) << e_in;
    // the dashpot constant is the one whose impact gives the asked e (Tsuji's closed form is
    // not: the law's curve with it is printed)
    EXPECT_NEAR(want.restitution, e_in, 1e-4) << e_in;
  }
}

// Test 4: oblique impacts of an alumina sphere on a plane at 3.9 m/s, mu 0.092, e 1.
TEST(HertzMindlin, ChungOoiTest4ObliqueImpactReboundAndSpin) {
  const Material& m = kAlumina;
  const double r = 0.0025, v = 3.9, mu = 0.092, e_in = 1.0;
  const HertzMindlinParams p = law(m, kInf, 0.0, e_in, mu);
  int reversed = 0, checked_sliding = 0;
  for (double angle_deg : {2.0, 5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 75.0, 88.0}) {
    const double a = angle_deg * kPi / 180.0;
    const double vn = v * std::cos(a), vt = v * std::sin(a);
    World w(settings(Vec3::Zero(), 0.0), ContactLawTable(1, p));
    w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
    add_sphere(w, Vec3(0, 0, r + 1e-5), r, Vec3(vt, 0, -vn), m.density);
    ASSERT_TRUE(w.prepare().ok());
    bool touched = false;
    for (int step = 0; step < 1000000; ++step) {
      ASSERT_TRUE(w.step().ok());
      const bool touching = w.contacts().touching_count() > 0;
      if (touched && !touching) break;
      touched |= touching;
    }
    ASSERT_TRUE(touched);
    const BodyStore& b = w.bodies();
    const double vt_out = b.velocity[0].x(), vn_out = b.velocity[0].z();
    const double spin = b.angular_velocity[0].y();  // +y spin rolls along +x on the plane
    const double slip_out = vt_out - spin * r;      // contact point's tangential velocity
    // Maw et al.'s normalised incident angle: 2 vt / (mu (1 + e) vn); gross sliding throughout the
    // contact for a solid sphere when it exceeds 7 (1 + m R^2 / I = 7/2 times 2)
    const double psi1 = 2.0 * vt / (mu * (1.0 + e_in) * vn);
    std::printf(
        "angle %4.0f deg psi1 %7.2f: rebound vn %.4f vt %.4f m/s, spin %.1f rad/s, contact-point "
        "slip %+.4f m/s\n",
        angle_deg, psi1, vn_out, vt_out, spin, slip_out);
    EXPECT_NEAR(vn_out / vn, e_in, 0.01) << angle_deg;
    if (psi1 > 7.5) {
      // sliding throughout: tangential impulse mu (1 + e) m vn, spin 5/2 of it over m R
      const double j = mu * (1.0 + e_in) * vn;
      EXPECT_NEAR(vt_out, vt - j, 0.01 * j) << angle_deg;
      EXPECT_NEAR(spin * r, 2.5 * j, 0.01 * 2.5 * j) << angle_deg;
      ++checked_sliding;
    }
    if (psi1 > 1.0 && psi1 < 7.0 && slip_out < 0.0) ++reversed;
  }
  EXPECT_GE(checked_sliding, 4);
  EXPECT_GE(reversed, 2) << "between sticking and sliding the tangential spring must reverse the "
                            "contact point's velocity (Maw et al.); friction alone cannot";
}

TEST(HertzMindlin, TheStepComesFromTheHertzStiffnessAtTheReferenceSpeed) {
  const Material& m = kGlass;
  HertzMindlinParams p = law(m, kInf, 0.0, 0.5);
  PairInertia in;
  const double r = 0.018, mass = m.density * 4.0 / 3.0 * kPi * r * r * r;
  in.inv_mass_sum = 1.0 / mass;
  in.rotation_sum = 3.5 / mass;
  in.r_eff = r;
  const CriticalStep slow = HertzMindlin::critical_step(p, in);
  {  // the closed form: the smaller 2/w (sqrt(1 + z^2) - z) of the two modes at the largest
     // overlap; the tangential dashpot is sized on the mass, its mode's mass is 1/3.5 of it, so
     // its damping ratio is z sqrt(3.5)
    const double v = p.reference_speed;
    const double d =
        std::pow(15.0 * mass * v * v / (16.0 * p.effective_modulus * std::sqrt(r)), 0.4);
    const double a = std::sqrt(r * d), z = std::sqrt(5.0 / 6.0) * p.damping_beta;
    const double zt = z * std::sqrt(3.5);
    const double wn = std::sqrt(2.0 * p.effective_modulus * a / mass);
    const double wt = std::sqrt(8.0 * p.effective_shear_modulus * a * 3.5 / mass);
    const double want = std::min(2.0 / wn * (std::sqrt(1.0 + z * z) - z),
                                 2.0 / wt * (std::sqrt(1.0 + zt * zt) - zt));
    EXPECT_NEAR(slow.dt_s, want, 1e-9 * want);
    EXPECT_STREQ(slow.mode, "Mindlin tangential");
  }
  p.reference_speed *= 32.0;  // 32^(1/5) = 2: the contact's frequency doubles
  const CriticalStep fast = HertzMindlin::critical_step(p, in);
  EXPECT_NEAR(slow.dt_s / fast.dt_s, 2.0, 1e-9);
  EXPECT_TRUE(std::isfinite(slow.dt_s));
  HertzMindlinParams bad = p;
  bad.restitution = 0.0;
  EXPECT_FALSE(bad.validate("contact.all.").ok());
  bad = p;
  bad.restitution = 0.3;  // beta still the 0.5's
  EXPECT_FALSE(bad.validate("contact.all.").ok());
  EXPECT_NE(bad.validate("contact.all.").error().field.find("restitution"), std::string::npos);
}

}  // namespace
}  // namespace sabodem::testing
