// The dam builder: element counts, geometry and validation of the default 1/40 model.
#include <gtest/gtest.h>

#include "sabodem/engine/scene/dam_builder.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

TEST(DamBuilder, DefaultModelCountsAndGeometry) {
  World w(settings(Vec3(0, 0, -9.81), 0.0), ContactLawTable());
  DamSettings ds;
  auto r = build_dam(w, ds);
  ASSERT_TRUE(r.ok()) << r.error().to_string();
  // 8 columns x 10 elements, 2 levels x (2 faces x 3 beams + 4 struts) x 2 elements = 120
  // (the paper's model: 119)
  EXPECT_EQ(r->frame.cylinders, 8u * 10u + 2u * (6u + 4u) * 2u);
  EXPECT_EQ(r->frame.spheres, 8u);  // one joint sphere on each column top, as in the paper
  EXPECT_EQ(r->frame.load_cell_springs, 8u);
  EXPECT_EQ(r->frame.support_springs, 0u);
  EXPECT_EQ(r->members, 28u);
  EXPECT_NEAR(r->clear_gap_m, (0.27 - 0.015) / 3.0 - 0.015, 1e-12);
  EXPECT_NEAR(r->width_m, 0.27, 1e-12);
  // every structure body lies inside the 260 x 270 x 90 mm envelope
  const BodyStore& b = w.bodies();
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (b.kind[i] != BodyKind::kStructure) continue;
    const Vec3 x = b.position[i];
    const double reach = b.radius[i] + b.half_length[i];
    EXPECT_GE(x.x() - b.radius[i], ds.upstream_face_x_m - 1e-9);
    EXPECT_LE(x.x() + b.radius[i], ds.upstream_face_x_m + ds.depth_m + 1e-9);
    EXPECT_LE(std::abs(x.y()), 0.5 * ds.width_m + reach);
    EXPECT_LE(x.z(), ds.height_m + 1e-9);
  }
  // fixed base: supports instead of the load cell
  World w2(settings(Vec3(0, 0, -9.81), 0.0), ContactLawTable());
  ds.support = DamSupport::kFixedBase;
  auto r2 = build_dam(w2, ds);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->frame.support_springs, 8u);
  EXPECT_EQ(r2->frame.load_cell_springs, 0u);
}

TEST(DamBuilder, BadSettingsNameTheField) {
  DamSettings ds;
  ds.columns_per_face = 12;  // 12 columns of 15 mm in 270 mm leave 8.2 mm gaps: fine
  EXPECT_TRUE(validate_dam(ds).ok());
  ds.columns_per_face = 19;  // overlapping columns
  EXPECT_EQ(validate_dam(ds).error().field, "dam.columns_per_face");
  ds = DamSettings{};
  ds.pipe_diameter_m = -0.015;
  EXPECT_EQ(validate_dam(ds).error().field, "dam.pipe_diameter_m");
  ds = DamSettings{};
  ds.wall_thickness_m = 0.008;
  EXPECT_EQ(validate_dam(ds).error().field, "dam.wall_thickness_m");
  ds = DamSettings{};
  ds.beam_levels = {0.6, 0.4, 1.0};
  EXPECT_EQ(validate_dam(ds).error().field, "dam.beam_levels");
  ds = DamSettings{};
  ds.column_elements = 0;
  EXPECT_EQ(validate_dam(ds).error().field, "dam.column_elements");
}

}  // namespace
}  // namespace sabodem::testing
