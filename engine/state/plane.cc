#include "sabodem/engine/state/plane.h"

namespace sabodem {

Plane Plane::half_space(const Vec3& origin, const Vec3& normal, std::uint16_t material) {
  Plane p;
  p.origin = origin;
  p.normal = normal.normalized();
  p.axis_u = any_orthogonal(p.normal);
  p.axis_v = p.normal.cross(p.axis_u);
  p.material = material;
  return p;
}

Plane Plane::rectangle(const Vec3& centre, const Vec3& u, const Vec3& v, double half_u,
                       double half_v, std::uint16_t material) {
  Plane p;
  p.origin = centre;
  p.axis_u = u.normalized();
  p.normal = p.axis_u.cross(v).normalized();
  p.axis_v = p.normal.cross(p.axis_u);
  p.half_u = half_u;
  p.half_v = half_v;
  p.material = material;
  return p;
}

}  // namespace sabodem
