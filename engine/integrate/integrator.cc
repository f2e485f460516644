#include "engine/integrate/integrator.h"

#include <algorithm>
#include <cmath>

#include "engine/integrate/posture_matrix.h"

namespace sabodem {
namespace {

Vec3 omega_from_momentum(const Mat3& r, const Vec3& inv_inertia, const Vec3& l) {
  return r * inv_inertia.cwiseProduct(r.transpose() * l);
}

}  // namespace

IntegrationStats integrate(BodyStore& b, const IntegrationInputs& in, std::size_t begin,
                           std::size_t end) {
  IntegrationStats stats;
  const double dt = in.dt;
  const std::size_t n = std::min(end, b.size());
  const bool watch = in.reference_position && in.reference_position->size() == b.size();
  const double limit = in.rebuild_distance;
  const double limit2 = limit * limit;
  double work = 0.0;
  for (std::size_t i = begin; i < n; ++i) {
    const double im = b.inv_mass[i];
    if (im == 0.0) continue;  // fixed bodies never move

    Vec3& v = b.velocity[i];
    v += b.force[i] * (im * dt);
    if (in.body_force) work += (*in.body_force)[i].dot(v) * dt;
    Vec3& x = b.position[i];
    x += v * dt;
    in.periodic.wrap(x);

    const Vec3& ii = b.inv_inertia_body[i];
    Vec3& w = b.angular_velocity[i];
    const bool isotropic = ii.x() == ii.y() && ii.y() == ii.z();
    if (isotropic) {
      w += b.torque[i] * (ii.x() * dt);
      const bool turn = b.kind[i] != BodyKind::kBoulder || in.boulder_orientation;
      if (turn && in.method == RotationMethod::kQuaternion) {
        b.orientation[i] = (quat_from_rotation_vector(w * dt) * b.orientation[i]).normalized();
        if (b.kind[i] != BodyKind::kBoulder) b.rotation[i] = b.orientation[i].toRotationMatrix();
      } else if (turn) {
        b.rotation[i] = posture_matrix_update(b.rotation[i].transpose(), w * dt).transpose();
        if (b.kind[i] != BodyKind::kBoulder) b.orientation[i] = Quat(b.rotation[i]).normalized();
      }
    } else {
      const Mat3& r0 = b.rotation[i];
      Vec3& l = b.angular_momentum[i];
      l += b.torque[i] * dt;
      const Vec3 w0 = omega_from_momentum(r0, ii, l);
      if (in.method == RotationMethod::kQuaternion) {
        const Quat q0 = b.orientation[i];
        const Quat qmid = (quat_from_rotation_vector(0.5 * dt * w0) * q0).normalized();
        const Vec3 wmid = omega_from_momentum(qmid.toRotationMatrix(), ii, l);
        b.orientation[i] = (quat_from_rotation_vector(dt * wmid) * q0).normalized();
        b.rotation[i] = b.orientation[i].toRotationMatrix();
      } else {
        b.rotation[i] = posture_matrix_update(r0.transpose(), w0 * dt).transpose();
        // connect springs read orientations as quaternions: the one nearest the posture matrix
        b.orientation[i] = Quat(b.rotation[i]).normalized();
      }
      w = omega_from_momentum(b.rotation[i], ii, l);
      b.axis[i] = b.rotation[i].col(0);
    }
    if (in.body_torque) work += (*in.body_torque)[i].dot(w) * dt;

    if (!std::isfinite(x.x() + x.y() + x.z() + v.x() + v.y() + v.z() + w.x() + w.y() + w.z())) {
      if (!stats.non_finite) stats.non_finite_body = static_cast<std::uint32_t>(i);
      stats.non_finite = true;
    }
    // rotational energy L.w / 2, with L known for anisotropic bodies
    stats.kinetic_energy +=
        0.5 * (b.mass[i] * v.squaredNorm() + (isotropic ? b.inertia_body[i].x() * w.squaredNorm()
                                                        : b.angular_momentum[i].dot(w)));

    if (watch && !stats.rebuild_due) {
      const Vec3 d = in.periodic.min_image(x - (*in.reference_position)[i]);
      if (b.half_length[i] == 0.0) {
        stats.rebuild_due = d.squaredNorm() > limit2;
      } else {
        // the far end of a cylinder moves by the centre's motion plus its turn times its half
        // length
        stats.rebuild_due =
            d.norm() + b.half_length[i] * (b.axis[i] - (*in.reference_axis)[i]).norm() > limit;
      }
    }
  }
  // Work of this step: the displacement over the step is exactly v_{n+1/2} dt, so W = F . v dt
  // with the velocity just updated. Only positive work counts, keeping the budget an upper bound.
  stats.work = work > 0.0 ? work : 0.0;
  if (!watch) stats.rebuild_due = true;
  return stats;
}

}  // namespace sabodem
