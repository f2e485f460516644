#include "sabodem/engine/contact/hertz_mindlin.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include "sabodem/engine/core/math.h"
#include "sabodem/engine/core/stability.h"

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
  if (!(restitution >= 1e-3 && restitution <= 1.0))
    return bad("restitution", "must be in [0.001, 1], got " + num(restitution));
  if (!(damping_beta >= 0.0) || !std::isfinite(damping_beta) ||
      std::abs(hertz_law_restitution(damping_beta) - restitution) > 1e-4)
    return bad("restitution", "the dashpot constant " + num(damping_beta) + " does not give e = " +
                                  num(restitution) + " (set both with set_restitution)");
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

double hertz_law_restitution(double beta) {
  const double c = std::sqrt(5.0) * beta, h = 1e-3;
  auto force = [&](double x, double u) {
    const double xp = std::max(0.0, x);
    return xp * std::sqrt(xp) + c * std::sqrt(std::sqrt(xp)) * u;
  };
  auto acc = [&](double x, double u) { return -force(x, u); };
  double x = 0.0, u = 1.0;
  for (int i = 0; i < 10000000; ++i) {
    const double k1x = u, k1u = acc(x, u);
    const double k2x = u + 0.5 * h * k1u, k2u = acc(x + 0.5 * h * k1x, u + 0.5 * h * k1u);
    const double k3x = u + 0.5 * h * k2u, k3u = acc(x + 0.5 * h * k2x, u + 0.5 * h * k2u);
    const double k4x = u + h * k3u, k4u = acc(x + h * k3x, u + h * k3u);
    const double xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    const double un = u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
    const double f = force(xn, un);
    if (f <= 0.0 && un < 0.0) {
      const double f0 = force(x, u);
      const double s = f0 > f ? f0 / (f0 - f) : 1.0;  // the force's zero inside the step
      return -(u + s * (un - u));
    }
    x = xn;
    u = un;
  }
  return 0.0;
}

