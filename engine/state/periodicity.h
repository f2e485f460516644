// Optional periodic boundary along x (the peer benchmark's chute is periodic in x; the flume is
// not).
#pragma once

#include <cmath>

#include "sabodem/engine/core/math.h"

namespace sabodem {

struct Periodicity {
  double length_x = 0.0;  // 0: not periodic
  double origin_x = 0.0;

  bool periodic() const { return length_x > 0.0; }
  // Displacements between bodies are less than one period, so one correction suffices; a branch
  // is several times cheaper than nearbyint() in the pair loop.
  Vec3 min_image(Vec3 d) const {
    if (length_x > 0.0) {
      const double half = 0.5 * length_x;
      if (d.x() > half) {
        d.x() -= length_x;
      } else if (d.x() < -half) {
        d.x() += length_x;
      }
    }
    return d;
  }
  // A body moves far less than a period per step: one correction suffices.
  void wrap(Vec3& x) const {
    if (length_x > 0.0) {
      if (x.x() >= origin_x + length_x) {
        x.x() -= length_x;
      } else if (x.x() < origin_x) {
        x.x() += length_x;
      }
    }
  }
};

}  // namespace sabodem
