// The Hertz-Mindlin contact law, the second law type of contact_law.h: Hertz's normal force,
// Mindlin's no-slip tangential stiffness, a dashpot set from a coefficient of restitution (the
// form of Tsuji, Tanaka & Ishida 1992 with the constant of Antypov & Elliott 2011 that makes the
// restitution the one given, as LIGGGHTS's hertz model and EDEM's Hertz-Mindlin no-slip use it),
// Coulomb friction and the linear law's EPSD rolling resistance.
//
// With E* (1/E* = (1-nu_a^2)/E_a + (1-nu_b^2)/E_b), G* (1/G* = 2(2-nu_a)(1+nu_a)/E_a + ...),
// R = R_eff, m = m_eff, overlap d and its rate d':
// Normal:      S_n = 2 E* sqrt(R d),  F_n = max(0, (4/3) E* sqrt(R) d^(3/2) + c_n d'),
//              c_n = 2 sqrt(5/6) beta sqrt(S_n m), beta the one whose impact rebounds with the
//              asked e (hertz_damping_beta; Tsuji's -ln e / sqrt(ln^2 e + pi^2) is not exact here)
//              The dashpot grows with the contact as d^(1/4): the force starts at zero at the touch
//              (it jumps in the linear law), so where in a step the touch falls matters much less.
// Tangential:  S_t = 8 G* sqrt(R d); xi <- xi turned into the tangent plane + v_t dt;
//              F_s = -S_t xi - c_t v_t, c_t = 2 sqrt(5/6) beta sqrt(S_t m), |F_s| <= mu F_n; on
//              slip xi is set to reproduce the capped force (as in the linear law).
// Rolling:     k_r = rolling_stiffness_factor S_t R^2, |M_r| <= mu_r R F_n (linear law's EPSD).
#pragma once

#include <cmath>
#include <string>

#include "sabodem/engine/contact/contact_law.h"
#include "sabodem/engine/core/result.h"

namespace sabodem {

// Parameters of the Hertz-Mindlin law between two materials (the pair's effective moduli).
struct HertzMindlinParams {
  double effective_modulus = 0.0;        // E* [Pa]
  double effective_shear_modulus = 0.0;  // G* [Pa]
  // The coefficient of restitution of a normal impact, e in (0, 1], and the dashpot constant beta
  // that gives it: set both with set_restitution (validate() refuses a beta that does not).
  double restitution = 1.0;
  double damping_beta = 0.0;
  void set_restitution(double e);
  double friction = 0.466;        // mu
  double rolling_friction = 0.0;  // mu_r (0: off)
  double rolling_stiffness_factor = 1.0;
  double rolling_damping_ratio = 0.0;
  // The closing speed the automatic step is set for: a Hertz contact stiffens with the speed of
  // the impact (S_n at the largest overlap grows as v^(2/5)), so its stability limit depends on
  // the fastest impact a scene sees. Impacts 5 times faster lower the limit by 1.38.
  double reference_speed = 5.0;  // [m/s]

  // Returns the first bad field, with `prefix` prepended to its path.
  Status validate(const std::string& prefix) const;
};

// E* and G* of two materials (E [Pa], Poisson's ratio); E_b = infinity: a rigid body b.
double hertz_effective_modulus(double e_a, double nu_a, double e_b, double nu_b);
double mindlin_effective_shear_modulus(double e_a, double nu_a, double e_b, double nu_b);
// The restitution of the law's normal impact for a dashpot constant beta: its dimensionless
// equation x'' = -x^(3/2) - sqrt(5) beta x^(1/4) x', x(0) = 0, x'(0) = 1, released at zero force,
// integrated by RK4 (1e-3 of its time; within 1e-5 of a 100 times finer step). It depends on
// beta alone: the law's restitution does not depend on the impact speed or the materials.
double hertz_law_restitution(double beta);
// The beta whose impact rebounds with `restitution` (bisection on hertz_law_restitution, ~2 ms,
// kept per e for the process: a case is validated, then built, then each ensemble member is
// built; 0 for e = 1). Tsuji's closed form beta = -ln e / sqrt(ln^2 e + pi^2) is exact for the
// linear law without the zero-force release, not for this one (it gives e = 0.25 where 0.1 is
// asked).
double hertz_damping_beta(double restitution);

// What a case gives for a Hertz-Mindlin pair: the two bodies' moduli (the first body is the
// boulder; the other is the other boulder, the flume or the dam), the restitution, friction and
// rolling resistance (as the linear law's), and the speed the time step is set for.
struct HertzMindlinInputs {
  double youngs_modulus_pa = 5.0e10;  // granite-like gravel
  double poisson_ratio = 0.25;
  double other_youngs_modulus_pa = 0.0;  // 0: the boulder's
  double other_poisson_ratio = -2.0;     // -2: the boulder's
  double restitution = 0.5;
  double reference_speed_m_per_s = 5.0;
  double friction = 0.466;
  double cohesion_n = 0.0;  // the law has none: only 0 is accepted (a case's `all` may set it)
  double rolling_friction = 0.0;
  double rolling_stiffness_factor = 1.0;
  double rolling_damping_ratio = 0.0;
};

class HertzMindlin {
 public:
  static constexpr const char* kName = "HERTZ_MINDLIN";
  static constexpr const char* kDoc =
      "Hertz's normal force and Mindlin's no-slip tangential stiffness from the two bodies' "
      "moduli, a dashpot that gives `restitution`, Coulomb friction, optional rolling resistance";
  using Inputs = HertzMindlinInputs;
  using Params = HertzMindlinParams;
  static std::span<const LawField<Inputs>> fields();
  // the pair's moduli give finite E* and G*, the restitution a dashpot, the onset is STEP
  static std::vector<Error> check(const Inputs& in, const LawContext& ctx,
                                  const std::string& prefix);
  // E* and G* of the two bodies, the dashpot that gives the restitution (hertz_damping_beta)
  static Params params(const Inputs& in, const LawContext& ctx);