namespace {

double bisect_damping_beta(double restitution) {
  double lo = 0.0, hi = 1.0;
  while (hertz_law_restitution(hi) > restitution && hi < 1e6) {
    lo = hi;
    hi *= 2.0;
  }
  for (int i = 0; i < 48 && hi - lo > 1e-9 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (hertz_law_restitution(mid) > restitution ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

double hertz_damping_beta(double restitution) {
  if (!(restitution < 1.0)) return 0.0;
  if (!(restitution > 0.0)) return std::numeric_limits<double>::infinity();
  // A few values per process (one per material pair of the cases it has seen), bounded anyway.
  // Never destroyed: a thread still building a case while the process exits must not find
  // them gone (still reachable from here, so the leak checker does not count them).
  static std::mutex& mu = *new std::mutex;
  static std::map<double, double>& known = *new std::map<double, double>;
  {
    std::lock_guard<std::mutex> lock(mu);
    if (auto it = known.find(restitution); it != known.end()) return it->second;
  }
  const double beta = bisect_damping_beta(restitution);  // not under the lock: it takes ~2 ms
  std::lock_guard<std::mutex> lock(mu);
  if (known.size() >= 256) known.clear();
  known.emplace(restitution, beta);
  return beta;
}

std::span<const LawField<HertzMindlinInputs>> HertzMindlin::fields() {
  using I = HertzMindlinInputs;
  static const LawField<I> kFields[] = {
      {"youngs_modulus_pa", "Pa", FieldRange::closed(1e4, 1e13), "the boulder's Young's modulus E",
       &I::youngs_modulus_pa},
      {"poisson_ratio", "1", FieldRange::above(-1, 0.5), "the boulder's Poisson's ratio nu",
       &I::poisson_ratio},
      {"other_youngs_modulus_pa", "Pa", FieldRange::closed(1e4, 1e13),
       "the other body's Young's modulus (the other boulder, the flume or the dam); absent: the "
       "boulder's",
       &I::other_youngs_modulus_pa, 0.0},
      {"other_poisson_ratio", "1", FieldRange::above(-1, 0.5),
       "the other body's Poisson's ratio; absent: the boulder's", &I::other_poisson_ratio, -2.0},
      {"restitution", "1", FieldRange::closed(1e-3, 1),
       "coefficient of restitution e of a normal impact (the dashpot is set to give it)",
       &I::restitution},
      {"reference_speed_m_per_s", "m/s", FieldRange::above(0, 1e3),
       "the closing speed the automatic step is set for (a Hertz contact stiffens as v^(1/5))",
       &I::reference_speed_m_per_s},
      {"friction", "1", FieldRange::closed(0, 10), "Coulomb friction mu: |F_s| <= mu F_n",
       &I::friction},
      {"cohesion_n", "N", FieldRange::closed(0, 0), "none: the law has no cohesion", &I::cohesion_n,
       std::numeric_limits<double>::quiet_NaN(),
       "must be 0 with law HERTZ_MINDLIN (the law has no cohesion)"},
      {"rolling_friction", "1", FieldRange::closed(0, 10),
       "rolling resistance mu_r (the linear law's EPSD model): |M_r| <= mu_r R_eff F_n; 0 is off",
       &I::rolling_friction},
      {"rolling_stiffness_factor", "1", FieldRange::above(0, 1e3),
       "rolling spring k_r = this S_t R_eff^2", &I::rolling_stiffness_factor},
      {"rolling_damping_ratio", "1", FieldRange::closed(0, 10),
       "rolling dashpot's ratio eta_r: c_r = 2 eta_r sqrt(I_eff k_r)", &I::rolling_damping_ratio},
  };
  return kFields;
}

HertzMindlinParams HertzMindlin::params(const Inputs& in, const LawContext&) {
  const double e_b =
      in.other_youngs_modulus_pa > 0.0 ? in.other_youngs_modulus_pa : in.youngs_modulus_pa;
  const double nu_b = in.other_poisson_ratio > -1.0 ? in.other_poisson_ratio : in.poisson_ratio;
  HertzMindlinParams p;
  p.effective_modulus = hertz_effective_modulus(in.youngs_modulus_pa, in.poisson_ratio, e_b, nu_b);
  p.effective_shear_modulus =
      mindlin_effective_shear_modulus(in.youngs_modulus_pa, in.poisson_ratio, e_b, nu_b);
  p.set_restitution(in.restitution);
  p.friction = in.friction;
  p.rolling_friction = in.rolling_friction;
  p.rolling_stiffness_factor = in.rolling_stiffness_factor;
  p.rolling_damping_ratio = in.rolling_damping_ratio;
  p.reference_speed = in.reference_speed_m_per_s;
  return p;
}

std::vector<Error> HertzMindlin::check(const Inputs& in, const LawContext& ctx,
                                       const std::string& prefix) {
  std::vector<Error> out;
  if (ctx.onset != ContactOnset::kStep)
    out.push_back(Error::invalid("numerics.contact_onset",
                                 "must be STEP when a pair uses HERTZ_MINDLIN (" + prefix +
                                     "law): EXACT is the linear law's scheme"));
  if (Status s = params(in, ctx).validate(prefix); !s) out.push_back(s.error());
  return out;
}

void HertzMindlinParams::set_restitution(double e) {
  restitution = e;
  damping_beta = e > 0.0 && e <= 1.0 ? hertz_damping_beta(e) : 0.0;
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
  const double zeta = std::sqrt(5.0 / 6.0) * p.damping_beta;
  const double wn = std::sqrt(2.0 * p.effective_modulus * a * m.inv_mass_sum);
  out.dt_s = central_difference_critical_step(wn, zeta);
  out.mode = "Hertz normal";
  // the tangential dashpot is sized on the pair's mass, the mode's mass is 1/rotation_sum: its
  // damping ratio is zeta sqrt(m_eff rotation_sum) (the linear law's critical_step says why)
  const double wt = std::sqrt(8.0 * p.effective_shear_modulus * a * m.rotation_sum);
  double dtt = central_difference_critical_step(wt, zeta * std::sqrt(me * m.rotation_sum));
  const char* mode = "Mindlin tangential";
  const double st = 8.0 * p.effective_shear_modulus * a;
  const double kr = p.rolling_stiffness_factor * st * m.r_eff * m.r_eff;
  if (p.rolling_friction > 0.0 && kr > 0.0) {  // the rolling spring stiffens the same turn
    const double cs = 2.0 * zeta * std::sqrt(st * me);
    const double cr = 2.0 * p.rolling_damping_ratio * std::sqrt(m.i_eff * kr);
    dtt = slip_and_roll_critical_step(st, cs, kr, cr, m);
    mode = "Mindlin tangential + rolling";
  }
  if (dtt < out.dt_s) {
    out.dt_s = dtt;
    out.mode = mode;
  }
  return out;
}

}  // namespace sabodem
