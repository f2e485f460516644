// The dam as a load-measuring structure: the load evaluation (Eqs. 20, 21, 23 and the load cell)
// against a known applied load in static equilibrium, action = reaction, and a boulder hitting a
// column against closed forms of the contact law with the column's flexibility.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <unsupported/Eigen/MatrixFunctions>

#include "sabodem/engine/scene/dam_builder.h"
#include "support/closed_forms.h"
#include "support/relax.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

// Spheres too big for the gaps rest against the upstream face of the default dam under a body
// force along +x (no vertical gravity): at equilibrium all evaluations must give the applied load.
void check_statics(DamSupport support) {
  const double g = 9.81;
  ContactParams law;  // paper's law
  WorldSettings ws = settings(Vec3(g, 0, 0), 0.0);
  World w(ws, ContactLawTable(1, law));
  DamSettings ds;
  ds.support = support;
  ds.column_elements = 4;  // statics do not depend on the resolution; a coarse frame is quick
  ds.beam_elements = 2;

  auto dam = build_dam(w, ds);
  ASSERT_TRUE(dam.ok()) << dam.error().to_string();
  auto drag = std::make_unique<StructureDrag>(400.0, /*boulders too*/ true);
  StructureDrag* drag_field = drag.get();
  w.add_force_field(std::move(drag));

  // wider than the 70 mm clear gap, so it sits on two columns; placed clear of the beam levels
  // (131 and 253 mm) and 5 mm from its neighbours in the next gap
  const double r = 0.040;
  const double gap_centre = ds.pipe_diameter_m + dam->clear_gap_m;  // column pitch
  double applied = 0.0;
  std::vector<std::uint32_t> spheres;
  for (int gap = 0; gap < 3; ++gap)
    for (double z : {0.05, 0.19}) {
      const double y = ds.centre_y_m - 1.5 * gap_centre + gap_centre * (gap + 0.5);
      // just touching the two columns of the gap
      const double half = 0.5 * gap_centre;
      const double reach = r + 0.5 * ds.pipe_diameter_m;
      const double x = ds.upstream_face_x_m + 0.5 * ds.pipe_diameter_m -
                       std::sqrt(reach * reach - half * half) - 1e-5;
      spheres.push_back(add_sphere(w, Vec3(x, y, z), r));
      applied += w.bodies().mass[spheres.back()] * g;
    }
  const Status prepared = w.prepare();
  ASSERT_TRUE(prepared.ok()) << prepared.error().to_string();
  const Status relaxed = relax(w, 1.0, 1e-8);

  ASSERT_TRUE(relaxed.ok()) << relaxed.error().to_string();
  drag_field->set_rate(0.0);  // one last step with contacts and gravity alone
  ASSERT_TRUE(w.step().ok());

  const Sample s = w.sample();
  ASSERT_TRUE(s.has_loads);
  const StructureLoads& L = s.loads;
  std::printf(
      "%s: applied %.4f N; Eq.20 %.4f, Eq.21 %.4f, Eq.23 %.4f, load cell %.4f, base %.4f N"
      " (KE %.1e J)\n",
      support == DamSupport::kHung ? "hung" : "fixed base", applied, L.contact_n, L.shear_n,
      L.total_n, L.load_cell_n, L.support_n, w.kinetic_energy());
  EXPECT_NEAR(L.contact_n, applied, 0.01 * applied);
  EXPECT_NEAR(L.total_n, applied, 0.01 * applied);
  if (support == DamSupport::kHung) {
    EXPECT_NEAR(L.load_cell_n, applied, 0.01 * applied);
  } else {
    EXPECT_NEAR(L.support_n, applied, 0.01 * applied);
  }
  // Eq. 20 member by member adds up to the total, and the spheres feel exactly the opposite
  Vec3 members = Vec3::Zero();
  for (const MemberLoad& m : L.members) members += m.contact;
  EXPECT_LT((members - L.contact).norm(), 1e-12 * applied);
  // action = reaction: the spheres touch only the dam, so their contact forces (total force less
  // gravity, the drag now off) are exactly minus what the contact stage recorded on the dam
  Vec3 on_spheres = Vec3::Zero();
  for (std::uint32_t i : spheres) {
    const BodyStore& b = w.bodies();
    on_spheres += b.force[i] - b.mass[i] * ws.gravity;
  }
  Vec3 on_structure = Vec3::Zero();
  for (const Vec3& f : w.contact_loads().element) on_structure += f;
  EXPECT_LT((on_spheres + on_structure).norm(), 1e-12 * applied);
}

TEST(DamStatics, HungDamLoadCellAndEquationsMatchAppliedLoad) {
  check_statics(DamSupport::kHung);
}
TEST(DamStatics, FixedBaseShearAndEquationsMatchAppliedLoad) {
  check_statics(DamSupport::kFixedBase);
}

// ---- a boulder hitting a column ----
struct Hit {
  double peak, first, duration, m_sphere, m_element;
};

