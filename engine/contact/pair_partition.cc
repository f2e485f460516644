#include "sabodem/engine/contact/pair_partition.h"

#include <algorithm>

namespace sabodem {

void PairPartition::build(const ContactCache& cache, std::size_t b0, std::size_t n,
                          const std::vector<std::uint8_t>& inner, int threads,
                          const std::vector<double>& extra) {
  threads = std::max(1, threads);
  shares_.resize(static_cast<std::size_t>(threads));
  b0_ = b0;
  const std::size_t count = n - b0;
  blocks_ = (count + kBlock - 1) / kBlock;

  // work per block: its bodies and the pairs they head
  std::vector<double> work(blocks_, 0.0);
  for (std::size_t k = 0; k < blocks_; ++k)
    work[k] = static_cast<double>(std::min(kBlock, count - k * kBlock));
  cache.for_each_list(PairKind::kBoulderBoulder, [&](const auto& l) {
    for (std::size_t p = 0; p < l.size(); ++p)
      if (!inner[l.a[p]] && !inner[l.b[p]]) work[(l.a[p] - b0) / kBlock] += 1.0;
  });
  cache.for_each_list(PairKind::kBoulderPlane, [&](const auto& l) {
    for (std::uint32_t a : l.a)
      if (!inner[a]) work[(a - b0) / kBlock] += 1.0;
  });
  auto extra_of = [&](int t) {
    return static_cast<std::size_t>(t) < extra.size() ? extra[static_cast<std::size_t>(t)] : 0.0;
  };
  double total = 0.0;
  for (double w : work) total += w;
  for (int t = 0; t < threads; ++t) total += extra_of(t);

  // cut where the running sum passes each thread's share; a thread's share includes its extra,
  // which it spends elsewhere
  std::size_t block = 0;
  double run = 0.0;
  for (int t = 0; t < threads; ++t) {
    ThreadShare& s = shares_[static_cast<std::size_t>(t)];
    s.begin = static_cast<std::uint32_t>(b0 + std::min(count, block * kBlock));
    run += extra_of(t);
    const double target = total * static_cast<double>(t + 1) / threads;
    double mine = 0.0;
    while (block < blocks_ && (t == threads - 1 || run + 0.5 * work[block] < target)) {
      mine += work[block];
      run += work[block++];
    }
    s.end = static_cast<std::uint32_t>(b0 + std::min(count, block * kBlock));
    s.work = mine;
  }

  // the inner set's pairs
  for_each_law_index([&](auto law) {
    constexpr std::size_t I = decltype(law)::value;
    auto& ip = std::get<I>(inner_pairs_);
    ip.boulder.clear();
    ip.plane.clear();
    const auto& ss = cache.set_at<I>()[PairKind::kBoulderBoulder];
    for (std::size_t p = 0; p < ss.size(); ++p)
      if (inner[ss.a[p]] || inner[ss.b[p]]) ip.boulder.push_back(static_cast<std::uint32_t>(p));
    const auto& sp = cache.set_at<I>()[PairKind::kBoulderPlane];
    for (std::size_t p = 0; p < sp.size(); ++p)
      if (inner[sp.a[p]]) ip.plane.push_back(static_cast<std::uint32_t>(p));
  });

  // crossing boulder-boulder pairs (those with an inner boulder are the inner set's)
  for (ThreadShare& s : shares_)
    for_each_law_index([&](auto law) {
      auto& c = std::get<decltype(law)::value>(s.cross);
      c.incoming.clear();
      c.outgoing.clear();
      c.outgoing_history.clear();
      c.outgoing_touching.clear();
    });
  if (threads == 1) return;
  std::vector<int> owner(count, 0);
  for (int t = 0; t < threads; ++t)
    for (std::uint32_t i = shares_[static_cast<std::size_t>(t)].begin;
         i < shares_[static_cast<std::size_t>(t)].end; ++i)
      owner[i - b0] = t;
  for_each_law_index([&](auto law) {
    constexpr std::size_t I = decltype(law)::value;
    const auto& l = cache.set_at<I>()[PairKind::kBoulderBoulder];
    for (std::size_t p = 0; p < l.size(); ++p) {
      if (inner[l.a[p]] || inner[l.b[p]]) continue;
      const int ta = owner[l.a[p] - b0], tb = owner[l.b[p] - b0];
      if (ta == tb) continue;
      std::get<I>(shares_[static_cast<std::size_t>(ta)].cross)
          .outgoing.push_back(static_cast<std::uint32_t>(p));
      std::get<I>(shares_[static_cast<std::size_t>(tb)].cross)
          .incoming.push_back(static_cast<std::uint32_t>(p));
    }
    for (ThreadShare& s : shares_) {
      auto& c = std::get<I>(s.cross);
      c.outgoing_history.resize(c.outgoing.size());
      c.outgoing_touching.resize(c.outgoing.size());
    }
  });
}

std::size_t PairPartition::crossing_pairs() const {
  std::size_t n = 0;
  for (const ThreadShare& s : shares_)
    for_each_law_index(
        [&](auto law) { n += std::get<decltype(law)::value>(s.cross).incoming.size(); });
  return n;
}

}  // namespace sabodem
