#include "sabodem/engine/world/sub_cycler.h"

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
  contact_element_ = element;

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
  const ContactInputs cin{*in.planes, *in.laws, *in.joints, in.periodic, dt};
  method_ = in.integration.method;
  IntegrationInputs ii = in.integration;
  ii.dt = dt;
  IntegrationStats stats;
  double work = 0.0;

  for (auto* v : {&held_force_, &held_torque_}) v->resize(n);
  acc_force_.resize(n, Vec3::Zero());
  acc_torque_.resize(n, Vec3::Zero());
  // the held slow forces; the inner forces start from zero (anchors gather spring forces nobody
  // reads, and are cleared here too)
  for (std::size_t j = 0; j < b0; ++j) {
    held_force_[j] = b.force[j];
    held_torque_[j] = b.torque[j];
    acc_force_[j].setZero();
    acc_torque_[j].setZero();
  }
  for (std::uint32_t i : inner_) {
    held_force_[i] = b.force[i];
    held_torque_[i] = b.torque[i];
    acc_force_[i].setZero();
    acc_torque_[i].setZero();
  }

  if (k == 1) {  // one rate: the general step, as every body would take it
    springs.compute(b, acc_force_, acc_torque_);
    merge(contacts, solve_structure_contacts(b, cache, cin, acc_force_, acc_torque_, loads, true));
    auto step_body = [&](std::size_t i) {
      b.force[i] = held_force_[i] + acc_force_[i];
      b.torque[i] = held_torque_[i] + acc_torque_[i];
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
  if (mobile_.empty() || dx_.size() != b0) {  // the first outer step: the structure's bodies
    mobile_.clear();
    for (std::size_t j = 0; j < b0; ++j)
      if (b.inv_mass[j] > 0.0) mobile_.push_back(static_cast<std::uint32_t>(j));
    anisotropic_.assign(b0, 0);
    for (std::uint32_t j : mobile_) anisotropic_[j] = !isotropic(b.inv_inertia_body[j]);
    dx_.assign(b0, Vec3::Zero());
    dtheta_.assign(b0, Vec3::Zero());
    x0_.assign(b0, Vec3::Zero());
    axis0_.assign(b0, Vec3::Zero());
    inv_inertia_world_.assign(b0, Mat3::Zero());
    step_theta0_.assign(b0, Vec3::Zero());
    tangent_valid_ = false;
  }
  // where this outer step starts, for the work of the held body forces
  step_x0_.assign(b.position.begin(), b.position.begin() + static_cast<std::ptrdiff_t>(b0));
  for (std::uint32_t j : mobile_) step_theta0_[j] = dtheta_[j];
  boulder_dx_.assign(inner_.size(), Vec3::Zero());
  boulder_dtheta_.assign(inner_.size(), Vec3::Zero());

  for (int s = 0; s < k; ++s) {
    const bool last = s == k - 1;
    if (!tangent_valid_ || max_turn2_ > kMaxTangentTurn * kMaxTangentTurn) {
      resync(b);
      springs.compute(b, acc_force_, acc_torque_);
    } else {
      springs.compute_increment(b, dx_, dtheta_, acc_force_, acc_torque_, last);
    }
    merge(contacts, solve_structure_contacts(b, cache, cin, acc_force_, acc_torque_, loads, last));

    // the structure: leapfrog on the held and the inner forces, the rotation since the tangent
    // summed (turned at the next renewal); the inner forces cleared for the next step
    double turn2 = 0.0;
    for (std::uint32_t j : mobile_) {
      const Vec3 f = held_force_[j] + acc_force_[j];
      const Vec3 t = held_torque_[j] + acc_torque_[j];
      Vec3& v = b.velocity[j];
      v += f * (b.inv_mass[j] * dt);
      dx_[j] += v * dt;
      b.position[j] = x0_[j] + dx_[j];
      Vec3& w = b.angular_velocity[j];
      if (anisotropic_[j]) {
        b.angular_momentum[j] += t * dt;
        w = inv_inertia_world_[j] * b.angular_momentum[j];
      } else {
        w += t * (b.inv_inertia_body[j].x() * dt);
      }
      dtheta_[j] += w * dt;
      turn2 = std::max(turn2, dtheta_[j].squaredNorm());
      // the elements boulders may touch carry their current axis for the narrow phase
      if (contact_element_[j]) b.axis[j] = axis0_[j] + dtheta_[j].cross(axis0_[j]);
      if (last) {
        b.force[j] = f;
        b.torque[j] = t;
      }
      acc_force_[j].setZero();
      acc_torque_[j].setZero();
    }
    max_turn2_ = turn2;

    for (std::size_t q = 0; q < inner_.size(); ++q) {
      const std::uint32_t i = inner_[q];
      const Vec3 f = held_force_[i] + acc_force_[i];
      const Vec3 t = held_torque_[i] + acc_torque_[i];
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
      acc_force_[i].setZero();
      acc_torque_[i].setZero();
    }
  }

  // The bookkeeping: the body forces are held over the outer step, so their work is force times
  // the displacement over it. Axes (for snapshots and the neighbour check) to first order.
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
    if (b.half_length[j] > 0.0) b.axis[j] = axis0_[j] + dtheta_[j].cross(axis0_[j]);
    account(j, anisotropic_[j], b.position[j] - step_x0_[j], dtheta_[j] - step_theta0_[j]);
  }
  for (std::size_t q = 0; q < inner_.size(); ++q)
    account(inner_[q], false, boulder_dx_[q], boulder_dtheta_[q]);
  stats.work = work > 0.0 ? work : 0.0;
  return stats;
}

