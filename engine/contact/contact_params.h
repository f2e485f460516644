// Parameters of the linear spring-dashpot law (linear_spring_dashpot.h) between two materials.
// Values are per material pair (not mixed from per-material values), because the reference paper
// and the peer codes state them per pair; ContactLawTable holds them.
#pragma once

#include <cstdint>
#include <string>

#include "sabodem/engine/core/result.h"

namespace sabodem {

// How the normal force treats the step in which a contact begins and ends (docs/speed-accuracy.md,
// "Contact onset within the step"; linear_spring_dashpot.h).
enum class ContactOnset : std::uint8_t {
  // F_n = max(0, K_n delta + c_n d(delta)/dt) at the step's overlap and half-step velocity: the
  // dashpot's force jumps at first touch, so the error is first order in the step and depends on
  // where in the step the touch falls.
  kStep = 0,
  // The force that moves the pair over the step as the law's damped oscillator does: touch and
  // release inside the step included, the pair's other loads held over the step.
  kExact = 1,
};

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

}  // namespace sabodem
