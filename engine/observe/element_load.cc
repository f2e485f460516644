#include "sabodem/engine/observe/element_load.h"

#include <cmath>

namespace sabodem {

SectionStress section_stress(const PipeSection& section, double axial_n, double bending_nm) {
  SectionStress s;
  const double area = section.area();
  const double w = section.section_modulus();
  if (!(area > 0.0) || !(w > 0.0)) return s;
  s.axial_pa = axial_n / area;
  s.bending_pa = std::abs(bending_nm) / w;
  // the same operations as LoadEvaluator's member maximum, so the two agree to the bit
  s.max_pa = std::abs(axial_n) / area + std::abs(bending_nm) / w;
  return s;
}

std::vector<ElementLoad> element_loads(const Structure& st, const BodyStore& b,
                                       const ConnectSprings& sp, const std::vector<Vec3>& contact) {
  std::vector<ElementLoad> out(b.size());
  for (std::size_t m = 0; m < st.members.size(); ++m)
    for (std::uint32_t e : st.members[m].elements)
      if (e < out.size()) {
        out[e].member = static_cast<std::int32_t>(m);
        out[e].member_kind = st.members[m].kind;
      }
  for (std::size_t i = 0; i < out.size() && i < contact.size(); ++i)
    if (b.kind[i] == BodyKind::kStructure) out[i].contact = contact[i];
  const auto member_at = [&](std::int32_t m) -> const Member* {
    return m >= 0 && static_cast<std::size_t>(m) < st.members.size() ? &st.members[m] : nullptr;
  };
  for (std::size_t s = 0; s < sp.size(); ++s) {
    // Tension positive whichever way the spring's x axis runs: the frame builder lays a member's
    // springs along the member, so at its last node x points from b back to a.
    const Vec3 ab = b.position[sp.b[s]] - b.position[sp.a[s]];
    const double along = sp.frame[s].col(0).dot(ab);
    const double axial = along >= 0.0 ? -sp.local_force[s].x() : sp.local_force[s].x();
    const double moment = std::hypot(sp.local_moment[s].y(), sp.local_moment[s].z());
    for (std::uint32_t e : {sp.a[s], sp.b[s]}) {
      if (e >= out.size() || b.kind[e] != BodyKind::kStructure) continue;
      ElementLoad& el = out[e];
      const Member* mem = member_at(sp.member[s]);
      if (!mem) mem = member_at(el.member);
      if (!mem) continue;
      const SectionStress ss = section_stress(mem->section, axial, moment);
      if (ss.max_pa <= el.stress.max_pa) continue;  // an unloaded spring leaves zeros
      el.axial_n = axial;
      el.bending_nm = moment;
      el.stress = ss;
      el.utilisation = mem->yield_stress_pa > 0.0 ? ss.max_pa / mem->yield_stress_pa : 0.0;
    }
  }
  return out;
}

}  // namespace sabodem
