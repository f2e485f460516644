// Everything a case specifies, as plain settings structs with defaults that reproduce the reference
// paper's experiment. Field names follow the case file (proto/sabodem/v1/case.proto), so that an
// error names the same path the user wrote ("flow.depth_m"). The engine knows nothing of the proto;
// the server maps one onto the other (server/case/case_mapping.cc).
#pragma once

#include <cstdint>
#include <string>

#include "sabodem/engine/bonds/grain_bonds.h"
#include "sabodem/engine/contact/linear_spring_dashpot.h"
#include "sabodem/engine/contact/pair_contact.h"
#include "sabodem/engine/flow/water_flow.h"
#include "sabodem/engine/integrate/integrator.h"
#include "sabodem/engine/observe/load_history.h"
#include "sabodem/engine/scene/dam_builder.h"

namespace sabodem {

struct FlumeSettings {
  double length_m = 4.35;
  double width_m = 0.30;
  double wall_height_m = 0.50;
  double slope_deg = 11.4;
};

struct BoulderSettings {
  int count = 1000;
  double diameter_min_m = 0.030;
  double diameter_max_m = 0.040;
  double specific_gravity = 2.6;
  // The pile's downstream face lies this far upstream of the dam's upstream face (the experiment's
  // 3.5 m). The pile fills the channel's width upstream of that face, in a jittered lattice.
  double release_distance_m = 3.5;
  double lattice_spacing_factor = 1.05;  // lattice pitch / largest diameter
  double initial_velocity_mps = 0.0;     // along the bed, at release
  // 0: all boulders start at rest-lattice places in a pile upstream of the release point and go
  // at once (one surge). > 0: they are fed instead, evenly over this many seconds, through an
  // inlet box just upstream of the release point (the channel's width, four largest diameters
  // long, supply_height_m deep), moving at initial_velocity_mps.
  double supply_duration_s = 0.0;
  double supply_height_m = 0.0;  // 0: the flow depth (flow.depth_m), at least one diameter
  // Multi-sphere grains (bonds/grain_bonds.h): members 1 is a plain sphere.
  GrainShape grain = {1, 1.5};
  GrainBondSettings grain_bonds = {1.0e6, 0.3};
  bool fed() const { return supply_duration_s > 0.0; }
};

// Contact laws for the three pairs a flume case has: the paper's Table 1 law for all three by
// default. Each pair holds every law's inputs and which law it uses (contact/pair_contact.h).
struct ContactSettings {
  PairContact boulder_boulder{paper_contact_law()};
  PairContact boulder_wall{paper_contact_law()};
  PairContact boulder_dam{paper_contact_law()};
};

struct NumericsSettings {
  double time_step_s = 0.0;  // 0: from the physics
  double contact_step_fraction = 0.2;
  double spring_step_fraction = 0.7;
  RotationMethod rotation = RotationMethod::kQuaternion;
  double skin_m = 0.0;  // 0: a tenth of the largest boulder diameter
  double max_overlap_fraction = 0.25;
  bool allow_above_critical = false;  // stability studies only
  bool boulder_orientation = false;   // integrate boulder orientation (output only)
  int threads = 0;                    // 0: every core the job is given (World::prepare)
  bool multi_rate = true;             // the frame on its own inner step (world/sub_cycler.h)
  int inner_steps = 0;                // 0: automatic
  // The contact normal force's time discretisation for every material pair (ContactOnset,
  // contact_onset.h): kStep as before; kExact resolves touch and release inside the step.
  ContactOnset contact_onset = ContactOnset::kStep;
};

struct OutputSettings {
  double end_time_s = 7.0;
  double sample_interval_s = 0.005;
  double snapshot_interval_s = 0.1;    // 0: no snapshots
  double checkpoint_interval_s = 1.0;  // simulated time between checkpoints; 0: none
  // The results' VTK files: true, turned about y by the slope into the world frame (gravity -z,
  // the flume tilted down as in the laboratory); false, the engine's bed coordinates.
  bool vtk_world_frame = true;
  // A hung dam's load cell as a logger records it: a second-order Butterworth low-pass at this
  // cutoff, run every step (load_cell_filter.h); 0: no filtered channel.
  double load_cell_filter_hz = 10.0;
};

// Design-guideline loads to compare against (paper Section 4.4).
struct DesignSettings {
  double internal_friction_deg = 35.0;  // phi_e
  double unit_weight_n_m3 = 15.9e3;     // gamma_e
  // C_e convention: Coulomb's active coefficient for a vertical back and a level deposit, with
  // this wall friction, horizontal component. 0 gives Rankine's tan^2(45 - phi/2).
  double wall_friction_deg = 35.0;
  double deposit_height_m = 0.0;  // h; 0: the dam height
  double width_m = 0.0;           // B; 0: the channel width
  // debris fluid force F = gamma_d / g D_d U^2 B (Japanese design standard)
  double debris_unit_weight_n_m3 = 0.0;  // 0: unit_weight_n_m3
  double flow_depth_m = 0.0;             // 0: flow.depth_m
  double flow_velocity_mps = 0.0;        // 0: flow.mean_velocity_mps
};

struct CaseSettings {
  std::string name = "flume-1-40";
  std::uint64_t seed = 1;
  FlumeSettings flume;
  bool has_dam = true;
  DamSettings dam;
  BoulderSettings boulders;
  FlowSettings flow;
  ContactSettings contact;
  NumericsSettings numerics;
  OutputSettings output;
  DesignSettings design;
  SummaryWindows figures;  // when the summary reads its figures (the paper's 1, 3, 5 s)
  // ensemble.members: how many seeds the server runs the case with (seed, seed + 1, ...); a
  // world runs one
  int ensemble_members = 1;
  double gravity_mps2 = 9.81;
  // resource limits the server applies (0: none)
  std::size_t max_elements = 0;
};

// The reference paper's experiment: the defaults, with the dam placed 0.35 m from the outflow end.
CaseSettings paper_flume_case();

}  // namespace sabodem
