#include "sabodem/engine/contact/contact_cache.h"

namespace sabodem {
namespace {
std::uint64_t key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
}
constexpr PairKind kKinds[kPairKinds] = {PairKind::kBoulderBoulder, PairKind::kBoulderPlane,
                                         PairKind::kBoulderCylinder, PairKind::kBoulderNode};
}  // namespace

void ContactCache::clear() {
  std::apply(
      [](auto&... s) {
        (..., [&] {
          for (auto& l : s.lists) l.clear();
        }());
      },
      sets_);
}

void ContactCache::save_history(const BodyStore& bodies) {
  for_each_law_index([&](auto law) {
    constexpr std::size_t I = decltype(law)::value;
    auto& set = std::get<I>(sets_);
    auto& saved = std::get<I>(saved_);
    for (PairKind kind : kKinds) {
      auto& map = saved.map[static_cast<int>(kind)];
      map.clear();
      const auto& l = set[kind];
      for (std::size_t p = 0; p < l.size(); ++p) {
        if (!l.touching[p]) continue;
        const std::uint32_t ka = bodies.id[l.a[p]];
        const std::uint32_t kb = kind == PairKind::kBoulderPlane ? l.b[p] : bodies.id[l.b[p]];
        // boulder pairs may come back in the other order: store them canonically (lower id
        // first), with the history seen from the lower id, and flip on restore
        if (kind == PairKind::kBoulderBoulder && kb < ka) {
          map.emplace(key(kb, ka), l.history[p].flipped());
        } else {
          map.emplace(key(ka, kb), l.history[p]);
        }
      }
    }
  });
}

void ContactCache::restore_history(const BodyStore& bodies) {
  for_each_law_index([&](auto law) {
    constexpr std::size_t I = decltype(law)::value;
    auto& set = std::get<I>(sets_);
    const auto& saved = std::get<I>(saved_);
    for (PairKind kind : kKinds) {
      const auto& map = saved.map[static_cast<int>(kind)];
      if (map.empty()) continue;
      auto& l = set[kind];
      for (std::size_t p = 0; p < l.size(); ++p) {
        const std::uint32_t ka = bodies.id[l.a[p]];
        const std::uint32_t kb = kind == PairKind::kBoulderPlane ? l.b[p] : bodies.id[l.b[p]];
        const bool flip = kind == PairKind::kBoulderBoulder && kb < ka;
        auto it = map.find(flip ? key(kb, ka) : key(ka, kb));
        if (it == map.end()) continue;
        l.history[p] = flip ? it->second.flipped() : it->second;
        l.touching[p] = 1;
      }
    }
  });
}

std::size_t ContactCache::touching_count() const {
  std::size_t n = 0;
  for (PairKind kind : kKinds)
    for_each_list(kind, [&](const auto& l) {
      for (auto t : l.touching) n += t;
    });
  return n;
}

std::size_t ContactCache::size(PairKind kind) const {
  std::size_t n = 0;
  for_each_list(kind, [&](const auto& l) { n += l.size(); });
  return n;
}

template <class Self, class A>
void ContactCache::visit(Self& self, A& a) {
  a.section("contacts");
  std::apply(
      [&](auto&... set) {
        auto one = [&](auto& s) {
          for (auto& l : s.lists) {
            a.io(l.a, "a pair list");
            a.io(l.b, "a pair list");
            a.io(l.slot, "a pair list");
            a.io(l.history, "the pair histories");
            a.io(l.coeff, "the pair coefficients");
            a.io(l.touching, "the touching flags");
            a.io(l.first, "a pair index");
            const std::size_t n = l.a.size();
            if constexpr (A::kReading)
              if (a.ok() && (l.b.size() != n || l.slot.size() != n || l.history.size() != n ||
                             l.coeff.size() != n || l.touching.size() != n))
                a.fail(Error{ErrorCode::kInvalidArgument,
                             "checkpoint: pair columns of different lengths", "checkpoint"});
          }
        };
        (one(set), ...);
      },
      self.sets_);
}

void ContactCache::save_state(ArchiveWriter& w) const {
  visit(*this, w);
}

Status ContactCache::load_state(ArchiveReader& r) {
  visit(*this, r);
  return r.status();
}

}  // namespace sabodem
