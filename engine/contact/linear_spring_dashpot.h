// The linear spring-dashpot contact law (the reference paper's Table 1), as a law type of
// contact_law.h: geometry and relative motion in, force out; the only state is the tangential
// (and rolling) spring history, which the contact cache owns and passes in.
//
// Normal:      F_n = max(0, K_n delta + c_n d(delta)/dt),  c_n = 2 h sqrt(m_eff K_n) + gamma_n
// m_eff
//              The max() is "no attraction at separation": the contact ends when the force reaches
//              zero, not when the overlap does (Schwager & Poeschel 2007). With h = 0.8 this gives
//              a restitution of 0.18, where the unclipped closed form exp(-pi h / sqrt(1-h^2))
//              would give 0.015 (docs/contact-law.md).
// Tangential:  xi <- xi rotated into the current tangent plane (length kept) + v_t dt
//              F_s = -K_s xi - c_s v_t, capped at C + tan(phi) F_n; on slip xi is reset to the
//              value that reproduces the capped force, so a later stick starts from the slip force.
// Rolling:     EPSD model (Ai et al. 2011, type C), same history treatment with the rolling angle.
//
// The normal force's time discretisation is ContactParams::onset. kStep evaluates the formula
// above at the step's overlap and half-step velocity. kExact (exact_normal_force) applies the
// force that moves the pair over the step as the law's damped oscillator does, from the touch
// (inside the step) to the release (force back to zero, inside the step), so restitution, contact
// time and peak force do not depend on where in a step the touch falls.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "sabodem/engine/contact/contact_law.h"
#include "sabodem/engine/contact/contact_onset.h"
#include "sabodem/engine/core/result.h"

namespace sabodem {

// The law's parameters between two materials. Values are per material pair (not mixed from
// per-material values), because the reference paper and the peer codes state them per pair;
// ContactLawTable holds them.
struct ContactParams {
  double normal_stiffness = 1.0e6;      // K_n [N/m] (paper Table 1)
  double tangential_stiffness = 3.5e5;  // K_s [N/m] (paper Table 1)
  // Normal dashpot c_n = 2 h sqrt(m_eff K_n) + gamma_n m_eff. The paper's form is the damping
  // ratio h; gamma_n is the mass-proportional form LAMMPS/LIGGGHTS/YADE use (peer benchmark).
  double normal_damping_ratio = 0.8;      // h (paper Table 1)
  double normal_damping_rate = 0.0;       // gamma_n [1/s]
  double tangential_damping_ratio = 0.0;  // c_s = 2 h_s sqrt(m_eff K_s)
  double friction = 0.466;                // tan(phi) (paper Table 1: phi = 25 deg)
  double cohesion = 0.0;                  // C [N]: |F_s| <= C + tan(phi) F_n (paper Table 1)
  // Rolling resistance, elastic-plastic spring-dashpot model ("type C" of Ai, Chen, Rotter & Ooi,
  // Powder Technology 206 (2011) 269-282): k_r = rolling_stiffness_factor * K_s * R_eff^2,
  // |M_r| <= mu_r R_eff F_n. mu_r = 0 switches it off (and skips its cost).
  double rolling_friction = 0.0;          // mu_r [-]
  double rolling_stiffness_factor = 1.0;  // [-]
  double rolling_damping_ratio = 0.0;     // eta_r [-], c_r = 2 eta_r sqrt(I_eff k_r)
  // The normal force's time discretisation (a numerical choice, not a material property; a case
  // sets it for every pair with numerics.contact_onset).
  ContactOnset onset = ContactOnset::kStep;

  // Returns the first bad field ("normal_stiffness: must be > 0, got -1"), with `prefix`
  // prepended to the field path.
  Status validate(const std::string& prefix) const;
};

// The reference paper's Table 1 law: K_n 1e6 N/m, K_s 3.5e5 N/m, h 0.8 (normal and tangential
// dashpots alike, as in the DEM family the paper belongs to), tan(phi) 0.466, C = 0.
ContactParams paper_contact_law();

class LinearSpringDashpot {
 public:
  static constexpr const char* kName = "LINEAR_SPRING_DASHPOT";
  static constexpr const char* kDoc =
      "the paper's (Table 1): linear springs K_n and K_s, dashpots, Coulomb friction with "
      "cohesion, optional rolling resistance";
  // A case gives the parameters the kernels read; the onset comes from the numerics.
  using Inputs = ContactParams;
  using Params = ContactParams;
  static std::span<const LawField<Inputs>> fields();
  static std::vector<Error> check(const Inputs&, const LawContext&, const std::string&) {
    return {};  // every input stands alone
  }
  static Params params(const Inputs& in, const LawContext& ctx) {
    Params p = in;
    p.onset = ctx.onset;
    return p;
  }

  struct History {
    Vec3 shear = Vec3::Zero();  // tangential spring stretch xi [m]
    Vec3 roll = Vec3::Zero();   // rolling spring angle [rad]
    // ContactOnset::kExact only: where the normal oscillator is (NormalPhase) and one number that
    // phase needs (exact_normal_force). Both are the same seen from either body.
    // (56 bytes, no padding: histories are checkpointed as bytes.)
    float normal_aux = 0.0f;
    std::uint32_t normal_phase = 0;
    History flipped() const { return History{-shear, -roll, normal_aux, normal_phase}; }
  };

