// An undamped beam fixed at both ends with a boulder bouncing on it, held over it by four
// cantilever posts (a ball on a round beam would roll off): every contact is one the structure's
// inner loop resolves, and nothing dissipates. The energy check of the multi-rate scheme
// (tests/verification/multi_rate_test.cc and its long version).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sabodem/engine/scene/frame_builder.h"
#include "support/scenes.h"

namespace sabodem::testing {

struct EnergyRun {
  double drift = 0.0;  // largest |E - E0| / E0 seen
  long steps = 0;
  double time = 0.0;
  int inner = 1;
};

// A beam fixed at both ends with a boulder bouncing on it, held over it by four cantilever posts
// around the point of impact (a ball on a round beam would roll off): every contact is one the
// structure's inner loop resolves, and nothing dissipates.
inline EnergyRun bouncing_energy(bool multi_rate, long outer_steps, double duration) {
  ContactParams law = frictionless(1e6, 0.0);
  WorldSettings ws = settings(Vec3(0, 0, -9.81), 0.0);
  ws.time_step.multi_rate = multi_rate;
  World w(ws, ContactLawTable(1, law));
  const double r = 0.0175, x0 = 0.045, post = 0.0075 + r + 0.004;
  FrameDesc d;
  d.damping_ratio = 0.0;
  d.nodes = {{Vec3(-0.15, 0, 0), NodeSupport::kFixed}, {Vec3(0.15, 0, 0), NodeSupport::kFixed}};
  FrameMember m;
  m.outer_diameter_m = 0.015;
  m.material = FrameMaterial{9.0e9, 0.6e9, 450.0, 50.0e6};
  m.from = 0;
  m.to = 1;
  m.elements = 4;  // a coarse frame: a million outer steps must stay quick
  d.members = {m};
  for (const Vec3& at :
       {Vec3(x0 - post, 0, 0), Vec3(x0 + post, 0, 0), Vec3(x0, -post, 0), Vec3(x0, post, 0)}) {
    const int base = static_cast<int>(d.nodes.size());
    d.nodes.push_back({at + Vec3(0, 0, 0.02), NodeSupport::kFixed});
    d.nodes.push_back({at + Vec3(0, 0, 0.12), NodeSupport::kFree});
    m.from = base;
    m.to = base + 1;
    m.elements = 2;
    d.members.push_back(m);
  }
  EXPECT_TRUE(build_frame(w, d).ok());
  add_sphere(w, Vec3(x0, 0, 0.0075 + r + 0.03), r);  // 3 cm above the beam
  EXPECT_TRUE(w.prepare().ok());
  const BodyStore& b = w.bodies();
  auto energy = [&] {
    double e = w.kinetic_energy() + w.spring_energy() + w.contact_energy();
    for (std::size_t i = 0; i < b.size(); ++i)
      if (b.inv_mass[i] > 0.0) e -= b.mass[i] * w.settings().gravity.dot(b.position[i]);
    return e;
  };
  // the kinetic energy is known after a step: start there
  EXPECT_TRUE(w.step().ok());
  const double e0 = energy();
  EnergyRun out;
  out.inner = w.time_step().inner_steps;
  for (long k = 1; (outer_steps > 0 ? k < outer_steps : w.time() < duration); ++k) {
    const Status s = w.step();
    if (!s.ok()) {
      ADD_FAILURE() << s.error().to_string();
      break;
    }
    if (k % 500 == 0) out.drift = std::max(out.drift, std::abs(energy() - e0) / std::abs(e0));
  }
  const std::uint32_t boulder = static_cast<std::uint32_t>(b.boulder_begin());
  EXPECT_GT(b.position[boulder].z(), 0.0) << "the boulder stayed in its cage";
  out.steps = w.steps();
  out.time = w.time();
  return out;
}

}  // namespace sabodem::testing
