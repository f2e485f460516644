#include "sabodem/engine/contact/linear_unclipped.h"

#include <cmath>

#include "sabodem/engine/core/stability.h"

namespace sabodem {

std::span<const LawField<LinearUnclippedParams>> LinearUnclipped::fields() {
  using P = LinearUnclippedParams;
  static const LawField<P> kFields[] = {
      {"normal_stiffness_n_per_m", "N/m", FieldRange::above(0, 1e12), "normal spring K_n",
       &P::normal_stiffness},
      {"tangential_stiffness_n_per_m", "N/m", FieldRange::closed(0, 1e12), "tangential spring K_s",
       &P::tangential_stiffness},
      {"damping_ratio", "1", FieldRange::below(0, 1),
       "normal dashpot's ratio h, underdamped: c_n = 2 h sqrt(m_eff K_n)", &P::damping_ratio},
      {"tangential_damping_ratio", "1", FieldRange::closed(0, 10),
       "tangential dashpot's ratio: c_s = 2 h_s sqrt(m_eff K_s)", &P::tangential_damping_ratio},
      {"friction", "1", FieldRange::closed(0, 10), "Coulomb friction: |F_s| <= mu max(F_n, 0)",
       &P::friction},
  };
  return kFields;
}

std::vector<Error> LinearUnclipped::check(const Inputs&, const LawContext& ctx,
                                          const std::string& prefix) {
  if (ctx.onset == ContactOnset::kStep) return {};
  return {Error::invalid("numerics.contact_onset", "must be STEP when a pair uses " +
                                                       std::string(kName) + " (" + prefix +
                                                       "law): EXACT is the linear law's scheme")};
}

CriticalStep LinearUnclipped::critical_step(const Params& p, const PairInertia& m) {
  CriticalStep out;
  out.dt_s = central_difference_critical_step(std::sqrt(p.normal_stiffness * m.inv_mass_sum),
                                              p.damping_ratio);
  out.mode = "normal";
  if (p.tangential_stiffness > 0.0) {
    if (const double dt =
            tangential_critical_step(p.tangential_stiffness, p.tangential_damping_ratio, m);
        dt < out.dt_s) {
      out.dt_s = dt;
      out.mode = "tangential";
    }
  }
  return out;
}

}  // namespace sabodem
