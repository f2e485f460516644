// The CLI's display rules: forces in the unit of their size, files untouched.
#include <gtest/gtest.h>

#include <cmath>

#include "sabodem/client/force_unit.h"
#include "sabodem/client/load_plot.h"

namespace sabodem::cli {
namespace {

TEST(ForceUnit, NBelowTenKilonewtonsThenKilonewtonsThenMeganewtons) {
  EXPECT_STREQ(force_unit_for(45.2).name, "N");
  EXPECT_STREQ(force_unit_for(9999.0).name, "N");
  EXPECT_STREQ(force_unit_for(1e4).name, "kN");
  EXPECT_STREQ(force_unit_for(-2.1e6).name, "kN");  // by magnitude
  EXPECT_STREQ(force_unit_for(1.2e7).name, "MN");
  EXPECT_STREQ(force_unit_for(std::nan("")).name, "N");  // no scale for no value
  // the full-scale design load of docs/cases.md
  EXPECT_EQ(format_force(2110720.17, force_unit_for(2110720.17)), "2110.72 kN");
  EXPECT_EQ(format_force(33.98, force_unit_for(33.98)), "33.98 N");
  EXPECT_EQ(format_force(12447488.7, force_unit_for(12447488.7), 1), "12.4 MN");
}

TEST(ForceUnit, PlotsScaleEverySeriesTheBandAndTheDesignLoad) {
  PlotSpec p;
  p.design_load = 2.11e6;
  p.series.push_back({"load cell", {0.0, 1.0}, {1.0e6, 3.0e6}, {2.0e5, 4.0e5}, 0, 0, 0, false});
  in_force_unit(&p);
  EXPECT_EQ(p.y_label, "load [kN]");
  EXPECT_EQ(p.force_unit, "kN");
  EXPECT_DOUBLE_EQ(p.design_load, 2110.0);
  EXPECT_DOUBLE_EQ(p.series[0].y[1], 3000.0);
  EXPECT_DOUBLE_EQ(p.series[0].sd[0], 200.0);
  // a model-scale plot stays in N, as it was
  PlotSpec m;
  m.design_load = 34.0;
  m.series.push_back({"load cell", {0.0}, {45.0}, {}, 0, 0, 0, false});
  in_force_unit(&m);
  EXPECT_EQ(m.y_label, "load [N]");
  EXPECT_DOUBLE_EQ(m.series[0].y[0], 45.0);
}

}  // namespace
}  // namespace sabodem::cli
