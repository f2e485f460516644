// A boulder supply fed at a steady rate: the experiment's debris flow was "made by rushing water
// and gravels", so the gravel reached the dam over several seconds (paper Fig. 15: from t0 to
// t0 + 6 s), not as one surge. Boulders appear at random places in an inlet box (the channel's
// width, a few diameters long, as deep as the flow) at evenly spaced times, moving with a given
// velocity. A place that would overlap a boulder already there is redrawn; when the inlet is too
// crowded the boulder waits for the next step, so the rate is a ceiling, never exceeded.
#pragma once

#include <cstddef>

#include "engine/core/random.h"
#include "engine/state/boulder_source.h"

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
};

class BoulderFeed : public BoulderSource {
 public:
  BoulderFeed(const BoulderFeedSettings& s, std::uint64_t seed);

  void emit(const BodyStore& bodies, double time_s, std::vector<BodyDesc>& out) override;
  BodyDesc lightest() const override;
  std::size_t remaining() const override { return s_.count - emitted_; }
  void save_state(ArchiveWriter& w) const override;
  Status load_state(ArchiveReader& r) override;

  std::size_t emitted() const { return emitted_; }
  // the most boulders that were ever due but waiting for room at once
  std::size_t max_backlog() const { return max_backlog_; }

 private:
  bool free_at(const BodyStore& bodies, const std::vector<BodyDesc>& out, const Vec3& x,
               double r) const;

  BoulderFeedSettings s_;
  Random rng_;
  std::size_t emitted_ = 0;
  std::size_t max_backlog_ = 0;
  double next_radius_ = 0.0;  // drawn once per boulder, so waiting does not change the sizes
};

}  // namespace sabodem
