#include "engine/contact/contact_cache.h"

#include "engine/world/body_store.h"

namespace sabodem {
namespace {
std::uint64_t key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
}
}  // namespace

void PairList::clear() {
  a.clear();
  b.clear();
  shear.clear();
  roll.clear();
  touching.clear();
  dashpots.clear();
}

void PairList::push(std::uint32_t ia, std::uint32_t ib) {
  a.push_back(ia);
  b.push_back(ib);
  shear.emplace_back(Vec3::Zero());
  roll.emplace_back(Vec3::Zero());
  touching.push_back(0);
  dashpots.emplace_back();
}

void ContactCache::save_history(const BodyStore& bodies) {
  PairList* lists[4] = {&sphere_sphere, &sphere_cylinder, &sphere_plane, &sphere_node};
  for (int t = 0; t < 4; ++t) {
    auto& map = saved_[t];
    map.clear();
    const PairList& l = *lists[t];
    for (std::size_t p = 0; p < l.size(); ++p) {
      if (!l.touching[p]) continue;
      const std::uint32_t ka = bodies.id[l.a[p]];
      const std::uint32_t kb = t == 2 ? l.b[p] : bodies.id[l.b[p]];
      // sphere-sphere pairs may come back in the other order: store them canonically (lower id
      // first), with the history seen from the lower id, and flip on restore
      if (t == 0 && kb < ka) {
        map.emplace(key(kb, ka), Saved{-l.shear[p], -l.roll[p]});
      } else {
        map.emplace(key(ka, kb), Saved{l.shear[p], l.roll[p]});
      }
    }
  }
}

void ContactCache::restore_history(const BodyStore& bodies) {
  PairList* lists[4] = {&sphere_sphere, &sphere_cylinder, &sphere_plane, &sphere_node};
  for (int t = 0; t < 4; ++t) {
    const auto& map = saved_[t];
    if (map.empty()) continue;
    PairList& l = *lists[t];
    for (std::size_t p = 0; p < l.size(); ++p) {
      const std::uint32_t ka = bodies.id[l.a[p]];
      const std::uint32_t kb = t == 2 ? l.b[p] : bodies.id[l.b[p]];
      const bool flip = t == 0 && kb < ka;
      auto it = map.find(flip ? key(kb, ka) : key(ka, kb));
      if (it == map.end()) continue;
      l.shear[p] = flip ? Vec3(-it->second.shear) : it->second.shear;
      l.roll[p] = flip ? Vec3(-it->second.roll) : it->second.roll;
      l.touching[p] = 1;
    }
  }
}

std::size_t ContactCache::touching_count() const {
  std::size_t n = 0;
  for (const PairList* l : {&sphere_sphere, &sphere_cylinder, &sphere_plane, &sphere_node})
    for (auto t : l->touching) n += t;
  return n;
}

}  // namespace sabodem
