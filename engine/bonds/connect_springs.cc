#include "sabodem/engine/bonds/connect_springs.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace sabodem {

namespace {
double min_inertia(const BodyStore& bs, std::uint32_t i) {
  return bs.inertia_body[i].minCoeff();
}
double series(double inv_a, double inv_b) {
  const double s = inv_a + inv_b;
  return s > 0.0 ? 1.0 / s : 0.0;
}
}  // namespace

Result<std::uint32_t> ConnectSprings::add(const BodyStore& bs, const ConnectSpringDesc& d) {
  if (d.body_a >= bs.size() || d.body_b >= bs.size() || d.body_a == d.body_b)
    return Error::invalid("body", "connect spring needs two distinct existing bodies");
  if (bs.inv_mass[d.body_a] == 0.0 && bs.inv_mass[d.body_b] == 0.0)
    return Error::invalid("body", "connect spring between two fixed bodies");
  const SpringStiffness& k = d.stiffness;
  for (double v : {k.axial, k.shear_y, k.shear_z, k.torsion, k.bending_y, k.bending_z})
    if (!(v >= 0.0) || !std::isfinite(v))
      return Error::invalid("stiffness", "connect spring stiffness must be finite and >= 0");
  if (!(d.damping_ratio >= 0.0))
    return Error::invalid("damping_ratio", "must be >= 0, got " + std::to_string(d.damping_ratio));
  if (!(d.axis.norm() > 0.0)) return Error::invalid("axis", "must be a non-zero vector");
  // the load evaluation reads a support's reaction as the force on body b: the anchor is body a
  if (d.role != SpringRole::kInternal && bs.inv_mass[d.body_a] != 0.0)
    return Error::invalid("body_a",
                          "a support or load-cell spring must have the fixed anchor as body a");

  const Mat3& ra = bs.rotation[d.body_a];
  const Mat3& rb = bs.rotation[d.body_b];
  a.push_back(d.body_a);
  b.push_back(d.body_b);
  arm_a.push_back(ra.transpose() * (d.point - bs.position[d.body_a]));
  arm_b.push_back(rb.transpose() * (d.point - bs.position[d.body_b]));
  Mat3 f;
  f.col(0) = d.axis.normalized();
  f.col(1) = any_orthogonal(f.col(0));
  f.col(2) = f.col(0).cross(f.col(1));
  frame_a.push_back(ra.transpose() * f);
  rest_q_.push_back((bs.orientation[d.body_a].conjugate() * bs.orientation[d.body_b]).normalized());
  frame_q_.push_back(Quat(frame_a.back()).normalized());
  stiffness.push_back(k);
  const double m = series(bs.inv_mass[d.body_a], bs.inv_mass[d.body_b]);
  const double ia = bs.inv_mass[d.body_a] > 0.0 ? 1.0 / min_inertia(bs, d.body_a) : 0.0;
  const double ib = bs.inv_mass[d.body_b] > 0.0 ? 1.0 / min_inertia(bs, d.body_b) : 0.0;
  const double inertia = series(ia, ib);
  const double z2 = 2.0 * d.damping_ratio;
  damping.push_back(SpringStiffness{
      z2 * std::sqrt(m * k.axial), z2 * std::sqrt(m * k.shear_y), z2 * std::sqrt(m * k.shear_z),
      z2 * std::sqrt(inertia * k.torsion), z2 * std::sqrt(inertia * k.bending_y),
      z2 * std::sqrt(inertia * k.bending_z)});
  member.push_back(d.member);
  role.push_back(d.role);
  damping_ratio.push_back(d.damping_ratio);
  point.push_back(d.point);
  frame.push_back(f);
  local_force.emplace_back(Vec3::Zero());
  local_moment.emplace_back(Vec3::Zero());
  force.emplace_back(Vec3::Zero());
  moment.emplace_back(Vec3::Zero());
  tangent_.emplace_back();
  return static_cast<std::uint32_t>(a.size() - 1);
}

