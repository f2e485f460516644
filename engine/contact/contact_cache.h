// Candidate pairs from the broad phase, one list per pair type (so each type runs its own kernel
// with no per-pair dispatch), and the persistent per-pair spring history. History is keyed by the
// bodies' stable ids and survives neighbour rebuilds and boulder removal.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "engine/contact/linear_spring_dashpot.h"
#include "engine/core/math.h"

namespace sabodem {

class BodyStore;

struct PairList {
  std::vector<std::uint32_t> a;  // the sphere
  std::vector<std::uint32_t> b;  // other body, or plane index for sphere-plane pairs
  std::vector<Vec3> shear;       // tangential spring history
  std::vector<Vec3> roll;        // rolling spring history
  std::vector<std::uint8_t> touching;
  std::vector<Dashpots> dashpots;  // per pair, set after each rebuild (contact_solver.h)

  std::size_t size() const { return a.size(); }
  void clear();
  void push(std::uint32_t ia, std::uint32_t ib);
};

enum class PairType : std::uint8_t {
  kSphereSphere = 0,    // two boulders
  kSphereCylinder = 1,  // a boulder and a cylindrical element
  kSpherePlane = 2,     // a boulder and a plane
  kSphereNode = 3,      // a boulder and a spherical structure element (a joint sphere)
};

class ContactCache {
 public:
  PairList sphere_sphere;    // boulder - boulder
  PairList sphere_cylinder;  // boulder - cylindrical element
  PairList sphere_plane;     // boulder - plane
  PairList sphere_node;      // boulder - spherical structure element

  // Before the lists are rebuilt (and before boulders are removed): remember the history of
  // every touching pair under its stable key.
  void save_history(const BodyStore& bodies);
  // After the lists are rebuilt: give each pair the history it had, or a fresh one.
  void restore_history(const BodyStore& bodies);
  std::size_t touching_count() const;

 private:
  struct Saved {
    Vec3 shear;
    Vec3 roll;
  };
  std::unordered_map<std::uint64_t, Saved> saved_[4];
};

}  // namespace sabodem
