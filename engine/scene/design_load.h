// Design-guideline loads (paper Section 4.4): the sediment pressure of Eq. 24,
// P_g = 1/2 C_e gamma_e h^2 B, and the Japanese design standard's debris fluid force
// F = gamma_d / g D_d U^2 B, so a designer sees both beside the simulated load.
#pragma once

#include <string>

#include "sabodem/engine/scene/case_settings.h"

namespace sabodem {

struct DesignLoads {
  double earth_pressure_coefficient = 0.0;  // C_e (horizontal component)
  double deposit_height_m = 0.0;            // h
  double width_m = 0.0;                     // B
  double sediment_load_n = 0.0;             // P_g, Eq. 24
  double rankine_coefficient = 0.0;         // for comparison: tan^2(45 - phi/2)
  double sediment_load_rankine_n = 0.0;
  double fluid_force_n = 0.0;  // F
  std::string convention;      // the C_e convention, in words
};

// C_e: Coulomb's active earth-pressure coefficient for a vertical back and level surface,
// horizontal component; delta = 0 is Rankine's.
double coulomb_active_horizontal(double phi_rad, double delta_rad);
DesignLoads design_loads(const CaseSettings& c);

}  // namespace sabodem
