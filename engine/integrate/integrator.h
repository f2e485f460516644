// Time integration: central differences (leapfrog) for translation, the same for angular momentum.
// Velocities are stored at half steps; forces at step n use velocities at n - 1/2, which gives the
// stability limit dt_c = 2/w0 (sqrt(1 + h^2) - h) for a spring-dashpot of damping ratio h.
//
// Rotation of a body with unequal principal inertias (a cylinder) keeps the world-frame angular
// momentum L as the integrated quantity: L += torque dt is exact when the torque is zero, so free
// precession conserves L to round-off. The orientation is then turned with the angular velocity
// at the mid-rotation (implicit midpoint, one fixed-point pass), second-order accurate.
#pragma once

#include <cstdint>

#include "engine/world/body_store.h"
#include "engine/world/periodicity.h"

namespace sabodem {

enum class RotationMethod : std::uint8_t { kQuaternion = 0, kPostureMatrix = 1 };

struct IntegrationStats {
  double kinetic_energy = 0.0;
  bool non_finite = false;
  std::uint32_t non_finite_body = 0;
};

IntegrationStats integrate(BodyStore& bodies, double dt, RotationMethod method,
                           const Periodicity& periodic);

}  // namespace sabodem
