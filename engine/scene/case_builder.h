// Turns a case into a running scene: the flume (an inclined channel of planes with an outflow
// end), the dam, the boulder pile and the water. This is the one place that knows what a flume
// case is; the builders it calls know what a dam or a boulder supply is.
#pragma once

#include <memory>
#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/engine/flow/water_flow.h"
#include "sabodem/engine/scene/case_settings.h"
#include "sabodem/engine/scene/dam_builder.h"
#include "sabodem/engine/scene/design_load.h"
#include "sabodem/engine/world/world.h"

namespace sabodem {

// Material ids of a flume case's contact-law table.
enum CaseMaterial : std::uint16_t { kBoulderMaterial = 0, kWallMaterial = 1, kDamMaterial = 2 };

struct SceneInfo {
  std::size_t boulders = 0;
  std::size_t structure_cylinders = 0;
  std::size_t structure_spheres = 0;
  std::size_t anchors = 0;
  std::size_t connect_springs = 0;
  std::size_t planes = 0;
  std::size_t members = 0;
  double dam_mass_kg = 0.0;
  double clear_gap_m = 0.0;
  double pile_back_x_m = 0.0;  // the pile spans [pile_back_x, release_x]
  double release_x_m = 0.0;
  double pile_height_m = 0.0;
  std::size_t pile_capacity = 0;  // boulders the lattice upstream of the release point can hold
  DesignLoads design;
  std::size_t memory_estimate_bytes = 0;
};

struct Scene {
  std::unique_ptr<World> world;
  SceneInfo info;
  const WaterFlow* flow = nullptr;  // owned by the world; null when the flow is off
};

// Every problem with the settings, each naming its field and the limit. Empty: the case is valid
// as far as can be told without building it (the time-step limit needs the built scene).
std::vector<Error> validate_case(const CaseSettings& c);

// Builds the scene and chooses (or checks) the time step. Fails with the first problem found.
Result<Scene> build_case(const CaseSettings& c);

// The channel's plane elements as build_case places them: bed, left wall, right wall, upstream
// end (in that order), in bed coordinates. The results' flume picture draws them.
std::vector<Plane> flume_planes(const CaseSettings& c);
// x of the channel's upstream end (behind the pile or the feed's inlet; at most 0).
double upstream_end_x(const CaseSettings& c);

}  // namespace sabodem
