// The reference paper's water flow model (Section 2.6), driving boulders (and loading the dam)
// through drag on their submerged part, F = 1/2 rho_w C_D A |u - v| (u - v), plus buoyancy. The
// water does not feel the boulders back (as in the paper). docs/flow-model.md states every
// reading of the paper this file makes:
//
//  approach domain (Eq. 11): U_d = U (1 - 0.2 d / h0), d the depth below the surface; the surface
//    velocity U makes the discharge U0 h0: the mean of the profile is 0.9 U, so U = U0 / 0.9.
//  trapping domain (Eqs. 12-18), the last `trapping_length` before the dam: the depth at the dam
//    h' follows the captured boulders' projected area over the flow section (Eq. 12); the mean
//    velocity is U_bar = h0/h' U (Eq. 13); the damming increment dh = k_m sin(theta_m) (D/W)
//    U^2/(2g) (Eq. 14, read as a velocity head), the damming depth h_s ~ N(h' + dh/2, dh/4) capped
//    at h' + dh and resampled each update; the profile U_d = (d/h)(alpha - beta) U_bar + beta U_bar
//    with alpha = alpha0 + gamma, beta = beta0 - 2 gamma, gamma = (1 - h0/h)(alpha0 + beta)/3
//    (Eqs. 15-18; Eq. 17's beta on both sides solved as the linear equation it is), alpha0 = 0.8
//    and beta0 = 1 so that at h = h0 the profile is Eq. 11's. The depth rises linearly from h0 at
//    the start of the trapping domain to h_s at the dam.
//  turbulence (Eq. 19): U_z ~ N(-0.15 U_d, 0.3 U_d / 4) clipped to +-0.3 U_d, normal to the bed,
//    per boulder and update, only in supercritical flow: local depth <= h_c = cbrt((h0 U)^2 / g).
//  water front: the water arrives with the debris; it starts at the release point and advances at
//    U0 (the experiment's "initial position of water is 3.5 m far from the dam").
//  buoyancy: the hydrostatic pressure of the flow (normal to the bed), with the push the rising
//    surface of the trapping domain adds along the bed.

#pragma once

#include <cstdint>
#include <vector>

#include "sabodem/engine/core/random.h"
#include "sabodem/engine/core/result.h"
#include "sabodem/engine/state/body_force_field.h"

namespace sabodem {

struct FlowSettings {
  bool enabled = true;
  double mean_velocity_mps = 2.0;  // U0 (paper Table 1)
  double depth_m = 0.10;           // h0 (paper Table 1)
  double drag_coefficient = 0.49;  // C_D (paper Table 1)
  double water_density_kg_m3 = 1000.0;
  bool buoyancy = true;
  // Readings of Section 2.6 other than ours, for docs/validation.md's table (both false: ours):
  // buoyancy as Archimedes' rho V g against gravity (still water), in place of the flow's
  // hydrostatic pressure normal to the bed; and Eqs. 13-18 with the dam's depth h_s throughout the
  // trapping domain (the paper writes h'), in place of the local depth.
  bool buoyancy_against_gravity = false;
  bool trapping_profile_at_dam_depth = false;
  // And Eq. 19's turbulent component along the flow ("tangential direction", read as the bed's
  // tangent): u = (1 + f) U_d along the bed, f drawn as for the normal reading, in place of
  // u_z = f U_d normal to the bed.
  bool turbulence_along_flow = false;
  // Length of the trapping domain upstream of the dam, at least; it reaches further upstream when
  // the deposit does (the dammed water stands over the whole deposit).
  double trapping_length_m = 0.5;

  double section_coefficient = 1.0;  // k_m of Eq. 14
  double column_angle_deg = 90.0;    // theta_m of Eq. 14: columns normal to the bed
  double capture_speed_mps = 0.2;    // a boulder this slow in the trapping domain is captured
  bool turbulence = true;
  double update_interval_s = 0.05;  // h', h_s and U_z are resampled this often
  bool advancing_front = true;
  bool drag_on_structure = true;  // the water's own load on the dam's members
  // Calibration (1 = the paper's model): drag on captured boulders, those Eq. 12 counts, is
  // multiplied by this. The paper's flow ignores the boulders' effect on the water, so a boulder
  // buried in the deposit feels the same water as one on its surface; in a packed deposit the
  // water seeps through the pores and most boulders are shielded (docs/validation.md).
  double deposit_drag_factor = 1.0;
  // The voidage drag (docs/flow-model.md), in place of deposit_drag_factor (which must then be 1):
  // the boulders' solid fraction on bins along the bed; in a bin the water is at most as fast as
  // the seepage at which the bin's boulders, under Di Felice's (1994) voidage function, take the
  // whole of the water's driving gradient; drag on a boulder is Di Felice's.
  bool voidage_drag = false;
  double water_viscosity_pa_s = 1.0e-3;  // mu, for the particle Reynolds number of Di Felice's chi
  // The water over the deposit (needs voidage_drag, whose grid gives the deposit's top): the
  // resting boulders take their part of the flow section, as Eq. 12 says they do at the dam, so
  // the discharge h0 U of Eq. 13 passes in the free column above the deposit's top. The column is
  // the local depth less the deposit, at least h0 (the water over a deposit runs no faster than
  // the approach); Eqs. 11-18 apply with the column's depth, and the surface rises where the
  // deposit would crowd the column below h0 (docs/flow-model.md).
  bool water_over_deposit = false;

