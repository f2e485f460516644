// The dam frame as rigid elements and connect springs, against beam theory: a cantilever (with a
// convergence check over elements per member), a fixed-fixed beam and a portal frame against an
// independent Timoshenko direct-stiffness solution, and the cantilever's first natural frequency.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "sabodem/engine/scene/frame_builder.h"
#include "support/closed_forms.h"
#include "support/frame_dsm.h"
#include "support/relax.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

// A steel pipe 15 x 2 mm (a 1/40 model of a 600 mm pipe would be 15 mm; the wall gives the
// hollow-section terms something to do).
FrameMember pipe(int from, int to, int elements) {
  FrameMember m;
  m.from = from;
  m.to = to;
  m.outer_diameter_m = 0.015;
  m.inner_diameter_m = 0.011;
  m.elements = elements;
  return m;
}

PipeSection section() {
  PipeSection s;
  s.youngs_modulus = 205e9;
  s.shear_modulus = 79e9;
  s.outer_diameter = 0.015;
  s.inner_diameter = 0.011;
  return s;
}

DsmSection dsm_section() {
  const PipeSection s = section();
  return {s.youngs_modulus, s.shear_modulus,      s.area(), s.second_moment(), s.second_moment(),
          s.polar_moment(), s.shear_coefficient()};
}

World frame_world(double drag) {
  WorldSettings s = settings(Vec3::Zero(), 0.0);
  World w(s, ContactLawTable());
  if (drag > 0.0) w.add_force_field(std::make_unique<StructureDrag>(drag));
  return w;
}

// Applies a force at a point of a body (as an external force plus its moment about the centre).
void push(World& w, std::uint32_t body, const Vec3& point, const Vec3& f) {
  w.bodies().external_force[body] += f;
  w.bodies().external_torque[body] += (point - w.bodies().position[body]).cross(f);
}

Vec3 tip_of(const World& w, std::uint32_t body) {
  const BodyStore& b = w.bodies();
  return b.position[body] + b.rotation[body].col(0) * b.half_length[body];
}

TEST(Frame, CantileverTipDeflectionConvergesToTimoshenko) {
  const double L = 0.26, P = 2.0;
  const PipeSection s = section();
  const double want = P * L * L * L / (3.0 * s.youngs_modulus * s.second_moment()) +
                      P * L / (s.shear_coefficient() * s.shear_modulus * s.area());
  double previous_error = 1e9;
  for (int n : {2, 4, 8, 16}) {
    World w = frame_world(3000.0);
    FrameDesc d;
    d.nodes = {{Vec3::Zero(), NodeSupport::kFixed}, {Vec3(L, 0, 0), NodeSupport::kFree}};
    d.members = {pipe(0, 1, n)};
    auto rep = build_frame(w, d);
    ASSERT_TRUE(rep.ok()) << rep.error().to_string();
    const std::uint32_t last = w.structure().members[0].elements.back();
    const Vec3 tip0 = tip_of(w, last);
    push(w, last, tip0, Vec3(0, 0, -P));
    ASSERT_TRUE(w.prepare().ok());
    ASSERT_TRUE(relax(w, 0.2).ok());
    const double got = -(tip_of(w, last) - tip0).z();
    const double err = std::abs(got / want - 1.0);
    std::printf("cantilever n=%2d: tip %.6e m, theory %.6e m, error %.3f %% (dt %.2e s)\n", n, got,
                want, 100.0 * err, w.dt());
    EXPECT_LT(err, previous_error) << "refining must reduce the error";
    previous_error = err;
    if (n >= 8) {
      EXPECT_LT(err, 0.02);
    }
  }
}

