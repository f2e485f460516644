#include "sabodem/engine/integrate/integrator.h"

#include <algorithm>
#include <cmath>

#include "sabodem/engine/integrate/posture_matrix.h"

namespace sabodem {
namespace {

Vec3 omega_from_momentum(const Mat3& r, const Vec3& inv_inertia, const Vec3& l) {
  return r * inv_inertia.cwiseProduct(r.transpose() * l);
}

inline bool moved_too_far(const BodyStore& b, const IntegrationInputs& in, std::size_t i,
                          const Vec3& x) {
  const Vec3 d = in.periodic.min_image(x - (*in.reference_position)[i]);
  if (b.half_length[i] == 0.0) return d.squaredNorm() > in.rebuild_distance * in.rebuild_distance;
  // the far end of a cylinder moves by the centre's motion plus its turn times its half length
  return d.norm() + b.half_length[i] * (b.axis[i] - (*in.reference_axis)[i]).norm() >
         in.rebuild_distance;
}

}  // namespace

void merge(IntegrationStats& into, const IntegrationStats& from) {
  into.kinetic_energy += from.kinetic_energy;
  into.work += from.work;
  into.rebuild_due = into.rebuild_due || from.rebuild_due;
  if (from.non_finite) into.note_non_finite(from.non_finite_body);
}

void turn_body(BodyStore& b, std::size_t i, const Vec3& turn, RotationMethod method) {
  if (method == RotationMethod::kQuaternion) {
    b.orientation[i] = (quat_from_rotation_vector(turn) * b.orientation[i]).normalized();
    b.rotation[i] = b.orientation[i].toRotationMatrix();
  } else {
    b.rotation[i] = posture_matrix_update(b.rotation[i].transpose(), turn).transpose();
    // connect springs read orientations as quaternions: the one nearest the posture matrix
    b.orientation[i] = Quat(b.rotation[i]).normalized();
  }
  b.axis[i] = b.rotation[i].col(0);
}

void integrate_body(BodyStore& b, const IntegrationInputs& in, std::size_t i,
                    IntegrationStats& stats, double& work) {
  const double dt = in.dt;
  const double im = b.inv_mass[i];
  if (im == 0.0) return;  // fixed bodies never move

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
      b.orientation[i] = Quat(b.rotation[i]).normalized();
    }
    w = omega_from_momentum(b.rotation[i], ii, l);
    b.axis[i] = b.rotation[i].col(0);
  }
  if (in.body_torque) work += (*in.body_torque)[i].dot(w) * dt;

  if (!std::isfinite(x.x() + x.y() + x.z() + v.x() + v.y() + v.z() + w.x() + w.y() + w.z()))
    stats.note_non_finite(static_cast<std::uint32_t>(i));
  // rotational energy L.w / 2, with L known for anisotropic bodies
  stats.kinetic_energy +=
      0.5 * (b.mass[i] * v.squaredNorm() +
             (isotropic ? b.inertia_body[i].x() * w.squaredNorm() : b.angular_momentum[i].dot(w)));
  const bool watch = in.reference_position && in.reference_position->size() == b.size();
  if (!watch || (!stats.rebuild_due && moved_too_far(b, in, i, x))) stats.rebuild_due = true;
}

IntegrationStats integrate_boulders(BodyStore& b, const IntegrationInputs& in, std::size_t begin,
                                    std::size_t end, const std::vector<StepClass>& step_class,
                                    double inner_dt, std::size_t block_size,
                                    std::vector<double>& block_energy,
                                    std::vector<double>& block_work) {
  IntegrationStats stats;
  end = std::min(end, b.size());
  const double dt = in.dt;
  const std::size_t b0 = b.boulder_begin();
  const bool watch = in.reference_position && in.reference_position->size() == b.size();
  const double limit2 = in.rebuild_distance * in.rebuild_distance;
  const bool turn = in.boulder_orientation;
  // the block loop keeps every sum inside one block, in body order
  for (std::size_t k0 = begin; k0 < end;) {
    const std::size_t block = (k0 - b0) / block_size;
    const std::size_t k1 = std::min(end, b0 + (block + 1) * block_size);
    double energy = 0.0, work = 0.0;
    for (std::size_t i = k0; i < k1; ++i) {
      const StepClass cls = step_class[i];
      if (cls == StepClass::kInner) continue;
      const double im = b.inv_mass[i];
      if (im == 0.0) continue;
      // a boulder back from the inner steps holds the velocity at t - inner/2: the kick that
      // brings it to t + outer/2 spans (outer + inner) / 2
      const double kick = cls == StepClass::kDemoted ? 0.5 * (dt + inner_dt) : dt;
      Vec3& v = b.velocity[i];
      v += b.force[i] * (im * kick);
      if (in.body_force) work += (*in.body_force)[i].dot(v) * dt;
      Vec3& x = b.position[i];
      x += v * dt;
      in.periodic.wrap(x);
      const double ii = b.inv_inertia_body[i].x();
      Vec3& w = b.angular_velocity[i];
      w += b.torque[i] * (ii * kick);
      if (turn) turn_body(b, i, w * dt, in.method);
      if (in.body_torque) work += (*in.body_torque)[i].dot(w) * dt;
      if (!std::isfinite(x.x() + x.y() + x.z() + v.x() + v.y() + v.z() + w.x() + w.y() + w.z()))
        stats.note_non_finite(static_cast<std::uint32_t>(i));
      energy += 0.5 * (b.mass[i] * v.squaredNorm() + b.inertia_body[i].x() * w.squaredNorm());
      if (!stats.rebuild_due &&
          (!watch || in.periodic.min_image(x - (*in.reference_position)[i]).squaredNorm() > limit2))
        stats.rebuild_due = true;
    }
    block_energy[block] = energy;
    // Work of this step: the displacement over the step is exactly v_{n+1/2} dt, so W = F . v dt
    // with the velocity just updated. Only positive work counts, keeping the budget an upper bound.
    block_work[block] = work > 0.0 ? work : 0.0;
    k0 = k1;
  }
  return stats;
}

}  // namespace sabodem
