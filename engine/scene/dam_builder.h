// A steel (at 1/40 scale: wooden) open Sabo dam of pipe members: a row of upstream columns and a
// row of downstream columns, tied at each beam level by beams across the flow (on both faces) and
// struts along it, optionally braced on the two side faces. Columns run through the intermediate
// levels; at the top, every column ends in a spherical joint element where the top beams and
// struts meet it (8 spheres for the default 2 x 4 columns, as in the paper's model).
//
// Defaults reproduce the reference paper's 1/40 model (Section 3, Fig. 13b): 260 mm high, 270 mm
// wide, 90 mm deep, 15 mm wooden columns, hung from the trestle through the load cell at the top.
// What the paper does not state (column count, levels, wood properties, load-cell stiffness) is
// chosen and stated in docs/dam.md.
#pragma once

#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/engine/scene/frame_builder.h"

namespace sabodem {

enum class DamSupport : std::uint8_t {
  kHung = 0,       // hung from the trestle through the load cell (the experiment)
  kFixedBase = 1,  // clamped at the bed (a prototype dam on its foundation)
};

struct DamSettings {
  // geometry, in the flume's frame (x downstream along the bed, y across, z normal to the bed)
  double upstream_face_x_m = 4.2;  // x of the upstream columns' upstream surface

  double base_z_m = 0.0;  // bed level under the dam
  double centre_y_m = 0.0;
  double height_m = 0.26;
  double width_m = 0.27;  // outside to outside of the outer columns
  double depth_m = 0.09;  // outside of the upstream face to outside of the downstream face
  int columns_per_face = 4;
  double clear_gap_m = 0.0;         // > 0: space columns by this gap (width then follows from it)
  double base_clearance_m = 0.002;  // hung dam: gap between the column feet and the bed
  std::vector<double> beam_levels = {0.5, 1.0};  // fractions of the height; 1.0 = the top
  bool side_braces = false;                      // a diagonal on each side face, per storey
  // pipes
  double pipe_diameter_m = 0.015;
  double wall_thickness_m = 0.0;                        // 0: a solid rod (the wooden model)
  FrameMaterial material{9.0e9, 0.6e9, 450.0, 50.0e6};  // wood (hinoki), bending strength 50 MPa
  int column_elements = 10;
  int beam_elements = 2;  // with 10 per column: 120 cylinders, the paper's 119 (Table 1)
  double damping_ratio = 0.05;
  DamSupport support = DamSupport::kHung;
  bool rigid = false;  // every element fixed, no connect springs: Eq. 20 only (studies)

  // the load cell as a whole (split evenly over the hangers at the column tops)
  double load_cell_stiffness_n_per_m = 2.0e6;
  double load_cell_rotational_stiffness_nm_per_rad = 400.0;
  std::uint16_t contact_material = 0;
};

struct DamReport {
  FrameReport frame;
  double clear_gap_m = 0.0;  // between neighbouring columns of a face
  double width_m = 0.0;      // as built
  std::size_t members = 0;
  double mass_kg = 0.0;
};

// Checks the settings (field paths "dam.*"); the flume builder checks that it fits the channel.
Status validate_dam(const DamSettings& s);
// The frame the settings describe (nodes and members), without building it.
Result<FrameDesc> describe_dam(const DamSettings& s);
Result<DamReport> build_dam(World& world, const DamSettings& s);

}  // namespace sabodem