  Status validate() const;
};

// Where things are, in the flume frame (x downstream along the bed, z normal to it, bed z = 0).
struct FlowGeometry {
  double gravity = 9.81;         // |g| [m/s^2]
  Vec3 down = -Vec3::UnitZ();    // unit vector of gravity
  double channel_width_m = 0.3;  // B
  double length_m = 4.35;        // the flume's, along the bed: the voidage grid covers [0, length]
  double boulder_diameter_m = 0.04;  // the largest: sizes the voidage grid's bins
  double dam_face_x_m = 4.0;         // upstream face of the dam
  double dam_depth_m = 0.09;
  double dam_height_m = 0.26;        // H of Eq. 12
  double column_diameter_m = 0.015;  // D of Eq. 14
  double clear_gap_m = 0.07;         // W of Eq. 14
  double front_start_x_m = 0.5;      // where the water front starts
  bool has_dam = true;
};

// The flow's state at the last update (for samples and tests).
struct FlowState {
  double captured_area_ratio = 0.0;  // sum A_di / A0
  double dam_depth_m = 0.0;          // h' (Eq. 12)
  double damming_increment_m = 0.0;  // dh (Eq. 14)
  double damming_depth_m = 0.0;      // h_s
  double mean_velocity_mps = 0.0;    // U_bar at the dam (Eq. 13)
  double alpha = 0.0, beta = 0.0;    // Eqs. 15-16 at the dam
  double front_x_m = 0.0;
  double trapping_start_x_m = 0.0;  // upstream end of the trapping domain (grows with the deposit)
  std::size_t captured = 0;

  // where the water pushes, along the bed, at the last step [N] (diagnostics)
  double drag_approach_n = 0.0;         // boulders upstream of the trapping domain
  double drag_trapping_n = 0.0;         // boulders in the trapping domain, not captured
  double drag_captured_n = 0.0;         // captured boulders (after deposit_drag_factor)
  double drag_structure_n = 0.0;        // the dam's members
  double buoyancy_n = 0.0;              // on boulders, normal to the bed
  double buoyancy_x_n = 0.0;            // on boulders, along the bed
  double drag_boulders_x_n = 0.0;       // all drag on boulders along the bed
  double densest_solid_fraction = 0.0;  // of the voidage grid's bins, at its last refresh
};

// Di Felice's (1994) exponent chi of the voidage function eps^-chi, at particle Reynolds number
// Re = rho eps |u - v| d / mu: 3.7 at high and low Re, 3.05 at Re = 10^1.5.
double di_felice_exponent(double reynolds);

// The gentlest bed slope at which the voidage drag's seepage limit leaves a lone boulder of the
// largest diameter, at rest in the surface velocity U, the paper's drag: below it the bed's slope
// is too small a gradient for the reading that a bin's boulders take all of it (the limit would
// throttle dilute bins), and a case is refused. [deg]; 4.75 deg for the paper's case.
double voidage_gentlest_slope_deg(const FlowSettings& flow, double gravity, double boulder_diameter,
                                  double channel_width);
// The voidage grid's cell count for a flume (bins x layers), to bound its memory.
double voidage_grid_cells(const FlowSettings& flow, double flume_length, double dam_height,
                          double boulder_diameter);

// The seepage through a packed bin: the interstitial slip |u - v| at which boulders of projected
// area per unit bin volume `area_per_volume`, at porosity `eps`, take the water's driving gradient
// `gradient` (rho g eps J per unit volume) under Di Felice's drag 1/2 rho C_D A eps^(2-chi)
// |u-v|^2. `diameter` sets the Reynolds number (iterated with chi). Returns the slip and its chi.
struct Seepage {
  double slip_mps = 0.0;
  double chi = 3.7;
};
Seepage seepage_slip(double eps, double area_per_volume, double gradient, double diameter,
                     double drag_coefficient, double density, double viscosity, double gravity);

class WaterFlow : public BodyForceField {
 public:
  WaterFlow(FlowSettings settings, FlowGeometry geometry, std::uint64_t seed);
  const char* name() const override { return "water flow"; }
  void begin_step(const BodyStore& bodies, double time_s, double dt_s, std::size_t slots) override;
  void apply(BodyStore& bodies, double time_s, double dt_s, std::size_t begin, std::size_t end,
             std::size_t slot) override;
  void end_step() override;
  void save_state(ArchiveWriter& w) const override;
  Status load_state(ArchiveReader& r) override;

