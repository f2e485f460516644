// What the dam builder knows about the structure and the load evaluation needs: which elements
// make up which member, the member's section and material. Cold metadata, never read by a step.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sabodem/engine/core/math.h"
#include "sabodem/engine/state/pipe_section.h"

namespace sabodem {

enum class MemberKind : std::uint8_t {
  kUpstreamColumn = 0,
  kDownstreamColumn = 1,
  kBeam = 2,   // horizontal, across the flow (ties the columns of one face)
  kStrut = 3,  // horizontal, along the flow (ties the upstream face to the downstream face)
  kBrace = 4,  // diagonal
  kOther = 5,
};
const char* to_string(MemberKind k);

struct Member {
  std::string name;
  MemberKind kind = MemberKind::kOther;
  PipeSection section;
  double yield_stress_pa = 0.0;         // 0: utilisation not evaluated
  Vec3 axis = Vec3::UnitX();            // unit, from the member's first node to its last
  std::vector<std::uint32_t> elements;  // body indices (cylinders, and joint spheres it owns)
};

struct Structure {
  std::vector<Member> members;
  Vec3 load_direction = Vec3::UnitX();  // unit; loads are reported along it (the flow direction)
  bool empty() const { return members.empty(); }
};

}  // namespace sabodem
