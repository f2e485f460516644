// The voidage drag (docs/flow-model.md, "The voidage drag") against its closed forms: Di Felice's
// exponent, the seepage balance, a packed bed at rest taking exactly the seepage force rho g eps J
// per unit volume, and a lone boulder feeling the paper's drag.
#include <gtest/gtest.h>

#include <cmath>

#include "sabodem/engine/core/state_archive.h"
#include "sabodem/engine/flow/water_flow.h"
#include "sabodem/engine/scene/case_builder.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

constexpr double kSlopeDeg = 11.4;

FlowSettings open_flow(bool voidage) {
  FlowSettings s;
  s.depth_m = 0.3;  // every test boulder under water
  s.turbulence = false;
  s.advancing_front = false;
  s.buoyancy = false;
  s.voidage_drag = voidage;
  return s;
}

FlowGeometry open_channel() {
  FlowGeometry g;
  const double th = deg_to_rad(kSlopeDeg);
  g.down = Vec3(std::sin(th), 0.0, -std::cos(th));
  g.has_dam = false;
  g.length_m = 4.35;
  g.boulder_diameter_m = 0.04;
  return g;
}

TEST(VoidageDrag, DiFeliceExponent) {
  EXPECT_NEAR(di_felice_exponent(std::pow(10.0, 1.5)), 3.05, 1e-12);  // the dip
  EXPECT_NEAR(di_felice_exponent(1e6), 3.7, 1e-3);
  EXPECT_NEAR(di_felice_exponent(1e-3), 3.7, 1e-3);
}

TEST(VoidageDrag, TheSeepageSlipBalancesTheGradient) {
  const double eps = 0.45, a = 20.0, j = 0.2, d = 0.035, cd = 0.49, rho = 1000, mu = 1e-3;
  const Seepage s = seepage_slip(eps, a, j, d, cd, rho, mu, 9.81);
  EXPECT_NEAR(s.chi, di_felice_exponent(rho * eps * s.slip_mps * d / mu), 1e-6);
  const double drag = a * 0.5 * rho * cd * std::pow(eps, 2.0 - s.chi) * s.slip_mps * s.slip_mps;
  EXPECT_NEAR(drag, rho * 9.81 * eps * j, 1e-9 * drag);
  EXPECT_EQ(seepage_slip(eps, a, 0.0, d, cd, rho, mu, 9.81).slip_mps, 0.0);  // no gradient
}

// A simple lattice laid on the grid: 4 boulders per bin length along the bed (one on the bin's
// centre), 6 across, planes 2 layers apart, so every layer of an interior bin holds the same solid
// fraction, 0.335, exactly.
struct Bed {
  World world{settings(Vec3::Zero(), 1e-6), ContactLawTable()};
  double r = 0.02, phi = 0.0;
  Bed() {
    for (int i = 0; i <= 20; ++i)
      for (int j = 0; j < 6; ++j)
        for (int k = 0; k < 4; ++k)
          add_sphere(world, Vec3(1.0 + 0.05 * i, -0.125 + 0.05 * j, 0.02 + 0.04 * k), r);
    const WaterFlow f(open_flow(true), open_channel(), 1);
    EXPECT_EQ(f.bin_length(), 0.2);  // 5 d for d = 0.04 m: the lattice below is laid on it
    EXPECT_EQ(f.layer_thickness(), 0.02);
    const double cell = f.bin_length() * f.layer_thickness() * 0.3;
    phi = 4 * 6 * 0.5 * (4.0 / 3.0 * kPi * r * r * r) / cell;
  }
  bool interior(std::size_t i) const {
    const double x = world.bodies().position[i].x();
    return x > 1.3 - 1e-9 && x < 1.7 + 1e-9;
  }
};

void drag_once(WaterFlow& f, BodyStore& b) {
  for (Vec3& v : b.force) v.setZero();
  f.begin_step(b, 0.0, 1e-6, 1);
  f.apply(b, 0.0, 1e-6, 0, b.size(), 0);
}

