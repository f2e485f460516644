// Vector types and the few rotation helpers the engine shares. Eigen fixed-size types compile to
// plain scalar code; we keep them unaligned (Vector3d) so std::vector<Vec3> is a dense SoA column.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace sabodem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat2 = Eigen::Matrix2d;
using Quat = Eigen::Quaterniond;

constexpr double kPi = 3.14159265358979323846;
inline double deg_to_rad(double deg) {
  return deg * kPi / 180.0;
}

// Unit quaternion of the rotation by vector `theta` (axis * angle), exact for any angle.
inline Quat quat_from_rotation_vector(const Vec3& theta) {
  const double a2 = theta.squaredNorm();
  if (a2 < 1e-6) {
    // a step turns a body by far less than a milliradian: the series cos(a/2) = 1 - a^2/8 + ...,
    // sin(a/2)/a = 1/2 - a^2/48 + ... is exact to round-off there (next terms ~a^4/384) and
    // needs no trigonometry
    const double s = 0.5 - a2 / 48.0;
    return Quat(1.0 - a2 / 8.0 + a2 * a2 / 384.0, s * theta.x(), s * theta.y(), s * theta.z())
        .normalized();
  }
  const double angle = std::sqrt(a2);
  const double s = std::sin(0.5 * angle) / angle;
  return Quat(std::cos(0.5 * angle), s * theta.x(), s * theta.y(), s * theta.z());
}

// Rotation vector (axis * angle, angle in [0, pi]) of a unit quaternion.
inline Vec3 rotation_vector_from_quat(Quat q) {
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation
  const Vec3 v(q.x(), q.y(), q.z());
  const double s2 = v.squaredNorm();
  if (s2 < 1e-8 && q.w() > 0.5) {
    // small rotations: 2 atan2(s, w) / s = (2/w)(1 - t^2/3 + t^4/5), t = s/w, exact to round-off
    const double t2 = s2 / (q.w() * q.w());
    return v * (2.0 / q.w() * (1.0 - t2 / 3.0 + t2 * t2 / 5.0));
  }
  const double s = std::sqrt(s2);
  if (s < 1e-12) return 2.0 * v;
  const double angle = 2.0 * std::atan2(s, q.w());
  return v * (angle / s);
}

inline Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// Any unit vector orthogonal to n (stable for every direction).
inline Vec3 any_orthogonal(const Vec3& n) {
  const Vec3 a = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return n.cross(a).normalized();
}

// A tangential (or rolling) spring's history turned into the current tangent plane with its
// length kept: the elastic energy is not changed by a rigid rotation of the pair. Every
// contact law's, and the grain bonds' stored shear.
inline Vec3 rotate_into_tangent_plane(const Vec3& history, const Vec3& n) {
  const double len2 = history.squaredNorm();
  if (len2 == 0.0) return history;
  Vec3 t = history - n * n.dot(history);
  const double t2 = t.squaredNorm();
  if (t2 > 0.0) t *= std::sqrt(len2 / t2);
  return t;
}

}  // namespace sabodem
