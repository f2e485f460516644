// The section of a pipe (or a solid rod) and the six stiffnesses of a connect spring over a
// length of it: value types the structure's metadata (state/structure.h), the connect springs
// (bonds/) and the load evaluation (observe/) all read, so they sit with the state every stage
// reads.
#pragma once

#include "sabodem/engine/core/math.h"

namespace sabodem {

// Six stiffnesses, diagonal in the spring's local frame (x = member axis).
struct SpringStiffness {
  double axial = 0.0;      // [N/m]
  double shear_y = 0.0;    // [N/m]
  double shear_z = 0.0;    // [N/m]
  double torsion = 0.0;    // [N m/rad]
  double bending_y = 0.0;  // [N m/rad], about local y
  double bending_z = 0.0;  // [N m/rad], about local z

  Vec3 translational() const { return Vec3(axial, shear_y, shear_z); }
  Vec3 rotational() const { return Vec3(torsion, bending_y, bending_z); }
  static SpringStiffness from(const Vec3& t, const Vec3& r) {
    return {t.x(), t.y(), t.z(), r.x(), r.y(), r.z()};
  }
};

// Stiffness of a pipe (or solid rod when inner_diameter = 0) of the given length, Timoshenko
// shear coefficient for a thin-walled/solid circular section included.
struct PipeSection {
  double youngs_modulus = 0.0;  // E [Pa]
  double shear_modulus = 0.0;   // G [Pa]
  double outer_diameter = 0.0;  // [m]
  double inner_diameter = 0.0;  // [m]

  double area() const;
  double second_moment() const;      // I [m^4]
  double polar_moment() const;       // J [m^4]
  double section_modulus() const;    // W = I / (D/2) [m^3]
  double shear_coefficient() const;  // kappa (Cowper 1966 for hollow circular sections)
  SpringStiffness spring_over(double length) const;
};

}  // namespace sabodem
