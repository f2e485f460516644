// Joint nodes where cylindrical elements meet (inside a member, and where members meet). A sphere
// near a joint is close to the ends of several elements at once; to feel the joint exactly once,
// a node contact is reported only by the node's owner (its first element), and only when the
// sphere is beyond the ends of *all* elements at that node. When it projects onto the mantle of
// one of them, that mantle contact is the one that counts, and it is never closer than the node
// (the node is an end point of that element's axis segment).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/core/math.h"
#include "engine/world/body_store.h"

namespace sabodem {

class JointTable {
 public:
  // Reads node_start / node_end of the store's cylinders.
  void build(const BodyStore& bodies);
  bool empty() const { return offset_.size() <= 1; }

  // Whether cylinder `cyl` should report a node contact at `node` for a sphere at `x`.
  bool accepts_node_contact(const BodyStore& bodies, int node, std::uint32_t cyl,
                            const Vec3& x) const;

 private:
  std::vector<std::uint32_t> offset_{0};  // CSR: elements of node k in [offset_[k], offset_[k+1])
  std::vector<std::uint32_t> element_;
};

}  // namespace sabodem
