// A force that acts on bodies by where they are and how they move, not through contacts: the
// water flow (drag and buoyancy). Called once per block of bodies and step, so a virtual call is
// fine here.
#pragma once

#include <cstddef>

#include "sabodem/engine/core/state_archive.h"
#include "sabodem/engine/state/body_store.h"

namespace sabodem {

class BodyForceField {
 public:
  virtual ~BodyForceField() = default;
  virtual const char* name() const = 0;
  // Once per step, before apply(): update whatever state the field keeps (single-threaded).
  // `slots` is how many distinct ranges apply() will be called with this step.
  virtual void begin_step(const BodyStore& /*bodies*/, double /*time_s*/, double /*dt_s*/,
                          std::size_t /*slots*/) {}
  // Adds forces (and torques) to bodies [begin, end) for the step starting at time_s. The world
  // calls it for several ranges at once from several threads, each with its own `slot` in
  // [0, slots): write only to those bodies and to per-slot state.
  virtual void apply(BodyStore& bodies, double time_s, double dt_s, std::size_t begin,
                     std::size_t end, std::size_t slot) = 0;
  // Once per step, after every apply() (single-threaded): combine per-slot state, in slot order.
  virtual void end_step() {}
  // What the field carries from step to step (its random state, its last update), for
  // checkpoints. A field with no such state writes and reads nothing.
  virtual void save_state(ArchiveWriter& /*w*/) const {}
  virtual Status load_state(ArchiveReader& /*r*/) { return {}; }
};

}  // namespace sabodem
