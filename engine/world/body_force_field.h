// A force that acts on bodies by where they are and how they move, not through contacts: the
// water flow (drag and buoyancy). Called once per step, so a virtual call is fine here.
#pragma once

#include <cstddef>

#include "engine/world/body_store.h"

namespace sabodem {

class BodyForceField {
 public:
  virtual ~BodyForceField() = default;
  virtual const char* name() const = 0;
  // Once per step, before apply(): update whatever state the field keeps (single-threaded).
  virtual void begin_step(const BodyStore& /*bodies*/, double /*time_s*/, double /*dt_s*/) {}
  // Adds forces (and torques) to bodies [begin, end) for the step starting at time_s. The world
  // may call it for the structure and the boulders at once from two threads: write only to
  // those bodies and to state that belongs to one of the two ranges.
  virtual void apply(BodyStore& bodies, double time_s, double dt_s, std::size_t begin,
                     std::size_t end) = 0;
};

}  // namespace sabodem
