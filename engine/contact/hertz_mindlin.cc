#include "engine/contact/hertz_mindlin.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/math.h"
#include "engine/core/stability.h"

namespace sabodem {

Status HertzMindlinParams::validate(const std::string& prefix) const {
  auto bad = [&](const char* field, const std::string& why) {
    return Error::invalid(prefix + field, why);
  };
  auto num = [](double v) { return std::to_string(v); };
  if (!(effective_modulus > 0.0) || !std::isfinite(effective_modulus))
    return bad("youngs_modulus_pa", "the pair's effective modulus must be > 0 and finite, got " +
                                        num(effective_modulus) + " Pa");
  if (!(effective_shear_modulus > 0.0) || !std::isfinite(effective_shear_modulus))
    return bad("poisson_ratio", "the pair's effective shear modulus must be > 0 and finite, got " +
                                    num(effective_shear_modulus) + " Pa");
  if (!(restitution > 0.0 && restitution <= 1.0))
    return bad("restitution", "must be in (0, 1], got " + num(restitution));
  if (!(friction >= 0.0) || !std::isfinite(friction))
    return bad("friction", "must be >= 0, got " + num(friction));
  if (!(rolling_friction >= 0.0) || !std::isfinite(rolling_friction))
    return bad("rolling_friction", "must be >= 0, got " + num(rolling_friction));
  if (!(rolling_stiffness_factor >= 0.0) || !std::isfinite(rolling_stiffness_factor))
    return bad("rolling_stiffness_factor", "must be >= 0, got " + num(rolling_stiffness_factor));
  if (!(rolling_damping_ratio >= 0.0) || !std::isfinite(rolling_damping_ratio))
    return bad("rolling_damping_ratio", "must be >= 0, got " + num(rolling_damping_ratio));
  if (!(reference_speed > 0.0) || !std::isfinite(reference_speed))
    return bad("reference_speed_m_per_s", "must be > 0, got " + num(reference_speed));
  return {};
}

double hertz_effective_modulus(double e_a, double nu_a, double e_b, double nu_b) {
  const double inv =
      (1.0 - nu_a * nu_a) / e_a + (std::isinf(e_b) ? 0.0 : (1.0 - nu_b * nu_b) / e_b);
  return 1.0 / inv;
}

double mindlin_effective_shear_modulus(double e_a, double nu_a, double e_b, double nu_b) {
  // G = E / (2 (1 + nu)); 1/G* = (2 - nu_a)/G_a + (2 - nu_b)/G_b
  const double inv = 2.0 * (2.0 - nu_a) * (1.0 + nu_a) / e_a +
                     (std::isinf(e_b) ? 0.0 : 2.0 * (2.0 - nu_b) * (1.0 + nu_b) / e_b);
  return 1.0 / inv;
}

double hertz_damping_beta(double restitution) {
  if (restitution >= 1.0) return 0.0;
  const double l = std::log(restitution);
  return -l / std::sqrt(l * l + kPi * kPi);
}

CriticalStep HertzMindlin::critical_step(const Params& p, const PairInertia& m) {
  CriticalStep out;
  if (!(m.inv_mass_sum > 0.0) || !(m.r_eff > 0.0)) {
    out.dt_s = std::numeric_limits<double>::infinity();
    out.mode = "normal";
    return out;
  }
  const double me = 1.0 / m.inv_mass_sum;
  const double v = p.reference_speed;
  const double dmax =
      std::pow(15.0 * me * v * v / (16.0 * p.effective_modulus * std::sqrt(m.r_eff)), 0.4);
  const double a = std::sqrt(m.r_eff * dmax);
  const double zeta = std::sqrt(5.0 / 6.0) * hertz_damping_beta(p.restitution);
  const double wn = std::sqrt(2.0 * p.effective_modulus * a * m.inv_mass_sum);
  out.dt_s = central_difference_critical_step(wn, zeta);
  out.mode = "normal (Hertz)";
  const double wt = std::sqrt(8.0 * p.effective_shear_modulus * a * m.rotation_sum);
  const double dtt = central_difference_critical_step(wt, zeta);
  if (dtt < out.dt_s) {
    out.dt_s = dtt;
    out.mode = "tangential (Mindlin)";
  }
  return out;
}

}  // namespace sabodem
