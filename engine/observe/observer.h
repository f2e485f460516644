// What the engine tells its subscribers while it runs. Observers are called on the engine's thread
// and must return at once: they copy what they need and hand it to their own queue or file. The
// server's job runner appends samples to the job store and wakes its streams with a notify, never
// waiting on a reader; a test or a benchmark just stores the values.
#pragma once

#include <cstdint>
#include <vector>

#include "sabodem/engine/core/math.h"
#include "sabodem/engine/core/result.h"
#include "sabodem/engine/observe/element_load.h"
#include "sabodem/engine/observe/structure_loads.h"

namespace sabodem {

class World;

struct Sample {
  double time_s = 0.0;
  std::int64_t step = 0;
  double kinetic_energy_j = 0.0;
  std::size_t boulders = 0;            // boulders still in the domain
  std::size_t removed_downstream = 0;  // left through the outflow end
  std::size_t removed_other = 0;       // left the domain elsewhere
  std::size_t contacts = 0;
  std::size_t structure_contacts = 0;  // boulder-structure contacts now
  bool has_loads = false;
  StructureLoads loads;  // Eqs. 20-23 and the load cell (has_loads)
};

struct Snapshot {
  double time_s = 0.0;
  std::int64_t step = 0;
  // one entry per body in the domain (anchors excluded)
  std::vector<std::uint32_t> id;
  std::vector<std::uint8_t> kind;   // BodyKind
  std::vector<std::uint8_t> shape;  // Shape
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
  std::vector<Vec3> angular_velocity;
  std::vector<Vec3> axis;  // cylinder axis (unit), x axis of the body for spheres
  std::vector<double> radius;
  std::vector<double> half_length;
  std::vector<Vec3> force;  // total force on the body at this step
  // one entry per structure entry above (kind kStructure), in their order: what the results'
  // pictures colour the dam by (contact force, spring forces, stresses, utilisation)
  std::vector<ElementLoad> element;
};

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_sample(const Sample&) {}
  virtual void on_snapshot(const Snapshot&) {}
  // Every RunOptions::checkpoint_interval_s, between steps (after that step's sample): the
  // world's state may be saved (World::save_state). A failed checkpoint is the observer's to
  // report; the run goes on.
  virtual void on_checkpoint(const World&) {}
  // Once, when the run ends (ok, cancelled, failed).
  virtual void on_finish(const Status&) {}
};

}  // namespace sabodem
