// Static plane elements: the flume bed and walls, or an unbounded half-space. A plane is one-sided:
// bodies live on the side its normal points to.
#pragma once

#include <cstdint>
#include <string>

#include "sabodem/engine/core/math.h"

namespace sabodem {

struct Plane {
  Vec3 origin = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();  // unit, points into the domain
  Vec3 axis_u = Vec3::UnitX();  // unit, in-plane
  Vec3 axis_v = Vec3::UnitY();  // unit, in-plane, normal x axis_u
  double half_u = 0.0;          // half extent along axis_u; <= 0 means unbounded
  double half_v = 0.0;          // half extent along axis_v; <= 0 means unbounded
  std::uint16_t material = 0;
  std::string name;

  bool bounded() const { return half_u > 0.0 || half_v > 0.0; }

  // A half-space through `origin` with the given normal.
  static Plane half_space(const Vec3& origin, const Vec3& normal, std::uint16_t material = 0);
  // A finite rectangle centred at `centre`, spanned by unit `u` and `v` (normal = u x v).
  static Plane rectangle(const Vec3& centre, const Vec3& u, const Vec3& v, double half_u,
                         double half_v, std::uint16_t material = 0);
};

}  // namespace sabodem
