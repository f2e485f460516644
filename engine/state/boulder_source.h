// Something that puts boulders into a running scene: a debris flow fed through an inlet rather
// than released at once. The world asks every source once per step, before the neighbour stage,
// and adds what it returns; a source never writes to the store itself.
#pragma once

#include <vector>

#include "sabodem/engine/core/state_archive.h"
#include "sabodem/engine/state/body_store.h"
#include "sabodem/engine/state/grain_shape.h"

namespace sabodem {

class BoulderSource {
 public:
  virtual ~BoulderSource() = default;
  // Boulders to add for the step starting at time_s. Each must overlap nothing in `bodies`
  // (the source checks; the contact law would otherwise be handed the overlap as an impact).
  virtual void emit(const BodyStore& bodies, double time_s, std::vector<BodyDesc>& out) = 0;
  // The lightest boulder this source can emit, so that the time step covers bodies that do not
  // exist yet when it is chosen.
  virtual BodyDesc lightest() const = 0;
  // The shape of its boulders: multi-sphere grains come as their members, in order
  // (BodyDesc::grain_member), and the world bonds them; lightest() is then the lightest member.
  virtual GrainShape grain() const { return {}; }
  // Boulders still to come; 0 once the source is spent.
  virtual std::size_t remaining() const = 0;
  // What the source carries from step to step (how many it has emitted, its random state), for
  // checkpoints.
  virtual void save_state(ArchiveWriter& w) const = 0;
  virtual Status load_state(ArchiveReader& r) = 0;
};

}  // namespace sabodem
