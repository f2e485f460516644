// libFuzzer target: a case file's text, as a client sends it (CaseSpec.case_json) or the CLI
// reads it, through the server's parser, the validation and, for small valid cases, the scene
// builder. None of them may crash, trip a sanitizer or throw: every bad case must come back as
// violations. A finding is whatever makes this function not return.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/engine/scene/case_settings.h"
#include "sabodem/server/case/case_mapping.h"

namespace {

// The fuzzer must stay at hundreds of inputs a second: a case the server would accept with a
// million boulders says nothing new about the builder that one with 200 does not, it only takes
// longer. The dam costs most: choosing the time step solves the frame's eigenproblem densely
// (ConnectSprings::highest_mode, cubic in the elements): about 1 s in this build for the 96
// elements of cases/demo-dam.json, and so near a minute, a false "timeout" finding, for the 390
// that the per-field limits alone would let through.
bool small_enough_to_build(const sabodem::CaseSettings& s) {
  if (s.boulders.count > 200) return false;
  // every thread is a WorkerTeam member started and joined per input
  if (s.numerics.threads > 2) return false;
  if (!s.has_dam) return true;
  const sabodem::DamSettings& d = s.dam;
  if (d.columns_per_face > 8 || d.column_elements > 20 || d.beam_elements > 8) return false;
  // validate_case's count (columns, beams and struts per level, top joints); fields are in range
  const long nc = d.columns_per_face;
  const long levels = static_cast<long>(d.beam_levels.size());
  const long elements =
      2 * nc * d.column_elements + levels * (2 * (nc - 1) + nc) * d.beam_elements + 2 * nc;
  return elements <= 100;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const sabodem::Result<sabodem::v1::Case> parsed = sabodem::server::parse_case_json(text);
  if (!parsed) return 0;
  sabodem::CaseSettings settings;
  const std::vector<sabodem::server::Violation> violations =
      sabodem::server::validate(*parsed, &settings);
  if (!violations.empty() || !small_enough_to_build(settings)) return 0;
  // A valid case may still fail to build (the time step is only checked on the built scene):
  // that is an error value, not a finding.
  const sabodem::Result<sabodem::Scene> scene = sabodem::build_case(settings);
  (void)scene;
  return 0;
}
