// A frame of pipe members, as rigid elements joined by connect springs (the rigid-body-spring
// model): nodes (joints, supports) and members between them, each member cut into elements.
//
// Accounting that makes the model converge to beam theory: every element's half next to a spring
// is represented by exactly one spring. Inside a member, neighbouring elements share a spring over
// their centre distance L. Where members end at a node, the node is a rigid spherical element (the
// paper's spherical elements, of the pipe's radius) and each member's end element joins it with a
// spring over L/2. At a fixed support the end element joins a fixed anchor over L/2 (these are
// Eq. 23's base springs). A member may run through intermediate nodes (a column passing a beam
// level): its elements are cut at the node, and the members ending there join the through-member's
// element below the node with their own L/2 springs.
#pragma once

#include <string>
#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/engine/state/structure.h"
#include "sabodem/engine/world/world.h"

namespace sabodem {

enum class NodeSupport : std::uint8_t {
  kFree = 0,
  kFixed = 1,  // clamped to the ground through support springs
  kHung = 2,   // hung from the trestle through a load-cell spring
};

struct FrameNode {
  Vec3 position = Vec3::Zero();
  NodeSupport support = NodeSupport::kFree;
};

struct FrameMaterial {
  double youngs_modulus_pa = 205e9;  // steel
  double shear_modulus_pa = 79e9;
  double density_kg_m3 = 7850.0;
  double yield_stress_pa = 235e6;  // SS400
};

struct FrameMember {
  std::string name;
  MemberKind kind = MemberKind::kOther;
  int from = 0;
  int to = 1;
  std::vector<int> through;  // intermediate nodes on the member's axis, in order from -> to
  double outer_diameter_m = 0.015;
  double inner_diameter_m = 0.0;
  FrameMaterial material;
  int elements = 8;  // over the whole member
};

struct LoadCellSettings {
  double stiffness_n_per_m = 1.0e6;               // axial and shear, per hanger
  double rotational_stiffness_nm_per_rad = 50.0;  // torsion and bending, per hanger
};

struct FrameDesc {
  std::vector<FrameNode> nodes;
  std::vector<FrameMember> members;
  double damping_ratio = 0.05;  // structural damping of every connect spring, per mode
  std::uint16_t contact_material = 0;
  LoadCellSettings load_cell;
  Vec3 load_direction = Vec3::UnitX();
  // Rigid: every element fixed where it stands, no connect springs, no supports. The load is then
  // Eq. 20 alone, and the time step is set by the boulders (for speed and accuracy studies).
  bool rigid = false;
};

struct FrameReport {
  std::size_t cylinders = 0;
  std::size_t spheres = 0;  // joint spheres
  std::size_t anchors = 0;
  std::size_t springs = 0;
  std::size_t support_springs = 0;
  std::size_t load_cell_springs = 0;
  std::vector<std::int64_t> node_body;  // body standing for each node (-1: free member end)
};

// Appends the frame to the world (before any boulder) and fills world.structure().
Result<FrameReport> build_frame(World& world, const FrameDesc& desc);

}  // namespace sabodem