TEST(VoidageDrag, APackedBedAtRestTakesTheSeepageForce) {
  Bed bed;
  WaterFlow f(open_flow(true), open_channel(), 1);
  BodyStore& b = bed.world.bodies();
  drag_once(f, b);
  ASSERT_NEAR(bed.phi, 0.335, 1e-3);
  const double eps = 1.0 - bed.phi, j = std::sin(deg_to_rad(kSlopeDeg));
  const double v = 4.0 / 3.0 * kPi * bed.r * bed.r * bed.r;
  // rho g eps J per unit volume, shared by phi / V boulders
  const double expected = 1000.0 * 9.81 * eps * j * v / bed.phi;
  int checked = 0;
  for (std::size_t i = b.boulder_begin(); i < b.size(); ++i) {
    if (!bed.interior(i)) continue;
    EXPECT_NEAR(b.force[i].x(), expected, 0.005 * expected) << "boulder at " << b.position[i].x();
    EXPECT_NEAR(b.force[i].z(), 0.0, 1e-12);
    ++checked;
  }
  EXPECT_EQ(checked, 9 * 6 * 4);
  EXPECT_NEAR(f.state().densest_solid_fraction, bed.phi, 1e-9);

  // the paper's drag on the same boulders: the water at full speed inside the bed
  Bed open;
  WaterFlow paper(open_flow(false), open_channel(), 1);
  drag_once(paper, open.world.bodies());
  const double full = open.world.bodies().force[b.boulder_begin()].x();
  EXPECT_GT(full, 7.0 * expected);  // the bed shields each boulder about eightfold (7.8)
}

TEST(VoidageDrag, ALoneBoulderFeelsThePapersDragWithinTwoPercent) {
  for (const double r : {0.015, 0.02}) {
    World lone(settings(Vec3::Zero(), 1e-6), ContactLawTable());
    add_sphere(lone, Vec3(2.0, 0.0, 0.1), r);
    World paper_world(settings(Vec3::Zero(), 1e-6), ContactLawTable());
    add_sphere(paper_world, Vec3(2.0, 0.0, 0.1), r);
    WaterFlow voidage(open_flow(true), open_channel(), 1),
        paper(open_flow(false), open_channel(), 1);
    drag_once(voidage, lone.bodies());
    drag_once(paper, paper_world.bodies());
    const double ratio = lone.bodies().force[0].x() / paper_world.bodies().force[0].x();
    // its own volume in a bin 0.2 x 0.02 x 0.3 m: eps about 0.99, eps^(2-chi) about 1.01
    EXPECT_GE(ratio, 1.0);
    EXPECT_LT(ratio, 1.02) << "r " << r;
  }
}

TEST(VoidageDrag, ABedMovingWithTheWaterFeelsNoSeepage) {
  Bed bed;
  BodyStore& b = bed.world.bodies();
  WaterFlow f(open_flow(true), open_channel(), 1);
  // every boulder at the water's velocity at its depth: no slip, no drag, whatever the packing
  for (std::size_t i = b.boulder_begin(); i < b.size(); ++i)
    b.velocity[i] = Vec3(f.velocity_at(b.position[i].x(), 0.3 - b.position[i].z()), 0.0, 0.0);
  drag_once(f, b);
  const double v = 4.0 / 3.0 * kPi * bed.r * bed.r * bed.r;
  const double seepage = 1000.0 * 9.81 * (1.0 - bed.phi) * 0.198 * v / bed.phi;
  for (std::size_t i = b.boulder_begin(); i < b.size(); ++i) {
    if (bed.interior(i)) {
      EXPECT_LT(std::abs(b.force[i].x()), 0.05 * seepage);
    }
  }
}

TEST(VoidageDrag, TheGridSurvivesACheckpoint) {
  Bed bed;
  BodyStore& b = bed.world.bodies();
  WaterFlow f(open_flow(true), open_channel(), 1);
  drag_once(f, b);
  ArchiveWriter w;
  f.save_state(w);
  // the boulders leave the grid: a grid rebuilt from them would be open water everywhere
  for (Vec3& x : b.position) x.x() += 100.0;
  WaterFlow back(open_flow(true), open_channel(), 1);
  ArchiveReader r(w.data());
  ASSERT_TRUE(back.load_state(r));
  back.begin_step(b, 0.0, 1e-6, 1);  // the refresh is not due (0 < 1 ms): the loaded grid stands
  double ratio0, factor0, ratio1, factor1;
  f.voidage_at(1.5, 0.06, ratio0, factor0);
  back.voidage_at(1.5, 0.06, ratio1, factor1);
  EXPECT_LT(ratio0, 0.5);  // inside the bed
  EXPECT_EQ(ratio1, ratio0);
  EXPECT_EQ(factor1, factor0);
  back.begin_step(b, 2.0 * WaterFlow::kRefresh, 1e-6, 1);  // now due: rebuilt, empty
  back.voidage_at(1.5, 0.06, ratio1, factor1);
  EXPECT_EQ(ratio1, 1.0);
  // a checkpoint of another case's grid is refused
  FlowSettings other = open_flow(true);
  other.depth_m = 0.5;  // more layers
  WaterFlow wrong(other, open_channel(), 1);
  ArchiveReader r2(w.data());
  EXPECT_FALSE(wrong.load_state(r2));
}

