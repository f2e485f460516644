// Load evaluation of the reference paper (Eqs. 20-23) at one instant.
//
//  Eq. 20  P_j  = sum_k p_kj: boulder contact forces on element j (recorded by the contact stage).
//  Eq. 21  P_Sj = S_1j - S_2j: the difference of the shear forces at element j's two tips, i.e.
//          the connect-spring forces on j perpendicular to j's axis, with the sign of a load.
//  Eq. 22  P_Nj = N_1j - N_2j: the same along j's axis.
//  Eq. 23  P_T  = sum_i S_Bi: the shear of the base supports (and, for a dam hung from the trestle,
//          the load-cell spring, which is what the experiment measured).
// Member values sum their elements. Horizontal loads are components along the structure's
// load direction (the flow direction), positive downstream. In quasi-static equilibrium
// Eq. 20 summed over all elements equals Eq. 23 less the weight/drag carried by the supports;
// Eq. 21 counts a spring force as a load on one element and as an axial force on another where
// members meet at an angle, so it differs from both where load passes through joints (docs/dam.md).
#pragma once

#include <cstdint>
#include <vector>

#include "sabodem/engine/bonds/connect_springs.h"
#include "sabodem/engine/observe/structure_loads.h"
#include "sabodem/engine/state/body_store.h"
#include "sabodem/engine/state/structure.h"

namespace sabodem {

// Self-weight is taken out of every load, as the experiment's load cell was tared with the dam in
// place: what is reported is the load from debris and water.
class LoadEvaluator {
 public:
  void prepare(const Structure& structure, const ConnectSprings& springs, const BodyStore& bodies,
               const Vec3& gravity);
  void evaluate(const Structure& structure, const BodyStore& bodies, const ConnectSprings& springs,
                const std::vector<Vec3>& element_contact_force, StructureLoads& out) const;
  bool has_load_cell() const { return has_load_cell_; }
  // The load cell's force alone (StructureLoads::load_cell_n), cheap enough for every step: the
  // load-cell springs only.
  double load_cell_n(const Structure& structure, const ConnectSprings& springs) const;

 private:
  struct Incidence {
    std::uint32_t spring;
    std::uint32_t element;
    double sign;  // +1: the element is body b of the spring, -1: body a
  };
  std::vector<std::vector<Incidence>> member_springs_;  // springs acting on each member's elements
  std::vector<std::vector<std::uint32_t>> member_own_;  // springs representing each member
  std::vector<Vec3> member_weight_;                     // per member, world frame
  Vec3 weight_ = Vec3::Zero();                          // whole structure
  bool has_support_ = false, has_load_cell_ = false;
  std::vector<std::uint32_t> load_cell_springs_;
};

}  // namespace sabodem
