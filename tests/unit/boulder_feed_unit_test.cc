// The fed boulder supply (engine/scene/boulder_feed.h): its schedule, its inlet, and that a
// scene fed through it steps like a scene built with its boulders in place.
#include <gtest/gtest.h>

#include <cmath>

#include "sabodem/engine/scene/boulder_feed.h"
#include "sabodem/engine/scene/case_builder.h"

namespace sabodem::testing {
namespace {

BoulderFeedSettings inlet(std::size_t count, double duration) {
  BoulderFeedSettings s;
  s.count = count;
  s.duration_s = duration;
  s.box_lo = Vec3(0.0, -0.15, 0.0);
  s.box_hi = Vec3(0.16, 0.15, 0.10);
  s.velocity = Vec3(2.0, 0.0, 0.0);
  return s;
}

// Adds what the feed emits at time t to the store; returns how many came.
std::size_t feed_at(BoulderFeed& f, BodyStore& b, double t) {
  std::vector<BodyDesc> out;
  f.emit(b, t, out);
  for (const BodyDesc& d : out) EXPECT_TRUE(b.add(d).ok());
  return out.size();
}

void expect_no_overlap_inside(const BodyStore& b, const BoulderFeedSettings& s) {
  for (std::size_t i = 0; i < b.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(b.position[i][k], s.box_lo[k] + b.radius[i] - 1e-12);
      EXPECT_LE(b.position[i][k], s.box_hi[k] - b.radius[i] + 1e-12);
    }
    EXPECT_GE(b.radius[i], 0.5 * s.diameter_min_m);
    EXPECT_LE(b.radius[i], 0.5 * s.diameter_max_m);
    for (std::size_t j = i + 1; j < b.size(); ++j)
      EXPECT_GE((b.position[i] - b.position[j]).norm(), b.radius[i] + b.radius[j]);
  }
}

TEST(BoulderFeed, ArrivesOnScheduleInsideTheInletWithoutOverlap) {
  BoulderFeedSettings s = inlet(40, 1.0);  // one every 25 ms
  s.box_hi.x() = 1.0;                      // room for all 40 at once

  BoulderFeed f(s, 7);
  BodyStore b;
  EXPECT_EQ(feed_at(f, b, 0.0), 1u);     // boulder 0 is due at t = 0
  EXPECT_EQ(feed_at(f, b, 0.0), 0u);     // and only once
  EXPECT_EQ(feed_at(f, b, 0.0124), 0u);  // boulder 1 is due at 25 ms
  EXPECT_EQ(feed_at(f, b, 0.1), 4u);     // 0.1 s: boulders 1..4
  EXPECT_EQ(f.emitted(), 5u);
  EXPECT_EQ(feed_at(f, b, 5.0), 35u);  // long after the end: the rest, never more
  EXPECT_EQ(f.remaining(), 0u);
  EXPECT_EQ(feed_at(f, b, 6.0), 0u);
  ASSERT_EQ(b.size(), 40u);
  expect_no_overlap_inside(b, s);
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_EQ(b.velocity[i], s.velocity);
    EXPECT_EQ(b.kind[i], BodyKind::kBoulder);
  }
}

TEST(BoulderFeed, CrowdedInletMakesBouldersWaitNeverOverlap) {
  BoulderFeedSettings s = inlet(10, 0.001);
  s.box_hi = Vec3(0.085, -0.065, 0.045);  // room for about two 40 mm boulders
  BoulderFeed f(s, 3);
  BodyStore b;
  const std::size_t first = feed_at(f, b, 1.0);
  EXPECT_GE(first, 1u);
  EXPECT_LT(first, 10u);
  EXPECT_EQ(f.max_backlog(), 10u);
  expect_no_overlap_inside(b, s);
  // the inlet clears (the boulders moved on): the waiting ones come
  BodyStore empty;
  EXPECT_GE(feed_at(f, empty, 1.001), 1u);
  EXPECT_EQ(f.emitted(), first + empty.size());
}

TEST(BoulderFeed, SameSeedSamePlacesOtherSeedOtherPlaces) {
  auto run = [](std::uint64_t seed) {
    BoulderFeed f(inlet(20, 0.2), seed);
    BodyStore b;
    feed_at(f, b, 1.0);
    return b.position;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

CaseSettings small_fed_case() {
  CaseSettings c = paper_flume_case();
  c.has_dam = false;
  c.flow.enabled = false;
  c.flume.length_m = 1.0;
  c.boulders.count = 30;
  c.boulders.release_distance_m = 0.5;
  c.boulders.supply_duration_s = 0.1;
  c.boulders.initial_velocity_mps = 1.0;
  c.numerics.threads = 1;
  return c;
}

TEST(BoulderFeed, FedSceneStartsEmptyAndItsStepCoversTheBouldersToCome) {
  const CaseSettings fed = small_fed_case();
  auto scene = build_case(fed);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  World& w = *scene->world;
  EXPECT_EQ(w.bodies().size(), 0u);
  // the step is the contact limit of the lightest boulder the feed can bring
  CaseSettings pile = fed;
  pile.boulders.supply_duration_s = 0.0;
  pile.boulders.diameter_max_m = pile.boulders.diameter_min_m;  // every boulder the lightest
  auto ref = build_case(pile);
  ASSERT_TRUE(ref.ok()) << ref.error().message;
  EXPECT_TRUE(std::isfinite(w.time_step().contact_critical_s));
  EXPECT_NEAR(w.time_step().contact_critical_s, ref->world->time_step().contact_critical_s,
              1e-12 * ref->world->time_step().contact_critical_s);
  // the run: every boulder arrives, none overlaps on arrival, the energy guard stays quiet
  RunOptions o;
  o.end_time_s = 0.3;
  ASSERT_TRUE(w.run(o, nullptr).ok());
  EXPECT_EQ(w.bodies().size() + w.removed_downstream() + w.removed_other(), 30u);
  EXPECT_EQ(w.boulder_sources().front()->remaining(), 0u);
}

TEST(BoulderFeed, CaseValidationNamesTheSupplyFields) {
  CaseSettings c = small_fed_case();
  c.boulders.supply_duration_s = -1.0;
  auto errors = validate_case(c);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field, "boulders.supply_duration_s");
  c = small_fed_case();
  c.boulders.supply_height_m = 2.0;  // above the 0.5 m walls
  errors = validate_case(c);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field, "boulders.supply_height_m");
  EXPECT_NE(errors.front().message.find("0.5"), std::string::npos);
  // a fed supply needs no pile room: a count the pile could not hold is fine when fed
  c = small_fed_case();
  c.boulders.count = 5000;
  EXPECT_TRUE(validate_case(c).empty());
  c.boulders.supply_duration_s = 0.0;
  ASSERT_FALSE(validate_case(c).empty());
  EXPECT_EQ(validate_case(c).front().field, "boulders.count");
}

