#pragma once

#include <algorithm>
#include <cmath>

#include "sabodem/engine/narrow_phase/contact_geometry.h"
#include "sabodem/engine/state/plane.h"

namespace sabodem {

// Sphere (centre x, radius r) against a one-sided plane or finite rectangle. A sphere whose
// centre has passed behind the plane by more than its radius is not in contact: a half-space
// never pulls a body through to its far side.
inline bool sphere_plane(const Vec3& x, double r, const Plane& p, ContactGeometry& g) {
  const Vec3 rel = x - p.origin;
  const double s = rel.dot(p.normal);
  if (s >= r || s <= -r) return false;
  if (!p.bounded()) {
    g.normal = p.normal;
    g.overlap = r - s;
    g.arm_a = -p.normal * (r - 0.5 * g.overlap);
    g.feature = ContactFeature::kSurface;
    return true;
  }
  const double u = rel.dot(p.axis_u);
  const double v = rel.dot(p.axis_v);
  const double uc = p.half_u > 0.0 ? std::clamp(u, -p.half_u, p.half_u) : u;
  const double vc = p.half_v > 0.0 ? std::clamp(v, -p.half_v, p.half_v) : v;
  if (uc == u && vc == v) {  // over the face
    g.normal = p.normal;
    g.overlap = r - s;
    g.arm_a = -p.normal * (r - 0.5 * g.overlap);
    g.feature = ContactFeature::kSurface;
    return true;
  }
  if (s < 0.0) return false;  // beside the rectangle and behind it: not touching its front
  const Vec3 closest = p.origin + uc * p.axis_u + vc * p.axis_v;
  const Vec3 d = x - closest;
  const double dist2 = d.squaredNorm();
  if (dist2 >= r * r || dist2 == 0.0) return false;
  const double dist = std::sqrt(dist2);
  g.normal = d / dist;
  g.overlap = r - dist;
  g.arm_a = -g.normal * (r - 0.5 * g.overlap);
  g.feature = ContactFeature::kEdge;
  return true;
}

}  // namespace sabodem
