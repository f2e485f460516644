// Loads on the structure at one sample, evaluated the ways the reference paper does (Eqs. 20-23)
// plus the load cell and what a designer checks next (bending stress, utilisation).
#pragma once

#include <string>
#include <vector>

#include "sabodem/engine/core/math.h"

namespace sabodem {

struct MemberLoad {
  Vec3 contact = Vec3::Zero();  // Eq. 20 summed over the member's elements: sum of p_ki [N]
  Vec3 shear = Vec3::Zero();    // Eq. 21: sum of P_Sj = S_1j - S_2j over the elements [N]
  Vec3 axial = Vec3::Zero();    // Eq. 22: sum of P_Nj = N_1j - N_2j over the elements [N]
  double max_moment_nm = 0.0;   // largest bending moment in the member's springs [N m]
  double max_axial_n = 0.0;     // largest |axial force| in the member's springs [N]
  double max_stress_pa = 0.0;   // |N|/A + M/W at the worst spring [Pa]
  double utilisation = 0.0;     // max_stress / yield stress [-]
};

struct StructureLoads {
  // Horizontal load in the flow direction (the unit vector `load_direction`), newtons:
  double total_n = 0.0;      // Eq. 23: sum of base shear S_B (support springs), or the load cell
  double contact_n = 0.0;    // Eq. 20 summed over all elements
  double shear_n = 0.0;      // Eq. 21 summed over all elements
  double support_n = 0.0;    // Eq. 23 from the base supports alone
  double load_cell_n = 0.0;  // load-cell spring force
  // the load cell through the logger's low-pass (load_cell_filter.h), when the run has one
  bool has_load_cell_filtered = false;
  double load_cell_filtered_n = 0.0;
  double load_cell_step_peak_n = 0.0;  // the raw load cell's largest over every step so far
  Vec3 contact = Vec3::Zero();         // the full vectors, world frame
  Vec3 support = Vec3::Zero();
  Vec3 load_cell = Vec3::Zero();
  double max_utilisation = 0.0;
  std::vector<MemberLoad> members;
};

}  // namespace sabodem
