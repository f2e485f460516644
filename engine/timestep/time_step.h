// Choosing the time step from the physics. The central-difference integrator with a dashpot of
// damping ratio h is stable below dt_c = 2/w (sqrt(1 + h^2) - h), w the highest natural frequency.
//  - contacts: w from the stiffest contact spring of each material pair and the lightest bodies
//    that can touch under it; the tangential mode includes the bodies' rotation (a force at the
//    surface also spins them): w_t^2 = K_s sum(1/m + l^2/I). The step is a stated fraction of this
//    single-contact limit (default 0.2), which leaves room for particles with many contacts.
//  - connect springs: w is the highest natural frequency of the assembled frame (linearised, with
//    each body's full inertia tensor), found by power iteration; Gershgorin's theorem gives a
//    rigorous bound beside it (reported, typically 20 % lower step). The step is a larger fraction
//    of this limit (0.7): the frame's spectrum is known, the contacts' coupling to it is soft.
#pragma once

#include <string>

#include "engine/bonds/connect_springs.h"
#include "engine/contact/contact_params.h"
#include "engine/core/result.h"
#include "engine/world/body_store.h"
#include "engine/world/plane.h"

namespace sabodem {

struct TimeStepSettings {
  double fixed_s = 0.0;               // > 0: use this step (checked against the limit)
  double contact_fraction = 0.2;      // of the single-contact critical step
  double spring_fraction = 0.7;       // of the connect-spring network's critical step
  bool allow_above_critical = false;  // only for stability studies: run a step above the limit
};

struct TimeStepReport {
  double dt_s = 0.0;
  double contact_critical_s = 0.0;  // +inf when no contacts are possible
  double spring_critical_s = 0.0;   // +inf when there are no connect springs
  double spring_bound_s = 0.0;      // the same from Gershgorin's bound (never above the true one)
  double critical_s = 0.0;          // min of the two
  double margin = 0.0;              // dt / critical
  bool fixed = false;
  std::string limited_by;  // "contacts (normal)", "contacts (tangential)", "connect springs"
};

// dt_c of the central-difference scheme for w [rad/s] and damping ratio h.
double central_difference_critical_step(double w, double h);

Result<TimeStepReport> choose_time_step(const BodyStore& bodies, const std::vector<Plane>& planes,
                                        const ConnectSprings& springs, const ContactLawTable& laws,
                                        const TimeStepSettings& settings);

}  // namespace sabodem