  struct History {
    Vec3 shear = Vec3::Zero();  // tangential displacement xi [m]
    Vec3 roll = Vec3::Zero();   // rolling angle [rad]
    History flipped() const { return History{-shear, -roll}; }
  };

  struct Coefficients {
    double sqrt_r = 0.0;   // sqrt(R_eff)
    double r_eff = 0.0;    // [m]
    double damping = 0.0;  // 2 sqrt(5/6) beta sqrt(m_eff): c = this * sqrt(S)
    // sqrt(S_t / S_n) = sqrt(4 G* / E*), the same at every overlap: c_t = c_n times this, one
    // square root per contact and step fewer
    double tangential_root = 0.0;
    double rolling_i = 0.0;  // I_eff (rolling dashpot)
  };

  static Coefficients coefficients(const Params& p, const PairInertia& m) {
    Coefficients c;
    c.r_eff = m.r_eff;
    c.sqrt_r = std::sqrt(m.r_eff);
    c.damping = 2.0 * std::sqrt(5.0 / 6.0) * p.damping_beta * std::sqrt(m.m_eff);
    c.tangential_root = p.effective_modulus > 0.0
                            ? std::sqrt(4.0 * p.effective_shear_modulus / p.effective_modulus)
                            : 0.0;
    c.rolling_i = m.i_eff;
    return c;
  }

  [[gnu::always_inline]] static ContactResponse respond(const Params& p, const Coefficients& c,
                                                        const ContactKinematics& k, double dt,
                                                        History& h) {
    ContactResponse out;
    const Vec3& n = k.normal;
    const double vn = n.dot(k.velocity);  // < 0 while approaching
    const double d = std::max(0.0, k.overlap);
    const double a = c.sqrt_r * std::sqrt(d);  // contact radius sqrt(R d)
    const double sn = 2.0 * p.effective_modulus * a;
    const double cn = c.damping * std::sqrt(sn);
    const double fn = std::max(0.0, (2.0 / 3.0) * sn * d - cn * vn);
    out.normal_force = fn;
    out.peak_normal_force = fn;

    const double st = 8.0 * p.effective_shear_modulus * a;
    const Vec3 vt = k.velocity - vn * n;
    h.shear = rotate_into_tangent_plane(h.shear, n) + vt * dt;
    const double ct = cn * c.tangential_root;
    Vec3 ft = -st * h.shear - ct * vt;
    const double cap = p.friction * fn;
    const double ft2 = ft.squaredNorm();
    if (ft2 > cap * cap) {
      ft *= ft2 > 0.0 ? cap / std::sqrt(ft2) : 0.0;
      out.sliding = true;
      h.shear = st > 0.0 ? Vec3(-(ft + ct * vt) / st) : Vec3::Zero();
    }
    out.force = fn * n + ft;

    if (p.rolling_friction > 0.0) {
      const Vec3 w = k.angular_velocity - n * n.dot(k.angular_velocity);
      h.roll = rotate_into_tangent_plane(h.roll, n) + w * dt;
      const double kr = p.rolling_stiffness_factor * st * c.r_eff * c.r_eff;
      const double cr = 2.0 * p.rolling_damping_ratio * std::sqrt(c.rolling_i * kr);
      Vec3 m = -kr * h.roll - cr * w;
      const double mcap = p.rolling_friction * c.r_eff * fn;
      const double m2 = m.squaredNorm();
      if (m2 > mcap * mcap) {
        m *= m2 > 0.0 ? mcap / std::sqrt(m2) : 0.0;
        h.roll = kr > 0.0 ? Vec3(-(m + cr * w) / kr) : Vec3::Zero();
      }
      out.rolling_torque = m;
    }
    return out;
  }

  // Hertz's normal energy (8/15) E* sqrt(R) d^(5/2) and the tangential spring's S_t xi^2 / 2.
  static double elastic_energy(const Params& p, const Coefficients& c, double overlap,
                               const History& h) {
    const double d = std::max(0.0, overlap);
    const double a = c.sqrt_r * std::sqrt(d);
    return (8.0 / 15.0) * p.effective_modulus * a * d * d +
           4.0 * p.effective_shear_modulus * a * h.shear.squaredNorm();
  }

  // The normal and tangential modes linearised at the largest overlap of a head-on impact at
  // Params::reference_speed (Hertz: d_max = (15 m v^2 / (16 E* sqrt(R)))^(2/5)), with the
  // dashpot's damping ratio sqrt(5/6) beta.
  static CriticalStep critical_step(const Params& p, const PairInertia& m);
};

}  // namespace sabodem
