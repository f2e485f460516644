#include "sabodem/engine/timestep/time_step.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "sabodem/engine/core/stability.h"

namespace sabodem {
namespace {

// The lightest mobile bodies of one material and one kind (boulders, or structure elements), and
// whether static elements (planes, fixed bodies) of the material exist, so that every kind of
// pair gets its own estimate.
struct Lightest {
  double inv_mass = 0.0;   // largest 1/m
  double rot = 0.0;        // largest 1/m + l^2/I (tangential mode)
  double r_max = 0.0;      // largest radius (a Hertz contact is the stiffer, the larger R)
  double inv_i = 0.0;      // largest 1/I (a rolling spring's turn)
  std::size_t mobile = 0;  // number of mobile bodies
};

struct Limit {
  double dt = std::numeric_limits<double>::infinity();
  std::string by;
  void consider(const CriticalStep& c, const std::string& what) {
    if (c.dt_s < dt) {
      dt = c.dt_s;
      by = what + " (" + c.mode + ")";
    }
  }
};

CriticalStep law_critical_step(const ContactModel& model, const PairInertia& m) {
  return std::visit(
      [&](const auto& params) {
        using Params = std::decay_t<decltype(params)>;
        CriticalStep out;
        for_each_law_index([&](auto law) {
          using Law = LawAt<decltype(law)::value>;
          if constexpr (std::is_same_v<typename Law::Params, Params>)
            out = Law::critical_step(params, m);
        });
        return out;
      },
      model);
}

std::string seconds(double s) {
  std::ostringstream os;
  os.precision(3);
  os << s << " s";
  return os.str();
}

}  // namespace

Result<TimeStepReport> choose_time_step(const BodyStore& b, const std::vector<Plane>& planes,
                                        const ConnectSprings& springs, const ContactLawTable& laws,
                                        const TimeStepSettings& s) {
  const double inf = std::numeric_limits<double>::infinity();
  TimeStepReport rep;
  const int nm = laws.material_count();
  std::vector<Lightest> boulder(static_cast<std::size_t>(nm)), element(boulder);
  std::vector<char> has_static(static_cast<std::size_t>(nm), 0);
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (b.kind[i] == BodyKind::kAnchor) continue;
    const int m = b.material[i];
    if (m >= nm)
      return Error::invalid("material",
                            "body material id " + std::to_string(m) + " has no contact law");
    if (b.inv_mass[i] == 0.0) {
      has_static[m] = 1;
      continue;
    }
    Lightest& l = b.kind[i] == BodyKind::kBoulder ? boulder[m] : element[m];
    ++l.mobile;
    // a tangential force at the surface also turns the body: about a cylinder's axis with the
    // lever r, about its transverse axes with a lever up to sqrt(h^2 + r^2)
    const double r = b.radius[i], h = b.half_length[i];
    const Vec3& ii = b.inv_inertia_body[i];
    const double turn = std::max(r * r * ii.x(), (h * h + r * r) * std::max(ii.y(), ii.z()));
    l.inv_mass = std::max(l.inv_mass, b.inv_mass[i]);
    l.rot = std::max(l.rot, b.inv_mass[i] + turn);
    l.r_max = std::max(l.r_max, r);
    l.inv_i = std::max(l.inv_i, ii.maxCoeff());
  }
  for (const Plane& p : planes) {
    if (p.material >= nm) return Error::invalid("material", "plane material has no contact law");
    has_static[p.material] = 1;
  }

  // contact limits: the boulders' own (boulder-boulder, boulder-static) and against elements
  Limit slow, fast;
  bool any_boulder = false;
  for (int ma = 0; ma < nm; ++ma) {
    const Lightest& a = boulder[ma];
    if (a.mobile == 0) continue;
    any_boulder = true;
    for (int mb = 0; mb < nm; ++mb) {
      const ContactModel& law = laws.model(ma, mb);
      const std::size_t others = boulder[mb].mobile - (ma == mb ? 1 : 0);
      if (boulder[mb].mobile > 0 && others > 0) {  // two mobile boulders
        PairInertia m;
        m.inv_mass_sum = a.inv_mass + boulder[mb].inv_mass;
        m.rotation_sum = a.rot + boulder[mb].rot;
        m.i_eff = 1.0 / (a.inv_i + boulder[mb].inv_i);
        m.r_eff = a.r_max * boulder[mb].r_max / (a.r_max + boulder[mb].r_max);
        slow.consider(law_critical_step(law, m), "contacts");
      }
      if (has_static[mb]) {  // against a wall or a fixed element
        PairInertia m;
        m.inv_mass_sum = a.inv_mass;
        m.rotation_sum = a.rot;
        m.i_eff = 1.0 / a.inv_i;
        m.r_eff = a.r_max;
        slow.consider(law_critical_step(law, m), "contacts");
      }
      if (element[mb].mobile > 0) {  // against a mobile structure element
        PairInertia m;
        m.inv_mass_sum = a.inv_mass + element[mb].inv_mass;
        m.rotation_sum = a.rot + element[mb].rot;
        m.i_eff = 1.0 / (a.inv_i + element[mb].inv_i);
        m.r_eff = a.r_max * element[mb].r_max / (a.r_max + element[mb].r_max);
        fast.consider(law_critical_step(law, m), "structure contacts");
      }
    }
  }
  // A lone boulder with nothing slow to meet still needs an outer step: the one a wall under its
  // own material's law would ask for.
  if (any_boulder && !std::isfinite(slow.dt))
    for (int ma = 0; ma < nm; ++ma)
      if (boulder[ma].mobile > 0) {
        PairInertia m;
        m.inv_mass_sum = boulder[ma].inv_mass;
        m.rotation_sum = boulder[ma].rot;
        m.i_eff = 1.0 / boulder[ma].inv_i;
        m.r_eff = boulder[ma].r_max;
        slow.consider(law_critical_step(laws.model(ma, ma), m), "contacts");
      }
  rep.contact_critical_s = slow.dt;
  rep.structure_critical_s = fast.dt;
  rep.grain_bond_critical_s = s.grain_bond_critical_s;

