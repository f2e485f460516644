#include "engine/contact/linear_spring_dashpot.h"

#include "engine/core/stability.h"

namespace sabodem {

CriticalStep LinearSpringDashpot::critical_step(const Params& p, const PairInertia& m) {
  CriticalStep out;
  const double wn = std::sqrt(p.normal_stiffness * m.inv_mass_sum);
  const double hn = p.normal_damping_ratio + (wn > 0.0 ? p.normal_damping_rate / (2.0 * wn) : 0.0);
  out.dt_s = central_difference_critical_step(wn, hn);
  out.mode = "normal";
  if (p.tangential_stiffness > 0.0) {
    const double wt = std::sqrt(p.tangential_stiffness * m.rotation_sum);
    const double dtt = central_difference_critical_step(wt, p.tangential_damping_ratio);
    if (dtt < out.dt_s) {
      out.dt_s = dtt;
      out.mode = "tangential";
    }
  }
  return out;
}

}  // namespace sabodem
