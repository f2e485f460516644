// Connect springs (paper Sections 2.2-2.5): permanent 6-component springs that join two elements
// (cylinder-cylinder, sphere-cylinder, or an element and a fixed anchor) at a joint point. Each
// spring carries axial force, two shear forces, torsion and two bending moments, computed in the
// spring's local frame (the posture matrix of the joint, the paper's Eqs. 1 and 5-6) and turned
// into global forces on the two elements (Eqs. 7-10).
//
// Kinematics are total, not incremental: the spring remembers where the joint point sits in each
// body's frame and the two bodies' relative rotation at creation, so a spring at rest stays
// exactly at rest and a rigid rotation of the whole frame produces no force. The local frame is
// the mid-rotation between the two bodies' frames, which keeps the spring symmetric in a and b.
// Forces are applied at the midpoint of the two attachment points, so angular momentum is
// conserved exactly.
//
// Together with rigid elements this is the rigid-body-spring model (Kawai 1978): with stiffnesses
// EA/L, kappa G A/L, GJ/L, EI/L over the centre distance L it converges to a Timoshenko beam as
// the number of elements grows (docs/dam.md derives the error, tests/verification checks it).
#pragma once

#include <cstdint>
#include <vector>

#include "sabodem/engine/core/math.h"
#include "sabodem/engine/core/result.h"
#include "sabodem/engine/core/state_archive.h"
#include "sabodem/engine/state/body_store.h"
#include "sabodem/engine/state/pipe_section.h"

namespace sabodem {

enum class SpringRole : std::uint8_t {
  kInternal = 0,  // between elements of the structure
  kSupport = 1,   // from a base element to a fixed anchor: Eq. 23's base shear S_B
  kLoadCell = 2,  // from the structure to the trestle: what the experiment measured
};

struct ConnectSpringDesc {
  std::uint32_t body_a = 0;
  std::uint32_t body_b = 0;
  Vec3 point = Vec3::Zero();  // joint point in world coordinates at creation
  Vec3 axis = Vec3::UnitX();  // the spring's local x (member axis) in world coordinates
  SpringStiffness stiffness;
  double damping_ratio = 0.0;  // per mode, c = 2 zeta sqrt(m_eff k)
  std::int32_t member = -1;    // member whose section this spring represents
  SpringRole role = SpringRole::kInternal;
};

class ConnectSprings {
 public:
  Result<std::uint32_t> add(const BodyStore& bodies, const ConnectSpringDesc& desc);
  std::size_t size() const { return a.size(); }
  bool empty() const { return a.empty(); }

  // Adds the spring forces and torques to `force` / `torque` (indexed like the bodies) and records
  // per-spring forces, from the bodies' current positions and orientations (total kinematics:
  // any rotation). Also keeps each spring's tangent at this configuration for compute_increment.
  void compute(const BodyStore& bodies, std::vector<Vec3>& force, std::vector<Vec3>& torque);
  // The same for springs [begin, end) only (two threads share the frame's inner loop).
  void compute(const BodyStore& bodies, std::vector<Vec3>& force, std::vector<Vec3>& torque,
               std::size_t begin, std::size_t end);

  // The same forces for small motions since the last compute(): the springs linearised about the
  // configuration compute() saw (frames, arms and levers held), with each body's displacement
  // `dx` and rotation `dtheta` since then (indexed like the bodies; anchors zero) and its current
  // velocities. Exact to first order in the motion since compute(); the frame's inner steps
  // (integrate/sub_cycler.h) call compute() once per outer step and this in between, where a
  // body turns by micro-radians. `record`: also store the per-spring results (for the loads).
  void compute_increment(const BodyStore& bodies, const std::vector<Vec3>& dx,
                         const std::vector<Vec3>& dtheta, std::vector<Vec3>& force,
                         std::vector<Vec3>& torque, bool record, std::size_t begin = 0,
                         std::size_t end = static_cast<std::size_t>(-1));

  // Upper bound on the highest natural frequency of the spring network (Gershgorin's circle
  // theorem on M^-1/2 K M^-1/2, K linearised at the current configuration) [rad/s].
  double max_frequency(const BodyStore& bodies) const;
  // The highest natural frequency itself [rad/s]: the top eigenvalue of M^-1/2 K M^-1/2 (K
  // linearised at the current configuration, M with each body's full inertia tensor), solved
  // exactly for up to 400 bodies and by power iteration above that. Gershgorin's bound is
  // rigorous but 20-60 % high on a frame; this is what the time step uses.
  struct Mode {
    double frequency = 0.0;      // [rad/s]
    double damping_ratio = 0.0;  // of that mode, from the springs' dashpots
  };
  Mode highest_mode(const BodyStore& bodies, int iterations = 2000) const;

  double max_damping_ratio() const;
  // Elastic energy stored in the springs at the bodies' current configuration (total kinematics),
  // sum of (k u^2 + k_r theta^2) / 2 over the six components [J]: for energy checks.
  // `pending`: per body, a rotation not yet applied to its orientation (the frame's inner loop
  // turns bodies at its tangent renewals only, world/sub_cycler.h); empty: none.
  double elastic_energy(const BodyStore& bodies, const std::vector<Vec3>& pending = {}) const;

  // The results of the last compute() and its tangent (checkpoints); the definition is the
  // scene's and must match (checked by count).
  void save_state(ArchiveWriter& w) const;
  Status load_state(ArchiveReader& r);

  // ---- definition (hot) ----
  std::vector<std::uint32_t> a, b;
  std::vector<Vec3> arm_a, arm_b;  // joint point in body a / body b frame
  std::vector<Mat3> frame_a;       // spring frame (columns x, y, z) in body a's frame
  std::vector<SpringStiffness> stiffness;
  std::vector<SpringStiffness> damping;  // dashpot coefficients per mode, same layout
  // ---- cold ----
  std::vector<std::int32_t> member;
  std::vector<SpringRole> role;
  std::vector<double> damping_ratio;

  // ---- results of the last compute() ----
  std::vector<Vec3> point;         // current joint point (world)
  std::vector<Mat3> frame;         // current spring frame (world, columns = local axes)
  std::vector<Vec3> local_force;   // on body b, spring frame: (axial N, shear y, shear z)
  std::vector<Vec3> local_moment;  // on body b, spring frame: (torsion, bending y, bending z)
  std::vector<Vec3> force;         // on body b, world
  std::vector<Vec3> moment;        // couple on body b, world (without the force's lever arm)

 private:
  // the checkpointed state, listed once for both directions (core/state_archive.h)
  template <class Self, class A>
  static void visit(Self& self, A& a);
  std::vector<Quat> rest_q_;   // q_a^-1 q_b at creation
  std::vector<Quat> frame_q_;  // frame_a as a quaternion
  // The tangent at the last compute(), in world axes: arms to the attachment points, levers to
  // the force's point, the elastic force and moment there, and the four stiffness and dashpot
  // tensors F diag(k) F^T (symmetric: 6 numbers each), so an inner step needs no frame change.
  struct Sym3 {
    double xx, yy, zz, xy, xz, yz;
    static Sym3 of(const Mat3& f, const Vec3& d);
    Vec3 operator*(const Vec3& v) const {
      return Vec3(xx * v.x() + xy * v.y() + xz * v.z(), xy * v.x() + yy * v.y() + yz * v.z(),
                  xz * v.x() + yz * v.y() + zz * v.z());
    }
  };
  struct Tangent {
    Vec3 arm_a, arm_b, lever_a, lever_b, force, moment;
    Sym3 kt, ct, kr, cr;
  };
  std::vector<Tangent> tangent_;
};

}  // namespace sabodem
