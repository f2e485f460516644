// What a narrow-phase kernel reports about one touching pair. Arms are measured from each body's
// centre to the common contact point (the middle of the overlap), so that equal and opposite
// forces at that one point conserve angular momentum exactly.
#pragma once

#include <cstdint>

#include "sabodem/engine/core/math.h"

namespace sabodem {

enum class ContactFeature : std::uint8_t {
  kSurface,    // sphere, plane face, or cylinder mantle
  kCapFace,    // flat end cap of a free cylinder end
  kCapRim,     // rim circle of a free cylinder end
  kNodeStart,  // rounded joint at a cylinder's -x end (shared with other cylinders)
  kNodeEnd,    // rounded joint at a cylinder's +x end
  kEdge,       // edge or corner of a finite plane rectangle
};

struct ContactGeometry {
  Vec3 normal;     // unit, from body b towards body a (a is always the sphere)
  double overlap;  // > 0 [m]
  Vec3 arm_a;      // contact point - centre of a
  Vec3 arm_b;      // contact point - centre of b (unused for static planes)
  ContactFeature feature = ContactFeature::kSurface;
};

}  // namespace sabodem