void SubCycler::resync(BodyStore& b) {
  // turn every structure body by its rotation since the last tangent, exactly, and start anew
  // from where it stands
  for (std::uint32_t j : mobile_) {
    if (tangent_valid_) turn_body(b, j, dtheta_[j], method_);
    if (anisotropic_[j])
      b.angular_velocity[j] =
          omega_from_momentum(b.rotation[j], b.inv_inertia_body[j], b.angular_momentum[j]);
    x0_[j] = b.position[j];
    axis0_[j] = b.axis[j];
    inv_inertia_world_[j] = b.inv_inertia_world(j);
    step_theta0_[j] -= dtheta_[j];  // the work of this outer step continues from here
    dx_[j].setZero();
    dtheta_[j].setZero();
  }
  max_turn2_ = 0.0;
  tangent_valid_ = true;
  ++resyncs_;
}

template <class Self, class A>
void SubCycler::visit(Self& self, A& a) {
  a.section("sub-cycler");
  for (auto* v : {&self.inner_by_id_, &self.contact_element_, &self.anisotropic_})
    a.io(*v, "the structure loop's flags");
  for (auto* v : {&self.inner_, &self.joined_, &self.demoted_, &self.mobile_})
    a.io(*v, "the structure loop's body lists");
  for (auto* v : {&self.held_force_, &self.held_torque_, &self.acc_force_, &self.acc_torque_,
                  &self.dx_, &self.dtheta_, &self.x0_, &self.axis0_, &self.boulder_dx_,
                  &self.boulder_dtheta_, &self.step_x0_, &self.step_theta0_})
    a.io(*v, "the structure loop's motion");
  a.io(self.inv_inertia_world_, "the structure loop's inertias");
  a.io(self.tangent_valid_, "the structure loop's tangent flag");
  a.io(self.max_turn2_, "the structure loop's turn");
  a.template io_as<std::uint64_t>(self.resyncs_, "the structure loop's renewals");
  a.io(self.method_, "the structure loop's rotation method");
}

void SubCycler::save_state(ArchiveWriter& w) const {
  visit(*this, w);
}

Status SubCycler::load_state(ArchiveReader& r) {
  visit(*this, r);
  return r.status();
}

}  // namespace sabodem
