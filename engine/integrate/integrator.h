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

#include "engine/world/body_store.h"
#include "engine/world/periodicity.h"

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
  double work = 0.0;         // positive work of body forces over the step, clipped per step
  bool rebuild_due = false;  // some body moved more than rebuild_distance
  bool non_finite = false;
  std::uint32_t non_finite_body = 0;
};

// Moves bodies [begin, end) (all of them by default).
IntegrationStats integrate(BodyStore& bodies, const IntegrationInputs& in, std::size_t begin = 0,
                           std::size_t end = static_cast<std::size_t>(-1));

}  // namespace sabodem
