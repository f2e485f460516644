#pragma once

#include <cmath>

#include "sabodem/engine/narrow_phase/contact_geometry.h"

namespace sabodem {

// d = x_a - x_b (minimum image when periodic). Returns false when the spheres do not overlap.
inline bool sphere_sphere(const Vec3& d, double ra, double rb, ContactGeometry& g) {
  const double rsum = ra + rb;
  const double dist2 = d.squaredNorm();
  if (dist2 >= rsum * rsum) return false;
  const double dist = std::sqrt(dist2);
  // coincident centres: any direction is as good as another; pick one deterministically
  g.normal = dist > 0.0 ? Vec3(d * (1.0 / dist)) : Vec3::UnitZ();  // one division, not three
  g.overlap = rsum - dist;
  g.arm_a = -g.normal * (ra - 0.5 * g.overlap);
  g.arm_b = g.arm_a + d;
  g.feature = ContactFeature::kSurface;
  return true;
}

}  // namespace sabodem
