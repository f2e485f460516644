#include "engine/scene/boulder_feed.h"

#include <algorithm>
#include <cmath>

namespace sabodem {

BoulderFeed::BoulderFeed(const BoulderFeedSettings& s, std::uint64_t seed)
    : s_(s), rng_(seed ^ 0x6a09e667f3bcc909ull) {
  next_radius_ = 0.5 * rng_.uniform(s_.diameter_min_m, s_.diameter_max_m);
}

BodyDesc BoulderFeed::lightest() const {
  BodyDesc d;
  d.kind = BodyKind::kBoulder;
  d.material = s_.material;
  d.radius = 0.5 * s_.diameter_min_m;
  d.density = s_.density;
  d.position = 0.5 * (s_.box_lo + s_.box_hi);
  return d;
}

bool BoulderFeed::free_at(const BodyStore& b, const std::vector<BodyDesc>& out, const Vec3& x,
                          double r) const {
  // only boulders can be near the inlet (the case builder keeps the structure downstream of it)
  const double reach = r + 0.5 * s_.diameter_max_m;
  for (std::size_t i = b.boulder_begin(); i < b.size(); ++i) {
    const Vec3 d = b.position[i] - x;
    if (std::abs(d.x()) > reach + b.radius[i]) continue;
    const double sum = r + b.radius[i];
    if (d.squaredNorm() < sum * sum) return false;
  }
  for (const BodyDesc& o : out) {
    const double sum = r + o.radius;
    if ((o.position - x).squaredNorm() < sum * sum) return false;
  }
  return true;
}

void BoulderFeed::emit(const BodyStore& bodies, double t, std::vector<BodyDesc>& out) {
  if (emitted_ >= s_.count) return;
  // boulder k is due at k * duration / count
  const double per = s_.duration_s / static_cast<double>(s_.count);
  const std::size_t due =
      std::min(s_.count, static_cast<std::size_t>(std::floor(t / per + 1e-9)) + 1);
  if (due <= emitted_) return;
  max_backlog_ = std::max(max_backlog_, due - emitted_);
  while (emitted_ < due) {
    const double r = next_radius_;
    bool placed = false;
    for (int a = 0; a < s_.attempts && !placed; ++a) {
      Vec3 x;
      for (int k = 0; k < 3; ++k) {
        const double lo = s_.box_lo[k] + r, hi = s_.box_hi[k] - r;
        x[k] = hi > lo ? rng_.uniform(lo, hi) : 0.5 * (lo + hi);
      }
      if (!free_at(bodies, out, x, r)) continue;
      BodyDesc d;
      d.kind = BodyKind::kBoulder;
      d.material = s_.material;
      d.radius = r;
      d.density = s_.density;
      d.position = x;
      d.velocity = s_.velocity;
      out.push_back(d);
      placed = true;
    }
    if (!placed) return;  // the inlet is crowded: try again next step
    ++emitted_;
    if (emitted_ < s_.count)
      next_radius_ = 0.5 * rng_.uniform(s_.diameter_min_m, s_.diameter_max_m);
  }
}

void BoulderFeed::save_state(ArchiveWriter& w) const {
  w.tag("boulder feed");
  w.put(rng_);
  w.put<std::uint64_t>(emitted_);
  w.put<std::uint64_t>(max_backlog_);
  w.put(next_radius_);
}

Status BoulderFeed::load_state(ArchiveReader& r) {
  if (Status s = r.expect("boulder feed"); !s) return s;
  std::uint64_t emitted = 0, backlog = 0;
  if (Status s = r.get(rng_, "the feed's random state"); !s) return s;
  if (Status s = r.get(emitted, "the feed's count"); !s) return s;
  if (Status s = r.get(backlog, "the feed's backlog"); !s) return s;
  if (emitted > s_.count)
    return Error{ErrorCode::kInvalidArgument, "checkpoint: the feed emitted more than its count",
                 "checkpoint"};
  emitted_ = static_cast<std::size_t>(emitted);
  max_backlog_ = static_cast<std::size_t>(backlog);
  return r.get(next_radius_, "the feed's next radius");
}

}  // namespace sabodem
