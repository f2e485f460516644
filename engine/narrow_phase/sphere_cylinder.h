#pragma once

#include <cmath>

#include "sabodem/engine/narrow_phase/contact_geometry.h"

namespace sabodem {

struct CylinderShape {
  Vec3 axis;           // unit
  double half_length;  // [m]
  double radius;       // [m]
  bool start_joined;   // -x end is a joint node (rounded, shared) rather than a free flat cap
  bool end_joined;     // +x end
};

// Where the sphere centre projects on the cylinder axis, as a parameter in [-h, h] when inside.
inline double axial_coordinate(const Vec3& d, const Vec3& axis) {
  return d.dot(axis);
}

// d = x_sphere - x_cylinder. The cylinder is a finite solid: mantle, and at each end either a flat
// cap (disc + rim) or, where the end is a joint with other cylinders, a spherical node of the
// cylinder radius, so that a chain of elements is a smooth union of capsules. Which of the
// elements meeting at a node reports a node contact is decided by the caller (narrow_phase.cc),
// so that the joint is felt exactly once.
inline bool sphere_cylinder(const Vec3& d, double r, const CylinderShape& c, ContactGeometry& g) {
  const double t = d.dot(c.axis);
  const Vec3 radial = d - t * c.axis;
  const double rho2 = radial.squaredNorm();
  const double h = c.half_length;

  // At a joint end the mantle is half-open: a centre exactly abreast of the joint belongs to the
  // node, which only the node's owner reports; closed intervals would let both elements claim it.
  const bool inside_start = c.start_joined ? t > -h : t >= -h;
  const bool inside_end = c.end_joined ? t < h : t <= h;
  if (inside_start && inside_end) {  // beside the mantle
    const double reach = r + c.radius;
    if (rho2 >= reach * reach) return false;
    const double rho = std::sqrt(rho2);
    if (rho > 0.0) {
      g.normal = radial / rho;
    } else {
      g.normal = any_orthogonal(c.axis);
    }
    g.overlap = reach - rho;
    // A centre inside the cylinder near a free cap leaves through the cap if that is shorter.
    const double to_cap = h - std::abs(t);
    const bool cap_free = t >= 0.0 ? !c.end_joined : !c.start_joined;
    if (rho < c.radius && cap_free && to_cap < c.radius - rho) {
      g.normal = t >= 0.0 ? Vec3(c.axis) : Vec3(-c.axis);
      g.overlap = r + to_cap;
      g.feature = ContactFeature::kCapFace;
    } else {
      g.feature = ContactFeature::kSurface;
    }
    g.arm_a = -g.normal * (r - 0.5 * g.overlap);
    g.arm_b = g.arm_a + d;
    return true;
  }

  const bool at_end = t > 0.0;  // outside the mantle interval: the sign says which end
  const bool joined = at_end ? c.end_joined : c.start_joined;
  const Vec3 tip = (at_end ? h : -h) * c.axis;
  if (joined) {  // rounded node of radius c.radius at the tip
    const Vec3 e = d - tip;
    const double reach = r + c.radius;
    const double dist2 = e.squaredNorm();
    if (dist2 >= reach * reach) return false;
    const double dist = std::sqrt(dist2);
    g.normal = dist > 0.0 ? Vec3(e / dist) : Vec3(at_end ? c.axis : Vec3(-c.axis));
    g.overlap = reach - dist;
    g.feature = at_end ? ContactFeature::kNodeEnd : ContactFeature::kNodeStart;
  } else if (rho2 <= c.radius * c.radius) {  // over the flat cap
    const double gap = std::abs(t) - h;
    if (gap >= r) return false;
    g.normal = at_end ? Vec3(c.axis) : Vec3(-c.axis);
    g.overlap = r - gap;
    g.feature = ContactFeature::kCapFace;
  } else {  // outside the rim circle
    const double rho = std::sqrt(rho2);
    const Vec3 rim = tip + radial * (c.radius / rho);
    const Vec3 e = d - rim;
    const double dist2 = e.squaredNorm();
    if (dist2 >= r * r) return false;
    const double dist = std::sqrt(dist2);
    g.normal = dist > 0.0 ? Vec3(e / dist) : Vec3(radial / rho);
    g.overlap = r - dist;
    g.feature = ContactFeature::kCapRim;
  }
  g.arm_a = -g.normal * (r - 0.5 * g.overlap);
  g.arm_b = g.arm_a + d;
  return true;
}

}  // namespace sabodem