  Limit frame;
  rep.spring_bound_s = inf;
  if (!springs.empty()) {
    const ConnectSprings::Mode top = springs.highest_mode(b);
    const double zeta = std::max(top.damping_ratio, springs.max_damping_ratio());
    frame.dt = central_difference_critical_step(top.frequency, zeta);
    frame.by = "connect springs";
    rep.spring_bound_s = central_difference_critical_step(springs.max_frequency(b), zeta);
  }
  rep.spring_critical_s = frame.dt;

  const double cf = s.contact_fraction, sf = s.spring_fraction;
  // the inner step's stability limit, and the step its fractions allow
  const Limit inner = fast.dt < frame.dt ? fast : frame;
  const double inner_max = std::min(cf * fast.dt, sf * frame.dt);
  double outer_max = cf * slow.dt;
  // the grains' bonds step with the boulders, at their own fraction: theirs is the limit the
  // outer step answers to when it is what sets the step
  const double bond = s.grain_bond_critical_s;
  if (sf * bond < outer_max) {
    outer_max = sf * bond;
    slow.dt = bond;
    slow.by = "grain bonds";
  }
  // a given step must also keep within the bonds' bound when the contacts set the automatic one
  if (s.fixed_s > bond && !s.allow_above_critical) {
    std::ostringstream os;
    os.precision(3);
    os << "must be <= the grain bonds' stability bound " << bond << " s (boulders.grain_*), got "
       << s.fixed_s << " s; leave it 0 to choose one";
    return Error::invalid("numerics.time_step_s", os.str());
  }
  const bool split = s.multi_rate && any_boulder && std::isfinite(inner_max) &&
                     (s.fixed_s > 0.0 ? s.fixed_s : outer_max) > inner_max;

  if (!split) {  // single-rate: everything on one step
    rep.critical_s = std::min(slow.dt, inner.dt);
    rep.limited_by = slow.dt <= inner.dt ? slow.by : inner.by;
    const double auto_dt = std::min(outer_max, inner_max);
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
    rep.inner_dt_s = rep.dt_s;
    rep.inner_steps = 1;
    rep.inner_critical_s = rep.critical_s;
    rep.inner_limited_by = rep.limited_by;
    rep.margin = rep.inner_margin = rep.dt_s / rep.critical_s;
    return rep;
  }

  // multi-rate
  rep.multi_rate = true;
  rep.critical_s = slow.dt;
  rep.limited_by = slow.by;
  rep.inner_critical_s = inner.dt;
  rep.inner_limited_by = inner.by;
  if (s.fixed_s > 0.0) {
    rep.fixed = true;
    rep.dt_s = s.fixed_s;
    if (s.fixed_s > rep.critical_s && !s.allow_above_critical) {
      std::ostringstream os;
      os.precision(3);
      os << "must be <= the boulders' stability limit " << rep.critical_s << " s ("
         << rep.limited_by << "), got " << s.fixed_s << " s; leave it 0 to choose " << outer_max
         << " s";
      return Error::invalid("numerics.time_step_s", os.str());
    }
  } else {
    rep.dt_s = outer_max;
  }
  // in double first: an absurd stiffness makes the ratio overflow int (undefined to convert);
  // clamped, the count is then refused by the step limits instead
  const double ratio = std::ceil(rep.dt_s / inner_max * (1.0 - 1e-12));
  const int needed = ratio < 1e9 ? static_cast<int>(ratio) : 1000000000;
  rep.inner_steps = s.inner_steps > 0 ? s.inner_steps : std::max(1, needed);
  rep.inner_dt_s = rep.dt_s / rep.inner_steps;
  if (rep.inner_dt_s > rep.inner_critical_s && !s.allow_above_critical) {
    const double stable_d = std::ceil(rep.dt_s / rep.inner_critical_s);
    const long long stable = stable_d < 1e18 ? static_cast<long long>(stable_d) : -1;
    std::ostringstream os;
    os << "must be at least " << stable << " for an outer step of " << seconds(rep.dt_s) << ": "
       << rep.inner_steps << " make an inner step of " << seconds(rep.inner_dt_s)
       << ", above the stability limit " << seconds(rep.inner_critical_s) << " ("
       << rep.inner_limited_by << "); leave it 0 to choose " << std::max(1, needed);
    return Error::invalid("numerics.inner_steps", os.str());
  }
  rep.margin = rep.dt_s / rep.critical_s;
  rep.inner_margin = rep.inner_dt_s / rep.inner_critical_s;
  return rep;
}

}  // namespace sabodem
