// Multi-rate stepping (world/sub_cycler.h) against the one-rate scheme at a step twenty times
// finer than the frame's: a boulder striking a flexible cantilever column and the paper's hung
// dam, read as the contact force history, its peak, the column's tip deflection and the load
// cell; energy over a million outer steps of an undamped beam with a boulder bouncing on it; and
// an inner count one below the stable one, which must stop with an instability error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sabodem/engine/scene/dam_builder.h"
#include "sabodem/engine/scene/frame_builder.h"
#include "support/bouncing_cage.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

constexpr double kReferenceStep = 1e-7;  // one rate, 21 times finer than the frame's auto step

// What a run records at every one of its steps.
struct Trace {
  std::vector<double> t_force, force;      // total boulder force on the structure, at the time it
                                           // was computed
  std::vector<double> t_state, tip, cell;  // tip deflection [m] and load cell [N] after the step
  double peak() const { return *std::max_element(force.begin(), force.end()); }
  double max_tip() const {
    double m = 0.0;
    for (double d : tip) m = std::max(m, std::abs(d));
    return m;
  }
};

// Linear interpolation of (t, v) at time x (t ascending).
double at(const std::vector<double>& t, const std::vector<double>& v, double x) {
  auto it = std::lower_bound(t.begin(), t.end(), x);
  if (it == t.begin()) return v.front();
  if (it == t.end()) return v.back();
  const std::size_t k = static_cast<std::size_t>(it - t.begin());
  const double f = (x - t[k - 1]) / (t[k] - t[k - 1]);
  return v[k - 1] + f * (v[k] - v[k - 1]);
}

// A run's history against the reference's at the run's sample times: the root-mean-square
// difference over the reference's root-mean-square (a relative L2 error: a force that jumps at
// first touch would otherwise be judged by where in a step the jump falls).
double history_error(const std::vector<double>& t, const std::vector<double>& v,
                     const std::vector<double>& t_ref, const std::vector<double>& v_ref) {
  double num = 0.0, den = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double r = at(t_ref, v_ref, t[k]);
    num += (v[k] - r) * (v[k] - r);
    den += r * r;
  }
  return std::sqrt(num / den);
}

// ---- a boulder striking a cantilever column: fixed at its foot, free at the top ----
struct Column {
  double length = 0.26, radius = 0.0075, boulder_r = 0.0175, v0 = 1.7, height = 0.20;
};

World column_world(const Column& c, bool multi_rate, double dt, std::uint32_t& tip,
                   int inner_steps = 0, double h = 0.8) {
  WorldSettings ws = settings(Vec3(0, 0, -9.81), dt);
  ws.time_step.multi_rate = multi_rate;
  ws.time_step.inner_steps = inner_steps;
  ws.time_step.allow_above_critical = inner_steps > 0;
  ContactParams law = paper_contact_law();
  law.normal_damping_ratio = law.tangential_damping_ratio = h;
  World w(ws, ContactLawTable(1, law));
  FrameDesc d;
  d.damping_ratio = 0.05;
  d.nodes = {{Vec3::Zero(), NodeSupport::kFixed}, {Vec3(0, 0, c.length), NodeSupport::kFree}};
  FrameMember m;
  m.from = 0;
  m.to = 1;
  m.outer_diameter_m = 2.0 * c.radius;
  m.material = FrameMaterial{9.0e9, 0.6e9, 450.0, 50.0e6};  // the paper's wooden model
  m.elements = 10;
  d.members = {m};
  EXPECT_TRUE(build_frame(w, d).ok());
  tip = w.structure().members[0].elements.back();
  add_sphere(w, Vec3(-(c.boulder_r + c.radius + 2e-4), 0, c.height), c.boulder_r, Vec3(c.v0, 0, 0));
  return w;
}

Trace run_column(const Column& c, bool multi_rate, double dt, double duration, double h) {
  std::uint32_t tip = 0;
  World w = column_world(c, multi_rate, dt, tip, 0, h);
  EXPECT_TRUE(w.prepare().ok());
  const double x0 = w.bodies().position[tip].x();
  // the force recorded in a step was computed from the positions one (inner) step before its end
  const double lag = w.time_step().inner_dt_s;
  Trace tr;
  while (w.time() < duration) {
    const Status s = w.step();
    EXPECT_TRUE(s.ok()) << s.error().to_string();
    if (!s.ok()) break;
    double f = 0.0;
    for (const Vec3& e : w.contact_loads().element) f += e.x();
    tr.t_force.push_back(w.time() - lag);
    tr.force.push_back(f);
    tr.t_state.push_back(w.time());
    tr.tip.push_back(w.bodies().position[tip].x() - x0);
  }
  return tr;
}

