#include "sabodem/engine/integrate/posture_matrix.h"

#include <cmath>

namespace sabodem {
namespace {
Vec3 turn(const Vec3& a, const Vec3& du) {
  const double x = a.x(), y = a.y(), z = a.z();
  const double lxy = std::hypot(x, y), lyz = std::hypot(y, z), lzx = std::hypot(z, x);
  const double phi = std::atan2(y, x), chi = std::atan2(z, y), psi = std::atan2(x, z);
  return Vec3(x + (lxy * std::cos(phi + du.z()) - x) + (lzx * std::sin(psi + du.y()) - x),
              y + (lyz * std::cos(chi + du.x()) - y) + (lxy * std::sin(phi + du.z()) - y),
              z + (lzx * std::cos(psi + du.y()) - z) + (lyz * std::sin(chi + du.x()) - z));
}
}  // namespace

Mat3 posture_matrix_update(const Mat3& a, const Vec3& du) {
  const Vec3 ax = turn(a.row(0).transpose(), du).normalized();
  const Vec3 ay = turn(a.row(1).transpose(), du).normalized();
  Mat3 out;
  out.row(0) = ax.transpose();
  out.row(1) = ay.transpose();
  out.row(2) = ax.cross(ay).transpose();
  return out;
}

}  // namespace sabodem
