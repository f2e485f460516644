#include "sabodem/engine/contact/linear_spring_dashpot.h"

#include <algorithm>
#include <cmath>

#include "sabodem/engine/core/stability.h"

namespace sabodem {

Status ContactParams::validate(const std::string& prefix) const {
  const std::vector<Error> errors =
      check_law_inputs<LinearSpringDashpot>(*this, LawContext{onset}, prefix);
  if (errors.empty()) return {};
  return errors.front();
}

ContactParams paper_contact_law() {
  ContactParams p;
  p.normal_stiffness = 1.0e6;
  p.tangential_stiffness = 3.5e5;
  p.normal_damping_ratio = 0.8;
  p.tangential_damping_ratio = 0.8;
  p.friction = 0.466;
  p.cohesion = 0.0;
  return p;
}

// The paper's Table 1 names the first six; the ranges are physical, wide enough for any flume or
// prototype (a spring stiffer than 1e12 N/m would need a step below 1e-9 s for a 30 mm boulder).
std::span<const LawField<ContactParams>> LinearSpringDashpot::fields() {
  using P = ContactParams;
  static const LawField<P> kFields[] = {
      {"normal_stiffness_n_per_m", "N/m", FieldRange::above(0, 1e12), "normal spring K_n",
       &P::normal_stiffness},
      {"tangential_stiffness_n_per_m", "N/m", FieldRange::closed(0, 1e12), "tangential spring K_s",
       &P::tangential_stiffness},
      {"damping_ratio", "1", FieldRange::closed(0, 10),
       "normal dashpot's ratio h: c_n = 2 h sqrt(m_eff K_n)", &P::normal_damping_ratio},
      {"damping_rate_per_s", "1/s", FieldRange::closed(0, 1e9),
       "normal dashpot's mass-proportional part gamma_n: c_n += gamma_n m_eff (the peer codes' "
       "form)",
       &P::normal_damping_rate},
      {"tangential_damping_ratio", "1", FieldRange::closed(0, 10),
       "tangential dashpot's ratio h_s: c_s = 2 h_s sqrt(m_eff K_s)", &P::tangential_damping_ratio},
      {"friction", "1", FieldRange::closed(0, 10),
       "Coulomb friction tan(phi): |F_s| <= C + tan(phi) F_n", &P::friction},
      {"cohesion_n", "N", FieldRange::closed(0, 1e9), "cohesion C of the Coulomb cap",
       &P::cohesion},
      {"rolling_friction", "1", FieldRange::closed(0, 10),
       "rolling resistance mu_r (EPSD, Ai et al. 2011): |M_r| <= mu_r R_eff F_n; 0 is off",
       &P::rolling_friction},
      {"rolling_stiffness_factor", "1", FieldRange::above(0, 1e3),
       "rolling spring k_r = this K_s R_eff^2", &P::rolling_stiffness_factor},
      {"rolling_damping_ratio", "1", FieldRange::closed(0, 10),
       "rolling dashpot's ratio eta_r: c_r = 2 eta_r sqrt(I_eff k_r)", &P::rolling_damping_ratio},
  };
  return kFields;
}

CriticalStep LinearSpringDashpot::critical_step(const Params& p, const PairInertia& m) {
  CriticalStep out;
  const double wn = std::sqrt(p.normal_stiffness * m.inv_mass_sum);
  const double hn = p.normal_damping_ratio + (wn > 0.0 ? p.normal_damping_rate / (2.0 * wn) : 0.0);
  out.dt_s = central_difference_critical_step(wn, hn);
  out.mode = "normal";
  if (p.tangential_stiffness > 0.0) {
    double dtt = tangential_critical_step(p.tangential_stiffness, p.tangential_damping_ratio, m);
    const char* mode = "tangential";
    const double kr = rolling_stiffness(p, m.r_eff);
    if (p.rolling_friction > 0.0 && kr > 0.0 && m.inv_mass_sum > 0.0) {
      // the rolling spring stiffens the same turn (contact_law.h)
      const double cs =
          2.0 * p.tangential_damping_ratio * std::sqrt(p.tangential_stiffness / m.inv_mass_sum);
      const double cr = 2.0 * p.rolling_damping_ratio * std::sqrt(m.i_eff * kr);
      dtt = slip_and_roll_critical_step(p.tangential_stiffness, cs, kr, cr, m);
      mode = "tangential + rolling";
    }
    if (dtt < out.dt_s) {
      out.dt_s = dtt;
      out.mode = mode;
    }
  }
  return out;
}

// ---- ContactOnset::kExact ----
//
// While engaged (its force f = K d + c d' > 0) the law's overlap d is a damped oscillator,
// m d'' + c d' + K d = m g, m the pair's effective mass and g the rest of the pair's relative
// acceleration along the normal (its other loads; held over a step). With x = d - g/w^2,
// w^2 = K/m, hw = c/(2m), q = w^2 - hw^2, over a time s from (x0, u0):
//   x(s) = E (x0 (Cs + hw Sn) + u0 Sn),  u(s) = E (u0 (Cs - hw Sn) - w^2 x0 Sn),
//   E = exp(-hw s), Cs, Sn = cos(wd s), sin(wd s)/wd (q = wd^2 > 0), cosh(l s), sinh(l s)/l
//   (q = -l^2 < 0), 1, s (q = 0).
// The law's force is f = K x + c u + m g, its free part obeys the same equation:
//   f(s) - m g = E (f0 (Cs - hw Sn) + K u0 Sn),  f0 = K x0 + c u0,
//   f'(s) = E (g0 (Cs - hw Sn) - w^2 f0 Sn),  g0 = K u0 - 2 hw f0.
// The contact is released where f reaches zero (Schwager & Poeschel 2007); free flight after.
//
// The integrator is leapfrog: the overlap d_n at t_n, its rate u = u_{n-1/2} at the half step,
// and the step's force F moves the pair to d_{n+1} = d_n + (u + g dt - F dt/m) dt. So the force
// that puts the pair where the law's motion over [t_n, t_{n+1}] takes it, d*, is
//   F = m (d_n + u dt + g dt^2 - d*) / dt^2.                                        (1)
// The motion needs the state at t_n; the phases of History give it:
//  - touch (fresh history, 0 < d_n <= u dt, to round-off): the pair touched tau = d_n / u
//    before t_n at the rate u (free flight before; the other loads, unknown yet, taken as 0). d* is
//    the law's motion from (0, u) over tau + dt. The body's overlap d_n is the free-flight one; the
//    law's, d(tau), is kept (kTouched) for the next step.
//  - engaged: two overlaps on the law's motion, d_n and the previous one d_{n-1} = d_n - u dt
//    (+ the kTouched correction), give the rate at t_n: u_n = (x_n (Cs - hw Sn) - E x_{n-1})/Sn
//    (Cs, Sn, E over dt). g is what changed the rate besides this contact at the last step:
//    g = (u - aux) / dt, aux the rate the contact alone left (kEngaged; 0 right after a touch).
//    At rest (u = u_{n-1} = 0) this gives F = m g, the law's static force: statics are exact.
//  - release inside the step (f(s) = 0, Newton's method in a bracket from the g = 0 root): d*
//    is the motion to the release and free flight after. When the pair still overlaps at
//    t_{n+1}, (1) puts it there and the next step removes the rate still left (kReleasing:
//    F = m aux / dt), else this step gives the free flight's rate itself: u_{n+1/2} = u* - g dt/2
//    for u* the rate at t_{n+1}, F = m (u + 3/2 g dt - u*) / dt.
//  The step after a touch may need a negative F (a contact of a few steps: the touching step's
//  free-flight overlap is far from the law's, and putting the pair on the law's motion overshoots
//  the rate); it is applied, returning part of the touching step's impulse, so the contact's total
//  stays the law's. Otherwise F >= 0.
//  - released: no force until K d + c u > 0 again (then engaged from (d_n, u)).
// For a pair alone the overlaps at every step are those of the law's motion to round-off, so
// restitution and contact time are exact at any step; the force applied is the step's impulse
// over dt, and `peak` is the largest law force over the step's part of the motion (the touch,
// an interior maximum and the step's end), which tiles the contact: its largest value is the
// contact's peak force. Cost: exp(-hw dt), cos and sin (cosh, sinh) of the step per touching pair
// and step, by Taylor series for the usual span (about half the default scheme's throughput on
// the peer chute; caching them per pair at the neighbour rebuild would remove it).
namespace {

constexpr double kPi = 3.14159265358979323846;
// 1/n! for the series in Oscillator::over (Estrin's scheme: short dependency chains)
constexpr double factorial_inverse(int n) {
  return n <= 1 ? 1.0 : factorial_inverse(n - 1) / n;
}
constexpr double kF[18] = {factorial_inverse(0),  factorial_inverse(1),  factorial_inverse(2),
                           factorial_inverse(3),  factorial_inverse(4),  factorial_inverse(5),
                           factorial_inverse(6),  factorial_inverse(7),  factorial_inverse(8),
                           factorial_inverse(9),  factorial_inverse(10), factorial_inverse(11),
                           factorial_inverse(12), factorial_inverse(13), factorial_inverse(14),
                           factorial_inverse(15), factorial_inverse(16), factorial_inverse(17)};

struct Oscillator {
  double k, c, m, im, iw2, w2, hw, q;  // (the reciprocals first: no division on the chain)
  Oscillator(double k_, double c_, double m_)
      : k(k_),
        c(c_),
        m(m_),
        im(1.0 / m_),
        iw2(m_ / k_),
        w2(k_ * im),
        hw(0.5 * c_ * im),
        q(w2 - hw * hw) {}
  struct Span {
    double e, cs, sn;
  };
  Span over(double s) const {
    const double a = hw * s, b2 = q * s * s;
    if (a < 0.5 && std::abs(b2) < 0.5) {
      // the step's usual span (a fraction of the period): Taylor series in -a and b2 = q s^2,
      // one formula for any damping, truncation below 1e-16; no calls into libm
      const double x = -a, x2 = x * x, x4 = x2 * x2, x8 = x4 * x4;
      const double e = (((kF[0] + kF[1] * x) + (kF[2] + kF[3] * x) * x2) +
                        ((kF[4] + kF[5] * x) + (kF[6] + kF[7] * x) * x2) * x4) +
                       (((kF[8] + kF[9] * x) + (kF[10] + kF[11] * x) * x2) +
                        ((kF[12] + kF[13] * x) + (kF[14] + kF[15] * x) * x2) * x4) *
                           x8;
      const double y = -b2, y2 = y * y, y4 = y2 * y2, y8 = y4 * y4;
      const double cs = (((kF[0] + kF[2] * y) + (kF[4] + kF[6] * y) * y2) +
                         ((kF[8] + kF[10] * y) + (kF[12] + kF[14] * y) * y2) * y4) +
                        kF[16] * y8;
      const double sn = (((kF[1] + kF[3] * y) + (kF[5] + kF[7] * y) * y2) +
                         ((kF[9] + kF[11] * y) + (kF[13] + kF[15] * y) * y2) * y4) +
                        kF[17] * y8;
      return {e, cs, sn * s};
    }
    const double e = std::exp(-hw * s);
    if (q > 0.0) {
      const double wd = std::sqrt(q);
      return {e, std::cos(wd * s), std::sin(wd * s) / wd};
    }
    if (q < 0.0) {
      const double l = std::sqrt(-q);
      return {e, std::cosh(l * s), std::sinh(l * s) / l};
    }
    return {e, 1.0, s};
  }
  // The first s > 0 with a Cs(s) = b Sn(s), given a >= 0 (+inf: none).
  double root(double a, double b) const {
    if (q > 0.0) {
      const double wd = std::sqrt(q);
      return std::atan2(wd * a, b) / wd;
    }
    if (q < 0.0) {
      const double l = std::sqrt(-q);
      return b > l * a ? std::atanh(l * a / b) / l : HUGE_VAL;
    }
    return b > 0.0 ? a / b : HUGE_VAL;
  }
  // does the step span the free part's half period (two roots possible)?
  bool long_span(double s) const { return q > 0.0 && q * s * s >= kPi * kPi; }
};

struct Motion {
  double d, u;    // overlap and its rate at the end
  bool released;  // the force reached zero (or was not positive at the start)
  double peak;    // the largest law force on the way
};

// The law's motion from (d0, u0) over T with the other loads' acceleration g.
Motion propagate(const Oscillator& o, double d0, double u0, double T, double g,
                 const Oscillator::Span* span = nullptr) {
  const double de = g * o.iw2, x0 = d0 - de, mg = o.m * g;
  const double f0 = o.k * d0 + o.c * u0;  // the law's force
  const double ff = f0 - mg;              // its free part
  const double g0 = o.k * u0 - 2.0 * o.hw * ff;
  if (f0 < 0.0 || (f0 == 0.0 && g0 <= 0.0))
    return {d0 + u0 * T + 0.5 * g * T * T, u0 + g * T, true, 0.0};
  const Oscillator::Span sp = span ? *span : o.over(T);
  const double x = sp.e * (x0 * (sp.cs + o.hw * sp.sn) + u0 * sp.sn);
  const double u = sp.e * (u0 * (sp.cs - o.hw * sp.sn) - o.w2 * x0 * sp.sn);
  const double ft = o.k * (x + de) + o.c * u;
  double peak = f0;
  // the force along the way, s from the start
  const auto force_at = [&](double s) {
    const Oscillator::Span a = o.over(s);
    return a.e * (ff * (a.cs - o.hw * a.sn) + o.k * u0 * a.sn) + mg;
  };
  if (ft > 0.0 && !o.long_span(T)) {
    peak = std::max(peak, ft);
    // an interior maximum: the slope turns from up to down inside the span
    const double gt = sp.e * (g0 * (sp.cs - o.hw * sp.sn) - o.w2 * ff * sp.sn);
    // (only when it can matter: the tangents at the ends bound it; a resting contact's force is
    // flat and its slopes are round-off)
    if (g0 > 0.0 && gt < 0.0 && g0 * -gt * T > 1e-9 * peak * (g0 - gt)) {
      const double s = o.root(g0, o.hw * g0 + o.w2 * ff);
      if (s < T) peak = std::max(peak, force_at(s));
    }
    return {x + de, u, false, peak};
  }
  // released inside (0, T]: f(lo) > 0 >= f(hi); Newton's method kept inside the bracket
  double lo = 0.0, hi = T;
  double s = ff > 0.0 ? o.root(ff, o.hw * ff - o.k * u0) : 0.5 * T;
  if (!(s > lo && s < hi)) s = 0.5 * T;
  for (int it = 0; it < 60; ++it) {
    const Oscillator::Span a = o.over(s);
    const double f = a.e * (ff * (a.cs - o.hw * a.sn) + o.k * u0 * a.sn) + mg;
    const double fp = a.e * (g0 * (a.cs - o.hw * a.sn) - o.w2 * ff * a.sn);
    (f > 0.0 ? lo : hi) = s;
    double next = fp != 0.0 ? s - f / fp : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const bool done = std::abs(next - s) <= 1e-13 * T || hi - lo <= 1e-13 * T;
    s = next;
    if (done) break;
  }
  const Oscillator::Span a = o.over(s);
  const double xz = a.e * (x0 * (a.cs + o.hw * a.sn) + u0 * a.sn);
  const double uz = a.e * (u0 * (a.cs - o.hw * a.sn) - o.w2 * x0 * a.sn);
  if (g0 > 0.0) {
    const double sp_peak = o.root(g0, o.hw * g0 + o.w2 * ff);
    if (sp_peak < s) peak = std::max(peak, force_at(sp_peak));
  }
  const double r = T - s;
  return {xz + de + uz * r + 0.5 * g * r * r, uz + g * r, true, peak};
}

}  // namespace

double LinearSpringDashpot::exact_normal_force(const Params& p, const Coefficients& c,
                                               double overlap, double rate, double dt, History& h,
                                               double& peak) {
  const double kn = p.normal_stiffness, m = c.m_eff;
  if (!(dt > 0.0) || !(m > 0.0)) {  // nothing to integrate over: the formula itself
    peak = std::max(0.0, kn * overlap + c.normal * rate);
    return peak;
  }
  const Oscillator o(kn, c.normal, m);
  const double idt = 1.0 / dt;
  const double d = overlap, u = rate;
  const std::uint32_t phase = h.normal_phase;
  const double aux = h.normal_aux;
  h.normal_aux = 0.0f;

  // the step's force from the motion's end: engaged on, or released (see the notes above)
  const auto finish = [&](const Motion& b, double g, bool after_touch) {
    peak = b.peak;
    const double f = m * (d + u * dt + g * dt * dt - b.d) * (idt * idt);
    if (!b.released) {
      h.normal_phase = kEngaged;
      return after_touch ? f : std::max(0.0, f);
    }
    if (b.d > 0.0) {
      h.normal_phase = kReleasing;
      h.normal_aux = static_cast<float>(u + 1.5 * g * dt - f * dt * o.im - b.u);
      return after_touch ? f : std::max(0.0, f);
    }
    h.normal_phase = kReleased;
    const double fv = m * (u + 1.5 * g * dt - b.u) * idt;
    return after_touch ? fv : std::max(0.0, fv);
  };

  if (phase == kFresh && u > 0.0 && d <= u * dt * (1.0 + 1e-9)) {  // touched inside the last step
    const Motion a = propagate(o, 0.0, u, std::min(dt, d / u), 0.0);
    const Motion b = propagate(o, a.d, a.u, dt, 0.0);
    const double f = finish(b, 0.0, true);
    if (h.normal_phase == kEngaged) {
      h.normal_phase = kTouched;
      h.normal_aux = static_cast<float>(a.d - d);
    }
    peak = std::max(a.peak, b.peak);
    return f;
  }
  if (phase == kReleasing) {
    h.normal_phase = kReleased;
    peak = 0.0;
    return m * aux * idt;
  }
  if (phase == kReleased) {
    if (kn * d + c.normal * u <= 0.0) {
      h.normal_phase = kReleased;
      peak = 0.0;
      return 0.0;
    }
    const double f = finish(propagate(o, d, u, dt, 0.0), 0.0, false);
    return f;
  }
  // engaged (or fresh but overlapping before the last step: a scene that starts overlapped)
  const double g = phase == kEngaged ? (u - aux) * idt : 0.0;
  const double prev = d - u * dt + (phase == kTouched ? aux : 0.0);
  const Oscillator::Span sp = o.over(dt);
  const double de = g * o.iw2;
  const double un = ((d - de) * (sp.cs - o.hw * sp.sn) - sp.e * (prev - de)) * (1.0 / sp.sn);
  const Motion b = propagate(o, d, un, dt, g, &sp);
  const double f = finish(b, g, phase == kTouched);
  if (h.normal_phase == kEngaged) h.normal_aux = static_cast<float>(u - f * dt * o.im);
  return f;
}

}  // namespace sabodem
