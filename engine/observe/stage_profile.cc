#include "sabodem/engine/observe/stage_profile.h"

namespace sabodem {

const char* to_string(Stage s) {
  switch (s) {
    case Stage::kNeighbours:
      return "neighbours";
    case Stage::kForces:
      return "forces";
    case Stage::kStructure:
      return "structure";
    case Stage::kIntegrate:
      return "integrate";
    case Stage::kObserve:
      return "observe";
    case Stage::kCount:
      break;
  }
  return "?";
}

double StageProfile::total() const {
  double t = 0.0;
  for (double s : seconds_) t += s;
  return t;
}

}  // namespace sabodem
