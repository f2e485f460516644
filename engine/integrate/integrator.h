// Time integration: central differences (leapfrog) for translation, the same for angular momentum.
// Velocities are stored at half steps; forces at step n use velocities at n - 1/2, which gives the
// stability limit dt_c = 2/w0 (sqrt(1 + h^2) - h) for a spring-dashpot of damping ratio h.
//
// Rotation of a body with unequal principal inertias (a cylinder) keeps the world-frame angular
// momentum L as the integrated quantity: L += torque dt is exact when the torque is zero, so free
// precession conserves L to round-off. The orientation is then turned with the angular velocity
// at the mid-rotation (implicit midpoint, one fixed-point pass), second-order accurate.
//
// The same pass that moves the bodies also does two cheap bookkeeping jobs that would otherwise
// each need a loop over all bodies: the work of the body forces (for the energy budget) and the
// neighbour-list check (has any body moved half the skin since the last build?).
#pragma once

#include <cstdint>
#include <vector>

#include "sabodem/engine/state/body_store.h"
#include "sabodem/engine/state/periodicity.h"

namespace sabodem {

enum class RotationMethod : std::uint8_t { kQuaternion = 0, kPostureMatrix = 1 };

struct IntegrationInputs {
  double dt = 0.0;
  RotationMethod method = RotationMethod::kQuaternion;
  Periodicity periodic;
  // Boulders are spheres: their orientation enters no force, so it is integrated only on request
  // (for output). Structure bodies always carry theirs.
  bool boulder_orientation = false;
  const std::vector<Vec3>* body_force = nullptr;  // non-contact forces, for their work
  const std::vector<Vec3>* body_torque = nullptr;
  const std::vector<Vec3>* reference_position = nullptr;  // at the last neighbour build
  const std::vector<Vec3>* reference_axis = nullptr;
  double rebuild_distance = 0.0;  // half the skin
};

struct IntegrationStats {
  double kinetic_energy = 0.0;
  double work = 0.0;         // positive work of body forces over the step, clipped per pass
  bool rebuild_due = false;  // some body moved more than rebuild_distance
  bool non_finite = false;
  std::uint32_t non_finite_body = 0;  // the lowest index of a non-finite body
  void note_non_finite(std::uint32_t i) {
    if (!non_finite || i < non_finite_body) non_finite_body = i;
    non_finite = true;
  }
};
void merge(IntegrationStats& into, const IntegrationStats& from);

// How a boulder steps this outer step (world.cc, integrate/sub_cycler.h).
enum class StepClass : std::uint8_t {
  kOuter = 0,    // the outer step, with the boulders
  kInner = 1,    // the inner steps, with the structure (sub_cycler)
  kDemoted = 2,  // back to the outer step this step: its velocity moves from the inner step's
                 // half-step level to the outer one's
};

// Moves one body by one step of in.dt (any shape; the single-rate path and the structure's
// single inner step), accumulating into `stats` and the work into `work`.
void integrate_body(BodyStore& bodies, const IntegrationInputs& in, std::size_t i,
                    IntegrationStats& stats, double& work);

// Moves boulders [begin, end) of class kOuter or kDemoted by one outer step (in.dt), skipping
// kInner ones. `inner_dt` is the inner step (for demoted boulders). Kinetic energy and work are
// summed per reduction block into `block_energy` / `block_work` (indexed by block_of), so that
// the totals do not depend on how the range was split.
IntegrationStats integrate_boulders(BodyStore& bodies, const IntegrationInputs& in,
                                    std::size_t begin, std::size_t end,
                                    const std::vector<StepClass>& step_class, double inner_dt,
                                    std::size_t block_size, std::vector<double>& block_energy,
                                    std::vector<double>& block_work);

// Quaternion or posture-matrix update of a body's orientation by the rotation vector `turn`
// (also refreshes the rotation matrix and the axis column).
void turn_body(BodyStore& bodies, std::size_t i, const Vec3& turn, RotationMethod method);

}  // namespace sabodem
