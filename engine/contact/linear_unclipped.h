// The linear spring-dashpot without the dashpot's clipping: F_n = K_n delta + c_n d(delta)/dt for
// as long as the bodies overlap, so the dashpot may pull at the end of a contact. It is the
// textbook damped oscillator, with closed forms for everything an impact does (restitution
// e = exp(-pi h / sqrt(1 - h^2)), contact time pi / (w0 sqrt(1 - h^2))), which is why it is here:
// the engine's third law, used by tests only (no case file names it: ContactLaw.law has no value
// for it), it shows that a law is its file pair and one line of contact_laws.h, and it checks the
// generic pair loops against those closed forms (tests/verification/unclipped_law_test.cc).
// Tangential: the linear law's spring and dashpot with a Coulomb cap on the pushing part of F_n.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "sabodem/engine/contact/contact_law.h"

namespace sabodem {

struct LinearUnclippedParams {
  double normal_stiffness = 1.0e6;      // K_n [N/m]
  double tangential_stiffness = 3.5e5;  // K_s [N/m]
  double damping_ratio = 0.2;           // h: c_n = 2 h sqrt(m_eff K_n)
  double tangential_damping_ratio = 0.0;
  double friction = 0.466;
};

class LinearUnclipped {
 public:
  static constexpr const char* kName = "LINEAR_UNCLIPPED";
  static constexpr const char* kDoc =
      "linear spring-dashpot without the clipping: the dashpot may pull at the end (for tests)";
  using Inputs = LinearUnclippedParams;
  using Params = LinearUnclippedParams;
  static std::span<const LawField<Inputs>> fields();
  static std::vector<Error> check(const Inputs& in, const LawContext& ctx,
                                  const std::string& prefix);
  static Params params(const Inputs& in, const LawContext&) { return in; }

  struct History {
    Vec3 shear = Vec3::Zero();  // tangential spring stretch [m]
    History flipped() const { return History{-shear}; }
  };
  struct Coefficients {
    double normal = 0.0;      // c_n [N s/m]
    double tangential = 0.0;  // c_s [N s/m]
  };

  static Coefficients coefficients(const Params& p, const PairInertia& m) {
    return {2.0 * p.damping_ratio * std::sqrt(m.m_eff * p.normal_stiffness),
            2.0 * p.tangential_damping_ratio * std::sqrt(m.m_eff * p.tangential_stiffness)};
  }

  [[gnu::always_inline]] static ContactResponse respond(const Params& p, const Coefficients& c,
                                                        const ContactKinematics& k, double dt,
                                                        History& h) {
    ContactResponse out;
    const Vec3& n = k.normal;
    const double vn = n.dot(k.velocity);
    const double fn = p.normal_stiffness * k.overlap - c.normal * vn;  // may pull: not clipped
    out.normal_force = std::max(0.0, fn);
    out.peak_normal_force = out.normal_force;
    const Vec3 vt = k.velocity - vn * n;
    h.shear = rotate_into_tangent_plane(h.shear, n) + vt * dt;
    Vec3 ft = -p.tangential_stiffness * h.shear - c.tangential * vt;
    const double cap = p.friction * out.normal_force;
    const double ft2 = ft.squaredNorm();
    if (ft2 > cap * cap) {
      ft *= ft2 > 0.0 ? cap / std::sqrt(ft2) : 0.0;
      out.sliding = true;
      h.shear = p.tangential_stiffness > 0.0
                    ? Vec3(-(ft + c.tangential * vt) / p.tangential_stiffness)
                    : Vec3::Zero();
    }
    out.force = fn * n + ft;
    return out;
  }

  static double elastic_energy(const Params& p, const Coefficients&, double overlap,
                               const History& h) {
    return 0.5 * p.normal_stiffness * overlap * overlap +
           0.5 * p.tangential_stiffness * h.shear.squaredNorm();
  }

  // The normal mode (w^2 = K_n sum 1/m, ratio h) and the tangential one, which turns the bodies
  // (w^2 = K_s sum(1/m + l^2/I), its dashpot sized on the pair's mass as the linear law's).
  static CriticalStep critical_step(const Params& p, const PairInertia& m);
};

}  // namespace sabodem
