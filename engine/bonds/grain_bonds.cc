#include "sabodem/engine/bonds/grain_bonds.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sabodem/engine/core/stability.h"

namespace sabodem {
namespace {

double pair_value(double a, double b) {
  return a * b / (a + b);
}

}  // namespace

void GrainBonds::add(const BodyStore& bodies, std::uint32_t id_a, std::uint32_t id_b) {
  const std::uint32_t ia = bodies.index_of(id_a), ib = bodies.index_of(id_b);
  Bond b;
  b.a = id_a;
  b.b = id_b;
  b.rest_length = (bodies.position[ib] - bodies.position[ia]).norm();
  b.radius = std::min(bodies.radius[ia], bodies.radius[ib]);
  bonds_.push_back(b);
}

double GrainBonds::apply(const BodyStore& bodies, double dt, std::vector<Vec3>& force,
                         std::vector<Vec3>& torque) {
  const double k = s_.stiffness_n_per_m, zeta = s_.damping_ratio;
  double worst = 0.0;
  std::size_t kept = 0;
  for (std::size_t q = 0; q < bonds_.size(); ++q) {
    Bond& bd = bonds_[q];
    const std::uint32_t ia = bodies.index_of(bd.a), ib = bodies.index_of(bd.b);
    if (ia == UINT32_MAX || ib == UINT32_MAX) continue;  // a member left the domain
    const Vec3 d = bodies.position[ib] - bodies.position[ia];
    const double len = d.norm();
    const Vec3 n = d / len;
    const Vec3 ra = 0.5 * d, rb = -0.5 * d;  // the bond point, midway, from each centre
    const Vec3 v_rel = bodies.velocity[ib] + bodies.angular_velocity[ib].cross(rb) -
                       bodies.velocity[ia] - bodies.angular_velocity[ia].cross(ra);
    const double vn = v_rel.dot(n);
    const Vec3 vt = v_rel - vn * n;
    const Vec3 w_rel = bodies.angular_velocity[ib] - bodies.angular_velocity[ia];

    const double ma = bodies.mass[ia], mb = bodies.mass[ib];
    const double m_pair = pair_value(ma, mb);
    const double i_pair = pair_value(bodies.inertia_body[ia].x(), bodies.inertia_body[ib].x());
    const double kr = 0.5 * k * bd.radius * bd.radius;
    const double c_lin = 2.0 * zeta * std::sqrt(m_pair * k);
    const double c_rot = 2.0 * zeta * std::sqrt(i_pair * kr);

    const double stretch = len - bd.rest_length;
    bd.stretch_energy = 0.5 * k * stretch * stretch;
    worst = std::max(worst, std::abs(stretch) / bd.rest_length);
    // the stored force and moment turn with the grain (the members' mean spin), and the shear
    // stays in the bond's tangent plane
    const Vec3 spin = 0.5 * (bodies.angular_velocity[ia] + bodies.angular_velocity[ib]);
    bd.shear = rotate_into_tangent_plane(bd.shear + dt * spin.cross(bd.shear), n) + k * dt * vt;
    bd.moment += dt * spin.cross(bd.moment) + kr * dt * w_rel;
    const Vec3 f_shear = bd.shear + c_lin * vt;
    const Vec3 f_a = (k * stretch + c_lin * vn) * n + f_shear;
    const Vec3 m_a = bd.moment + c_rot * w_rel;
    force[ia] += f_a;
    force[ib] -= f_a;
    torque[ia] += ra.cross(f_shear) + m_a;
    torque[ib] += rb.cross(-f_shear) - m_a;
    bonds_[kept++] = bd;
  }
  bonds_.resize(kept);
  return worst;
}

double GrainBonds::elastic_energy() const {
  double e = 0.0;
  const double k = s_.stiffness_n_per_m;
  for (const Bond& bd : bonds_) {
    const double kr = 0.5 * k * bd.radius * bd.radius;
    e += bd.stretch_energy + 0.5 * bd.shear.squaredNorm() / k + 0.5 * bd.moment.squaredNorm() / kr;
  }
  return e;
}

double GrainBonds::critical_step(double m, double i, double r, double l, int bonds) const {
  if (bonds <= 0) return std::numeric_limits<double>::infinity();
  const double k = s_.stiffness_n_per_m, kr = 0.5 * k * r * r, lever = 0.5 * l;
  const double coupling = 2.0 * k * lever / std::sqrt(m * i);
  // each bond's rows of the mass-normalised stiffness (absolute sums): the normal, the shear
  // (with its turning), the bending (with its shear) and the twisting degree of freedom
  const double row = std::max({2.0 * k / m, 2.0 * k / m + coupling,
                               2.0 * (k * lever * lever + kr) / i + coupling, 2.0 * kr / i});
  const double w = std::sqrt(static_cast<double>(bonds) * row);
  // The dashpots are stiffness-proportional (c = alpha K, one alpha for the springs on distance,
  // one for those on turning): a mode of frequency w has the damping ratio alpha w / 2, largest
  // in the top mode.
  const double zeta = s_.damping_ratio;
  const double alpha =
      std::max(2.0 * zeta * std::sqrt(0.5 * m / k), 2.0 * zeta * std::sqrt(0.5 * i / kr));
  return central_difference_critical_step(w, 0.5 * alpha * w);
}

double GrainBonds::critical_step(const BodyStore& bodies) const {
  double dt = std::numeric_limits<double>::infinity();
  std::vector<int> count;
  for (const Bond& bd : bonds_)
    for (std::uint32_t id : {bd.a, bd.b}) {
      if (id >= count.size()) count.resize(id + 1, 0);
      ++count[id];
    }
  for (const Bond& bd : bonds_) {
    const std::uint32_t ia = bodies.index_of(bd.a), ib = bodies.index_of(bd.b);
    if (ia == UINT32_MAX || ib == UINT32_MAX) continue;
    const double m = std::min(bodies.mass[ia], bodies.mass[ib]);
    const double i = std::min(bodies.inertia_body[ia].x(), bodies.inertia_body[ib].x());
    dt = std::min(
        dt, critical_step(m, i, bd.radius, bd.rest_length, std::max(count[bd.a], count[bd.b])));
  }
  return dt;
}

template <class Self, class A>
void GrainBonds::visit(Self& self, A& a) {
  a.section("grain bonds");
  a.io(self.bonds_, "the grain bonds");  // ids, lengths and the springs' force and moment
}

void GrainBonds::save_state(ArchiveWriter& w) const {
  visit(*this, w);
}

Status GrainBonds::load_state(ArchiveReader& r) {
  visit(*this, r);
  return r.status();
}

}  // namespace sabodem
