#include "engine/bonds/connect_springs.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace sabodem {

double PipeSection::area() const {
  return kPi / 4.0 * (outer_diameter * outer_diameter - inner_diameter * inner_diameter);
}
double PipeSection::second_moment() const {
  const double d4 = std::pow(outer_diameter, 4) - std::pow(inner_diameter, 4);
  return kPi / 64.0 * d4;
}
double PipeSection::polar_moment() const {
  return 2.0 * second_moment();
}
double PipeSection::section_modulus() const {
  return second_moment() / (0.5 * outer_diameter);
}
double PipeSection::shear_coefficient() const {
  // Cowper (1966), hollow circular section with m = d_i / d_o; m = 0 gives the solid rod's
  // 6(1+nu)/(7+6nu). Poisson's ratio from E and G.
  const double nu = youngs_modulus / (2.0 * shear_modulus) - 1.0;
  const double m = outer_diameter > 0.0 ? inner_diameter / outer_diameter : 0.0;
  const double m2 = m * m;
  const double s = (1.0 + m2) * (1.0 + m2);
  return 6.0 * (1.0 + nu) * s / ((7.0 + 6.0 * nu) * s + (20.0 + 12.0 * nu) * m2);
}
SpringStiffness PipeSection::spring_over(double length) const {
  SpringStiffness k;
  k.axial = youngs_modulus * area() / length;
  k.shear = shear_coefficient() * shear_modulus * area() / length;
  k.torsion = shear_modulus * polar_moment() / length;
  k.bending = youngs_modulus * second_moment() / length;
  return k;
}

namespace {
double min_inertia(const BodyStore& bs, std::uint32_t i) {
  return bs.inertia_body[i].minCoeff();
}
double series(double inv_a, double inv_b) {
  const double s = inv_a + inv_b;
  return s > 0.0 ? 1.0 / s : 0.0;
}
// Rotation vector of a (nearly) orthonormal matrix. The posture-matrix method lets frames drift
// slightly from orthonormal; the quaternion built from the matrix absorbs that drift smoothly.
Vec3 log_rotation(const Mat3& r) {
  return rotation_vector_from_quat(Quat(r).normalized());
}
}  // namespace

Result<std::uint32_t> ConnectSprings::add(const BodyStore& bs, const ConnectSpringDesc& d) {
  if (d.body_a >= bs.size() || d.body_b >= bs.size() || d.body_a == d.body_b)
    return Error::invalid("body", "connect spring needs two distinct existing bodies");
  if (bs.inv_mass[d.body_a] == 0.0 && bs.inv_mass[d.body_b] == 0.0)
    return Error::invalid("body", "connect spring between two fixed bodies");
  const SpringStiffness& k = d.stiffness;
  for (double v : {k.axial, k.shear, k.torsion, k.bending})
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
  rest_rotation.push_back(ra.transpose() * rb);
  stiffness.push_back(k);
  const double m = series(bs.inv_mass[d.body_a], bs.inv_mass[d.body_b]);
  const double ia = bs.inv_mass[d.body_a] > 0.0 ? 1.0 / min_inertia(bs, d.body_a) : 0.0;
  const double ib = bs.inv_mass[d.body_b] > 0.0 ? 1.0 / min_inertia(bs, d.body_b) : 0.0;
  const double inertia = series(ia, ib);
  const double z2 = 2.0 * d.damping_ratio;
  damping.push_back(SpringStiffness{z2 * std::sqrt(m * k.axial), z2 * std::sqrt(m * k.shear),
                                    z2 * std::sqrt(inertia * k.torsion),
                                    z2 * std::sqrt(inertia * k.bending)});
  member.push_back(d.member);
  role.push_back(d.role);
  damping_ratio.push_back(d.damping_ratio);
  point.push_back(d.point);
  frame.push_back(f);
  local_force.emplace_back(Vec3::Zero());
  local_moment.emplace_back(Vec3::Zero());
  force.emplace_back(Vec3::Zero());
  moment.emplace_back(Vec3::Zero());
  return static_cast<std::uint32_t>(a.size() - 1);
}

