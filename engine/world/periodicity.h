// Optional periodic boundary along x (the peer benchmark's chute is periodic in x; the flume is
// not).
#pragma once

#include <cmath>

#include "engine/core/math.h"

namespace sabodem {

struct Periodicity {
  double length_x = 0.0;  // 0: not periodic
  double origin_x = 0.0;

  bool periodic() const { return length_x > 0.0; }
  Vec3 min_image(Vec3 d) const {
    if (length_x > 0.0) d.x() -= length_x * std::nearbyint(d.x() / length_x);
    return d;
  }
  void wrap(Vec3& x) const {
    if (length_x > 0.0) {
      x.x() -= length_x * std::floor((x.x() - origin_x) / length_x);
    }
  }
};

}  // namespace sabodem
