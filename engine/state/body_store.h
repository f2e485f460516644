// Every moving (or movable) element of a scene: boulders (spheres), the dam's cylindrical and
// spherical elements, and fixed anchors. Hot per-step state lives in one contiguous column per
// quantity (structure-of-arrays); what a step never reads (names, materials, member ids) is kept
// in separate cold columns so it does not share cache lines with positions and forces.
#pragma once

#include <cstdint>
#include <vector>

#include "sabodem/engine/core/math.h"
#include "sabodem/engine/core/result.h"
#include "sabodem/engine/core/state_archive.h"

namespace sabodem {

enum class Shape : std::uint8_t { kSphere = 0, kCylinder = 1 };

// What a body is for. Order in the store: anchors and structure first, boulders last, so that
// removing or reordering boulders never moves a body a connect spring refers to.
enum class BodyKind : std::uint8_t { kBoulder = 0, kStructure = 1, kAnchor = 2 };

struct BodyDesc {
  Shape shape = Shape::kSphere;
  BodyKind kind = BodyKind::kBoulder;
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();  // cylinders: body x axis is the cylinder axis
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
  double radius = 0.0;        // sphere radius, or cylinder outer radius [m]
  double half_length = 0.0;   // cylinders only [m]
  double inner_radius = 0.0;  // hollow pipes: affects mass and inertia only [m]
  double density = 2600.0;    // [kg/m^3]
  bool fixed = false;         // infinite mass: never moves (anchors, static cylinders)
  std::uint16_t material = 0;
  std::int32_t member = -1;  // structure member this element belongs to, -1 if none
  // A boulder that is one sphere of a multi-sphere grain (bonds/grain_bonds.h): its place among
  // the grain's members, 0 for the first; the others are added right after it, in order.
  // -1: a boulder on its own.
  std::int32_t grain_member = -1;
};

class BodyStore {
 public:
  void reserve(std::size_t n);
  std::size_t size() const { return position.size(); }
  std::size_t boulder_begin() const { return boulder_begin_; }

  // Validates the description (positive sizes, finite numbers) and appends the body.
  // Structure and anchors must be added before the first boulder (see BodyKind).
  Result<std::uint32_t> add(const BodyDesc& desc);

  // Removes boulder i (swap with the last body). Returns false for a non-boulder.
  bool remove_boulder(std::size_t i);
  // Reorders the boulders: the boulder at index order[k] moves to boulder_begin() + k. `order` is
  // a permutation of [boulder_begin(), size()). The neighbour stage sorts boulders by cell so that
  // a thread's share is a compact region of space and its pairs sit close in memory.
  void permute_boulders(const std::vector<std::uint32_t>& order);
  // Index of the body with stable id `id`, or UINT32_MAX when it has left the scene. Indices
  // change when boulders are removed or reordered; ids never do.
  std::uint32_t index_of(std::uint32_t id) const {
    return id < index_of_id_.size() ? index_of_id_[id] : UINT32_MAX;
  }

  // World-frame inverse inertia tensor of body i (R I^-1 R^T).
  Mat3 inv_inertia_world(std::size_t i) const;
  // Sets angular_momentum from angular_velocity for every body (after editing velocities).
  void sync_angular_momentum();
  double kinetic_energy(std::size_t i) const;

  // Every column, hot and cold, and the id index (checkpoints). load_state expects a store built
  // from the same scene: the same structure in front (checked), any boulders after it.
  void save_state(ArchiveWriter& w) const;
  Status load_state(ArchiveReader& r);

  // ---- hot state (read or written every step) ----
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;          // at the half step (leapfrog)
  std::vector<Vec3> angular_velocity;  // world frame, at the half step
  // World-frame angular momentum at the half step: the integrated quantity for bodies with unequal
  // principal inertias (angular_velocity is derived from it), so that a drifting orientation can
  // never feed back into L. World::prepare() sets it from angular_velocity.
  std::vector<Vec3> angular_momentum;
  std::vector<Vec3> force;
  std::vector<Vec3> torque;
  std::vector<Quat> orientation;
  std::vector<Mat3> rotation;  // body -> world; derived from `orientation` or, with the
                               // posture-matrix method, the posture matrix itself (transposed)
  std::vector<Vec3> axis;      // rotation.col(0): cylinder axis, cached for the narrow phase
  std::vector<double> radius;
  std::vector<double> half_length;
  std::vector<double> inv_mass;        // 0 for fixed bodies
  std::vector<Vec3> inv_inertia_body;  // principal, body frame; 0 for fixed bodies
  std::vector<Shape> shape;

  // ---- cold state ----
  std::vector<double> mass;
  std::vector<Vec3> inertia_body;
  std::vector<std::uint32_t> id;  // stable over removals and reordering
  std::vector<BodyKind> kind;
  std::vector<std::uint16_t> material;
  std::vector<std::int32_t> member;
  // boulders: the id of the grain's first member for the spheres of a multi-sphere grain (they
  // never touch each other), -1 for a lone boulder
  std::vector<std::int32_t> grain;
  std::vector<std::int32_t> node_start;  // joint node at the cylinder's -x end, -1 = free end
  std::vector<std::int32_t> node_end;    // joint node at the cylinder's +x end, -1 = free end
  std::vector<Vec3> external_force;      // applied loads (tests, load cases); zero by default
  std::vector<Vec3> external_torque;

 private:
  // the checkpointed state, listed once for both directions (core/state_archive.h)
  template <class Self, class A>
  static void visit(Self& self, A& a);
  // Calls f(column) for every per-body column, hot and cold: the one list of them, so reserve,
  // removal and reordering can never miss one.
  template <class F>
  void for_each_column(F&& f);

  std::vector<std::uint32_t> index_of_id_;
  std::size_t boulder_begin_ = 0;
  std::uint32_t next_id_ = 0;
  bool any_boulder_ = false;
};

}  // namespace sabodem
