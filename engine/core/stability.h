// The stability limit of the central-difference (leapfrog) integrator for one linear mode of
// natural frequency w [rad/s] and damping ratio h, with the dashpot reading the half-step velocity:
// dt_c = 2/w (sqrt(1 + h^2) - h). Every part of the engine that sets a step (contact laws, connect
// springs) uses this one formula; a pair of coupled modes whose damping is not proportional to
// their stiffness (a contact's slip and its rolling turn) uses the exact two-mode limit below.
#pragma once

#include <cmath>
#include <limits>

#include "sabodem/engine/core/math.h"

namespace sabodem {

inline double central_difference_critical_step(double w, double h) {
  if (!(w > 0.0)) return std::numeric_limits<double>::infinity();
  return 2.0 / w * (std::sqrt(1.0 + h * h) - h);
}

// The same for two coupled degrees of freedom in mass-normalised coordinates: x'' = -K x - C x'
// (K, C symmetric, C read at the half step). One leapfrog step maps (x_n, v_n-1/2) by
// A = [[1 - dt^2 K, dt (1 - dt C)], [-dt K, 1 - dt C]]; the limit is the largest dt whose A has
// no eigenvalue outside the unit circle (to 1e-6), bisected to 1e-9 below the undamped
// 2 / w_max.
double central_difference_critical_step(const Mat2& k, const Mat2& c);

}  // namespace sabodem