void ConnectSprings::compute(const BodyStore& bs, std::vector<Vec3>& force_out,
                             std::vector<Vec3>& torque_out) {
  compute(bs, force_out, torque_out, 0, a.size());
}

void ConnectSprings::compute(const BodyStore& bs, std::vector<Vec3>& force_out,
                             std::vector<Vec3>& torque_out, std::size_t begin, std::size_t end) {
  const std::size_t n = std::min(end, a.size());
  for (std::size_t s = begin; s < n; ++s) {
    const std::uint32_t ia = a[s], ib = b[s];
    const Mat3& ra = bs.rotation[ia];
    const Mat3& rb = bs.rotation[ib];
    const Vec3 la = ra * arm_a[s];
    const Vec3 lb = rb * arm_b[s];
    const Vec3 pa = bs.position[ia] + la;
    const Vec3 pb = bs.position[ib] + lb;

    // relative rotation of b against a since creation, in a's body frame (quaternions: a few
    // products instead of matrix products and a matrix-to-quaternion conversion)
    const Quat& qa = bs.orientation[ia];
    Quat qd = qa.conjugate() * bs.orientation[ib] * rest_q_[s].conjugate();
    if (qd.w() < 0.0) qd.coeffs() = -qd.coeffs();  // the shorter way round
    const Vec3 theta_a = rotation_vector_from_quat(qd);
    // half of it, exactly: sqrt(q) = normalize(1 + q) for a unit q with w >= 0
    const Quat half = Quat(1.0 + qd.w(), qd.x(), qd.y(), qd.z()).normalized();
    const Mat3 f = (qa * half * frame_q_[s]).toRotationMatrix();  // mid-rotation spring frame

    const Vec3 u = f.transpose() * (pb - pa);
    const Vec3 theta = frame_a[s].transpose() * theta_a;  // (torsion, bend y, bend z)
    const Vec3 v_rel = (bs.velocity[ib] + bs.angular_velocity[ib].cross(lb)) -
                       (bs.velocity[ia] + bs.angular_velocity[ia].cross(la));
    const Vec3 v = f.transpose() * v_rel;
    const Vec3 w = f.transpose() * (bs.angular_velocity[ib] - bs.angular_velocity[ia]);

    const SpringStiffness& k = stiffness[s];
    const SpringStiffness& c = damping[s];
    const Vec3 fl = -(k.translational().cwiseProduct(u) + c.translational().cwiseProduct(v));
    const Vec3 ml = -(k.rotational().cwiseProduct(theta) + c.rotational().cwiseProduct(w));
    const Vec3 fg = f * fl;
    const Vec3 mg = f * ml;
    const Vec3 p = 0.5 * (pa + pb);

    force_out[ib] += fg;
    torque_out[ib] += (p - bs.position[ib]).cross(fg) + mg;
    force_out[ia] -= fg;
    torque_out[ia] -= (p - bs.position[ia]).cross(fg) + mg;

    point[s] = p;
    frame[s] = f;
    local_force[s] = fl;
    local_moment[s] = ml;
    force[s] = fg;
    moment[s] = mg;
    Tangent& tg = tangent_[s];
    tg.arm_a = la;
    tg.arm_b = lb;
    tg.lever_a = p - bs.position[ia];
    tg.lever_b = p - bs.position[ib];
    tg.force = f * Vec3(-k.translational().cwiseProduct(u));
    tg.moment = f * Vec3(-k.rotational().cwiseProduct(theta));
    tg.kt = Sym3::of(f, k.translational());
    tg.ct = Sym3::of(f, c.translational());
    tg.kr = Sym3::of(f, k.rotational());
    tg.cr = Sym3::of(f, c.rotational());
  }
}

ConnectSprings::Sym3 ConnectSprings::Sym3::of(const Mat3& f, const Vec3& d) {
  const Mat3 m = f * d.asDiagonal() * f.transpose();
  return Sym3{m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(0, 2), m(1, 2)};
}

