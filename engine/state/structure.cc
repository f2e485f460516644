#include "sabodem/engine/state/structure.h"

namespace sabodem {

const char* to_string(MemberKind k) {
  switch (k) {
    case MemberKind::kUpstreamColumn:
      return "upstream_column";
    case MemberKind::kDownstreamColumn:
      return "downstream_column";
    case MemberKind::kBeam:
      return "beam";
    case MemberKind::kStrut:
      return "strut";
    case MemberKind::kBrace:
      return "brace";
    case MemberKind::kOther:
      return "other";
  }
  return "other";
}

}  // namespace sabodem
