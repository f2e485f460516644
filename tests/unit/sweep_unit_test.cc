// A sweep's points from its base case and variations (server/sweep_points): any scalar case
// field set by path, ranges without float noise, factorial and zipped orders, and every problem
// named by the variation or by the point and its field.
#include <gtest/gtest.h>

#include "sabodem/server/sweeps/sweep_points.h"

namespace sabodem::server {
namespace {

v1::Variation vary_values(const std::string& field, std::vector<std::string> values) {
  v1::Variation v;
  v.set_field(field);
  for (const std::string& x : values) v.add_values(x);
  return v;
}

v1::Variation vary_range(const std::string& field, double first, double last, double step) {
  v1::Variation v;
  v.set_field(field);
  v.mutable_range()->set_first(first);
  v.mutable_range()->set_last(last);
  v.mutable_range()->set_step(step);
  return v;
}

TEST(SweepPoints, SetsNestedFieldsByProtoOrJsonName) {
  v1::Case c;
  ASSERT_TRUE(set_case_field(c, "dam.clear_gap_m", "0.05").ok());
  EXPECT_DOUBLE_EQ(c.dam().clear_gap_m(), 0.05);
  ASSERT_TRUE(set_case_field(c, "flume.slopeDeg", "15").ok());
  EXPECT_DOUBLE_EQ(c.flume().slope_deg(), 15.0);
  ASSERT_TRUE(set_case_field(c, "seed", "7").ok());
  EXPECT_EQ(c.seed(), 7u);
  ASSERT_TRUE(set_case_field(c, "dam.support", "FIXED_BASE").ok());
  EXPECT_EQ(c.dam().support(), v1::FIXED_BASE);
  ASSERT_TRUE(set_case_field(c, "name", "\"gap study\"").ok());
  EXPECT_EQ(c.name(), "gap study");
}

TEST(SweepPoints, RefusesWhatIsNotOneScalarNamingThePath) {
  v1::Case c;
  struct Bad {
    std::string path, value, says;
  };
  const std::vector<Bad> bad = {
      {"dam.clear_gap", "0.05", "no field 'clear_gap' in Dam"},
      {"dam", "1", "is a message"},
      {"dam.beam_levels", "0.5", "is a list"},
      {"seed.x", "1", "scalar with no fields"},
      {"seed", "-1", "must be an integer in [0,"},
      {"seed", "1.5", "must be an integer"},
      {"dam.clear_gap_m", "wide", "must be a finite number"},
      {"dam.clear_gap_m", "nan", "must be a finite number"},
      {"dam.support", "FLOATING", "must be one of"},
      {"", "1", "empty"},
  };
  for (const Bad& b : bad) {
    const Status s = set_case_field(c, b.path, b.value);
    ASSERT_FALSE(s.ok()) << b.path << "=" << b.value;
    EXPECT_NE(s.error().to_string().find(b.says), std::string::npos)
        << b.path << "=" << b.value << ": " << s.error().to_string();
    if (!b.path.empty()) {
      EXPECT_EQ(s.error().field, b.path);
    }
  }
}

TEST(SweepPoints, RangesReadAsWrittenWithTheirLastValue) {
  auto v = variation_values(vary_range("dam.clear_gap_m", 0.04, 0.08, 0.01));
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(*v, (std::vector<std::string>{"0.04", "0.05", "0.06", "0.07", "0.08"}));
  auto seeds = variation_values(vary_range("seed", 1, 5, 1));
  ASSERT_TRUE(seeds.ok());
  EXPECT_EQ(*seeds, (std::vector<std::string>{"1", "2", "3", "4", "5"}));
  EXPECT_FALSE(variation_values(vary_range("seed", 1, 5, 0)).ok());
  EXPECT_FALSE(variation_values(vary_range("seed", 5, 1, 1)).ok());
  EXPECT_FALSE(variation_values(vary_range("seed", 0, 1e6, 1)).ok());  // > 1000 values
  v1::Variation both = vary_values("seed", {"1"});
  *both.mutable_range() = vary_range("seed", 1, 2, 1).range();
  EXPECT_FALSE(variation_values(both).ok());
}

TEST(SweepPoints, FactorialVariesTheFirstSlowestAndZipPairs) {
  google::protobuf::RepeatedPtrField<v1::Variation> vary;
  *vary.Add() = vary_values("dam.clear_gap_m", {"0.04", "0.06"});
  *vary.Add() = vary_range("seed", 1, 3, 1);
  std::vector<Violation> v;
  const auto points = expand_sweep(v1::Case(), vary, v1::FACTORIAL, &v);
  ASSERT_TRUE(v.empty());
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(labels_text(points[0].labels), "dam.clear_gap_m=0.04, seed=1");
  EXPECT_EQ(labels_text(points[2].labels), "dam.clear_gap_m=0.04, seed=3");
  EXPECT_EQ(labels_text(points[3].labels), "dam.clear_gap_m=0.06, seed=1");
  EXPECT_DOUBLE_EQ(points[5].c.dam().clear_gap_m(), 0.06);
  EXPECT_EQ(points[5].c.seed(), 3u);

  google::protobuf::RepeatedPtrField<v1::Variation> zip;
  *zip.Add() = vary_values("flume.slope_deg", {"11.4", "15"});
  *zip.Add() = vary_values("seed", {"1", "2"});
  const auto pairs = expand_sweep(v1::Case(), zip, v1::ZIP, &v);
  ASSERT_TRUE(v.empty());
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(labels_text(pairs[1].labels), "flume.slope_deg=15, seed=2");
  *zip.Add() = vary_values("dam.clear_gap_m", {"0.05"});
  EXPECT_TRUE(expand_sweep(v1::Case(), zip, v1::ZIP, &v).empty());
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].field, "vary[2]");
  EXPECT_NE(v[0].description.find("equal lengths"), std::string::npos);
}

TEST(SweepPoints, ProblemsNameTheVariationOrThePointAndField) {
  google::protobuf::RepeatedPtrField<v1::Variation> vary;
  *vary.Add() = vary_values("dam.clear_gap", {"0.05"});
  std::vector<Violation> v;
  EXPECT_TRUE(expand_sweep(v1::Case(), vary, v1::FACTORIAL, &v).empty());
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].field, "vary[0].field");

  vary.Clear();
  *vary.Add() = vary_values("seed", {"1", "-2"});
  v.clear();
  EXPECT_TRUE(expand_sweep(v1::Case(), vary, v1::FACTORIAL, &v).empty());
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].field, "points[1] (seed=-2): seed");
  EXPECT_NE(v[0].description.find("must be an integer"), std::string::npos);

  vary.Clear();
  *vary.Add() = vary_range("seed", 1, 40, 1);
  *vary.Add() = vary_range("dam.clear_gap_m", 0.01, 0.3, 0.01);  // 40 x 30 = 1200 points
  v.clear();
  EXPECT_TRUE(expand_sweep(v1::Case(), vary, v1::FACTORIAL, &v).empty());
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].description.find("more than 1000 points"), std::string::npos);

  vary.Clear();
  v.clear();
  EXPECT_TRUE(expand_sweep(v1::Case(), vary, v1::FACTORIAL, &v).empty());
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].field, "vary");
}

}  // namespace
}  // namespace sabodem::server
