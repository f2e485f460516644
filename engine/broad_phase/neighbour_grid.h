// Broad phase: a uniform cell grid with a Verlet skin. Pairs closer than their bounding radii plus
// the skin are listed; the list stays valid until some body has moved half the skin, so it is
// rebuilt only then (typically every 50-500 steps). Cost is linear in the number of bodies: a
// counting sort into cells, then a half-shell stencil of 13 neighbour cells per cell.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/contact/contact_cache.h"
#include "engine/world/body_store.h"
#include "engine/world/periodicity.h"
#include "engine/world/plane.h"

namespace sabodem {

struct BroadPhaseSettings {
  double skin = 0.004;  // [m]
};

class NeighbourGrid {
 public:
  NeighbourGrid() = default;
  explicit NeighbourGrid(BroadPhaseSettings s) : settings_(s) {}

  const BroadPhaseSettings& settings() const { return settings_; }
  bool needs_rebuild(const BodyStore& bodies, const Periodicity& periodic) const;
  // Rebuilds the candidate lists of `cache` (histories are carried over by the caller).
  Status build(const BodyStore& bodies, const std::vector<Plane>& planes,
               const Periodicity& periodic, ContactCache& cache);

  std::size_t builds() const { return builds_; }
  const std::vector<Vec3>& reference_positions() const { return position_at_build_; }
  const std::vector<Vec3>& reference_axes() const { return axis_at_build_; }
  double cell_size() const { return cell_size_; }

  // Bounding radius used for cylinders: a capsule of the cylinder's half length and radius.
  static double bounding_radius(const BodyStore& b, std::size_t i) {
    return b.radius[i] + b.half_length[i];
  }

 private:
  BroadPhaseSettings settings_;
  std::vector<Vec3> position_at_build_;
  std::vector<Vec3> axis_at_build_;
  std::size_t builds_ = 0;
  double cell_size_ = 0.0;
  // reused scratch
  std::vector<std::uint32_t> cell_of_, cell_start_, sorted_;
};

}  // namespace sabodem
