#include "engine/world/sub_cycler.h"

#include <algorithm>
#include <cmath>

namespace sabodem {
namespace {

Vec3 omega_from_momentum(const Mat3& r, const Vec3& inv_inertia, const Vec3& l) {
  return r * inv_inertia.cwiseProduct(r.transpose() * l);
}

bool isotropic(const Vec3& ii) {
  return ii.x() == ii.y() && ii.y() == ii.z();
}

}  // namespace

void SubCycler::classify(const BodyStore& b, const ContactCache& cache,
                         std::vector<StepClass>& step_class) {
  const std::size_t n = b.size(), b0 = b.boulder_begin();
  std::vector<std::uint8_t> near(n, 0);
  std::vector<std::uint8_t> element(b0, 0);
  cache.for_each_list(PairKind::kBoulderCylinder, [&](const auto& l) {
    for (std::size_t p = 0; p < l.size(); ++p) {
      near[l.a[p]] = 1;
      element[l.b[p]] = 1;
    }
  });
  cache.for_each_list(PairKind::kBoulderNode, [&](const auto& l) {
    for (std::uint32_t a : l.a) near[a] = 1;
  });
  contact_elements_.clear();
  for (std::size_t j = 0; j < b0; ++j)
    if (element[j]) contact_elements_.push_back(static_cast<std::uint32_t>(j));

  std::uint32_t max_id = 0;
  for (std::size_t i = b0; i < n; ++i) max_id = std::max(max_id, b.id[i]);
  if (inner_by_id_.size() <= max_id) inner_by_id_.resize(static_cast<std::size_t>(max_id) + 1, 0);
  step_class.assign(n, StepClass::kOuter);
  inner_.clear();
  joined_.clear();
  demoted_.clear();
  for (std::size_t i = b0; i < n; ++i) {
    std::uint8_t& was = inner_by_id_[b.id[i]];
    const auto ii = static_cast<std::uint32_t>(i);
    if (near[i]) {
      step_class[i] = StepClass::kInner;
      inner_.push_back(ii);
      if (!was) joined_.push_back(ii);
    } else if (was) {
      step_class[i] = StepClass::kDemoted;
      demoted_.push_back(ii);
    }
    was = near[i];
  }
}

void SubCycler::settle(std::vector<StepClass>& step_class) {
  for (std::uint32_t i : demoted_)
    if (i < step_class.size()) step_class[i] = StepClass::kOuter;
  demoted_.clear();
}

IntegrationStats SubCycler::advance(BodyStore& b, ConnectSprings& springs, ContactCache& cache,
                                    const SubCycleInputs& in, ContactLoads& loads,
                                    ContactStats& contacts) {
  const std::size_t n = b.size(), b0 = b.boulder_begin();
  const int k = std::max(1, in.steps);
  const double outer = in.outer_dt, dt = outer / k;
  held_force_.resize(n);
  held_torque_.resize(n);
  inner_force_.resize(n);
  inner_torque_.resize(n);
  for (std::size_t j = 0; j < b0; ++j) {
    held_force_[j] = b.force[j];
    held_torque_[j] = b.torque[j];
  }
  for (std::uint32_t i : inner_) {
    held_force_[i] = b.force[i];
    held_torque_[i] = b.torque[i];
  }
  auto zero_inner = [&] {
    std::fill(inner_force_.begin(), inner_force_.begin() + static_cast<std::ptrdiff_t>(b0),
              Vec3::Zero());
    std::fill(inner_torque_.begin(), inner_torque_.begin() + static_cast<std::ptrdiff_t>(b0),
              Vec3::Zero());
    for (std::uint32_t i : inner_) {
      inner_force_[i].setZero();
      inner_torque_[i].setZero();
    }
  };
  const ContactInputs cin{*in.planes, *in.laws, *in.joints, in.periodic, dt};
  IntegrationInputs ii = in.integration;
  ii.dt = dt;
  IntegrationStats stats;
  double work = 0.0;

  if (k == 1) {  // one rate: the general step, as every body would take it
    zero_inner();
    springs.compute(b, inner_force_, inner_torque_);
    merge(contacts,
          solve_structure_contacts(b, cache, cin, inner_force_, inner_torque_, loads, true));
    auto step_body = [&](std::size_t i) {
      b.force[i] = held_force_[i] + inner_force_[i];
      b.torque[i] = held_torque_[i] + inner_torque_[i];
      integrate_body(b, ii, i, stats, work);
    };
    for (std::size_t j = 0; j < b0; ++j) step_body(j);
    for (std::uint32_t i : inner_) step_body(i);
    stats.work = work > 0.0 ? work : 0.0;
    return stats;
  }

  // boulders that joined at the last rebuild: from the outer half step to the inner one
  for (std::uint32_t i : joined_) {
    const double shift = 0.5 * (outer - dt);
    b.velocity[i] += held_force_[i] * (b.inv_mass[i] * shift);
    b.angular_velocity[i] += held_torque_[i] * (b.inv_inertia_body[i].x() * shift);
  }
  joined_.clear();

  mobile_.clear();
  for (std::size_t j = 0; j < b0; ++j)
    if (b.inv_mass[j] > 0.0) mobile_.push_back(static_cast<std::uint32_t>(j));
  dx_.assign(b0, Vec3::Zero());
  dtheta_.assign(b0, Vec3::Zero());
  x0_.assign(b.position.begin(), b.position.begin() + static_cast<std::ptrdiff_t>(b0));
  axis0_.assign(b.axis.begin(), b.axis.begin() + static_cast<std::ptrdiff_t>(b0));
  inv_inertia_world_.resize(b0);
  for (std::uint32_t j : mobile_) inv_inertia_world_[j] = b.inv_inertia_world(j);
  boulder_dx_.assign(inner_.size(), Vec3::Zero());
  boulder_dtheta_.assign(inner_.size(), Vec3::Zero());

  zero_inner();
  for (int s = 0; s < k; ++s) {
    const bool last = s == k - 1;
    if (s == 0) {
      springs.compute(b, inner_force_, inner_torque_);
    } else {
      springs.compute_increment(b, dx_, dtheta_, inner_force_, inner_torque_, last);
    }
    merge(contacts,
          solve_structure_contacts(b, cache, cin, inner_force_, inner_torque_, loads, last));

    // the structure: leapfrog on the held and the inner forces; the rotation since the outer
    // step began summed (turned once at its end); the inner forces cleared for the next step
    for (std::uint32_t j : mobile_) {
      Vec3& fi = inner_force_[j];
      Vec3& ti = inner_torque_[j];
      const Vec3 f = held_force_[j] + fi;
      const Vec3 t = held_torque_[j] + ti;
      Vec3& v = b.velocity[j];
      v += f * (b.inv_mass[j] * dt);
      dx_[j] += v * dt;
      b.position[j] = x0_[j] + dx_[j];
      const Vec3& inv_i = b.inv_inertia_body[j];
      Vec3& w = b.angular_velocity[j];
      if (isotropic(inv_i)) {
        w += t * (inv_i.x() * dt);
      } else {
        b.angular_momentum[j] += t * dt;
        w = inv_inertia_world_[j] * b.angular_momentum[j];
      }
      dtheta_[j] += w * dt;
      if (last) {
        b.force[j] = f;
        b.torque[j] = t;
      }
      fi.setZero();
      ti.setZero();
    }
    // the elements boulders may touch carry their current axis for the narrow phase (to first
    // order; the others are turned at the end of the outer step)
    for (std::uint32_t e : contact_elements_) b.axis[e] = axis0_[e] + dtheta_[e].cross(axis0_[e]);

    for (std::size_t q = 0; q < inner_.size(); ++q) {
      const std::uint32_t i = inner_[q];
      Vec3& fi = inner_force_[i];
      Vec3& ti = inner_torque_[i];
      const Vec3 f = held_force_[i] + fi;
      const Vec3 t = held_torque_[i] + ti;
      Vec3& v = b.velocity[i];
      v += f * (b.inv_mass[i] * dt);
      const Vec3 step = v * dt;
      boulder_dx_[q] += step;
      b.position[i] += step;
      in.periodic.wrap(b.position[i]);
      Vec3& w = b.angular_velocity[i];
      w += t * (b.inv_inertia_body[i].x() * dt);
      boulder_dtheta_[q] += w * dt;
      if (ii.boulder_orientation) turn_body(b, i, w * dt, ii.method);
      if (last) {
        b.force[i] = f;
        b.torque[i] = t;
      }
      fi.setZero();
      ti.setZero();
    }
  }

  // turn the structure by its inner steps' rotation, and take the bookkeeping: the body forces
  // are held over the outer step, so their work is force times the displacement over it
  const bool watch =
      ii.reference_position && ii.reference_position->size() == b.size() && ii.reference_axis;
  const std::vector<Vec3>* body_force = in.integration.body_force;
  const std::vector<Vec3>* body_torque = in.integration.body_torque;
  auto account = [&](std::size_t i, bool anisotropic, const Vec3& moved, const Vec3& turned) {
    if (body_force) work += (*body_force)[i].dot(moved);
    if (body_torque) work += (*body_torque)[i].dot(turned);
    const Vec3& x = b.position[i];
    const Vec3& v = b.velocity[i];
    const Vec3& w = b.angular_velocity[i];
    if (!std::isfinite(x.x() + x.y() + x.z() + v.x() + v.y() + v.z() + w.x() + w.y() + w.z()))
      stats.note_non_finite(static_cast<std::uint32_t>(i));
    stats.kinetic_energy += 0.5 * (b.mass[i] * v.squaredNorm() +
                                   (anisotropic ? b.angular_momentum[i].dot(w)
                                                : b.inertia_body[i].x() * w.squaredNorm()));
    if (stats.rebuild_due) return;
    if (!watch) {
      stats.rebuild_due = true;
      return;
    }
    const Vec3 d = in.periodic.min_image(x - (*ii.reference_position)[i]);
    const double limit = ii.rebuild_distance;
    if (b.half_length[i] == 0.0) {
      stats.rebuild_due = d.squaredNorm() > limit * limit;
    } else {
      stats.rebuild_due =
          d.norm() + b.half_length[i] * (b.axis[i] - (*ii.reference_axis)[i]).norm() > limit;
    }
  };
  for (std::uint32_t j : mobile_) {
    turn_body(b, j, dtheta_[j], ii.method);
    const Vec3& inv_i = b.inv_inertia_body[j];
    const bool aniso = !isotropic(inv_i);
    if (aniso)
      b.angular_velocity[j] = omega_from_momentum(b.rotation[j], inv_i, b.angular_momentum[j]);
    account(j, aniso, dx_[j], dtheta_[j]);
  }
  for (std::size_t q = 0; q < inner_.size(); ++q)
    account(inner_[q], false, boulder_dx_[q], boulder_dtheta_[q]);
  stats.work = work > 0.0 ? work : 0.0;
  return stats;
}

}  // namespace sabodem
