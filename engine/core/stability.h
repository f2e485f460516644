// The stability limit of the central-difference (leapfrog) integrator for one linear mode of
// natural frequency w [rad/s] and damping ratio h, with the dashpot reading the half-step velocity:
// dt_c = 2/w (sqrt(1 + h^2) - h). Every part of the engine that sets a step (contact laws, connect
// springs) uses this one formula.
#pragma once

#include <cmath>
#include <limits>

namespace sabodem {

inline double central_difference_critical_step(double w, double h) {
  if (!(w > 0.0)) return std::numeric_limits<double>::infinity();
  return 2.0 / w * (std::sqrt(1.0 + h * h) - h);
}

}  // namespace sabodem
