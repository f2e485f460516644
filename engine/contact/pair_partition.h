// How the step's threads share the boulders' contacts, so that the result is bitwise the same for
// any thread count.
//
// Each thread owns a contiguous range of boulders (after the broad phase's sort: a slab of the
// channel), aligned to blocks of kBlock bodies, and computes every force that acts on its own
// boulders: the pairs of its boulders (boulder-boulder pairs are listed from their lower index,
// boulder-plane pairs from their boulder) and, for a pair whose lower boulder belongs to a thread
// before it, the same pair once more, applying only its own side ("incoming" pairs). A body
// therefore receives its pairs' forces in list order whatever the split, and each pair's force is
// the same function of the same inputs on both threads. The one write two threads could race on
// is the history of a pair that crosses two ranges: its owner (the lower boulder's thread) keeps
// the new history aside ("outgoing") and stores it after the barrier that ends the force stage,
// so the other thread reads the old one meanwhile, as one thread would.
//
// The boulders that step with the structure (the inner set, world/sub_cycler.h) are everybody's
// exception: the thread that runs the structure's loop (thread 0) computes all their pairs first,
// applies the forces on them, and keeps the partner's side aside; the partners' threads skip
// those pairs and add the kept forces after the barrier, in list order. So every body receives
// first its pairs with boulders outside the inner set, then those with inner ones, each group in
// list order, whatever the split; and no other thread reads an inner boulder while the
// structure's loop moves it.
//
// Sums over bodies (kinetic energy, work, plane loads) are taken per block in body order and the
// blocks summed in block order: again the same for any split.
#pragma once

#include <array>
#include <cstdint>
#include <tuple>
#include <vector>

#include "sabodem/engine/contact/contact_cache.h"

namespace sabodem {

constexpr std::size_t kBlock = 64;  // bodies per reduction block

// The side of a pair with an inner boulder that belongs to a boulder outside the inner set.
struct PartnerForce {
  std::uint32_t body;
  Vec3 force, torque;
};

template <class Law>
struct CrossPairs {
  std::vector<std::uint32_t> incoming;  // pair indices, ascending
  std::vector<std::uint32_t> outgoing;  // pairs of this thread's segment whose b is beyond it
  std::vector<typename Law::History> outgoing_history;  // their new state, stored after the
  std::vector<std::uint8_t> outgoing_touching;          // force stage
};

template <class Tuple>
struct CrossPairsOf;
template <class... Laws>
struct CrossPairsOf<std::tuple<Laws...>> {
  using type = std::tuple<CrossPairs<Laws>...>;
};

struct ThreadShare {
  std::uint32_t begin = 0, end = 0;  // boulders [begin, end)
  double work = 0.0;                 // in the partition's units (a body, or a pair)
  typename CrossPairsOf<ContactLaws>::type cross;
};

// Every pair with an inner boulder, per law and kind, ascending.
template <class Law>
struct InnerPairs {
  std::vector<std::uint32_t> boulder;  // boulder-boulder pairs
  std::vector<std::uint32_t> plane;    // boulder-plane pairs
};
template <class Tuple>
struct InnerPairsOf;
template <class... Laws>
struct InnerPairsOf<std::tuple<Laws...>> {
  using type = std::tuple<InnerPairs<Laws>...>;
};

class PairPartition {
 public:
  // Splits the boulders [b0, n) into `threads` block-aligned ranges of about equal work (a body
  // plus its pairs), thread t's range lightened by extra[t] units it spends elsewhere (the
  // structure's loop), and lists each range's crossing pairs and the inner set's pairs.
  // `inner[i]` marks the inner boulders (indexed like the bodies). Call after every rebuild.
  void build(const ContactCache& cache, std::size_t b0, std::size_t n,
             const std::vector<std::uint8_t>& inner, int threads,
             const std::vector<double>& extra = {});
  int threads() const { return static_cast<int>(shares_.size()); }
  ThreadShare& share(int t) { return shares_[static_cast<std::size_t>(t)]; }
  const ThreadShare& share(int t) const { return shares_[static_cast<std::size_t>(t)]; }
  std::size_t blocks() const { return blocks_; }
  std::size_t block_of(std::size_t i) const { return (i - b0_) / kBlock; }
  std::size_t crossing_pairs() const;
  typename InnerPairsOf<ContactLaws>::type& inner_pairs() { return inner_pairs_; }
  // the slot of the inner boulders' plane loads (after the blocks)
  std::size_t inner_slot() const { return blocks_; }
  std::vector<PartnerForce>& partner_forces() { return partner_forces_; }
  const std::vector<PartnerForce>& partner_forces() const { return partner_forces_; }

 private:
  std::vector<ThreadShare> shares_;
  typename InnerPairsOf<ContactLaws>::type inner_pairs_;
  std::vector<PartnerForce> partner_forces_;
  std::size_t b0_ = 0, blocks_ = 0;
};

}  // namespace sabodem