// A 130 mm steel pipe column (15 x 2 mm) clamped at both ends, hit at midspan at 1 m/s.
Hit hit_column(double h, bool fixed_column) {
  const double L = 0.13, r = 0.0175, v0 = 1.0;
  // the flexible column's springs set a fine step; against a fixed one, resolve the contact
  // with 2000 steps. One rate: the contact is read once per step, and every step is the frame's
  // (the multi-rate step is checked against this one in multi_rate_test.cc).
  WorldSettings ws = settings(Vec3::Zero(), fixed_column ? 5e-7 : 0.0);
  ws.time_step.multi_rate = false;
  World w(ws, ContactLawTable(1, frictionless(1e6, h)));
  FrameDesc d;
  d.damping_ratio = 0.02;
  d.nodes = {{Vec3::Zero(), NodeSupport::kFixed}, {Vec3(0, 0, L), NodeSupport::kFixed}};
  FrameMember m;
  m.from = 0;
  m.to = 1;
  m.outer_diameter_m = 0.015;
  m.inner_diameter_m = 0.011;
  m.elements = 15;
  d.members = {m};
  std::uint32_t mid = 0;
  if (fixed_column) {
    mid = add_cylinder(w, Vec3(0, 0, L / 2), Vec3::UnitZ(), 0.0075, L / 30, true);
  } else {
    EXPECT_TRUE(build_frame(w, d).ok());
    mid = w.structure().members[0].elements[7];
  }
  const std::uint32_t s = add_sphere(w, Vec3(-(r + 0.0075 + 1e-7), 0, L / 2), r, Vec3(v0, 0, 0));
  EXPECT_TRUE(w.prepare().ok());
  Hit out{0, 0, 0, w.bodies().mass[s], w.bodies().mass[mid]};
  int steps = 0;
  bool touched = false;
  for (int i = 0; i < 2000000; ++i) {
    EXPECT_TRUE(w.step().ok());
    const double f = w.contact_loads().element[mid].norm();
    if (f > 0.0) {
      if (!touched) out.first = f;
      touched = true;
      ++steps;
      out.peak = std::max(out.peak, f);
    } else if (touched) {
      break;
    }
  }
  out.duration = steps * w.dt();
  return out;
}

double column_stiffness(double L) {  // Timoshenko, fixed-fixed, midspan load
  PipeSection s;
  s.youngs_modulus = 205e9;
  s.shear_modulus = 79e9;
  s.outer_diameter = 0.015;
  s.inner_diameter = 0.011;
  return 1.0 / (L * L * L / (192.0 * s.youngs_modulus * s.second_moment()) +
                L / (4.0 * s.shear_coefficient() * s.shear_modulus * s.area()));
}

TEST(ColumnImpact, SpringContactOnFlexibleColumnMatchesSeriesStiffness) {
  // h = 0: the contact spring in series with the column (quasi-static: the column's first mode,
  // 5 kHz, is far above the contact's 650 Hz): K = K_n k_c / (K_n + k_c),
  // F_peak = v0 sqrt(m K), t_c = pi sqrt(m / K).
  const Hit hit = hit_column(0.0, false);
  const double kc = column_stiffness(0.13);
  const double k = 1e6 * kc / (1e6 + kc);
  const double peak = std::sqrt(hit.m_sphere * k), tc = kPi * std::sqrt(hit.m_sphere / k);
  std::printf(
      "h=0 column: peak %.2f N (series closed form %.2f, rigid %.2f), duration %.4e s "
      "(%.4e, rigid %.4e)\n",
      hit.peak, peak, std::sqrt(hit.m_sphere * 1e6), hit.duration, tc,
      kPi * std::sqrt(hit.m_sphere / 1e6));
  EXPECT_NEAR(hit.peak, peak, 0.02 * peak);
  EXPECT_NEAR(hit.duration, tc, 0.02 * tc);
}