TEST(VoidageDrag, TheDamsBackFaceIsAWallForTheGrid) {
  FlowGeometry g = open_channel();
  g.has_dam = true;
  g.dam_face_x_m = 4.1;  // back face 4.17: not on a multiple of the bin length, the grid is laid
  g.dam_depth_m = 0.07;  // from it
  const double back = 4.17;
  World world(settings(Vec3::Zero(), 1e-6), ContactLawTable());
  for (int i = 0; i < 16; ++i)  // a packed bed over the 0.8 m in front of the back face
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 4; ++k)
        add_sphere(world, Vec3(back - 0.025 - 0.05 * i, -0.125 + 0.05 * j, 0.02 + 0.04 * k), 0.02);
  WaterFlow f(open_flow(true), g, 1);
  BodyStore& b = world.bodies();
  drag_once(f, b);
  double in_front, fac, at_face, behind;
  f.voidage_at(back - 0.1, 0.06, in_front, fac);  // the centre of the bin in front of the wall
  f.voidage_at(back - 0.005, 0.06, at_face, fac);
  f.voidage_at(back + 0.005, 0.06, behind, fac);
  EXPECT_LT(in_front, 0.5);
  EXPECT_EQ(at_face, in_front);  // not averaged with the open water behind the dam
  EXPECT_EQ(behind, 1.0);
}

TEST(VoidageDrag, TheGentlestSlopeLeavesALoneBoulderThePapersDrag) {
  const FlowSettings s = open_flow(true);
  const double gentlest = voidage_gentlest_slope_deg(s, 9.81, 0.04, 0.3);
  // the paper's flow (U = 2.22 m/s) and 40 mm boulders: U^2 C_D a / (2 g eps^2.7) = sin 4.75 deg
  EXPECT_NEAR(gentlest, 4.754, 0.001);
  for (const double slope : {gentlest + 0.01, 0.5 * gentlest}) {
    FlowGeometry g = open_channel();
    const double th = deg_to_rad(slope);
    g.down = Vec3(std::sin(th), 0.0, -std::cos(th));
    World lone(settings(Vec3::Zero(), 1e-6), ContactLawTable());
    add_sphere(lone, Vec3(2.1, 0.0, 0.05), 0.02);  // the worst place: a bin's and a layer's centre
    WaterFlow f(s, g, 1);
    drag_once(f, lone.bodies());
    double ratio, factor;
    f.voidage_at(2.1, 0.05, ratio, factor);
    if (slope > gentlest) {
      EXPECT_EQ(ratio, 1.0) << slope << " deg";
    } else {
      EXPECT_LT(ratio, 0.9) << slope << " deg: the limit the case validation refuses";
    }
  }
}

TEST(VoidageDrag, ACaseTooGentleOrTooFineForTheGridIsRefused) {
  CaseSettings c = paper_flume_case();
  c.flow.voidage_drag = true;
  EXPECT_TRUE(validate_case(c).empty());
  c.flume.slope_deg = 3.0;
  auto errors = validate_case(c);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field, "flume.slope_deg");
  EXPECT_NE(errors.front().message.find("voidage_drag"), std::string::npos);
  c.flow.voidage_drag = false;  // the paper's drag has no such limit
  EXPECT_TRUE(validate_case(c).empty());
  c = paper_flume_case();
  c.flow.voidage_drag = true;
  c.flume.length_m = 1000.0;
  c.boulders.diameter_min_m = c.boulders.diameter_max_m = 0.002;
  errors = validate_case(c);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field, "boulders.diameter_max_m");
  EXPECT_NE(errors.front().message.find("1e7"), std::string::npos);
}

