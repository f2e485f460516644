// Element loads and section stresses (engine/observe/element_load.h): the formula on its own
// against hand-computed sections, and a cantilever column with a tip load against statics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "sabodem/engine/observe/element_load.h"
#include "sabodem/engine/scene/frame_builder.h"
#include "support/relax.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

constexpr double kPi = 3.14159265358979323846;

PipeSection pipe(double outer, double inner) {
  PipeSection s;
  s.youngs_modulus = 205e9;
  s.shear_modulus = 79e9;
  s.outer_diameter = outer;
  s.inner_diameter = inner;
  return s;
}

TEST(SectionStress, SolidRodAndHollowPipeByHand) {
  // solid rod D = 20 mm: A = pi D^2 / 4, W = pi D^3 / 32
  {
    const double d = 0.020, n = -1500.0, m = 12.0;
    const SectionStress s = section_stress(pipe(d, 0.0), n, m);
    const double a = kPi * d * d / 4.0, w = kPi * d * d * d / 32.0;
    EXPECT_NEAR(s.axial_pa, n / a, 1e-9 * std::abs(n / a));
    EXPECT_NEAR(s.bending_pa, m / w, 1e-9 * m / w);
    EXPECT_NEAR(s.max_pa, std::abs(n) / a + m / w, 1e-9 * (std::abs(n) / a + m / w));
  }
  // pipe 15 x 2 mm: A = pi (D^2 - d^2) / 4, W = pi (D^4 - d^4) / (32 D)
  {
    const double o = 0.015, i = 0.011, n = 800.0, m = -3.0;
    const SectionStress s = section_stress(pipe(o, i), n, m);
    const double a = kPi * (o * o - i * i) / 4.0;
    const double w = kPi * (o * o * o * o - i * i * i * i) / (32.0 * o);
    EXPECT_NEAR(s.axial_pa, n / a, 1e-9 * n / a);
    EXPECT_NEAR(s.bending_pa, 3.0 / w, 1e-9 * 3.0 / w);  // the magnitude
    EXPECT_NEAR(s.max_pa, n / a + 3.0 / w, 1e-9 * (n / a + 3.0 / w));
  }
  // no section: zeros, not infinities
  const SectionStress none = section_stress(PipeSection{}, 10.0, 1.0);
  EXPECT_EQ(none.max_pa, 0.0);
  EXPECT_EQ(none.axial_pa, 0.0);
}

// A column clamped at the bed, a horizontal load F at its top: at the root the bending moment is
// F L and the stress F L / W (no axial force, no gravity). The frame is relaxed to rest (dynamic
// relaxation); the deflection, F L^3 / 3 E I = 3e-5 m, changes the lever by far less than the
// 0.5 % allowed, which is what relaxation leaves of the transient.
TEST(ElementLoads, CantileverColumnTipLoadGivesFLAtTheRoot) {
  const double L = 0.26, F = 2.0;
  WorldSettings ws = settings(Vec3::Zero(), 0.0);
  World w(ws, ContactLawTable());
  w.add_force_field(std::make_unique<StructureDrag>(3000.0));
  FrameDesc d;
  d.nodes = {{Vec3::Zero(), NodeSupport::kFixed}, {Vec3(0, 0, L), NodeSupport::kFree}};
  FrameMember col;
  col.name = "column";
  col.kind = MemberKind::kUpstreamColumn;
  col.outer_diameter_m = 0.015;
  col.inner_diameter_m = 0.011;
  col.elements = 8;
  d.members = {col};
  auto rep = build_frame(w, d);
  ASSERT_TRUE(rep.ok()) << rep.error().to_string();
  const Member& member = w.structure().members[0];
  const std::uint32_t root = member.elements.front();
  const std::uint32_t top = member.elements.back();
  BodyStore& b = w.bodies();
  const Vec3 tip = b.position[top] + b.rotation[top].col(0) * b.half_length[top];
  b.external_force[top] += Vec3(F, 0, 0);
  b.external_torque[top] += (tip - b.position[top]).cross(Vec3(F, 0, 0));
  ASSERT_TRUE(w.prepare().ok());
  ASSERT_TRUE(relax(w, 0.3).ok());

  const std::vector<ElementLoad> loads =
      element_loads(w.structure(), w.bodies(), w.springs(), w.contact_loads().element);
  ASSERT_EQ(loads.size(), w.bodies().size());
  const ElementLoad& r = loads[root];
  EXPECT_EQ(r.member, 0);
  EXPECT_EQ(r.member_kind, MemberKind::kUpstreamColumn);
  const double wmod = member.section.section_modulus();
  std::printf("cantilever root: M %.6e N m, F L %.6e N m (%.4f %%), sigma_b %.6e Pa\n",
              r.bending_nm, F * L, 100.0 * (r.bending_nm / (F * L) - 1.0), r.stress.bending_pa);
  EXPECT_NEAR(r.bending_nm, F * L, 0.005 * F * L);
  EXPECT_NEAR(r.stress.bending_pa, F * L / wmod, 0.005 * F * L / wmod);
  EXPECT_LT(std::abs(r.axial_n), 1e-3 * F);
  EXPECT_NEAR(r.utilisation, r.stress.max_pa / member.yield_stress_pa, 1e-12);
  // along the column the moment falls linearly to the top: F (L - z) at each spring, and an
  // element reports its worse end, the lower one
  for (std::uint32_t e : member.elements) {
    const double z_low = b.position[e].z() - b.half_length[e];
    const double want = F * (L - std::max(0.0, z_low));
    EXPECT_NEAR(loads[e].bending_nm, want, 0.005 * F * L) << "element at z = " << b.position[e].z();
  }
  // the top element: its lower spring sits one element length below the tip
  EXPECT_GT(loads[top].bending_nm, 0.0);
}

}  // namespace
}  // namespace sabodem::testing