  // ---- the model's pieces, exposed for tests and docs ----
  double surface_velocity() const { return surface_; }  // U
  double critical_depth() const;                        // h_c
  double depth_at(double x) const;                      // local flow depth
  double surface_slope_at(double x) const;              // d(depth)/dx: the surface's rise

  // Velocity along the bed at depth d below the local surface, at x (no deposit under it).
  double velocity_at(double x, double depth_below_surface) const;
  // The same in a free column of depth h (the local depth, or the column over a deposit).
  double velocity_in(double h, double depth_below_surface) const;
  // water_over_deposit: the deposit's top at x (0 without one), from the voidage grid's resting
  // boulders; and the free column over it for the paper's local depth h, at least h0.
  double deposit_top_at(double x) const;
  double column_over(double h, double deposit_top) const;
  // Eq. 12-13 and 15-17 for a given h' (pure).
  double dam_depth_for(double area_ratio) const;
  void profile_for(double h, double& u_bar, double& alpha, double& beta) const;
  const FlowState& state() const { return state_; }

  // The voidage grid (voidage_drag): bins along the bed, across the channel's width, in layers
  // normal to it, sized by the largest boulder d: bins 5 d long keep a lone boulder's own volume
  // from reading as a dense bin (it adds 1-2 % solids); layers d / 2 thick resolve the deposit's
  // top (0.2 m and 0.02 m in the paper's case). Refreshed every kRefresh: the paper's boulders
  // move 2 mm at most between.
  static constexpr double kRefresh = 1e-3;
  double bin_length() const { return bin_length_; }
  double layer_thickness() const { return layer_; }
  // At (x, z) in the flume frame: the water's velocity over the paper's, and eps^(2-chi).
  void voidage_at(double x, double z, double& ratio, double& factor) const;
  void refresh_voidage(const BodyStore& bodies);
  // The two bins around x along the bed and the second one's linear weight; false off the grid.
  bool bin_weights(double x, int& i0, double& w1) const;
  const FlowSettings& settings() const { return s_; }

 private:
  // the checkpointed state, listed once for both directions (core/state_archive.h)
  template <class Self, class A>
  static void visit(Self& self, A& a);
  // the voidage grid's cell of a bin and a layer (widened before the product)
  std::size_t cell_index(int bin, int layer) const {
    return static_cast<std::size_t>(bin) * static_cast<std::size_t>(layers_) +
           static_cast<std::size_t>(layer);
  }
  void update(const BodyStore& bodies, double time_s);
  double front_x(double time_s) const;

  FlowSettings s_;
  FlowGeometry g_;
  Random rng_;
  double surface_ = 0.0;
  double next_update_ = 0.0;
  FlowState state_;
  std::vector<double> uz_factor_;  // per boulder id: U_z / U_d, resampled each update
  // the voidage grid, bin (i, k) at i * layers_ + k: sums while refreshing, then per bin the
  // water's velocity over the paper's (1 in an empty bin) and Di Felice's eps^(2-chi)
  double bin_length_ = 0.0, layer_ = 0.0, grid_x0_ = 0.0;
  int face_bin_ = -1;  // the first bin behind the dam's back face (-1: no dam)
  int bins_ = 0, layers_ = 0;
  double next_voidage_ = 0.0;
  std::vector<double> bin_volume_, bin_area_, bin_momentum_;
  std::vector<double> bin_ratio_, bin_factor_;
  // water_over_deposit: per bin, the packed height of its resting boulders (the deposit's top)
  std::vector<double> deposit_top_;
  // the diagnostics of FlowState, per slot of apply(), summed in slot order by end_step()
  struct alignas(64) Tally {  // one cache line each: threads fill neighbouring slots
    double approach = 0, trapping = 0, captured = 0, structure = 0;
    double buoyancy = 0, buoyancy_x = 0, boulders_x = 0;
  };
  std::vector<Tally> tallies_;
};

// Submerged part of a sphere of radius r whose lowest point is `s` below the surface (0..2r).
double submerged_cap_area(double r, double s);    // projected area of the wet segment
double submerged_cap_volume(double r, double s);  // volume of the wet cap

}  // namespace sabodem