void ConnectSprings::compute(BodyStore& bs) {
  for (std::size_t s = 0; s < a.size(); ++s) {
    const std::uint32_t ia = a[s], ib = b[s];
    const Mat3& ra = bs.rotation[ia];
    const Mat3& rb = bs.rotation[ib];
    const Vec3 la = ra * arm_a[s];
    const Vec3 lb = rb * arm_b[s];
    const Vec3 pa = bs.position[ia] + la;
    const Vec3 pb = bs.position[ib] + lb;

    // relative rotation of b against a since creation, in a's body frame
    const Vec3 theta_a = log_rotation(ra.transpose() * rb * rest_rotation[s].transpose());
    const Mat3 half = quat_from_rotation_vector(0.5 * theta_a).toRotationMatrix();
    const Mat3 f = ra * half * frame_a[s];  // mid-rotation spring frame, world

    const Vec3 u = f.transpose() * (pb - pa);
    const Vec3 theta = frame_a[s].transpose() * theta_a;  // (torsion, bend y, bend z)
    const Vec3 v_rel = (bs.velocity[ib] + bs.angular_velocity[ib].cross(lb)) -
                       (bs.velocity[ia] + bs.angular_velocity[ia].cross(la));
    const Vec3 v = f.transpose() * v_rel;
    const Vec3 w = f.transpose() * (bs.angular_velocity[ib] - bs.angular_velocity[ia]);

    const SpringStiffness& k = stiffness[s];
    const SpringStiffness& c = damping[s];
    const Vec3 fl(-k.axial * u.x() - c.axial * v.x(), -k.shear * u.y() - c.shear * v.y(),
                  -k.shear * u.z() - c.shear * v.z());
    const Vec3 ml(-k.torsion * theta.x() - c.torsion * w.x(),
                  -k.bending * theta.y() - c.bending * w.y(),
                  -k.bending * theta.z() - c.bending * w.z());
    const Vec3 fg = f * fl;
    const Vec3 mg = f * ml;
    const Vec3 p = 0.5 * (pa + pb);

    bs.force[ib] += fg;
    bs.torque[ib] += (p - bs.position[ib]).cross(fg) + mg;
    bs.force[ia] -= fg;
    bs.torque[ia] -= (p - bs.position[ia]).cross(fg) + mg;

    point[s] = p;
    frame[s] = f;
    local_force[s] = fl;
    local_moment[s] = ml;
    force[s] = fg;
    moment[s] = mg;
  }
}

double ConnectSprings::max_damping_ratio() const {
  return damping_ratio.empty() ? 0.0
                               : *std::max_element(damping_ratio.begin(), damping_ratio.end());
}

double ConnectSprings::max_frequency(const BodyStore& bs) const {
  if (a.empty()) return 0.0;
  // row sums of |M^-1/2 K M^-1/2| per (body, dof); structure bodies only
  std::vector<double> rows(6 * bs.size(), 0.0);
  Eigen::Matrix<double, 12, 12> kmat;
  Eigen::Matrix<double, 3, 12> bt, br;
  for (std::size_t s = 0; s < a.size(); ++s) {
    const std::uint32_t ia = a[s], ib = b[s];
    const Mat3& f = frame[s];
    const Vec3 la = point[s] - bs.position[ia];
    const Vec3 lb = point[s] - bs.position[ib];
    bt.setZero();
    br.setZero();
    bt.block<3, 3>(0, 0) = -Mat3::Identity();
    bt.block<3, 3>(0, 3) = skew(la);
    bt.block<3, 3>(0, 6) = Mat3::Identity();
    bt.block<3, 3>(0, 9) = -skew(lb);
    br.block<3, 3>(0, 3) = -Mat3::Identity();
    br.block<3, 3>(0, 9) = Mat3::Identity();
    const SpringStiffness& k = stiffness[s];
    const Mat3 kt = f * Vec3(k.axial, k.shear, k.shear).asDiagonal() * f.transpose();
    const Mat3 kr = f * Vec3(k.torsion, k.bending, k.bending).asDiagonal() * f.transpose();
    kmat = bt.transpose() * kt * bt + br.transpose() * kr * br;
    double scale[12];
    const std::uint32_t body[2] = {ia, ib};
    for (int e = 0; e < 2; ++e) {
      const std::uint32_t i = body[e];
      const bool free = bs.inv_mass[i] > 0.0;
      const double m = free ? bs.mass[i] : 0.0;
      const double in = free ? min_inertia(bs, i) : 0.0;
      for (int d = 0; d < 3; ++d) {
        scale[6 * e + d] = free ? 1.0 / std::sqrt(m) : 0.0;
        scale[6 * e + 3 + d] = free ? 1.0 / std::sqrt(in) : 0.0;
      }
    }
    for (int r = 0; r < 12; ++r) {
      if (scale[r] == 0.0) continue;
      double sum = 0.0;
      for (int c = 0; c < 12; ++c) sum += std::abs(kmat(r, c)) * scale[r] * scale[c];
      rows[6 * body[r / 6] + r % 6] += sum;
    }
  }
  const double lambda = *std::max_element(rows.begin(), rows.end());
  return std::sqrt(lambda);
}

}  // namespace sabodem
