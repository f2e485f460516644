// The contact law as a stateless kernel: geometry and relative motion in, force out. The only
// state is the tangential (and rolling) spring history, which the caller owns (the contact cache)
// and passes by reference, so the same kernel serves sphere-sphere, sphere-plane and
// sphere-cylinder pairs.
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
#pragma once

#include <cmath>

#include "engine/contact/contact_params.h"
#include "engine/core/math.h"

namespace sabodem {

struct ContactKinematics {
  Vec3 normal;            // unit, from body b towards body a
  double overlap;         // > 0 when touching [m]
  Vec3 velocity;          // velocity of a relative to b at the contact point
  Vec3 angular_velocity;  // omega_a - omega_b (rolling resistance only)
  double r_eff;           // rolling radius R_a R_b / (R_a + R_b), or R_a against a wall
};

// Dashpot coefficients of one pair. They depend only on the pair's masses and law, so they are
// computed once per neighbour rebuild (contact_dashpots) rather than with a square root per step.
struct Dashpots {
  double normal = 0.0;      // c_n [N s/m]
  double tangential = 0.0;  // c_s [N s/m]
  double rolling = 0.0;     // c_r [N m s/rad]
};

// m_eff = 1/(1/m_a + 1/m_b); i_eff likewise for the rolling dashpot; r_eff as above.
inline Dashpots contact_dashpots(const ContactParams& p, double m_eff, double i_eff, double r_eff) {
  Dashpots d;
  d.normal = 2.0 * p.normal_damping_ratio * std::sqrt(m_eff * p.normal_stiffness) +
             p.normal_damping_rate * m_eff;
  d.tangential = 2.0 * p.tangential_damping_ratio * std::sqrt(m_eff * p.tangential_stiffness);
  const double kr = p.rolling_stiffness_factor * p.tangential_stiffness * r_eff * r_eff;
  d.rolling = 2.0 * p.rolling_damping_ratio * std::sqrt(i_eff * kr);
  return d;
}

struct ContactResponse {
  Vec3 force = Vec3::Zero();           // on body a (b gets the opposite) at the contact point
  Vec3 rolling_torque = Vec3::Zero();  // on body a (b gets the opposite)
  double normal_force = 0.0;           // >= 0
  bool sliding = false;
};

inline Vec3 rotate_into_tangent_plane(const Vec3& history, const Vec3& n) {
  const double len2 = history.squaredNorm();
  if (len2 == 0.0) return history;
  Vec3 t = history - n * n.dot(history);
  const double t2 = t.squaredNorm();
  // keep the spring's stretch when the tangent plane turns: the elastic energy is not changed by
  // a rigid rotation of the pair
  if (t2 > 0.0) t *= std::sqrt(len2 / t2);
  return t;
}

[[gnu::always_inline]] inline ContactResponse linear_spring_dashpot(const ContactParams& p,
                                                                    const ContactKinematics& k,
                                                                    const Dashpots& c, double dt,
                                                                    Vec3& shear, Vec3& roll) {
  ContactResponse out;
  const Vec3& n = k.normal;
  const double vn = n.dot(k.velocity);  // < 0 while approaching
  const double cn = c.normal;
  const double fn = std::max(0.0, p.normal_stiffness * k.overlap - cn * vn);
  out.normal_force = fn;

  const Vec3 vt = k.velocity - vn * n;
  shear = rotate_into_tangent_plane(shear, n) + vt * dt;
  const double ct = c.tangential;
  Vec3 ft = -p.tangential_stiffness * shear - ct * vt;
  const double cap = p.cohesion + p.friction * fn;
  const double ft2 = ft.squaredNorm();
  if (ft2 > cap * cap) {
    const double ft_len = std::sqrt(ft2);
    ft *= cap / ft_len;
    out.sliding = true;
    shear = p.tangential_stiffness > 0.0 ? Vec3(-(ft + ct * vt) / p.tangential_stiffness)
                                         : Vec3::Zero();
  }
  out.force = fn * n + ft;

  if (p.rolling_friction > 0.0) {
    const Vec3 w = k.angular_velocity - n * n.dot(k.angular_velocity);
    roll = rotate_into_tangent_plane(roll, n) + w * dt;
    const double kr = p.rolling_stiffness_factor * p.tangential_stiffness * k.r_eff * k.r_eff;
    const double cr = c.rolling;
    Vec3 m = -kr * roll - cr * w;
    const double mcap = p.rolling_friction * k.r_eff * fn;
    const double m2 = m.squaredNorm();
    if (m2 > mcap * mcap) {
      m *= mcap / std::sqrt(m2);
      roll = kr > 0.0 ? Vec3(-(m + cr * w) / kr) : Vec3::Zero();
    }
    out.rolling_torque = m;
  }
  return out;
}

}  // namespace sabodem
