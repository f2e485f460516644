#include "engine/world/body_store.h"

#include <cmath>
#include <string>

namespace sabodem {
namespace {
bool finite(const Vec3& v) {
  return v.allFinite();
}
Vec3 momentum_of(const Quat& q, const Vec3& inertia, const Vec3& w) {
  const Mat3 r = q.toRotationMatrix();
  return r * inertia.cwiseProduct(r.transpose() * w);
}
}  // namespace

void BodyStore::reserve(std::size_t n) {
  position.reserve(n);
  velocity.reserve(n);
  angular_velocity.reserve(n);
  angular_momentum.reserve(n);
  force.reserve(n);
  torque.reserve(n);
  orientation.reserve(n);
  rotation.reserve(n);
  axis.reserve(n);
  radius.reserve(n);
  half_length.reserve(n);
  inv_mass.reserve(n);
  inv_inertia_body.reserve(n);
  shape.reserve(n);
  mass.reserve(n);
  inertia_body.reserve(n);
  id.reserve(n);
  kind.reserve(n);
  material.reserve(n);
  member.reserve(n);
  node_start.reserve(n);
  node_end.reserve(n);
  external_force.reserve(n);
  external_torque.reserve(n);
}

Result<std::uint32_t> BodyStore::add(const BodyDesc& d) {
  if (!(d.radius > 0.0) || !std::isfinite(d.radius))
    return Error::invalid("radius", "must be > 0, got " + std::to_string(d.radius));
  if (d.shape == Shape::kCylinder && (!(d.half_length > 0.0) || !std::isfinite(d.half_length)))
    return Error::invalid("half_length", "must be > 0, got " + std::to_string(d.half_length));
  if (d.inner_radius < 0.0 || d.inner_radius >= d.radius)
    return Error::invalid("inner_radius",
                          "must be in [0, radius), got " + std::to_string(d.inner_radius));
  if (!(d.density > 0.0) || !std::isfinite(d.density))
    return Error::invalid("density", "must be > 0, got " + std::to_string(d.density));
  if (!finite(d.position) || !finite(d.velocity) || !finite(d.angular_velocity) ||
      !d.orientation.coeffs().allFinite())
    return Error::invalid("position", "must be finite");
  if (d.kind == BodyKind::kBoulder) {
    any_boulder_ = true;
  } else if (any_boulder_) {
    return Error{ErrorCode::kInternal, "structure bodies must be added before boulders", ""};
  }

  double m = 0.0;
  Vec3 inertia;
  const double r2 = d.radius * d.radius;
  if (d.shape == Shape::kSphere) {
    m = d.density * 4.0 / 3.0 * kPi * r2 * d.radius;
    const double i = 0.4 * m * r2;
    inertia = Vec3(i, i, i);
  } else {
    const double ri2 = d.inner_radius * d.inner_radius;
    const double len = 2.0 * d.half_length;
    m = d.density * kPi * (r2 - ri2) * len;
    const double axial = 0.5 * m * (r2 + ri2);
    const double transverse = m * (3.0 * (r2 + ri2) + len * len) / 12.0;
    inertia = Vec3(axial, transverse, transverse);
  }

  const Quat q = d.orientation.normalized();
  position.push_back(d.position);
  velocity.push_back(d.fixed ? Vec3::Zero() : d.velocity);
  angular_velocity.push_back(d.fixed ? Vec3::Zero() : d.angular_velocity);
  angular_momentum.push_back(momentum_of(q, inertia, angular_velocity.back()));
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  orientation.push_back(q);
  rotation.push_back(q.toRotationMatrix());
  axis.push_back(rotation.back().col(0));
  radius.push_back(d.radius);
  half_length.push_back(d.shape == Shape::kCylinder ? d.half_length : 0.0);
  inv_mass.push_back(d.fixed ? 0.0 : 1.0 / m);
  inv_inertia_body.push_back(d.fixed ? Vec3(Vec3::Zero()) : Vec3(inertia.cwiseInverse()));
  shape.push_back(d.shape);
  mass.push_back(m);
  inertia_body.push_back(inertia);
  id.push_back(next_id_++);
  kind.push_back(d.kind);
  material.push_back(d.material);
  member.push_back(d.member);
  node_start.push_back(-1);
  node_end.push_back(-1);
  external_force.push_back(Vec3::Zero());
  external_torque.push_back(Vec3::Zero());
  if (d.kind != BodyKind::kBoulder) boulder_begin_ = size();
  return static_cast<std::uint32_t>(size() - 1);
}

bool BodyStore::remove_boulder(std::size_t i) {
  if (i >= size() || kind[i] != BodyKind::kBoulder) return false;
  const std::size_t last = size() - 1;
  auto move_last = [&](auto& column) {
    column[i] = column[last];
    column.pop_back();
  };
  move_last(position);
  move_last(velocity);
  move_last(angular_velocity);
  move_last(angular_momentum);
  move_last(force);
  move_last(torque);
  move_last(orientation);
  move_last(rotation);
  move_last(axis);
  move_last(radius);
  move_last(half_length);
  move_last(inv_mass);
  move_last(inv_inertia_body);
  move_last(shape);
  move_last(mass);
  move_last(inertia_body);
  move_last(id);
  move_last(kind);
  move_last(material);
  move_last(member);
  move_last(node_start);
  move_last(node_end);
  move_last(external_force);
  move_last(external_torque);
  return true;
}

Mat3 BodyStore::inv_inertia_world(std::size_t i) const {
  const Mat3& r = rotation[i];
  return r * inv_inertia_body[i].asDiagonal() * r.transpose();
}

void BodyStore::sync_angular_momentum() {
  for (std::size_t i = 0; i < size(); ++i) {
    const Mat3& r = rotation[i];
    angular_momentum[i] = r * inertia_body[i].cwiseProduct(r.transpose() * angular_velocity[i]);
  }
}

double BodyStore::kinetic_energy(std::size_t i) const {
  if (inv_mass[i] == 0.0) return 0.0;
  const Mat3& r = rotation[i];
  const Vec3 w_body = r.transpose() * angular_velocity[i];
  return 0.5 * mass[i] * velocity[i].squaredNorm() +
         0.5 * w_body.dot(inertia_body[i].cwiseProduct(w_body));
}

}  // namespace sabodem
