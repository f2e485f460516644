#include "sabodem/engine/core/stability.h"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace sabodem {

double central_difference_critical_step(const Mat2& k, const Mat2& c) {
  const Eigen::SelfAdjointEigenSolver<Mat2> modes(k);
  const double w2 = modes.eigenvalues().maxCoeff();
  if (!(w2 > 0.0)) return std::numeric_limits<double>::infinity();
  auto stable = [&](double dt) {
    Eigen::Matrix4d a;
    const Mat2 one = Mat2::Identity();
    a << one - dt * dt * k, dt * (one - dt * c), -dt * k, one - dt * c;
    const Eigen::EigenSolver<Eigen::Matrix4d> es(a, false);
    // undamped, the eigenvalues sit on the unit circle and meet at -1 at the limit, where a
    // double root carries an error of sqrt(epsilon): past the limit |lambda| - 1 grows as the
    // square root of the excess, so 1e-6 costs 1e-12 of the step
    return es.eigenvalues().cwiseAbs().maxCoeff() <= 1.0 + 1e-6;
  };
  // damping read at the half step lowers the limit below the undamped 2 / w_max, never raises it
  double lo = 0.0, hi = 2.0 / std::sqrt(w2);
  if (stable(hi * (1.0 - 1e-12))) return hi;
  for (int it = 0; it < 60 && hi - lo > 1e-9 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace sabodem
