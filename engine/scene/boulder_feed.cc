#include "sabodem/engine/scene/boulder_feed.h"

#include <algorithm>
#include <cmath>

namespace sabodem {

BoulderFeed::BoulderFeed(const BoulderFeedSettings& s, std::uint64_t seed)
    : s_(s), rng_(seed ^ 0x6a09e667f3bcc909ull) {
  next_radius_ = 0.5 * rng_.uniform(s_.diameter_min_m, s_.diameter_max_m);
}

GrainLayout grain_layout(const GrainShape& shape, double radius) {
  GrainLayout g;
  const int n = std::max(1, shape.members);
  g.member_radius = radius * std::cbrt(1.0 / n);
  if (n == 1) {
    g.offsets = {Vec3::Zero()};
    return g;
  }
  const double s = 2.0 * g.member_radius * (shape.aspect_ratio - 1.0);
  g.spacing = s;
  if (n == 2) {
    g.offsets = {Vec3(-0.5 * s, 0, 0), Vec3(0.5 * s, 0, 0)};
  } else if (n == 3) {  // circumradius s / sqrt(3)
    const double c = s / std::sqrt(3.0);
    for (int k = 0; k < 3; ++k) {
      const double a = 2.0 * kPi * k / 3.0;
      g.offsets.push_back(Vec3(c * std::cos(a), c * std::sin(a), 0.0));
    }
  } else {  // alternate corners of a cube of edge s / sqrt(2)
    const double h = s / (2.0 * std::sqrt(2.0));
    g.offsets = {Vec3(h, h, h), Vec3(h, -h, -h), Vec3(-h, h, -h), Vec3(-h, -h, h)};
  }
  return g;
}

BodyDesc BoulderFeed::lightest() const {
  BodyDesc d;
  d.kind = BodyKind::kBoulder;
  d.material = s_.material;
  d.radius = grain_layout(s_.grain, 0.5 * s_.diameter_min_m).member_radius;
  d.density = s_.density;
  d.position = 0.5 * (s_.box_lo + s_.box_hi);
  return d;
}

bool BoulderFeed::free_at(const BodyStore& b, const std::vector<BodyDesc>& out,
                          std::size_t out_count, const Vec3& x, double r) const {
  // only boulders can be near the inlet (the case builder keeps the structure downstream of it)
  const double reach = r + 0.5 * s_.diameter_max_m;
  for (std::size_t i = b.boulder_begin(); i < b.size(); ++i) {
    const Vec3 d = b.position[i] - x;
    if (std::abs(d.x()) > reach + b.radius[i]) continue;
    const double sum = r + b.radius[i];
    if (d.squaredNorm() < sum * sum) return false;
  }
  for (std::size_t k = 0; k < out_count; ++k) {
    const BodyDesc& o = out[k];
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
    if (s_.grain.members > 1) {
      if (!place_grain(bodies, out)) return;
      continue;
    }
    const double r = next_radius_;
    bool placed = false;
    for (int a = 0; a < s_.attempts && !placed; ++a) {
      Vec3 x;
      for (int k = 0; k < 3; ++k) {
        const double lo = s_.box_lo[k] + r, hi = s_.box_hi[k] - r;
        x[k] = hi > lo ? rng_.uniform(lo, hi) : 0.5 * (lo + hi);
      }
      if (!free_at(bodies, out, out.size(), x, r)) continue;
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

bool BoulderFeed::place_grain(const BodyStore& bodies, std::vector<BodyDesc>& out) {
  const GrainLayout g = grain_layout(s_.grain, next_radius_);
  const double reach = g.offsets[0].norm() + g.member_radius;  // every member as far out
  for (int a = 0; a < s_.attempts; ++a) {
    Vec3 x;
    for (int k = 0; k < 3; ++k) {
      const double lo = s_.box_lo[k] + reach, hi = s_.box_hi[k] - reach;
      x[k] = hi > lo ? rng_.uniform(lo, hi) : 0.5 * (lo + hi);
    }
    // a uniformly random turn (Shoemake 1992), drawn with every attempt
    const double u1 = rng_.uniform(), u2 = 2.0 * kPi * rng_.uniform(),
                 u3 = 2.0 * kPi * rng_.uniform();
    const Quat q(std::sqrt(u1) * std::cos(u3), std::sqrt(1.0 - u1) * std::sin(u2),
                 std::sqrt(1.0 - u1) * std::cos(u2), std::sqrt(u1) * std::sin(u3));
    const Mat3 rot = q.toRotationMatrix();
    const std::size_t first = out.size();
    bool free = true;
    for (std::size_t m = 0; m < g.offsets.size() && free; ++m) {
      const Vec3 xm = x + rot * g.offsets[m];
      // against what is there and the grains placed before this one, not its own members
      free = free_at(bodies, out, first, xm, g.member_radius);
      if (!free) break;
      BodyDesc d;
      d.kind = BodyKind::kBoulder;
      d.material = s_.material;
      d.radius = g.member_radius;
      d.density = s_.density;
      d.position = xm;
      d.orientation = q;
      d.velocity = s_.velocity;
      d.grain_member = static_cast<std::int32_t>(m);
      out.push_back(d);
    }
    if (!free) {
      out.resize(first);
      continue;
    }
    ++emitted_;
    if (emitted_ < s_.count)
      next_radius_ = 0.5 * rng_.uniform(s_.diameter_min_m, s_.diameter_max_m);
    return true;
  }
  return false;  // the inlet is crowded: try again next step
}

template <class Self, class A>
void BoulderFeed::visit(Self& self, A& a) {
  a.section("boulder feed");
  a.io(self.rng_, "the feed's random state");
  a.template io_as<std::uint64_t>(self.emitted_, "the feed's count");
  a.template io_as<std::uint64_t>(self.max_backlog_, "the feed's backlog");
  a.io(self.next_radius_, "the feed's next radius");
}

void BoulderFeed::save_state(ArchiveWriter& w) const {
  visit(*this, w);
}

Status BoulderFeed::load_state(ArchiveReader& r) {
  visit(*this, r);
  if (r.ok() && emitted_ > s_.count)
    r.fail(Error{ErrorCode::kInvalidArgument, "checkpoint: the feed emitted more than its count",
                 "checkpoint"});
  return r.status();
}

}  // namespace sabodem
