// Joint nodes where cylindrical elements meet (inside a member, and where members meet). A sphere
// near a joint is close to the ends of several elements at once; to feel the joint exactly once,
// a node contact is reported only by the node's owner (its first element), and only when the
// sphere is beyond the ends of *all* elements at that node. When it projects onto the mantle of
// one of them, that mantle contact is the one that counts, and it is never closer than the node
// (the node is an end point of that element's axis segment).
//
// A node may carry a spherical element of the elements' radius (the paper's rigid joints where
// members end). Then the sphere is the node: no element reports a node contact there, and the
// sphere's own contact counts only when no element's mantle has the boulder (same rule).
#pragma once

#include <cstdint>
#include <vector>

#include "sabodem/engine/core/math.h"
#include "sabodem/engine/state/body_store.h"

namespace sabodem {

class JointTable {
 public:
  // Reads node_start / node_end of the store's cylinders.
  void build(const BodyStore& bodies);
  bool empty() const { return offset_.size() <= 1; }

  // Whether cylinder `cyl` should report a node contact at `node` for a sphere at `x`.
  bool accepts_node_contact(const BodyStore& bodies, int node, std::uint32_t cyl,
                            const Vec3& x) const;
  // Whether the spherical element at `node` should report a contact with a boulder at `x`.
  bool accepts_sphere_contact(const BodyStore& bodies, int node, const Vec3& x) const;

 private:
  bool beside_a_mantle(const BodyStore& bodies, int node, const Vec3& x) const;
  std::vector<std::uint8_t> has_sphere_;
  std::vector<std::uint32_t> offset_{0};  // CSR: elements of node k in [offset_[k], offset_[k+1])
  std::vector<std::uint32_t> element_;
};

}  // namespace sabodem
