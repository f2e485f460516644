// A boulder supply fed at a steady rate: the experiment's debris flow was "made by rushing water
// and gravels", so the gravel reached the dam over several seconds (paper Fig. 15: from t0 to
// t0 + 6 s), not as one surge. Boulders appear at random places in an inlet box (the channel's
// width, a few diameters long, as deep as the flow) at evenly spaced times, moving with a given
// velocity. A place that would overlap a boulder already there is redrawn; when the inlet is too
// crowded the boulder waits for the next step, so the rate is a ceiling, never exceeded.
//
// A boulder may be a multi-sphere grain (GrainShape, bonds/grain_bonds.h): 2 spheres in a row,
// 3 at the corners of an equilateral triangle or 4 at those of a regular tetrahedron, all of
// one radius, the grain turned at random. The members' volumes sum to the drawn boulder's (a
// sphere of the drawn diameter), so its mass, buoyancy and share of the flow's solid fraction are
// those of the drawn boulder; the lens where two members overlap counts twice, so the grain's
// envelope is somewhat smaller than its volume (at aspect ratio 1.5, a dumbbell's envelope holds
// 84 % of it). A grain is placed whole or waits.
#pragma once

#include <cstddef>

#include "sabodem/engine/bonds/grain_bonds.h"
#include "sabodem/engine/core/random.h"
#include "sabodem/engine/state/boulder_source.h"

namespace sabodem {

struct BoulderFeedSettings {
  std::size_t count = 0;
  double duration_s = 1.0;  // the count arrives evenly over [0, duration)
  double diameter_min_m = 0.03;
  double diameter_max_m = 0.04;
  double density = 2600.0;
  std::uint16_t material = 0;
  Vec3 box_lo = Vec3::Zero();  // centres lie in [box_lo + r, box_hi - r] on every axis
  Vec3 box_hi = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  int attempts = 32;  // places tried per boulder and step before it waits
  GrainShape grain;   // one sphere each by default
};

// The member centres of a grain in its own frame (centred on the members' mean) and the members'
// radius, for a grain of the volume of a sphere of radius `radius`.
struct GrainLayout {
  double member_radius = 0.0;
  double spacing = 0.0;  // between neighbouring centres (every pair for 2-4 members)
  std::vector<Vec3> offsets;
};
GrainLayout grain_layout(const GrainShape& shape, double radius);

class BoulderFeed : public BoulderSource {
 public:
  BoulderFeed(const BoulderFeedSettings& s, std::uint64_t seed);

  void emit(const BodyStore& bodies, double time_s, std::vector<BodyDesc>& out) override;
  BodyDesc lightest() const override;
  GrainShape grain() const override { return s_.grain; }
  std::size_t remaining() const override { return s_.count - emitted_; }
  void save_state(ArchiveWriter& w) const override;
  Status load_state(ArchiveReader& r) override;

  std::size_t emitted() const { return emitted_; }
  // the most boulders that were ever due but waiting for room at once
  std::size_t max_backlog() const { return max_backlog_; }

 private:
  // the checkpointed state, listed once for both directions (core/state_archive.h)
  template <class Self, class A>
  static void visit(Self& self, A& a);
  // no overlap with the store's boulders and the first out_count of `out`
  bool free_at(const BodyStore& bodies, const std::vector<BodyDesc>& out, std::size_t out_count,
               const Vec3& x, double r) const;
  // Places the grain due next (members > 1); false when no free place was found.
  bool place_grain(const BodyStore& bodies, std::vector<BodyDesc>& out);

  BoulderFeedSettings s_;
  Random rng_;
  std::size_t emitted_ = 0;
  std::size_t max_backlog_ = 0;
  double next_radius_ = 0.0;  // drawn once per boulder, so waiting does not change the sizes
};

}  // namespace sabodem
