#include "sabodem/engine/scene/design_load.h"

#include <cmath>
#include <sstream>

namespace sabodem {

double coulomb_active_horizontal(double phi, double delta) {
  const double root = std::sqrt(std::sin(phi + delta) * std::sin(phi) / std::cos(delta));
  const double ka = std::cos(phi) * std::cos(phi) / (std::cos(delta) * (1.0 + root) * (1.0 + root));
  return ka * std::cos(delta);
}

DesignLoads design_loads(const CaseSettings& c) {
  const DesignSettings& d = c.design;
  DesignLoads out;
  const double phi = deg_to_rad(d.internal_friction_deg);
  const double delta = deg_to_rad(d.wall_friction_deg);
  out.earth_pressure_coefficient = coulomb_active_horizontal(phi, delta);
  out.rankine_coefficient = std::pow(std::tan(kPi / 4.0 - phi / 2.0), 2);
  out.deposit_height_m = d.deposit_height_m > 0.0 ? d.deposit_height_m : c.dam.height_m;
  out.width_m = d.width_m > 0.0 ? d.width_m : c.flume.width_m;
  const double base =
      0.5 * d.unit_weight_n_m3 * out.deposit_height_m * out.deposit_height_m * out.width_m;
  out.sediment_load_n = out.earth_pressure_coefficient * base;
  out.sediment_load_rankine_n = out.rankine_coefficient * base;
  const double gamma_d =
      d.debris_unit_weight_n_m3 > 0.0 ? d.debris_unit_weight_n_m3 : d.unit_weight_n_m3;
  const double depth = d.flow_depth_m > 0.0 ? d.flow_depth_m : c.flow.depth_m;
  const double u = d.flow_velocity_mps > 0.0 ? d.flow_velocity_mps : c.flow.mean_velocity_mps;
  out.fluid_force_n = gamma_d / c.gravity_mps2 * depth * u * u * out.width_m;
  std::ostringstream os;
  os.precision(4);
  os << "Coulomb active, vertical back, level deposit, wall friction " << d.wall_friction_deg
     << " deg, horizontal component: C_e = " << out.earth_pressure_coefficient << " (phi_e "
     << d.internal_friction_deg << " deg); h = " << out.deposit_height_m
     << " m, B = " << out.width_m << " m";
  out.convention = os.str();
  return out;
}

}  // namespace sabodem