struct FixedFixed {
  double deflection, reaction, end_moment;
};
FixedFixed fixed_fixed(int n, double L, double P) {
  World w = frame_world(3000.0);
  FrameDesc d;
  d.nodes = {{Vec3::Zero(), NodeSupport::kFixed}, {Vec3(L, 0, 0), NodeSupport::kFixed}};
  d.members = {pipe(0, 1, n)};
  EXPECT_TRUE(build_frame(w, d).ok());
  const std::uint32_t mid = w.structure().members[0].elements[n / 2];
  const Vec3 x0 = w.bodies().position[mid];
  push(w, mid, x0, Vec3(0, 0, -P));
  EXPECT_TRUE(w.prepare().ok());
  EXPECT_TRUE(relax(w, 0.2).ok());
  FixedFixed out{-(w.bodies().position[mid] - x0).z(), 0.0, 0.0};
  const ConnectSprings& sp = w.springs();
  for (std::size_t k = 0; k < sp.size(); ++k) {
    if (sp.role[k] != SpringRole::kSupport || sp.point[k].x() > L / 2) continue;
    out.reaction = sp.force[k].z();  // the support pushes the frame up
    out.end_moment = std::hypot(sp.local_moment[k].y(), sp.local_moment[k].z());
  }
  return out;
}

TEST(Frame, FixedFixedBeamMatchesDirectStiffness) {
  const double L = 0.27, P = 5.0;
  FrameDsm dsm;
  const int a = dsm.add_node(Vec3::Zero()), m = dsm.add_node(Vec3(L / 2, 0, 0)),
            b = dsm.add_node(Vec3(L, 0, 0));
  dsm.fix(a);
  dsm.fix(b);
  dsm.add_element(a, m, dsm_section());
  dsm.add_element(m, b, dsm_section());
  dsm.load(m, Vec3(0, 0, -P));
  Eigen::VectorXd reac;
  const Eigen::VectorXd u = dsm.solve(&reac);
  const double want = -u[6 * m + 2];
  double previous = 1e9;
  for (int n : {5, 9, 15, 21}) {  // odd: an element centre at midspan, where the load goes
    const FixedFixed got = fixed_fixed(n, L, P);
    const double err = std::abs(got.deflection / want - 1.0);
    std::printf(
        "fixed-fixed n=%2d: midspan %.6e m (DSM %.6e, error %.3f %%), reaction %.4f N "
        "(DSM %.4f), end moment %.5f N m (DSM %.5f)\n",
        n, got.deflection, want, 100.0 * err, got.reaction, reac[6 * a + 2], got.end_moment,
        std::abs(reac[6 * a + 4]));
    EXPECT_LT(err, previous);
    previous = err;
    // statics hold at any resolution: each support takes half the load
    EXPECT_NEAR(got.reaction, reac[6 * a + 2], 0.01 * P);
    if (n >= 15) {
      EXPECT_LT(err, 0.02);
      EXPECT_NEAR(got.end_moment, std::abs(reac[6 * a + 4]), 0.02 * std::abs(reac[6 * a + 4]));
    }
  }
}

