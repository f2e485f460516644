#include "engine/timestep/time_step.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace sabodem {

double central_difference_critical_step(double w, double h) {
  if (!(w > 0.0)) return std::numeric_limits<double>::infinity();
  return 2.0 / w * (std::sqrt(1.0 + h * h) - h);
}

namespace {
// The lightest mobile bodies of one material, and whether static elements (planes, fixed bodies)
// of that material exist, so that body-body and body-wall pairs get their own estimate.
struct Lightest {
  double inv_mass = 0.0;   // largest 1/m of the material's mobile bodies
  double rot = 0.0;        // largest 1/m + l^2/I (tangential mode)
  std::size_t mobile = 0;  // number of mobile bodies
  bool boulder = false;    // a boulder has this material (so it takes part in contacts)
  bool has_static = false;
};
}  // namespace

Result<TimeStepReport> choose_time_step(const BodyStore& b, const std::vector<Plane>& planes,
                                        const ConnectSprings& springs, const ContactLawTable& laws,
                                        const TimeStepSettings& s) {
  const double inf = std::numeric_limits<double>::infinity();
  TimeStepReport rep;
  const int nm = laws.material_count();
  std::vector<Lightest> light(static_cast<std::size_t>(nm));
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (b.kind[i] == BodyKind::kAnchor) continue;
    const int m = b.material[i];
    if (m >= nm)
      return Error::invalid("material",
                            "body material id " + std::to_string(m) + " has no contact law");
    Lightest& l = light[m];
    if (b.kind[i] == BodyKind::kBoulder) l.boulder = true;
    if (b.inv_mass[i] == 0.0) {
      l.has_static = true;
      continue;
    }
    ++l.mobile;
    // a tangential force at the surface also turns the body: about a cylinder's axis with the
    // lever r, about its transverse axes with a lever up to sqrt(h^2 + r^2)
    const double r = b.radius[i], h = b.half_length[i];
    const Vec3& ii = b.inv_inertia_body[i];
    const double turn = std::max(r * r * ii.x(), (h * h + r * r) * std::max(ii.y(), ii.z()));
    l.inv_mass = std::max(l.inv_mass, b.inv_mass[i]);
    l.rot = std::max(l.rot, b.inv_mass[i] + turn);
  }
  for (const Plane& p : planes) {
    if (p.material >= nm) return Error::invalid("material", "plane material has no contact law");
    light[p.material].has_static = true;
  }

  rep.contact_critical_s = inf;
  auto consider = [&](const ContactParams& p, double inv_m, double rot) {
    const double wn = std::sqrt(p.normal_stiffness * inv_m);
    // damping ratio of the lightest pair; the mass-proportional part gamma m_eff adds gamma/(2 w)
    const double hn = p.normal_damping_ratio + p.normal_damping_rate / (2.0 * wn);
    const double dtn = central_difference_critical_step(wn, hn);
    if (dtn < rep.contact_critical_s) {
      rep.contact_critical_s = dtn;
      rep.limited_by = "contacts (normal)";
    }
    if (p.tangential_stiffness > 0.0) {
      const double wt = std::sqrt(p.tangential_stiffness * rot);
      const double dtt = central_difference_critical_step(wt, p.tangential_damping_ratio);
      if (dtt < rep.contact_critical_s) {
        rep.contact_critical_s = dtt;
        rep.limited_by = "contacts (tangential)";
      }
    }
  };
  for (int ma = 0; ma < nm; ++ma) {
    if (!light[ma].boulder || light[ma].mobile == 0) continue;
    for (int mb = 0; mb < nm; ++mb) {
      const ContactParams& p = laws.get(ma, mb);
      const std::size_t others = light[mb].mobile - (ma == mb ? 1 : 0);
      if (light[mb].mobile > 0 && others > 0)  // two mobile bodies
        consider(p, light[ma].inv_mass + light[mb].inv_mass, light[ma].rot + light[mb].rot);
      if (light[mb].has_static)  // against a wall or fixed element
        consider(p, light[ma].inv_mass, light[ma].rot);
    }
  }

  rep.spring_critical_s = inf;
  rep.spring_bound_s = inf;
  if (!springs.empty()) {
    const ConnectSprings::Mode top = springs.highest_mode(b);
    const double zeta = std::max(top.damping_ratio, springs.max_damping_ratio());
    rep.spring_critical_s = central_difference_critical_step(top.frequency, zeta);
    rep.spring_bound_s = central_difference_critical_step(springs.max_frequency(b), zeta);
  }

  rep.critical_s = std::min(rep.contact_critical_s, rep.spring_critical_s);
  if (rep.spring_critical_s < rep.contact_critical_s) rep.limited_by = "connect springs";

  const double auto_dt = std::min(s.contact_fraction * rep.contact_critical_s,
                                  s.spring_fraction * rep.spring_critical_s);
  if (s.fixed_s > 0.0) {
    rep.fixed = true;
    rep.dt_s = s.fixed_s;
    if (s.fixed_s > rep.critical_s && !s.allow_above_critical) {
      std::ostringstream os;
      os.precision(3);
      os << "must be <= the stability limit " << rep.critical_s << " s (" << rep.limited_by
         << "), got " << s.fixed_s << " s; leave it 0 to choose " << auto_dt << " s";
      return Error::invalid("numerics.time_step_s", os.str());
    }
  } else {
    if (!std::isfinite(auto_dt))
      return Error::invalid("numerics.time_step_s",
                            "cannot be chosen automatically: the scene has no springs or "
                            "contacts; give a fixed time step");
    rep.dt_s = auto_dt;
  }
  rep.margin = rep.dt_s / rep.critical_s;
  return rep;
}

}  // namespace sabodem
