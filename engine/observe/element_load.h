// What one structure element carries at an instant, for the pictures a designer looks at (the
// results' VTK files colour the dam by it): the boulders' contact force on the element (Eq. 20's
// p_kj summed) and, at the element's most stressed connect spring, the spring's axial force and
// bending moment with the stresses they give in the pipe section. Member values (structure_loads.h)
// take the worst over a member; these keep the place along it.
#pragma once

#include <cstdint>
#include <vector>

#include "sabodem/engine/bonds/connect_springs.h"
#include "sabodem/engine/core/math.h"
#include "sabodem/engine/state/body_store.h"
#include "sabodem/engine/state/structure.h"

namespace sabodem {

// Extreme-fibre stresses of a circular pipe (or solid rod) under an axial force and a bending
// moment: sigma = N/A + M/W. The axial part keeps its sign (tension positive), the bending part
// is the magnitude at the outer fibre, the maximum adds their magnitudes (the fibre where both
// pull or both push the same way). A section with no area or modulus gives zeros.
struct SectionStress {
  double axial_pa = 0.0;    // N / A, tension positive
  double bending_pa = 0.0;  // |M| / W
  double max_pa = 0.0;      // |N| / A + |M| / W
};
SectionStress section_stress(const PipeSection& section, double axial_n, double bending_nm);

struct ElementLoad {
  std::int32_t member = -1;  // index into Structure::members; -1: no member owns it
  MemberKind member_kind = MemberKind::kOther;
  Vec3 contact = Vec3::Zero();  // boulders' contact force on the element, world [N]
  // at the element's connect spring with the largest max stress (0 when no spring touches it)
  double axial_n = 0.0;     // tension positive
  double bending_nm = 0.0;  // resultant of the two bending moments, >= 0
  SectionStress stress;
  double utilisation = 0.0;  // stress.max_pa / yield stress of the spring's member (0: no yield)
};

// One entry per body (anchors and boulders stay default). A spring's section is the member it
// represents (ConnectSprings::member), else the element's own member. `contact` is indexed like
// the bodies (ContactLoads::element); shorter means no contact force on the rest.
std::vector<ElementLoad> element_loads(const Structure& structure, const BodyStore& bodies,
                                       const ConnectSprings& springs,
                                       const std::vector<Vec3>& contact);

}  // namespace sabodem
