#include "sabodem/engine/narrow_phase/joint_table.h"

#include <algorithm>
#include <cmath>

namespace sabodem {

void JointTable::build(const BodyStore& b) {
  int nodes = 0;
  for (std::size_t i = 0; i < b.size(); ++i)
    nodes = std::max({nodes, b.node_start[i] + 1, b.node_end[i] + 1});
  std::vector<std::uint32_t> count(static_cast<std::size_t>(nodes), 0);
  has_sphere_.assign(static_cast<std::size_t>(nodes), 0);
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (b.shape[i] == Shape::kSphere) {
      if (b.node_start[i] >= 0) has_sphere_[b.node_start[i]] = 1;
      continue;
    }
    if (b.node_start[i] >= 0) ++count[b.node_start[i]];
    if (b.node_end[i] >= 0) ++count[b.node_end[i]];
  }
  offset_.assign(static_cast<std::size_t>(nodes) + 1, 0);
  for (int k = 0; k < nodes; ++k) offset_[k + 1] = offset_[k] + count[k];
  element_.assign(offset_.back(), 0);
  std::vector<std::uint32_t> fill(offset_.begin(), offset_.end() - 1);
  // ascending body index: the owner (first entry) is the lowest index, independent of order of
  // joint declaration
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (b.shape[i] == Shape::kSphere) continue;
    if (b.node_start[i] >= 0) element_[fill[b.node_start[i]]++] = static_cast<std::uint32_t>(i);
    if (b.node_end[i] >= 0 && b.node_end[i] != b.node_start[i])
      element_[fill[b.node_end[i]]++] = static_cast<std::uint32_t>(i);
  }
}

bool JointTable::beside_a_mantle(const BodyStore& b, int node, const Vec3& x) const {
  for (std::uint32_t k = offset_[node]; k < offset_[node + 1]; ++k) {
    const std::uint32_t e = element_[k];
    const double t = (x - b.position[e]).dot(b.axis[e]);
    if (std::abs(t) < b.half_length[e]) return true;
  }
  return false;
}

bool JointTable::accepts_node_contact(const BodyStore& b, int node, std::uint32_t cyl,
                                      const Vec3& x) const {
  if (node < 0 || static_cast<std::size_t>(node) + 1 >= offset_.size()) return true;
  if (has_sphere_[node]) return false;  // the spherical element is the node
  const std::uint32_t begin = offset_[node];
  if (begin == offset_[node + 1] || element_[begin] != cyl) return false;  // not the owner
  return !beside_a_mantle(b, node, x);
}

bool JointTable::accepts_sphere_contact(const BodyStore& b, int node, const Vec3& x) const {
  if (node < 0 || static_cast<std::size_t>(node) + 1 >= offset_.size()) return true;
  return !beside_a_mantle(b, node, x);
}

}  // namespace sabodem
