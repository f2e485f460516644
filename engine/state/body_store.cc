#include "sabodem/engine/state/body_store.h"

#include <cstring>

#include <cmath>
#include <string>
#include <type_traits>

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

template <class F>
void BodyStore::for_each_column(F&& f) {
  f(position);
  f(velocity);
  f(angular_velocity);
  f(angular_momentum);
  f(force);
  f(torque);
  f(orientation);
  f(rotation);
  f(axis);
  f(radius);
  f(half_length);
  f(inv_mass);
  f(inv_inertia_body);
  f(shape);
  f(mass);
  f(inertia_body);
  f(id);
  f(kind);
  f(material);
  f(member);
  f(grain);
  f(node_start);
  f(node_end);
  f(external_force);
  f(external_torque);
}

template <class Self, class A>
void BodyStore::visit(Self& self, A& a) {
  a.section("bodies");
  a.template same<std::uint64_t>(self.boulder_begin_, "the number of structure bodies");
  // for_each_column hands out mutable columns; the writer only reads them
  const_cast<BodyStore&>(self).for_each_column(
      [&](auto& column) { a.io(column, "a body column"); });
  a.io(self.index_of_id_, "the body id index");
  a.io(self.next_id_, "the next body id");
  a.io(self.any_boulder_, "the boulder flag");
}

void BodyStore::save_state(ArchiveWriter& w) const {
  visit(*this, w);
}

Status BodyStore::load_state(ArchiveReader& r) {
  const std::vector<double> mass_before(mass.begin(),
                                        mass.begin() + static_cast<std::ptrdiff_t>(boulder_begin_));
  visit(*this, r);
  if (!r.ok()) return r.status();
  bool sizes_agree = true;
  const std::size_t n = position.size();
  for_each_column([&](const auto& column) { sizes_agree = sizes_agree && column.size() == n; });
  if (!sizes_agree || n < boulder_begin_)
    return Error{ErrorCode::kInvalidArgument, "checkpoint: body columns of different lengths",
                 "checkpoint"};
  for (std::uint32_t k : index_of_id_)
    if (k != UINT32_MAX && k >= n)
      return Error{ErrorCode::kInvalidArgument, "checkpoint: a body id points past the store",
                   "checkpoint"};
  for (std::size_t j = 0; j < boulder_begin_; ++j)
    if (std::memcmp(&mass[j], &mass_before[j], sizeof(double)) != 0)
      return Error{ErrorCode::kInvalidArgument,
                   "checkpoint: the structure's masses differ from this scene's (written for "
                   "another case)",
                   "checkpoint"};
  return {};
}

void BodyStore::reserve(std::size_t n) {
  for_each_column([n](auto& column) { column.reserve(n); });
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
  if (d.kind == BodyKind::kBoulder && d.shape != Shape::kSphere)
    return Error::invalid("shape", "boulders are spheres");
  std::int32_t grain_of = -1;
  if (d.grain_member >= 0 && d.kind != BodyKind::kBoulder)
    return Error::invalid("grain_member", "only boulders are members of grains");
  if (d.grain_member > 0) {  // joins the grain of the body added last
    if (size() == 0 || grain.back() < 0)
      return Error::invalid("grain_member", "a grain's member " + std::to_string(d.grain_member) +
                                                " must follow the grain's first member");
    grain_of = grain.back();
  } else if (d.grain_member == 0) {
    grain_of = static_cast<std::int32_t>(next_id_);
  }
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
  index_of_id_.push_back(static_cast<std::uint32_t>(size() - 1));
  id.push_back(next_id_++);
  kind.push_back(d.kind);
  material.push_back(d.material);
  member.push_back(d.member);
  grain.push_back(grain_of);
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
  index_of_id_[id[i]] = UINT32_MAX;
  if (i != last) index_of_id_[id[last]] = static_cast<std::uint32_t>(i);
  for_each_column([i, last](auto& column) {
    column[i] = column[last];
    column.pop_back();
  });
  return true;
}

void BodyStore::permute_boulders(const std::vector<std::uint32_t>& order) {
  const std::size_t b0 = boulder_begin_;
  for_each_column([&](auto& column) {
    using Column = std::remove_reference_t<decltype(column)>;
    // one scratch column per type, kept between calls: a rebuild allocates nothing
    static thread_local Column scratch;
    scratch.assign(column.begin() + static_cast<std::ptrdiff_t>(b0), column.end());
    for (std::size_t k = 0; k < order.size(); ++k) column[b0 + k] = scratch[order[k] - b0];
  });
  for (std::size_t i = b0; i < size(); ++i) index_of_id_[id[i]] = static_cast<std::uint32_t>(i);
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