TEST(ColumnImpact, PaperDampingPeakIsTheDashpotForceAtFirstTouch) {
  const double h = 0.8, v0 = 1.0;
  // against a fixed column the pair's m_eff is the boulder's mass: for h > 1/2 the clipped law's
  // force falls from its first value, F'(0) = m w0^2 v0 (1 - 4 h^2) < 0, so the peak is c v0
  const Hit fixed = hit_column(h, true);
  const double c_fixed = 2.0 * h * std::sqrt(fixed.m_sphere * 1e6);
  const double w0 = std::sqrt(1e6 / fixed.m_sphere);
  const double tc = clipped_dashpot_impact(h).w0_tc / w0;
  std::printf(
      "h=0.8 fixed column: peak %.2f N (c v0 = %.2f, v0 sqrt(m K_n) = %.2f), duration "
      "%.4e s (%.4e)\n",
      fixed.peak, c_fixed * v0, std::sqrt(fixed.m_sphere * 1e6) * v0, fixed.duration, tc);
  EXPECT_NEAR(fixed.peak, c_fixed * v0, 0.02 * c_fixed * v0);
  EXPECT_NEAR(fixed.duration, tc, 0.02 * tc);

  // a flexible column: the dashpot's m_eff is the struck element's (as implemented), so the first
  // touch gives c v0 with that m_eff ...
  const Hit flex = hit_column(h, false);
  const double m_eff = flex.m_sphere * flex.m_element / (flex.m_sphere + flex.m_element);
  const double c = 2.0 * h * std::sqrt(m_eff * 1e6);
  // ... and the duration follows the boulder and the struck element on the column's stiffness
  // (two masses, exact solution of the linear system until the contact force returns to zero)
  const double kc = column_stiffness(0.13), ms = flex.m_sphere, me = flex.m_element;
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  a(0, 2) = a(1, 3) = 1.0;
  a(2, 0) = -1e6 / ms;
  a(2, 1) = 1e6 / ms;
  a(2, 2) = -c / ms;
  a(2, 3) = c / ms;
  a(3, 0) = 1e6 / me;
  a(3, 1) = -(1e6 + kc) / me;
  a(3, 2) = c / me;
  a(3, 3) = -c / me;
  const double step = 1e-8;
  const Eigen::Matrix4d prop = (a * step).exp();
  Eigen::Vector4d x(0, 0, v0, 0);
  double t = 0.0, peak2 = 0.0;
  for (;;) {
    const double f = 1e6 * (x[0] - x[1]) + c * (x[2] - x[3]);
    if (t > 0.0 && f <= 0.0) break;
    peak2 = std::max(peak2, f);
    x = prop * x;
    t += step;
  }
  std::printf(
      "h=0.8 flexible column: first touch %.2f N (c v0 = %.2f), duration %.4e s (two-mass "
      "%.4e), peak %.2f N (two-mass %.2f)\n",
      flex.first, c * v0, flex.duration, t, flex.peak, peak2);
  EXPECT_NEAR(flex.first, c * v0, 0.02 * c * v0);
  EXPECT_NEAR(flex.duration, t, 0.02 * t);
  // the peak then comes later, from the spring, above the first touch; the two-mass lump puts it
  // within 5 % (the column's distributed mass is not a lump): docs/verification.md
  EXPECT_GT(flex.peak, flex.first);
  EXPECT_NEAR(flex.peak, peak2, 0.05 * peak2);
}

}  // namespace
}  // namespace sabodem::testing

namespace sabodem::testing {
namespace {

// The frame's stability limit: the step chosen from the assembled frame's highest mode (with that
// mode's own damping) against the limit measured by bisection, and a step 1.5 x above it stopped
// by the instability check.
Status run_dam(double dt, int steps, double* critical) {
  WorldSettings s = settings(Vec3(9.81 * std::sin(0.2), 0, -9.81 * std::cos(0.2)), dt);
  s.time_step.allow_above_critical = true;
  World w(s, ContactLawTable());
  DamSettings ds;
  ds.column_elements = 4;
  ds.beam_elements = 2;
  if (auto r = build_dam(w, ds); !r) return r.error();
  if (Status st = w.prepare(); !st) return st;
  if (critical) *critical = w.time_step().spring_critical_s;
  for (int i = 0; i < steps; ++i)
    if (Status st = w.step(); !st) return st;
  return {};
}

TEST(DamStability, MeasuredCriticalStepMatchesTheFrameEstimate) {
  double estimate = 0.0;
  ASSERT_TRUE(run_dam(1e-7, 1, &estimate).ok());
  double lo = 0.5 * estimate, hi = 1.5 * estimate;
  for (int it = 0; it < 9; ++it) {
    const double mid = 0.5 * (lo + hi);
    (run_dam(mid, 3000, nullptr).ok() ? lo : hi) = mid;
  }
  const double measured = 0.5 * (lo + hi);
  std::printf("dam: estimated critical step %.4e s, measured %.4e s (%.1f %%)\n", estimate,
              measured, 100.0 * (measured / estimate - 1.0));
  EXPECT_NEAR(measured, estimate, 0.10 * estimate);
  const Status above = run_dam(1.5 * measured, 3000, nullptr);
  ASSERT_FALSE(above.ok());
  EXPECT_EQ(above.error().code, ErrorCode::kInstability);
  std::printf("  at 1.5 x: %s\n", above.error().message.c_str());
  // the automatic step: the stated fraction of the estimate, below the measured limit
  WorldSettings s = settings(Vec3(0, 0, -9.81), 0.0);
  World w(s, ContactLawTable());
  DamSettings ds;
  ds.column_elements = 4;
  ds.beam_elements = 2;
  ASSERT_TRUE(build_dam(w, ds).ok());
  ASSERT_TRUE(w.prepare().ok());
  EXPECT_NEAR(w.dt(), s.time_step.spring_fraction * estimate, 1e-6 * estimate);
  EXPECT_LT(w.dt(), measured);
}

}  // namespace
}  // namespace sabodem::testing
