// Choosing the time steps from the physics. The central-difference integrator with a dashpot of
// damping ratio h is stable below dt_c = 2/w (sqrt(1 + h^2) - h), w the highest natural frequency
// (core/stability.h). Three limits:
//  - the boulders' contacts: each law's stiffest mode (contact_law.h) for the lightest bodies that
//    can touch under it, boulder-boulder and boulder-wall (or fixed element) apart;
//  - boulders against mobile structure elements: the same, with the element's mass and turning;
//  - connect springs: the highest natural frequency of the assembled frame (linearised, with each
//    body's full inertia tensor, its own modal damping), by an exact eigen-solve; Gershgorin's
//    bound is reported beside it.
// Contact steps are a stated fraction of their single-contact limit (default 0.2, room for
// particles with many contacts and for accuracy: docs/speed-accuracy.md); the frame's step a
// larger fraction (0.7) of its limit, whose spectrum is known exactly.
//
// Multi-rate (the default when a scene has a flexible structure): the boulders step on the outer
// step their own contacts allow; the frame, its elements' contacts and the boulders near it step
// on an inner step that divides it, inner = outer / n with n the smallest count that keeps the
// inner step within the frame's and the element contacts' fractions (integrate/sub_cycler.h).
// Single-rate: every body on the smallest of all three.
#pragma once

#include <limits>
#include <string>

#include "sabodem/engine/bonds/connect_springs.h"
#include "sabodem/engine/contact/contact_law_table.h"
#include "sabodem/engine/core/result.h"
#include "sabodem/engine/state/body_store.h"
#include "sabodem/engine/state/plane.h"

namespace sabodem {

struct TimeStepSettings {
  double fixed_s = 0.0;               // > 0: use this (outer) step (checked against the limit)
  double contact_fraction = 0.2;      // of the single-contact critical step
  double spring_fraction = 0.7;       // of the connect-spring network's critical step
  bool multi_rate = true;             // the frame on its own inner step; false: single-rate
  int inner_steps = 0;                // > 0: this many inner steps per outer step (checked)
  bool allow_above_critical = false;  // only for stability studies: run a step above the limit
  // Set by the world from its grains (bonds/grain_bonds.h): a bound on the bonds' limit, so it is
  // taken at spring_fraction like the frame's; +inf: no multi-sphere grains.
  double grain_bond_critical_s = std::numeric_limits<double>::infinity();
};

struct TimeStepReport {
  double dt_s = 0.0;        // the (outer) step every body takes at least
  double inner_dt_s = 0.0;  // the frame's step: dt_s / inner_steps
  int inner_steps = 1;      // 1: single-rate
  bool multi_rate = false;  // inner_steps > 1 by choice of the scheme (a rate of its own)

  double contact_critical_s = 0.0;    // boulders' own contacts; +inf when none are possible
  double structure_critical_s = 0.0;  // boulders against mobile structure elements; +inf: none
  double spring_critical_s = 0.0;     // +inf when there are no connect springs
  double spring_bound_s = 0.0;        // the same from Gershgorin's bound (never above the true one)
  double grain_bond_critical_s = 0.0;  // +inf when there are no grains
  double critical_s = 0.0;             // the limit the outer step answers to
  double inner_critical_s = 0.0;       // the limit the inner step answers to
  double margin = 0.0;                 // dt / critical
  double inner_margin = 0.0;           // inner_dt / inner_critical
  bool fixed = false;
  std::string limited_by;        // "contacts (normal)", "contacts (tangential)", "grain bonds"
  std::string inner_limited_by;  // "connect springs", "structure contacts (normal)", ...
};

Result<TimeStepReport> choose_time_step(const BodyStore& bodies, const std::vector<Plane>& planes,
                                        const ConnectSprings& springs, const ContactLawTable& laws,
                                        const TimeStepSettings& settings);

}  // namespace sabodem
