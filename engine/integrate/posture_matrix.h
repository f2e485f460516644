// The reference paper's posture-matrix update (its Eqs. 2-3), kept as a selectable rotation method
// so that it can be compared with unit quaternions.
//
// Reading of Eq. 2: each axis vector a = (x, y, z) is turned by the three planar rotations of the
// increment du = omega dt, each applied to a(t), and the three changes are summed:
//   x' = x + [l_xy cos(phi + du_z) - x] + [l_zx sin(psi + du_y) - x]
//   y' = y + [l_yz cos(chi + du_x) - y] + [l_xy sin(phi + du_z) - y]
//   z' = z + [l_zx cos(psi + du_y) - z] + [l_yz sin(chi + du_x) - z]
// with phi = atan2(y, x), chi = atan2(z, y), psi = atan2(x, z) and l the projected lengths. As
// printed, Eq. 2a adds whole projections to x(t) (three times the vector for du = 0) and uses du_x
// in the xy term; the bracketed increments and du_z are the reading that reduces to an exact
// rotation when only one component of du is non-zero. atan2 replaces atan(y/x) to keep the
// quadrant. Then a_x and a_y are normalised (Eq. 3a-b) and a_z = a_x x a_y (Eq. 3c). The method is
// first order and does not keep a_x and a_y orthogonal; the verification suite measures its drift.
#pragma once

#include "sabodem/engine/core/math.h"

namespace sabodem {

// A has rows a_x, a_y, a_z (the body axes in world coordinates), i.e. A = R^T.
Mat3 posture_matrix_update(const Mat3& a, const Vec3& du);

}  // namespace sabodem