// Grains (GrainShape): each comes whole, its members one radius, their volumes the drawn
// boulder's, every member overlapping every other (the layout's spacing) and none overlapping
// another grain's; the store marks them one grain by the first member's id.
TEST(BoulderFeed, GrainsComeWholeWithTheDrawnVolume) {
  for (int members : {2, 3, 4}) {
    BoulderFeedSettings s = inlet(12, 1.0);
    s.box_hi.x() = 1.0;
    s.grain = {members, 1.5};
    BoulderFeed f(s, 3);
    BodyStore b;
    feed_at(f, b, 2.0);  // all due
    ASSERT_EQ(b.size(), 12u * members) << members;
    for (std::size_t g = 0; g < 12; ++g) {
      const std::size_t first = g * members;
      double volume = 0.0;
      for (int k = 0; k < members; ++k) {
        const std::size_t i = first + k;
        EXPECT_EQ(b.grain[i], static_cast<std::int32_t>(b.id[first]));
        EXPECT_DOUBLE_EQ(b.radius[i], b.radius[first]);
        volume += 4.0 / 3.0 * kPi * std::pow(b.radius[i], 3);
        for (int l = 0; l < k; ++l)  // every pair one radius apart: overlapping, bonded
          EXPECT_NEAR((b.position[i] - b.position[first + l]).norm(), b.radius[i], 1e-12);
        for (int a = 0; a < 3; ++a) {
          EXPECT_GE(b.position[i][a], s.box_lo[a] + b.radius[i] - 1e-12);
          EXPECT_LE(b.position[i][a], s.box_hi[a] - b.radius[i] + 1e-12);
        }
        for (std::size_t j = first + members; j < b.size(); ++j)
          EXPECT_GE((b.position[i] - b.position[j]).norm(), b.radius[i] + b.radius[j]);
      }
      const double d = std::cbrt(6.0 * volume / kPi);  // the drawn diameter
      EXPECT_GE(d, s.diameter_min_m - 1e-12);
      EXPECT_LE(d, s.diameter_max_m + 1e-12);
    }
    // the step covers the lightest member
    EXPECT_NEAR(f.lightest().radius, 0.5 * s.diameter_min_m * std::cbrt(1.0 / members), 1e-15);
  }
}

// A fed case of dumbbells runs: the world bonds each grain as it comes, the grains' members never
// get a contact with each other, and a grain leaving counts once.
TEST(BoulderFeed, AFedCaseOfGrainsIsBondedAsItComes) {
  CaseSettings c = small_fed_case();
  c.boulders.grain = {2, 1.5};
  auto scene = build_case(c);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  World& w = *scene->world;
  RunOptions o;
  o.end_time_s = 0.3;
  ASSERT_TRUE(w.run(o, nullptr).ok());
  const BodyStore& b = w.bodies();
  EXPECT_EQ(b.size() + 2 * (w.removed_downstream() + w.removed_other()), 60u);
  EXPECT_EQ(w.grain_bonds().size(), b.size() / 2);
  const ContactCache& cc = w.contacts();
  std::size_t own = 0;
  cc.for_each_list(PairKind::kBoulderBoulder, [&](const auto& l) {
    for (std::size_t k = 0; k < l.size(); ++k)
      if (b.grain[l.a[k]] >= 0 && b.grain[l.a[k]] == b.grain[l.b[k]]) ++own;
  });
  EXPECT_EQ(own, 0u);
}

TEST(BoulderFeed, CaseValidationNamesTheGrainFields) {
  CaseSettings c = small_fed_case();
  c.boulders.grain.members = 5;
  auto errors = validate_case(c);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field, "boulders.grain_members");
  c = small_fed_case();
  c.boulders.grain = {2, 2.5};
  errors = validate_case(c);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field, "boulders.grain_aspect_ratio");
  EXPECT_NE(errors.front().message.find("(1, 2]"), std::string::npos);
  c = small_fed_case();
  c.boulders.grain = {3, 1.5};
  c.boulders.grain_bonds.stiffness_n_per_m = -1.0;
  errors = validate_case(c);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field, "boulders.grain_bond_stiffness_n_per_m");
  c = small_fed_case();
  c.boulders.grain = {2, 1.5};
  c.boulders.supply_duration_s = 0.0;  // a pile: spheres only
  errors = validate_case(c);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field, "boulders.grain_members");
  EXPECT_NE(errors.front().message.find("supply_duration_s"), std::string::npos);
}

}  // namespace
}  // namespace sabodem::testing
