// Closed-form answers the verification suite compares against. Each is derived in
// docs/verification.md; none of them calls engine code.
#pragma once

#include <algorithm>
#include <cmath>

namespace sabodem::testing {

constexpr double kPi = 3.14159265358979323846;

// Linear spring-dashpot, damping ratio h < 1, contact released when the force (not the overlap)
// returns to zero (no attraction): Schwager & Poeschel (2007).
//   delta(t) = v0/wd e^{-h w0 t} sin(wd t),  F = m(w0^2 delta + 2 h w0 delta') = 0 at
//   wd t_c = pi - atan2(2h sqrt(1-h^2), 1 - 2h^2)
struct Impact {
  double restitution;
  double w0_tc;  // w0 * contact duration
};
inline Impact clipped_dashpot_impact(double h) {
  const double s = std::sqrt(1.0 - h * h);
  const double phase = kPi - std::atan2(2.0 * h * s, 1.0 - 2.0 * h * h);  // wd * t_c
  const double w0_tc = phase / s;
  // delta'(t_c)/v0 = e^{-h w0 t_c} (cos(wd t_c) - h/s sin(wd t_c)); e = -delta'(t_c)/v0
  const double e = -std::exp(-h * w0_tc) * (std::cos(phase) - h / s * std::sin(phase));
  return {e, w0_tc};
}

// The largest force of that contact over m v0 w0. F/(m v0 w0) = e^{-h w0 t} (2h cos(wd t) +
// (1 - 2h^2)/sqrt(1-h^2) sin(wd t)): at the touch (2h, the dashpot's jump) for h >= 1/2, else where
// its slope vanishes, wd t = atan2(s (1 - 4h^2), h (1 - 4h^2) + 2h).
inline double clipped_dashpot_peak_force(double h) {
  if (h >= 0.5) return 2.0 * h;
  const double s = std::sqrt(1.0 - h * h);
  const double a = 1.0 - 4.0 * h * h;
  const double t = std::atan2(s * a, h * a + 2.0 * h) / s;  // w0 t
  return std::exp(-h * t) * (2.0 * h * std::cos(s * t) + (1.0 - 2.0 * h * h) / s * std::sin(s * t));
}

// The same law if the contact lasted until the overlap returned to zero (the textbook formula).
inline Impact overlap_release_impact(double h) {
  const double s = std::sqrt(1.0 - h * h);
  return {std::exp(-kPi * h / s), kPi / s};
}

// Stability limit of central differences with the dashpot evaluated at the half step before.
inline double central_difference_limit(double w0, double h) {
  return 2.0 / w0 * (std::sqrt(1.0 + h * h) - h);
}

// Hertz's normal impact with the restitution-set dashpot of HertzMindlin (Tsuji et al. 1992):
//   m d'' = -K d^(3/2) - c d^(1/4) d',  K = (4/3) E* sqrt(R),  c = 2 sqrt(5/6) beta sqrt(1.5 m K),
// released where the force returns to zero. In units of d* = (m v0^2 / K)^(2/5) (overlap), d*/v0
// (time) and K d*^(3/2) (force) it is  x'' = -x^(3/2) - sqrt(5) beta x^(1/4) x',  x(0) = 0,
// x'(0) = 1: one curve per beta, integrated here by RK4 at 1e-5 of its time (converged to 1e-9).
// Elastic (beta = 0): x_max = (5/4)^(2/5), tau_c = 2 x_max Int_0^1 (1 - u^(5/2))^(-1/2) du = 3.2180
// (Hertz's t_c = 2.9432 d_max / v0), f_max = x_max^(3/2).
struct HertzImpact {
  double restitution;  // -x'(release)
  double tau_c;        // contact time over d*/v0
  double f_max;        // largest force over K d*^(3/2)
  double x_max;        // largest overlap over d*
};
inline HertzImpact hertz_impact(double beta) {
  const double c = std::sqrt(5.0) * beta, h = 1e-5;
  auto acc = [&](double x, double u) {
    const double xp = std::max(0.0, x);
    return -std::pow(xp, 1.5) - c * std::pow(xp, 0.25) * u;
  };
  double x = 0.0, u = 1.0, t = 0.0;
  HertzImpact out{0.0, 0.0, 0.0, 0.0};
  for (int i = 0; i < 100000000; ++i) {
    const double k1x = u, k1u = acc(x, u);
    const double k2x = u + 0.5 * h * k1u, k2u = acc(x + 0.5 * h * k1x, u + 0.5 * h * k1u);
    const double k3x = u + 0.5 * h * k2u, k3u = acc(x + 0.5 * h * k2x, u + 0.5 * h * k2u);
    const double k4x = u + h * k3u, k4u = acc(x + h * k3x, u + h * k3u);
    const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double un = u + h / 6.0 * (k1u + 2 * k2u + 2 * k3u + k4u);
    const double f = std::pow(std::max(0.0, xn), 1.5) + c * std::pow(std::max(0.0, xn), 0.25) * un;
    if (f <= 0.0 && un < 0.0) {
      // the zero of the force inside the last step, by linear interpolation of the force
      const double f0 = std::pow(std::max(0.0, x), 1.5) + c * std::pow(std::max(0.0, x), 0.25) * u;
      const double s = f0 / (f0 - f);
      out.restitution = -(u + s * (un - u));
      out.tau_c = t + s * h;
      return out;
    }
    x = xn;
    u = un;
    t += h;
    out.f_max = std::max(out.f_max, f);
    out.x_max = std::max(out.x_max, x);
  }
  return out;
}

// Tsuji's closed-form beta of a coefficient of restitution (exact for the unclipped linear law;
// HertzMindlin does not use it: it bisects on its own impact, and the tests print the difference).
inline double restitution_beta(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(l * l + kPi * kPi);
}

}  // namespace sabodem::testing
