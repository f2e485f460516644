// Candidate pairs from the broad phase, one list per pair kind and contact law (so each list runs
// one kernel with no per-pair dispatch), and the persistent per-pair history. History is keyed by
// the bodies' stable ids and survives neighbour rebuilds, reordering and boulder removal.
//
// Order: boulder-boulder pairs have a < b and are grouped by a in ascending order, boulder-plane
// pairs likewise by their boulder; `first` gives each boulder's first pair. The step's threads
// rely on it: the order in which a body receives its pairs' forces is the list order, whatever
// the thread count (contact_solver.h).
#pragma once

#include <array>
#include <cstdint>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "sabodem/engine/contact/contact_laws.h"
#include "sabodem/engine/core/math.h"
#include "sabodem/engine/core/state_archive.h"
#include "sabodem/engine/state/body_store.h"

namespace sabodem {

enum class PairKind : std::uint8_t {
  kBoulderBoulder = 0,   // two boulders
  kBoulderPlane = 1,     // a boulder and a plane (b is the plane's index)
  kBoulderCylinder = 2,  // a boulder and a cylindrical element
  kBoulderNode = 3,      // a boulder and a spherical structure element (a joint sphere)
};
constexpr int kPairKinds = 4;

template <class Law>
struct PairList {
  std::vector<std::uint32_t> a;     // the boulder
  std::vector<std::uint32_t> b;     // the other body, or the plane index
  std::vector<std::uint16_t> slot;  // material pair in the law table
  std::vector<typename Law::History> history;
  std::vector<typename Law::Coefficients> coeff;  // set after each rebuild
  std::vector<std::uint8_t> touching;
  // boulder-boulder and boulder-plane lists: pairs of boulder i are [first[i - b0], first[i-b0+1])
  std::vector<std::uint32_t> first;

  std::size_t size() const { return a.size(); }
  void clear() {
    a.clear();
    b.clear();
    slot.clear();
    history.clear();
    coeff.clear();
    touching.clear();
    first.clear();
  }
  void push(std::uint32_t ia, std::uint32_t ib, std::uint16_t s) {
    a.push_back(ia);
    b.push_back(ib);
    slot.push_back(s);
    history.emplace_back();
    coeff.emplace_back();
    touching.push_back(0);
  }
  // The list's pairs grouped by a in ascending order: offsets per boulder of [b0, n).
  void index_by_first(std::size_t b0, std::size_t n) {
    first.assign(n - b0 + 1, 0);
    for (std::uint32_t i : a) ++first[i - b0 + 1];
    for (std::size_t k = 1; k < first.size(); ++k) first[k] += first[k - 1];
  }
};

template <class Law>
struct PairSet {
  std::array<PairList<Law>, kPairKinds> lists;
  PairList<Law>& operator[](PairKind k) { return lists[static_cast<int>(k)]; }
  const PairList<Law>& operator[](PairKind k) const { return lists[static_cast<int>(k)]; }
};

template <class Tuple>
struct PairSetsOf;
template <class... Laws>
struct PairSetsOf<std::tuple<Laws...>> {
  using type = std::tuple<PairSet<Laws>...>;
};

class ContactCache {
 public:
  template <class Law>
  PairSet<Law>& set() {
    return std::get<PairSet<Law>>(sets_);
  }
  template <class Law>
  const PairSet<Law>& set() const {
    return std::get<PairSet<Law>>(sets_);
  }
  template <std::size_t I>
  PairSet<LawAt<I>>& set_at() {
    return std::get<I>(sets_);
  }
  template <std::size_t I>
  const PairSet<LawAt<I>>& set_at() const {
    return std::get<I>(sets_);
  }
  // Calls f(list) for every pair list of the given kind, law by law.
  template <class F>
  void for_each_list(PairKind kind, F&& f) {
    std::apply([&](auto&... s) { (f(s[kind]), ...); }, sets_);
  }
  template <class F>
  void for_each_list(PairKind kind, F&& f) const {
    std::apply([&](const auto&... s) { (f(s[kind]), ...); }, sets_);
  }

  void clear();
  // Before the lists are rebuilt (and before boulders are removed or reordered): remember the
  // history of every touching pair under its stable key.
  void save_history(const BodyStore& bodies);
  // After the lists are rebuilt: give each pair the history it had, or a fresh one.
  void restore_history(const BodyStore& bodies);
  std::size_t touching_count() const;
  // Every list, with its histories and coefficients (checkpoints).
  void save_state(ArchiveWriter& w) const;
  Status load_state(ArchiveReader& r);
  std::size_t size(PairKind kind) const;

 private:
  // the checkpointed state, listed once for both directions (core/state_archive.h)
  template <class Self, class A>
  static void visit(Self& self, A& a);
  template <class Law>
  struct Saved {
    std::array<std::unordered_map<std::uint64_t, typename Law::History>, kPairKinds> map;
  };
  template <class Tuple>
  struct SavedOf;
  template <class... Laws>
  struct SavedOf<std::tuple<Laws...>> {
    using type = std::tuple<Saved<Laws>...>;
  };

  typename PairSetsOf<ContactLaws>::type sets_;
  typename SavedOf<ContactLaws>::type saved_;
};

}  // namespace sabodem
