// Dynamic relaxation for static tests: a mass-proportional drag on the structure (a force field,
// so the engine is unchanged) takes a frame to its static equilibrium in a few periods.
#pragma once

#include <algorithm>

#include "sabodem/engine/state/body_force_field.h"
#include "sabodem/engine/world/world.h"

namespace sabodem::testing {

class StructureDrag : public BodyForceField {
 public:
  explicit StructureDrag(double rate_per_s, bool boulders_too = false)
      : rate_(rate_per_s), all_(boulders_too) {}
  void set_rate(double rate_per_s) { rate_ = rate_per_s; }
  const char* name() const override { return "structure drag"; }
  void apply(BodyStore& b, double, double, std::size_t begin, std::size_t end,
             std::size_t) override {
    if (rate_ == 0.0) return;
    if (!all_) end = std::min(end, b.boulder_begin());
    for (std::size_t i = begin; i < end; ++i) {
      if (b.inv_mass[i] == 0.0) continue;
      b.force[i] -= rate_ * b.mass[i] * b.velocity[i];
      // rotational drag alike, through the inertia
      const Mat3& r = b.rotation[i];
      const Vec3 wb = r.transpose() * b.angular_velocity[i];
      b.torque[i] -= rate_ * (r * b.inertia_body[i].cwiseProduct(wb));
    }
  }

 private:
  double rate_;
  bool all_;
};

// Steps until the structure's kinetic energy stays below `tol` J (or max_time passes).
inline Status relax(World& w, double max_time_s, double tol = 1e-14) {
  while (w.time() < max_time_s) {
    if (Status s = w.step(); !s) return s;
    if (w.steps() > 2000 && w.kinetic_energy() < tol) break;
  }
  return {};
}

}  // namespace sabodem::testing