void ConnectSprings::compute_increment(const BodyStore& bs, const std::vector<Vec3>& dx,
                                       const std::vector<Vec3>& dtheta,
                                       std::vector<Vec3>& force_out, std::vector<Vec3>& torque_out,
                                       bool record, std::size_t begin, std::size_t end) {
  const std::size_t n = std::min(end, a.size());
  for (std::size_t s = begin; s < n; ++s) {
    const std::uint32_t ia = a[s], ib = b[s];
    const Tangent& tg = tangent_[s];
    // the attachment points' relative motion and the relative rotation, to first order
    const Vec3 d = (dx[ib] + dtheta[ib].cross(tg.arm_b)) - (dx[ia] + dtheta[ia].cross(tg.arm_a));
    const Vec3 v_rel = (bs.velocity[ib] + bs.angular_velocity[ib].cross(tg.arm_b)) -
                       (bs.velocity[ia] + bs.angular_velocity[ia].cross(tg.arm_a));
    const Vec3 fg = tg.force - tg.kt * d - tg.ct * v_rel;
    const Vec3 mg = tg.moment - tg.kr * Vec3(dtheta[ib] - dtheta[ia]) -
                    tg.cr * Vec3(bs.angular_velocity[ib] - bs.angular_velocity[ia]);
    force_out[ib] += fg;
    torque_out[ib] += tg.lever_b.cross(fg) + mg;
    force_out[ia] -= fg;
    torque_out[ia] -= tg.lever_a.cross(fg) + mg;
    if (record) {
      const Mat3& f = frame[s];
      local_force[s] = f.transpose() * fg;
      local_moment[s] = f.transpose() * mg;
      force[s] = fg;
      moment[s] = mg;
    }
  }
}

double ConnectSprings::elastic_energy(const BodyStore& bs, const std::vector<Vec3>& pending) const {
  auto orientation = [&](std::uint32_t i) {
    if (i >= pending.size()) return bs.orientation[i];
    return Quat((quat_from_rotation_vector(pending[i]) * bs.orientation[i]).normalized());
  };
  double e = 0.0;
  for (std::size_t s = 0; s < a.size(); ++s) {
    const std::uint32_t ia = a[s], ib = b[s];
    const Quat qa = orientation(ia), qb = orientation(ib);
    const Vec3 pa = bs.position[ia] + qa.toRotationMatrix() * arm_a[s];
    const Vec3 pb = bs.position[ib] + qb.toRotationMatrix() * arm_b[s];
    Quat qd = qa.conjugate() * qb * rest_q_[s].conjugate();
    if (qd.w() < 0.0) qd.coeffs() = -qd.coeffs();
    const Quat half = Quat(1.0 + qd.w(), qd.x(), qd.y(), qd.z()).normalized();
    const Mat3 f = (qa * half * frame_q_[s]).toRotationMatrix();
    const Vec3 u = f.transpose() * (pb - pa);
    const Vec3 theta = frame_a[s].transpose() * rotation_vector_from_quat(qd);
    const SpringStiffness& k = stiffness[s];
    e += 0.5 *
         (k.translational().dot(u.cwiseProduct(u)) + k.rotational().dot(theta.cwiseProduct(theta)));
  }
  return e;
}

double ConnectSprings::max_damping_ratio() const {
  return damping_ratio.empty() ? 0.0
                               : *std::max_element(damping_ratio.begin(), damping_ratio.end());
}

