// A multi-sphere grain's shape, as a boulder source emits it and the grain bonds join it: a value
// type of the state (state/boulder_source.h), below the bonds that read it.
#pragma once

namespace sabodem {

// The shape of the grains a source emits: how many spheres, how far apart (scene/boulder_feed.h).
struct GrainShape {
  int members = 1;            // 1: a plain sphere, no bonds
  double aspect_ratio = 1.0;  // (centre spacing + member diameter) / member diameter
};

}  // namespace sabodem