struct ColumnErrors {
  double peak, tip, force, tip_history;
};
// The run's samples against the reference at the same instants (the peak of a history is the
// peak of its samples: the engine reports instantaneous loads at its sample times).
ColumnErrors compare(const Trace& run, const Trace& ref) {
  double peak_ref = 0.0, tip_ref = 0.0;
  for (double t : run.t_force) peak_ref = std::max(peak_ref, at(ref.t_force, ref.force, t));
  for (double t : run.t_state) tip_ref = std::max(tip_ref, std::abs(at(ref.t_state, ref.tip, t)));
  return {std::abs(run.peak() / peak_ref - 1.0), std::abs(run.max_tip() / tip_ref - 1.0),
          history_error(run.t_force, run.force, ref.t_force, ref.force),
          history_error(run.t_state, run.tip, ref.t_state, ref.tip)};
}

TEST(MultiRate, BoulderOnACantileverMatchesOneRateAtAFineStep) {
  const Column c;
  const double duration = 3e-3;  // the contact and the column's first swing
  std::uint32_t tip = 0;
  World probe = column_world(c, true, 0.0, tip);
  ASSERT_TRUE(probe.prepare().ok());
  const TimeStepReport ts = probe.time_step();
  ASSERT_GT(ts.inner_steps, 1) << "the scene must be multi-rate";
  for (double h : {0.0, 0.8}) {
    const Trace ref = run_column(c, false, kReferenceStep, duration, h);
    const Trace mr = run_column(c, true, 0.0, duration, h);
    // one rate at the multi-rate scheme's inner step: what the step alone costs in accuracy
    const Trace same = run_column(c, false, ts.inner_dt_s, duration, h);
    const ColumnErrors e = compare(mr, ref), e_step = compare(same, ref),
                       e_scheme = compare(mr, same);
    std::printf(
        "cantilever h=%.1f: outer %.3g s x %d inner %.3g s; peak %.3f N (1e-7: %.3f), against "
        "1e-7: "
        "peak %.2f %% tip %.2f %% force history %.2f %% tip history %.2f %%; one rate at the inner "
        "step against 1e-7: peak %.2f %% force %.2f %%; multi-rate against it: peak %.2f %% tip "
        "%.2f %% force %.2f %% tip history %.2f %%\n",
        h, ts.dt_s, ts.inner_steps, ts.inner_dt_s, mr.peak(), mr.peak() / (1 + e.peak),
        100 * e.peak, 100 * e.tip, 100 * e.force, 100 * e.tip_history, 100 * e_step.peak,
        100 * e_step.force, 100 * e_scheme.peak, 100 * e_scheme.tip, 100 * e_scheme.force,
        100 * e_scheme.tip_history);
    // The scheme itself: within 1 % of the one-rate step at its inner step, at either damping.
    EXPECT_LT(e_scheme.peak, 0.01) << "h " << h;
    EXPECT_LT(e_scheme.tip, 0.01) << "h " << h;
    EXPECT_LT(e_scheme.force, 0.01) << "h " << h;
    EXPECT_LT(e_scheme.tip_history, 0.01) << "h " << h;
    // Against one rate at 1e-7 s: within 1 % without a dashpot. With the paper's h = 0.8 the
    // dashpot's force jumps at first touch, and that errs at first order in the step wherever in
    // a step the touch falls: 2.9 % on the sampled peak, 3.2 % on the force history, one rate at
    // the same step erring alike (the scheme adds nothing above). A limit of the contact law's
    // discretisation, not of the multi-rate scheme (docs/verification.md); bounded as measured.
    const double bound = h == 0.0 ? 0.01 : 0.04;
    EXPECT_LT(e.peak, bound) << "h " << h;
    EXPECT_LT(e.force, bound) << "h " << h;
    EXPECT_LT(e.tip, 0.01) << "h " << h;
    EXPECT_LT(e.tip_history, 0.01) << "h " << h;
  }
}

// ---- the paper's hung dam: a boulder strikes a column, the load cell rings ----
Trace run_dam(bool multi_rate, double dt, double duration) {
  WorldSettings ws = settings(Vec3(0, 0, -9.81), dt);
  ws.time_step.multi_rate = multi_rate;
  World w(ws, ContactLawTable(1, paper_contact_law()));
  DamSettings ds;  // the paper's 1/40 model, hung from the load cell
  auto dam = build_dam(w, ds);
  EXPECT_TRUE(dam.ok()) << dam.error().to_string();
  // a boulder at 1.7 m/s onto the second upstream column at 40 % of the height
  const double pitch = ds.pipe_diameter_m + dam->clear_gap_m;
  const double y = ds.centre_y_m - 1.5 * pitch + pitch;
  add_sphere(w, Vec3(ds.upstream_face_x_m - 0.0175 - 2e-4, y, 0.4 * ds.height_m), 0.0175,
             Vec3(1.7, 0, 0));
  EXPECT_TRUE(w.prepare().ok());
  const double lag = w.time_step().inner_dt_s;
  Trace tr;
  const double cell0 = w.sample().loads.load_cell_n;
  while (w.time() < duration) {
    const Status s = w.step();
    EXPECT_TRUE(s.ok()) << s.error().to_string();
    if (!s.ok()) break;
    const Sample smp = w.sample();
    tr.t_force.push_back(w.time() - lag);
    tr.force.push_back(smp.loads.contact_n);
    tr.t_state.push_back(w.time() - lag);  // the load cell's spring force: the same instant
    tr.cell.push_back(smp.loads.load_cell_n - cell0);
  }
  return tr;
}

