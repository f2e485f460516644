// A direct stiffness (matrix) solver for 3D frames of Timoshenko beam elements, independent of the
// engine: the reference the rigid-body-spring frame is checked against. For loads at the nodes
// the Timoshenko element stiffness is exact, so any difference is the engine's discretisation.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace sabodem::testing {

struct DsmSection {
  double E, G, A, Iy, Iz, J, kappa;
};

class FrameDsm {
 public:
  using Vec3d = Eigen::Vector3d;
  int add_node(const Vec3d& x) {
    nodes_.push_back(x);
    fixed_.push_back(false);
    load_.conservativeResize(6 * static_cast<int>(nodes_.size()));
    load_.tail(6).setZero();
    return static_cast<int>(nodes_.size()) - 1;
  }
  void fix(int n) { fixed_[n] = true; }
  void load(int n, const Vec3d& f, const Vec3d& m = Vec3d::Zero()) {
    load_.segment<3>(6 * n) += f;
    load_.segment<3>(6 * n + 3) += m;
  }
  // `up` picks the local y axis (orthogonal to the element); sections here are symmetric anyway.
  void add_element(int a, int b, const DsmSection& s) { elements_.push_back({a, b, s}); }

  // Solves K u = f with the fixed dofs removed; returns the nodal displacements (6 per node) and
  // fills the reactions at fixed nodes (force and moment the support exerts on the frame).
  Eigen::VectorXd solve(Eigen::VectorXd* reactions = nullptr) const {
    const int n = 6 * static_cast<int>(nodes_.size());
    Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n);
    for (const auto& e : elements_) {
      const Eigen::Matrix<double, 12, 12> ke = global_stiffness(e);
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
          const int ni = i == 0 ? e.a : e.b, nj = j == 0 ? e.a : e.b;
          k.block<6, 6>(6 * ni, 6 * nj) += ke.block<6, 6>(6 * i, 6 * j);
        }
    }
    std::vector<int> free;
    for (int d = 0; d < n; ++d)
      if (!fixed_[d / 6]) free.push_back(d);
    Eigen::MatrixXd kf(free.size(), free.size());
    Eigen::VectorXd ff(free.size());
    for (std::size_t i = 0; i < free.size(); ++i) {
      ff[i] = load_[free[i]];
      for (std::size_t j = 0; j < free.size(); ++j) kf(i, j) = k(free[i], free[j]);
    }
    const Eigen::VectorXd uf = kf.ldlt().solve(ff);
    Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
    for (std::size_t i = 0; i < free.size(); ++i) u[free[i]] = uf[i];
    if (reactions) *reactions = k * u - load_;
    return u;
  }

 private:
  struct Element {
    int a, b;
    DsmSection s;
  };
  Eigen::Matrix<double, 12, 12> global_stiffness(const Element& e) const {
    const Vec3d d = nodes_[e.b] - nodes_[e.a];
    const double L = d.norm();
    const Vec3d ex = d / L;
    const Vec3d ref = std::abs(ex.z()) < 0.9 ? Vec3d::UnitZ() : Vec3d::UnitX();
    const Vec3d ey = ref.cross(ex).normalized();
    const Vec3d ez = ex.cross(ey);
    Eigen::Matrix3d r;
    r.row(0) = ex;
    r.row(1) = ey;
    r.row(2) = ez;
    const DsmSection& s = e.s;
    Eigen::Matrix<double, 12, 12> kl = Eigen::Matrix<double, 12, 12>::Zero();
    const double ka = s.E * s.A / L, kt = s.G * s.J / L;
    kl(0, 0) = kl(6, 6) = ka;
    kl(0, 6) = kl(6, 0) = -ka;
    kl(3, 3) = kl(9, 9) = kt;
    kl(3, 9) = kl(9, 3) = -kt;
    // bending in x-y (v, theta_z) with I_z, and in x-z (w, theta_y) with I_y
    auto bend = [&](int v1, int t1, int v2, int t2, double ei, double sign) {
      const double phi = 12.0 * ei / (s.kappa * s.G * s.A * L * L);
      const double c = ei / ((1.0 + phi) * L * L * L);
      const int idx[4] = {v1, t1, v2, t2};
      const double m[4][4] = {{12, sign * 6 * L, -12, sign * 6 * L},
                              {sign * 6 * L, (4 + phi) * L * L, -sign * 6 * L, (2 - phi) * L * L},
                              {-12, -sign * 6 * L, 12, -sign * 6 * L},
                              {sign * 6 * L, (2 - phi) * L * L, -sign * 6 * L, (4 + phi) * L * L}};
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) kl(idx[i], idx[j]) += c * m[i][j];
    };
    bend(1, 5, 7, 11, s.E * s.Iz, +1.0);
    bend(2, 4, 8, 10, s.E * s.Iy, -1.0);
    Eigen::Matrix<double, 12, 12> t = Eigen::Matrix<double, 12, 12>::Zero();
    for (int k = 0; k < 4; ++k) t.block<3, 3>(3 * k, 3 * k) = r;
    return t.transpose() * kl * t;
  }
  std::vector<Vec3d> nodes_;
  std::vector<bool> fixed_;
  Eigen::VectorXd load_;
  std::vector<Element> elements_;
};

}  // namespace sabodem::testing
