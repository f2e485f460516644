// Broad phase: a uniform cell grid with a Verlet skin. Pairs closer than their bounding radii plus
// the skin are listed; the list stays valid until some body has moved half the skin, so it is
// rebuilt only then (typically every 50-500 steps). Cost is linear in the number of bodies: a
// counting sort into cells, then the 27 cells around each boulder.
//
// Each build also sorts the boulders by cell, the flow direction (x) slowest: a contiguous range
// of boulders is then a slab of the channel, which is how the step's threads share the work
// (few pairs cross two slabs), and bodies that touch sit close in memory. Boulders within reach
// of the structure come first, apart from the others (world/sub_cycler.h).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "sabodem/engine/contact/contact_cache.h"
#include "sabodem/engine/contact/contact_law_table.h"
#include "sabodem/engine/state/body_store.h"
#include "sabodem/engine/state/periodicity.h"
#include "sabodem/engine/state/plane.h"

namespace sabodem {

struct BroadPhaseSettings {
  double skin = 0.004;        // [m]
  bool sort_boulders = true;  // reorder boulders by cell at each build (results are the same
                              // physics either way; the order decides which thread owns what)
};

class NeighbourGrid {
 public:
  NeighbourGrid() = default;
  explicit NeighbourGrid(BroadPhaseSettings s) : settings_(s) {}

  const BroadPhaseSettings& settings() const { return settings_; }
  // Sorts the boulders (when enabled) and rebuilds the candidate lists of `cache`, each pair in
  // the list of its law; histories are carried over by the caller (save before, restore after).
  Status build(BodyStore& bodies, const std::vector<Plane>& planes, const Periodicity& periodic,
               const ContactLawTable& laws, ContactCache& cache);

  std::size_t builds() const { return builds_; }
  const std::vector<Vec3>& reference_positions() const { return position_at_build_; }
  const std::vector<Vec3>& reference_axes() const { return axis_at_build_; }
  double cell_size() const { return cell_size_; }
  // Where the bodies were at the last build (what the skin test measures from), the build count
  // and cell size (checkpoints).
  void save_state(ArchiveWriter& w) const;
  Status load_state(ArchiveReader& r);

  // Bounding radius used for cylinders: a capsule of the cylinder's half length and radius.
  static double bounding_radius(const BodyStore& b, std::size_t i) {
    return b.radius[i] + b.half_length[i];
  }

 private:
  // the checkpointed state, listed once for both directions (core/state_archive.h)
  template <class Self, class A>
  static void visit(Self& self, A& a);
  BroadPhaseSettings settings_;
  std::vector<Vec3> position_at_build_;
  std::vector<Vec3> axis_at_build_;
  std::size_t builds_ = 0;
  double cell_size_ = 0.0;
  // reused scratch
  std::vector<std::uint32_t> cell_of_, cell_start_, sorted_, order_, key_start_;
};

}  // namespace sabodem