TEST(MultiRate, HungDamLoadCellMatchesOneRateAtAFineStep) {
  const double duration = 4e-3;  // contact, and the load cell's first oscillations
  const Trace ref = run_dam(false, kReferenceStep, duration);
  const Trace mr = run_dam(true, 0.0, duration);
  double cell_peak = 0.0, cell_peak_ref = 0.0;
  for (double v : mr.cell) cell_peak = std::max(cell_peak, std::abs(v));
  for (double t : mr.t_state)
    cell_peak_ref = std::max(cell_peak_ref, std::abs(at(ref.t_state, ref.cell, t)));
  double peak_ref = 0.0;
  for (double t : mr.t_force) peak_ref = std::max(peak_ref, at(ref.t_force, ref.force, t));
  const double e_peak = std::abs(mr.peak() / peak_ref - 1.0);
  const double e_force = history_error(mr.t_force, mr.force, ref.t_force, ref.force);
  const double e_cell = history_error(mr.t_state, mr.cell, ref.t_state, ref.cell);
  const double e_cell_peak = std::abs(cell_peak / cell_peak_ref - 1.0);
  std::printf(
      "hung dam: contact peak %.3f N (one rate at 1e-7: %.3f, %.2f %%), history %.2f %%; load "
      "cell peak %.3f N (%.3f, %.2f %%), history %.2f %% of its peak\n",
      mr.peak(), peak_ref, 100 * e_peak, 100 * e_force, cell_peak, cell_peak_ref, 100 * e_cell_peak,
      100 * e_cell);
  EXPECT_LT(e_peak, 0.01);
  EXPECT_LT(e_force, 0.01);
  EXPECT_LT(e_cell_peak, 0.01);
  EXPECT_LT(e_cell, 0.01);
}

// ---- energy: an undamped beam, a boulder bouncing on it, no friction, no dashpots ----
// (a million outer steps: tests/verification_long/multi_rate_energy_test.cc, label
// verification-long; here a hundred thousand)
TEST(MultiRate, UndampedBeamAndBouncingBoulderKeepTheirEnergy) {
  const EnergyRun mr = bouncing_energy(true, 100000, 0.0);
  const EnergyRun sr = bouncing_energy(false, 0, mr.time);
  std::printf(
      "energy over %.2f s: multi-rate %ld outer steps (x %d inner) drift %.2e; one rate "
      "%ld steps drift %.2e\n",
      mr.time, mr.steps, mr.inner, mr.drift, sr.steps, sr.drift);
  ASSERT_GT(mr.inner, 1);
  EXPECT_LT(mr.drift, 3.0 * sr.drift + 1e-9);
}

// ---- an inner count below the stable one fails loudly ----
TEST(MultiRate, OneInnerStepTooFewStopsWithAnInstabilityError) {
  const Column c;
  std::uint32_t tip = 0;
  World probe = column_world(c, true, 0.0, tip);
  ASSERT_TRUE(probe.prepare().ok());
  const TimeStepReport& ts = probe.time_step();
  const int stable = static_cast<int>(std::ceil(ts.dt_s / ts.inner_critical_s));
  ASSERT_GT(stable, 2);

  // without allow_above_critical the count is refused up front, naming the field
  WorldSettings ws = settings(Vec3(0, 0, -9.81), 0.0);
  ws.time_step.inner_steps = stable - 1;
  {
    World w(ws, ContactLawTable(1, paper_contact_law()));
    std::uint32_t t2 = 0;
    World refused = column_world(c, true, 0.0, t2);
    (void)w;
    TimeStepSettings tss;
    tss.inner_steps = stable - 1;
    auto rep = choose_time_step(refused.bodies(), refused.planes(), refused.springs(),
                                refused.laws(), tss);
    ASSERT_FALSE(rep.ok());
    EXPECT_EQ(rep.error().field, "numerics.inner_steps");
    std::printf("refused: %s\n", rep.error().to_string().c_str());
  }
  // with it, the run stops with an instability error that names the inner step and its limit
  World w = column_world(c, true, 0.0, tip, stable - 1);
  ASSERT_TRUE(w.prepare().ok());
  EXPECT_GT(w.time_step().inner_dt_s, w.time_step().inner_critical_s);
  Status st;
  for (int i = 0; i < 200000 && st.ok(); ++i) st = w.step();
  ASSERT_FALSE(st.ok()) << "an inner step above the frame's limit ran " << w.steps() << " steps";
  EXPECT_EQ(st.error().code, ErrorCode::kInstability);
  EXPECT_NE(st.error().message.find("inner step"), std::string::npos) << st.error().message;
  std::printf("stopped: %s\n", st.error().message.c_str());
  // with the stable count the same scene runs on
  World ok = column_world(c, true, 0.0, tip, stable);
  ASSERT_TRUE(ok.prepare().ok());
  for (int i = 0; i < 20000; ++i) ASSERT_TRUE(ok.step().ok());
}

}  // namespace
}  // namespace sabodem::testing
