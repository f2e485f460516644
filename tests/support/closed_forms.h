// Closed-form answers the verification suite compares against. Each is derived in
// docs/verification.md; none of them calls engine code.
#pragma once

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

}  // namespace sabodem::testing