  // The phases of ContactOnset::kExact's normal force.
  enum NormalPhase : std::uint32_t {
    kFresh = 0,      // value-initialised: the pair did not touch at the last step
    kTouched = 1,    // touched inside the last step; aux: the law's overlap then minus the body's
    kEngaged = 2,    // aux: the overlap rate the contact alone left at the last step
    kReleasing = 3,  // released inside the last step; aux: the rate still to remove
    kReleased = 4,   // the force has returned to zero (the overlap need not have)
  };

  // Set at each neighbour rebuild from the pair's masses (square roots once, not every step).
  struct Coefficients {
    double normal = 0.0;      // c_n [N s/m]
    double tangential = 0.0;  // c_s [N s/m]
    double rolling = 0.0;     // c_r [N m s/rad]
    double r_eff = 0.0;       // rolling radius [m]
    double m_eff = 0.0;       // the normal mode's mass [kg] (ContactOnset::kExact)
  };

  static Coefficients coefficients(const Params& p, const PairInertia& m) {
    Coefficients c;
    c.normal = 2.0 * p.normal_damping_ratio * std::sqrt(m.m_eff * p.normal_stiffness) +
               p.normal_damping_rate * m.m_eff;
    c.tangential = 2.0 * p.tangential_damping_ratio * std::sqrt(m.m_eff * p.tangential_stiffness);
    c.r_eff = m.r_eff;
    c.m_eff = m.m_eff;
    const double kr = rolling_stiffness(p, m.r_eff);
    c.rolling = 2.0 * p.rolling_damping_ratio * std::sqrt(m.i_eff * kr);
    return c;
  }

  static double rolling_stiffness(const Params& p, double r_eff) {
    return p.rolling_stiffness_factor * p.tangential_stiffness * r_eff * r_eff;
  }

  [[gnu::always_inline]] static ContactResponse respond(const Params& p, const Coefficients& c,
                                                        const ContactKinematics& k, double dt,
                                                        History& h) {
    ContactResponse out;
    const Vec3& n = k.normal;
    const double vn = n.dot(k.velocity);  // < 0 while approaching
    double fn;
    if (p.onset == ContactOnset::kExact) {
      fn = exact_normal_force(p, c, k.overlap, -vn, dt, h, out.peak_normal_force);
    } else {
      fn = std::max(0.0, p.normal_stiffness * k.overlap - c.normal * vn);
      out.peak_normal_force = fn;
    }
    // kExact may return a negative impulse in the step after the touch of a contact of a few
    // steps (linear_spring_dashpot.cc): it is applied, but friction and rolling see no pull
    const double fc = std::max(0.0, fn);
    out.normal_force = fc;

    const Vec3 vt = k.velocity - vn * n;
    h.shear = rotate_into_tangent_plane(h.shear, n) + vt * dt;
    const double ct = c.tangential;
    Vec3 ft = -p.tangential_stiffness * h.shear - ct * vt;
    const double cap = p.cohesion + p.friction * fc;
    const double ft2 = ft.squaredNorm();
    if (ft2 > cap * cap) {
      ft *= cap / std::sqrt(ft2);
      out.sliding = true;
      h.shear = p.tangential_stiffness > 0.0 ? Vec3(-(ft + ct * vt) / p.tangential_stiffness)
                                             : Vec3::Zero();
    }
    out.force = fn * n + ft;

    if (p.rolling_friction > 0.0) {
      const Vec3 w = k.angular_velocity - n * n.dot(k.angular_velocity);
      h.roll = rotate_into_tangent_plane(h.roll, n) + w * dt;
      const double kr = rolling_stiffness(p, c.r_eff);
      const double cr = c.rolling;
      Vec3 m = -kr * h.roll - cr * w;
      const double mcap = p.rolling_friction * c.r_eff * fc;
      const double m2 = m.squaredNorm();
      if (m2 > mcap * mcap) {
        m *= mcap / std::sqrt(m2);
        h.roll = kr > 0.0 ? Vec3(-(m + cr * w) / kr) : Vec3::Zero();
      }
      out.rolling_torque = m;
    }
    return out;
  }

  // ContactOnset::kExact's normal force for the step dt from the overlap and its rate
  // (d(delta)/dt, the half-step value) now; updates the history's normal phase and sets `peak`
  // (ContactResponse::peak_normal_force). The equations are in linear_spring_dashpot.cc.
  static double exact_normal_force(const Params& p, const Coefficients& c, double overlap,
                                   double rate, double dt, History& h, double& peak);

  // The normal spring's energy: what a scene that starts with overlaps puts into the budget.
  static double elastic_energy(const Params& p, const Coefficients&, double overlap,
                               const History&) {
    return 0.5 * p.normal_stiffness * overlap * overlap;
  }

  // The stiffest of the normal mode (w^2 = K_n sum 1/m, its own damping ratio, the
  // mass-proportional part gamma m_eff adding gamma/(2 w)) and the tangential mode, which turns
  // the bodies too (w^2 = K_s sum(1/m + l^2/I)).
  static CriticalStep critical_step(const Params& p, const PairInertia& m);
};

}  // namespace sabodem