namespace {
// Stiffness of spring s in the 12 dofs (u_a, theta_a, u_b, theta_b), mass-scaled: S = D K D with
// D = blockdiag(m^-1/2 I, R I_body^-1/2 R^T) per body (the exact M^-1/2 of a rigid body), zero for
// fixed bodies. The eigenvalues of the assembled S are the squared natural frequencies.
Eigen::Matrix<double, 12, 12> scaled_block(const ConnectSprings& sp, const BodyStore& bs,
                                           std::size_t s, bool dashpots = false) {
  const std::uint32_t ia = sp.a[s], ib = sp.b[s];
  const Mat3& f = sp.frame[s];
  const Vec3 la = sp.point[s] - bs.position[ia];
  const Vec3 lb = sp.point[s] - bs.position[ib];
  Eigen::Matrix<double, 3, 12> bt = Eigen::Matrix<double, 3, 12>::Zero();
  Eigen::Matrix<double, 3, 12> br = Eigen::Matrix<double, 3, 12>::Zero();
  bt.block<3, 3>(0, 0) = -Mat3::Identity();
  bt.block<3, 3>(0, 3) = skew(la);
  bt.block<3, 3>(0, 6) = Mat3::Identity();
  bt.block<3, 3>(0, 9) = -skew(lb);
  br.block<3, 3>(0, 3) = -Mat3::Identity();
  br.block<3, 3>(0, 9) = Mat3::Identity();
  const SpringStiffness& k = dashpots ? sp.damping[s] : sp.stiffness[s];
  const Mat3 kt = f * k.translational().asDiagonal() * f.transpose();

  const Mat3 kr = f * k.rotational().asDiagonal() * f.transpose();
  const Eigen::Matrix<double, 12, 12> kmat = bt.transpose() * kt * bt + br.transpose() * kr * br;
  Eigen::Matrix<double, 12, 12> d = Eigen::Matrix<double, 12, 12>::Zero();
  const std::uint32_t body[2] = {ia, ib};
  for (int e = 0; e < 2; ++e) {
    const std::uint32_t i = body[e];
    if (bs.inv_mass[i] == 0.0) continue;
    d.block<3, 3>(6 * e, 6 * e) = Mat3::Identity() / std::sqrt(bs.mass[i]);
    const Mat3& r = bs.rotation[i];
    d.block<3, 3>(6 * e + 3, 6 * e + 3) =
        r * bs.inertia_body[i].cwiseInverse().cwiseSqrt().asDiagonal() * r.transpose();
  }
  return d * kmat * d;
}
}  // namespace

