// A force that acts on bodies by where they are and how they move, not through contacts: the
// water flow (drag and buoyancy). Called once per step, so a virtual call is fine here.
#pragma once

#include "engine/world/body_store.h"

namespace sabodem {

class BodyForceField {
 public:
  virtual ~BodyForceField() = default;
  virtual const char* name() const = 0;
  // Adds forces (and torques) to bodies.force / bodies.torque for the step starting at time_s.
  virtual void apply(BodyStore& bodies, double time_s, double dt_s) = 0;
};

}  // namespace sabodem