TEST(Frame, PortalFrameSwayMatchesDirectStiffness) {
  const double H = 0.26, B = 0.27, P = 3.0;
  World w = frame_world(2000.0);
  FrameDesc d;
  d.nodes = {{Vec3(0, 0, 0), NodeSupport::kFixed},
             {Vec3(0, 0, H), NodeSupport::kFree},
             {Vec3(B, 0, H), NodeSupport::kFree},
             {Vec3(B, 0, 0), NodeSupport::kFixed}};
  d.members = {pipe(0, 1, 12), pipe(1, 2, 12), pipe(3, 2, 12)};
  auto rep = build_frame(w, d);
  ASSERT_TRUE(rep.ok()) << rep.error().to_string();
  ASSERT_EQ(rep->spheres, 2u);  // the two corners are rigid joint spheres
  const std::uint32_t corner = static_cast<std::uint32_t>(rep->node_body[1]);
  const Vec3 x0 = w.bodies().position[corner];
  push(w, corner, x0, Vec3(P, 0, 0));
  ASSERT_TRUE(w.prepare().ok());
  ASSERT_TRUE(relax(w, 0.3).ok());
  const double sway = (w.bodies().position[corner] - x0).x();

  FrameDsm dsm;
  int nd[4];
  for (int k = 0; k < 4; ++k) nd[k] = dsm.add_node(d.nodes[k].position);
  dsm.fix(nd[0]);
  dsm.fix(nd[3]);
  dsm.add_element(nd[0], nd[1], dsm_section());
  dsm.add_element(nd[1], nd[2], dsm_section());
  dsm.add_element(nd[3], nd[2], dsm_section());
  dsm.load(nd[1], Vec3(P, 0, 0));
  Eigen::VectorXd reac;
  const Eigen::VectorXd u = dsm.solve(&reac);
  const double want = u[6 * nd[1]];
  // base shears and moments from the support springs
  const ConnectSprings& sp = w.springs();
  double shear_left = 0, shear_right = 0, moment_left = 0;
  for (std::size_t k = 0; k < sp.size(); ++k) {
    if (sp.role[k] != SpringRole::kSupport) continue;
    const double fx = -sp.force[k].x();
    if (sp.point[k].x() < B / 2) {
      shear_left = fx;
      moment_left = sp.moment[k].y();
    } else {
      shear_right = fx;
    }
  }
  std::printf(
      "portal: sway %.6e m (DSM %.6e, error %.3f %%), base shears %.4f + %.4f N (DSM %.4f "
      "+ %.4f), base moment %.5f N m (DSM %.5f)\n",
      sway, want, 100.0 * (sway / want - 1.0), shear_left, shear_right, -reac[6 * nd[0]],
      -reac[6 * nd[3]], -moment_left, reac[6 * nd[0] + 4]);
  EXPECT_NEAR(sway, want, 0.02 * want);
  EXPECT_NEAR(shear_left, -reac[6 * nd[0]], 0.02 * P);
  EXPECT_NEAR(shear_right, -reac[6 * nd[3]], 0.02 * P);
  // the spring's couple is the one on the frame; the DSM reaction likewise: compare magnitudes
  EXPECT_NEAR(std::abs(moment_left), std::abs(reac[6 * nd[0] + 4]),
              0.02 * std::abs(reac[6 * nd[0] + 4]));
}

TEST(Frame, CantileverFirstNaturalFrequency) {
  const double L = 0.5;
  const int n = 20;
  World w = frame_world(0.0);
  auto drag = std::make_unique<StructureDrag>(3000.0);
  StructureDrag* drag_field = drag.get();
  w.add_force_field(std::move(drag));
  FrameDesc d;
  d.damping_ratio = 0.0;
  d.nodes = {{Vec3::Zero(), NodeSupport::kFixed}, {Vec3(L, 0, 0), NodeSupport::kFree}};
  d.members = {pipe(0, 1, n)};
  ASSERT_TRUE(build_frame(w, d).ok());
  const std::uint32_t last = w.structure().members[0].elements.back();
  const Vec3 tip0 = tip_of(w, last);
  // released from the static shape of a tip load, the beam vibrates mostly in its first mode
  push(w, last, tip0, Vec3(0, 0, -1.0));
  ASSERT_TRUE(w.prepare().ok());
  ASSERT_TRUE(relax(w, 0.3).ok());
  w.bodies().external_force[last].setZero();
  w.bodies().external_torque[last].setZero();
  drag_field->set_rate(0.0);
  // period from upward zero crossings of the tip deflection over ten periods
  std::vector<double> crossings;
  double prev = (tip_of(w, last) - tip0).z();
  while (crossings.size() < 11 && w.time() < 2.0) {
    ASSERT_TRUE(w.step().ok());
    const double z = (tip_of(w, last) - tip0).z();
    if (prev < 0.0 && z >= 0.0) crossings.push_back(w.time() - w.dt() * z / (z - prev));
    prev = z;
  }
  ASSERT_EQ(crossings.size(), 11u);
  const double f = 10.0 / (crossings.back() - crossings.front());
  const PipeSection s = section();
  const double rho_a = 7850.0 * s.area();
  const double want = 1.875104 * 1.875104 / (2.0 * kPi) *
                      std::sqrt(s.youngs_modulus * s.second_moment() / (rho_a * std::pow(L, 4)));
  std::printf("cantilever first frequency: %.3f Hz, Euler-Bernoulli %.3f Hz (%.2f %%)\n", f, want,
              100.0 * (f / want - 1.0));
  EXPECT_NEAR(f, want, 0.03 * want);
}

}  // namespace
}  // namespace sabodem::testing