ConnectSprings::Mode ConnectSprings::highest_mode(const BodyStore& bs, int iterations) const {
  if (a.empty()) return {};
  std::vector<Eigen::Matrix<double, 12, 12>> blocks(a.size());

  for (std::size_t s = 0; s < a.size(); ++s) blocks[s] = scaled_block(*this, bs, s);
  // dofs of the bodies the springs touch, numbered compactly
  std::vector<std::int64_t> slot(bs.size(), -1);
  std::size_t bodies_in = 0;
  for (std::size_t s = 0; s < a.size(); ++s)
    for (std::uint32_t i : {a[s], b[s]})
      if (slot[i] < 0) slot[i] = static_cast<std::int64_t>(bodies_in++);
  const std::size_t n = 6 * bodies_in;
  auto dof = [&](std::uint32_t body, int k) {
    return static_cast<Eigen::Index>(6 * slot[body] + k);
  };
  if (n <= 2400) {
    // a frame of a few hundred elements: assemble and solve the symmetric eigenproblem exactly
    const auto nn = static_cast<Eigen::Index>(n);
    Eigen::MatrixXd k = Eigen::MatrixXd::Zero(nn, nn), c = Eigen::MatrixXd::Zero(nn, nn);
    for (std::size_t s = 0; s < a.size(); ++s) {
      const std::uint32_t body[2] = {a[s], b[s]};
      const Eigen::Matrix<double, 12, 12> cs = scaled_block(*this, bs, s, true);
      for (int r = 0; r < 12; ++r)
        for (int q = 0; q < 12; ++q) {
          k(dof(body[r / 6], r % 6), dof(body[q / 6], q % 6)) += blocks[s](r, q);
          c(dof(body[r / 6], r % 6), dof(body[q / 6], q % 6)) += cs(r, q);
        }
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(k);
    const Eigen::Index top = nn - 1;  // eigenvalues come sorted ascending
    Mode mode;
    mode.frequency = std::sqrt(std::max(0.0, eig.eigenvalues()[top]));
    // the top mode's own damping ratio, phi^T C phi = 2 zeta w (mass-scaled, unit phi): the
    // dashpots of a frame damp its highest mode more than their nominal ratio says
    const Eigen::VectorXd phi = eig.eigenvectors().col(top);
    if (mode.frequency > 0.0) mode.damping_ratio = phi.dot(c * phi) / (2.0 * mode.frequency);
    return mode;
  }

  auto multiply = [&](const Eigen::VectorXd& x, Eigen::VectorXd& y) {
    y.setZero(static_cast<Eigen::Index>(n));
    for (std::size_t s = 0; s < a.size(); ++s) {
      Eigen::Matrix<double, 12, 1> xs;
      const std::uint32_t body[2] = {a[s], b[s]};
      for (int r = 0; r < 12; ++r) xs[r] = x[dof(body[r / 6], r % 6)];
      const Eigen::Matrix<double, 12, 1> ys = blocks[s] * xs;
      for (int r = 0; r < 12; ++r) y[dof(body[r / 6], r % 6)] += ys[r];
    }
  };
  // deterministic start vector with every component present
  Eigen::VectorXd x(static_cast<Eigen::Index>(n)), y;
  for (std::size_t i = 0; i < n; ++i) x[i] = 1.0 + 0.37 * std::sin(1.7 * static_cast<double>(i));
  x.normalize();
  double lambda = 0.0;
  for (int it = 0; it < iterations; ++it) {
    multiply(x, y);
    const double next = x.dot(y);  // Rayleigh quotient: converges from below
    const double norm = y.norm();
    if (norm == 0.0) return {};
    x = y / norm;
    if (it > 200 && std::abs(next - lambda) < 1e-10 * next) {
      lambda = next;
      break;
    }
    lambda = next;
  }
  // the Rayleigh quotient approaches the top eigenvalue from below: the norm of the last product
  // bounds it from above for a symmetric matrix and unit x, so take that
  multiply(x, y);
  Mode mode;
  mode.frequency = std::sqrt(std::max(lambda, y.norm()));
  mode.damping_ratio = max_damping_ratio();
  return mode;
}

double ConnectSprings::max_frequency(const BodyStore& bs) const {
  if (a.empty()) return 0.0;
  // row sums of |M^-1/2 K M^-1/2| per (body, dof); structure bodies only
  std::vector<double> rows(6 * bs.size(), 0.0);
  for (std::size_t s = 0; s < a.size(); ++s) {
    const Eigen::Matrix<double, 12, 12> kmat = scaled_block(*this, bs, s);
    const std::uint32_t body[2] = {a[s], b[s]};
    for (int r = 0; r < 12; ++r) {
      double sum = 0.0;
      for (int c = 0; c < 12; ++c) sum += std::abs(kmat(r, c));
      rows[6 * body[r / 6] + r % 6] += sum;
    }
  }
  const double lambda = *std::max_element(rows.begin(), rows.end());
  return std::sqrt(lambda);
}

template <class Self, class A>
void ConnectSprings::visit(Self& self, A& ar) {
  ar.section("springs");
  ar.template same<std::uint64_t>(self.a.size(), "the number of connect springs");
  for (auto* v : {&self.point, &self.local_force, &self.local_moment, &self.force, &self.moment})
    ar.io(*v, "the springs' last results");
  ar.io(self.frame, "the springs' frames");
  ar.io(self.tangent_, "the springs' tangent");
}

void ConnectSprings::save_state(ArchiveWriter& w) const {
  visit(*this, w);
}

Status ConnectSprings::load_state(ArchiveReader& r) {
  visit(*this, r);
  return r.status();
}

}  // namespace sabodem