// flow.water_over_deposit (docs/flow-model.md, "The water over the deposit"): the resting bed is
// the flow's bed. The lattice at rest stands 0.16 m high at phi 0.335 a layer, so its packed top
// is 0.16 x 0.335 / 0.6 = 0.089 m. In a flow 0.15 m deep a probe at rest at 0.2 m, just over the
// lattice, feels Eq. 11's water below the raised surface (0.239 m), where the paper's flow
// (surface 0.15 m over the bed) leaves it dry.
TEST(VoidageDrag, TheWaterOverADepositRunsOnItsTop) {
  FlowSettings s = open_flow(true);
  s.depth_m = 0.15;
  s.water_over_deposit = true;
  Bed bed;
  const double top = 0.16 * bed.phi / 0.6;
  const double rp = 0.004, zp = 0.2;
  add_sphere(bed.world, Vec3(1.5, 0.0, zp), rp);  // in an interior bin, above the lattice
  BodyStore& b = bed.world.bodies();
  const std::size_t probe = b.size() - 1;
  WaterFlow f(s, open_channel(), 1);
  drag_once(f, b);
  EXPECT_NEAR(f.deposit_top_at(1.5), top, 1e-3 * top);  // the probe's own layer is not bed
  EXPECT_NEAR(f.column_over(f.depth_at(1.5), top), 0.15, 1e-12);  // no dam: the approach depth
  const double u = f.surface_velocity() * (1.0 - 0.2 * (top + 0.15 - zp) / 0.15);  // Eq. 11
  const double drag = 0.5 * 1000.0 * 0.49 * kPi * rp * rp * u * u;  // eps about 1 round the probe
  EXPECT_NEAR(b.force[probe].x(), drag, 0.02 * drag);

  // without the option, or with the bed moving (a layer of moving boulders is flow, not bed),
  // the surface stays 0.15 m over the bed and the probe is dry
  for (const bool moving : {false, true}) {
    FlowSettings paper = s;
    paper.water_over_deposit = moving;
    if (moving)
      for (std::size_t i = b.boulder_begin(); i < probe; ++i) b.velocity[i] = Vec3(1.0, 0, 0);
    WaterFlow g(paper, open_channel(), 1);
    drag_once(g, b);
    EXPECT_LT(g.deposit_top_at(1.5), 1e-5);  // the resting probe's own volume at most
    EXPECT_EQ(b.force[probe].x(), 0.0) << (moving ? "a moving bed" : "the paper's flow");
  }
}

// Over a deposit in the trapping domain the column carries the discharge Eq. 13 gives: its mean
// velocity is h0 U / column with the column's own profile (Eqs. 15-18), at least h0 deep; and the
// deposit's top survives a checkpoint of a case with the option (and only there is written).
TEST(VoidageDrag, TheColumnOverADepositCarriesEq13sDischarge) {
  FlowSettings s = open_flow(true);
  s.depth_m = 0.1;
  s.water_over_deposit = true;
  const WaterFlow f(s, open_channel(), 1);
  for (const double h : {0.15, 0.26, 0.31}) {
    for (const double top : {0.0, 0.05, 0.12, 0.3}) {
      const double column = f.column_over(h, top);
      EXPECT_NEAR(column, std::max(h - top, 0.1), 1e-15);
      double u_bar, alpha, beta;
      f.profile_for(column, u_bar, alpha, beta);
      EXPECT_NEAR(u_bar * column, 0.1 * f.surface_velocity(), 1e-12);  // Eq. 13 over the column
      EXPECT_NEAR(f.velocity_in(column, 0.0), beta * u_bar, 1e-12);    // Eq. 18 at its surface
    }
  }
  Bed bed;
  BodyStore& b = bed.world.bodies();
  WaterFlow a(s, open_channel(), 1);
  drag_once(a, b);
  ArchiveWriter w;
  a.save_state(w);
  for (Vec3& x : b.position) x.x() += 100.0;
  WaterFlow back(s, open_channel(), 1);
  ArchiveReader r(w.data());
  ASSERT_TRUE(back.load_state(r));
  back.begin_step(b, 0.0, 1e-6, 1);  // not due: the loaded top stands
  EXPECT_EQ(back.deposit_top_at(1.5), a.deposit_top_at(1.5));
  EXPECT_GT(back.deposit_top_at(1.5), 0.05);
  FlowSettings without = s;
  without.water_over_deposit = false;  // its archive is one vector shorter
  WaterFlow other(without, open_channel(), 1);
  ArchiveWriter w2;
  other.save_state(w2);
  EXPECT_LT(w2.data().size(), w.data().size());
}

TEST(VoidageDrag, TheWaterOverTheDepositNeedsTheVoidageGrid) {
  FlowSettings s = open_flow(false);
  s.water_over_deposit = true;
  const Status st = s.validate();
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().field, "flow.water_over_deposit");
  EXPECT_NE(st.error().message.find("voidage_drag"), std::string::npos);
  s.voidage_drag = true;
  EXPECT_TRUE(s.validate());
}

}  // namespace
}  // namespace sabodem::testing
