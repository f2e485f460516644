#include "sabodem/engine/scene/case_builder.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sabodem/engine/core/random.h"
#include "sabodem/engine/scene/boulder_feed.h"

namespace sabodem {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

struct Collector {
  std::vector<Error> errors;
  void need(bool ok, const std::string& field, const std::string& rule, double got) {
    if (!ok) errors.push_back(Error::invalid(field, rule + ", got " + num(got)));
  }
  void add(const Status& s) {
    if (!s) errors.push_back(s.error());
  }
};

bool finite_positive(double v) {
  return v > 0.0 && std::isfinite(v);
}

// The boulder pile: a lattice upstream of the release point, filled bottom layer first.
struct PileLayout {
  double pitch = 0.0;    // along the flume and normal to the bed
  double pitch_y = 0.0;  // across
  int per_row = 0;       // lattice sites across the channel
  int rows = 0;          // along the flume, between the flume start and the release point
  int layers = 0;        // that fit under the wall top
  double release_x = 0.0;
  std::size_t capacity() const {
    return static_cast<std::size_t>(per_row) * static_cast<std::size_t>(rows) *
           static_cast<std::size_t>(layers);
  }
};

// floor(x) as a count: a ratio of in-range lengths can still exceed int (a 1e-300 m boulder in a
// 0.3 m flume), and converting that is undefined; such a count is clamped, never wrapped
int count_of(double x) {
  if (!(x > 0.0)) return 0;
  return x >= 2147483647.0 ? 2147483647 : static_cast<int>(std::floor(x));
}

PileLayout pile_layout(const CaseSettings& c) {
  PileLayout p;
  const BoulderSettings& b = c.boulders;
  p.pitch = b.lattice_spacing_factor * b.diameter_max_m;
  p.per_row = count_of(c.flume.width_m / p.pitch);
  p.pitch_y = p.per_row > 0 ? c.flume.width_m / p.per_row : 0.0;
  const double face = c.has_dam ? c.dam.upstream_face_x_m : c.flume.length_m;
  p.release_x = face - b.release_distance_m;
  p.rows = count_of(p.release_x / p.pitch);
  p.layers = count_of(c.flume.wall_height_m / p.pitch);
  return p;
}

// The fed supply's inlet: the channel's width, four largest diameters long, ending at the release
// point, as deep as the flow (at least one diameter, at most the walls).
BoulderFeedSettings feed_settings(const CaseSettings& c, double release_x) {
  const BoulderSettings& b = c.boulders;
  BoulderFeedSettings s;
  s.count = static_cast<std::size_t>(b.count);
  s.duration_s = b.supply_duration_s;
  s.diameter_min_m = b.diameter_min_m;
  s.diameter_max_m = b.diameter_max_m;
  s.density = 1000.0 * b.specific_gravity;
  s.material = kBoulderMaterial;
  const double depth = b.supply_height_m > 0.0
                           ? b.supply_height_m
                           : (c.flow.enabled ? c.flow.depth_m : b.diameter_max_m);
  const double height = std::min(c.flume.wall_height_m, std::max(depth, 1.05 * b.diameter_max_m));
  s.box_lo = Vec3(release_x - 4.0 * b.diameter_max_m, -0.5 * c.flume.width_m, 0.0);
  s.box_hi = Vec3(release_x, 0.5 * c.flume.width_m, height);
  s.velocity = Vec3(b.initial_velocity_mps, 0.0, 0.0);
  s.grain = b.grain;
  return s;
}

}  // namespace

CaseSettings paper_flume_case() {
  return CaseSettings{};
}

std::vector<Error> validate_case(const CaseSettings& c) {
  Collector v;
  const FlumeSettings& f = c.flume;
  v.need(finite_positive(f.length_m) && f.length_m <= 1000.0, "flume.length_m",
         "must be in (0, 1000]", f.length_m);
  v.need(finite_positive(f.width_m) && f.width_m <= 100.0, "flume.width_m", "must be in (0, 100]",
         f.width_m);
  v.need(finite_positive(f.wall_height_m), "flume.wall_height_m", "must be > 0", f.wall_height_m);
  v.need(f.slope_deg >= 0.0 && f.slope_deg < 60.0, "flume.slope_deg", "must be in [0, 60)",
         f.slope_deg);
  v.need(finite_positive(c.gravity_mps2) && c.gravity_mps2 < 100.0, "gravity_mps2",
         "must be in (0, 100)", c.gravity_mps2);

  if (c.has_dam) {
    const DamSettings& d = c.dam;
    v.add(validate_dam(d));
    if (v.errors.empty()) {
      const double spacing = d.clear_gap_m > 0.0
                                 ? d.clear_gap_m + d.pipe_diameter_m
                                 : (d.width_m - d.pipe_diameter_m) / (d.columns_per_face - 1);
      const double built_width = spacing * (d.columns_per_face - 1) + d.pipe_diameter_m;
      const double half_room = 0.5 * f.width_m - std::abs(d.centre_y_m);
      if (built_width > 2.0 * half_room + 1e-12)
        v.errors.push_back(Error::invalid(
            d.clear_gap_m > 0.0 ? "dam.clear_gap_m" : "dam.width_m",
            "the dam (" + num(built_width) + " m wide) must fit in the flume (flume.width_m " +
                num(f.width_m) + " m, centre offset " + num(d.centre_y_m) + " m)"));
      v.need(d.height_m <= f.wall_height_m, "dam.height_m",
             "must be <= flume.wall_height_m (" + num(f.wall_height_m) + " m)", d.height_m);
      v.need(d.upstream_face_x_m > 0.0 && d.upstream_face_x_m + d.depth_m <= f.length_m,
             "dam.upstream_face_x_m",
             "the dam must stand inside the flume: 0 < x and x + dam.depth_m <= flume.length_m (" +
                 num(f.length_m) + " m)",
             d.upstream_face_x_m);
    }
  }

  const BoulderSettings& b = c.boulders;
  v.need(b.count >= 0 && b.count <= 2000000, "boulders.count", "must be in [0, 2000000]", b.count);
  v.need(finite_positive(b.diameter_min_m), "boulders.diameter_min_m", "must be > 0",
         b.diameter_min_m);
  v.need(finite_positive(b.diameter_max_m) && b.diameter_max_m >= b.diameter_min_m,
         "boulders.diameter_max_m",
         "must be >= boulders.diameter_min_m (" + num(b.diameter_min_m) + " m)", b.diameter_max_m);
  v.need(b.diameter_max_m < std::min(f.width_m, f.wall_height_m), "boulders.diameter_max_m",
         "must be smaller than the flume (width " + num(f.width_m) + " m, walls " +
             num(f.wall_height_m) + " m)",
         b.diameter_max_m);
  v.need(finite_positive(b.specific_gravity) && b.specific_gravity < 30.0,
         "boulders.specific_gravity", "must be in (0, 30)", b.specific_gravity);
  v.need(finite_positive(b.release_distance_m), "boulders.release_distance_m", "must be > 0",
         b.release_distance_m);
  v.need(b.lattice_spacing_factor >= 1.0 && b.lattice_spacing_factor <= 5.0,
         "boulders.lattice_spacing_factor", "must be in [1, 5]", b.lattice_spacing_factor);
  v.need(std::isfinite(b.initial_velocity_mps) && std::abs(b.initial_velocity_mps) <= 50.0,
         "boulders.initial_velocity_mps", "must be in [-50, 50]", b.initial_velocity_mps);
  v.need(b.supply_duration_s >= 0.0 && b.supply_duration_s <= 3600.0, "boulders.supply_duration_s",
         "must be 0 (a pile released at once) or in (0, 3600]", b.supply_duration_s);
  v.need(
      b.supply_height_m >= 0.0 && b.supply_height_m <= f.wall_height_m, "boulders.supply_height_m",
      "must be 0 (the flow depth) or in (0, flume.wall_height_m = " + num(f.wall_height_m) + " m]",
      b.supply_height_m);
  v.need(b.grain.members >= 1 && b.grain.members <= 4, "boulders.grain_members",
         "must be 1 (spheres) to 4", b.grain.members);
  if (b.grain.members > 1) {
    v.need(b.fed(), "boulders.grain_members",
           "above 1 needs a fed supply (boulders.supply_duration_s > 0): the pile is a lattice of "
           "spheres",
           b.grain.members);
    // above 2 the members would no longer overlap their neighbours: not one grain
    v.need(b.grain.aspect_ratio > 1.0 && b.grain.aspect_ratio <= 2.0, "boulders.grain_aspect_ratio",
           "must be in (1, 2]", b.grain.aspect_ratio);
    v.need(
        finite_positive(b.grain_bonds.stiffness_n_per_m) && b.grain_bonds.stiffness_n_per_m <= 1e12,
        "boulders.grain_bond_stiffness_n_per_m", "must be in (0, 1e12]",
        b.grain_bonds.stiffness_n_per_m);
    v.need(b.grain_bonds.damping_ratio >= 0.0 && b.grain_bonds.damping_ratio <= 10.0,
           "boulders.grain_bond_damping_ratio", "must be in [0, 10]", b.grain_bonds.damping_ratio);
  }
  if (v.errors.empty() && b.count > 0) {
    const PileLayout p = pile_layout(c);
    if (p.release_x <= 0.0) {
      v.errors.push_back(Error::invalid("boulders.release_distance_m",
                                        "the release point must lie inside the flume: at most " +
                                            num(c.has_dam ? c.dam.upstream_face_x_m : f.length_m) +
                                            " m, got " + num(b.release_distance_m)));
    } else if (!b.fed() && p.capacity() < static_cast<std::size_t>(b.count)) {
      v.errors.push_back(Error::invalid(
          "boulders.count", "must fit in the pile upstream of the release point (room for " +
                                std::to_string(p.capacity()) + " boulders of " +
                                num(b.diameter_max_m) + " m), got " + std::to_string(b.count)));
    }
  }

  v.add(c.flow.validate());
  if (c.flow.enabled && c.flow.voidage_drag && v.errors.empty()) {
    const double gentlest =
        voidage_gentlest_slope_deg(c.flow, c.gravity_mps2, b.diameter_max_m, f.width_m);
    v.need(f.slope_deg >= gentlest, "flume.slope_deg",
           "must be >= " + num(gentlest) +
               " deg with flow.voidage_drag at this flow and boulder "
               "size: the seepage limit reads the bed's slope as the water's gradient, and on a "
               "gentler bed it would throttle the drag on a lone boulder",
           f.slope_deg);
    const double cells =
        voidage_grid_cells(c.flow, f.length_m, c.has_dam ? c.dam.height_m : 0.0, b.diameter_max_m);
    v.need(cells <= 1e7, "boulders.diameter_max_m",
           "too small for the voidage grid over this flume (" + num(cells) +
               " cells, at most 1e7: bins 5 diameters long, layers half a diameter thick)",
           b.diameter_max_m);
  }
  if (c.flow.enabled && c.has_dam)
    v.need(c.flow.trapping_length_m < c.dam.upstream_face_x_m, "flow.trapping_length_m",
           "must be shorter than the distance from the flume start to the dam (" +
               num(c.dam.upstream_face_x_m) + " m)",
           c.flow.trapping_length_m);

  // each pair's law holds its own inputs (its ranges, then what they must satisfy together)
  const LawContext law_context{c.numerics.contact_onset};
  for (auto [prefix, pair] : {std::pair{"contact.boulder_boulder.", &c.contact.boulder_boulder},
                              std::pair{"contact.boulder_wall.", &c.contact.boulder_wall},
                              std::pair{"contact.boulder_dam.", &c.contact.boulder_dam}})
    for (const Error& e : pair->check(law_context, prefix)) v.errors.push_back(e);

  const NumericsSettings& n = c.numerics;
  v.need(n.time_step_s >= 0.0 && n.time_step_s < 1.0, "numerics.time_step_s",
         "must be 0 (automatic) or a step in (0, 1) s", n.time_step_s);
  v.need(n.contact_step_fraction > 0.0 && n.contact_step_fraction <= 1.0,
         "numerics.contact_step_fraction", "must be in (0, 1]", n.contact_step_fraction);
  v.need(n.spring_step_fraction > 0.0 && n.spring_step_fraction <= 1.0,
         "numerics.spring_step_fraction", "must be in (0, 1]", n.spring_step_fraction);
  v.need(n.skin_m >= 0.0 && n.skin_m < 1.0, "numerics.skin_m", "must be in [0, 1)", n.skin_m);
  v.need(n.max_overlap_fraction > 0.0 && n.max_overlap_fraction <= 1.0,
         "numerics.max_overlap_fraction", "must be in (0, 1]", n.max_overlap_fraction);
  v.need(n.threads >= 0 && n.threads <= 256, "numerics.threads",
         "must be 0 (every core the job is given) or a count in [1, 256]", n.threads);
  v.need(n.inner_steps >= 0 && n.inner_steps <= 100000, "numerics.inner_steps",
         "must be 0 (automatic) or a count in [1, 100000]", n.inner_steps);

  const OutputSettings& o = c.output;
  v.need(finite_positive(o.end_time_s) && o.end_time_s <= 3600.0, "output.end_time_s",
         "must be in (0, 3600]", o.end_time_s);
  v.need(finite_positive(o.sample_interval_s) && o.sample_interval_s <= o.end_time_s,
         "output.sample_interval_s", "must be in (0, output.end_time_s]", o.sample_interval_s);
  v.need(o.snapshot_interval_s >= 0.0 && o.snapshot_interval_s <= 3600.0,
         "output.snapshot_interval_s", "must be 0 (none) or in (0, 3600]", o.snapshot_interval_s);
  v.need(o.checkpoint_interval_s >= 0.0 && o.checkpoint_interval_s <= 3600.0,
         "output.checkpoint_interval_s", "must be 0 (none) or in (0, 3600]",
         o.checkpoint_interval_s);
  if (o.sample_interval_s > 0.0 && o.end_time_s / o.sample_interval_s > 1e7)
    v.errors.push_back(
        Error::invalid("output.sample_interval_s", "would give more than 1e7 samples"));

  const SummaryWindows& fw = c.figures;
  v.need(finite_positive(fw.load_after_front_s) && fw.load_after_front_s <= 3600.0,
         "figures.load_after_front_s", "must be in (0, 3600]", fw.load_after_front_s);
  v.need(fw.plateau_from_s >= 0.0 && fw.plateau_from_s <= 3600.0, "figures.plateau_from_s",
         "must be in [0, 3600]", fw.plateau_from_s);
  v.need(std::isfinite(fw.plateau_to_s) && fw.plateau_to_s > fw.plateau_from_s &&
             fw.plateau_to_s <= 3600.0,
         "figures.plateau_to_s", "must be in (figures.plateau_from_s, 3600]", fw.plateau_to_s);

  const DesignSettings& ds = c.design;
  v.need(ds.internal_friction_deg > 0.0 && ds.internal_friction_deg < 90.0,
         "design.internal_friction_deg", "must be in (0, 90)", ds.internal_friction_deg);
  v.need(ds.wall_friction_deg >= 0.0 && ds.wall_friction_deg <= ds.internal_friction_deg,
         "design.wall_friction_deg", "must be in [0, design.internal_friction_deg]",
         ds.wall_friction_deg);
  v.need(finite_positive(ds.unit_weight_n_m3), "design.unit_weight_n_m3", "must be > 0",
         ds.unit_weight_n_m3);
  for (auto [val, field] : {std::pair{ds.deposit_height_m, "design.deposit_height_m"},
                            {ds.width_m, "design.width_m"},
                            {ds.debris_unit_weight_n_m3, "design.debris_unit_weight_n_m3"},
                            {ds.flow_depth_m, "design.flow_depth_m"},
                            {ds.flow_velocity_mps, "design.flow_velocity_mps"}})
    v.need(val >= 0.0 && std::isfinite(val), field, "must be >= 0 (0: from the case)", val);

  if (c.max_elements > 0 && v.errors.empty()) {
    std::size_t structure = 0;
    if (c.has_dam) {
      const std::size_t nc = static_cast<std::size_t>(c.dam.columns_per_face);
      structure = 2 * nc * static_cast<std::size_t>(c.dam.column_elements) +
                  c.dam.beam_levels.size() * (2 * (nc - 1) + nc) *
                      static_cast<std::size_t>(c.dam.beam_elements) +
                  2 * nc;
    }
    const std::size_t total = structure + static_cast<std::size_t>(b.count);
    if (total > c.max_elements)
      v.errors.push_back(Error{ErrorCode::kLimitExceeded,
                               "the case has " + std::to_string(total) +
                                   " elements; this server accepts at most " +
                                   std::to_string(c.max_elements),
                               "boulders.count"});
  }
  return v.errors;
}

// Where the channel starts: behind the pile (or the feed's inlet), at x = 0 at the latest.
double upstream_end_x(const CaseSettings& c) {
  const PileLayout pile = pile_layout(c);
  const BoulderFeedSettings feed = feed_settings(c, pile.release_x);
  return c.boulders.fed() ? std::min(0.0, feed.box_lo.x())
                          : std::min(0.0, pile.release_x - pile.rows * pile.pitch);
}

std::vector<Plane> flume_planes(const CaseSettings& c) {
  const FlumeSettings& f = c.flume;
  const double back = upstream_end_x(c);
  // the channel: bed, two side walls, and a back wall behind the pile (paper: 3 plane elements,
  // plus the back wall that holds the pile before release)
  const double len = f.length_m - back;
  const Vec3 mid(back + 0.5 * len, 0.0, 0.0);
  Plane bed = Plane::rectangle(mid, Vec3::UnitX(), Vec3::UnitY(), 0.5 * len, 0.5 * f.width_m,
                               kWallMaterial);
  bed.name = "bed";
  Plane left =
      Plane::rectangle(Vec3(mid.x(), -0.5 * f.width_m, 0.5 * f.wall_height_m), Vec3::UnitZ(),
                       Vec3::UnitX(), 0.5 * f.wall_height_m, 0.5 * len, kWallMaterial);
  left.name = "left wall";
  Plane right =
      Plane::rectangle(Vec3(mid.x(), 0.5 * f.width_m, 0.5 * f.wall_height_m), Vec3::UnitX(),
                       Vec3::UnitZ(), 0.5 * len, 0.5 * f.wall_height_m, kWallMaterial);
  right.name = "right wall";
  Plane end = Plane::rectangle(Vec3(back, 0.0, 0.5 * f.wall_height_m), Vec3::UnitY(), Vec3::UnitZ(),
                               0.5 * f.width_m, 0.5 * f.wall_height_m, kWallMaterial);
  end.name = "upstream end";
  return {bed, left, right, end};
}

Result<Scene> build_case(const CaseSettings& c) {
  if (auto errors = validate_case(c); !errors.empty()) return errors.front();
  const FlumeSettings& f = c.flume;
  const double theta = deg_to_rad(f.slope_deg);
  const Vec3 down(std::sin(theta), 0.0, -std::cos(theta));

  WorldSettings ws;
  ws.gravity = c.gravity_mps2 * down;
  ws.rotation = c.numerics.rotation;
  ws.broad_phase.skin =
      c.numerics.skin_m > 0.0 ? c.numerics.skin_m : 0.1 * c.boulders.diameter_max_m;
  ws.time_step.fixed_s = c.numerics.time_step_s;
  ws.time_step.contact_fraction = c.numerics.contact_step_fraction;
  ws.time_step.spring_fraction = c.numerics.spring_step_fraction;
  ws.time_step.allow_above_critical = c.numerics.allow_above_critical;
  ws.stability.max_overlap_fraction = c.numerics.max_overlap_fraction;
  ws.boulder_orientation = c.numerics.boulder_orientation;
  ws.threads = c.numerics.threads;
  ws.load_cell_filter_hz = c.output.load_cell_filter_hz;
  ws.time_step.multi_rate = c.numerics.multi_rate;
  ws.time_step.inner_steps = c.numerics.inner_steps;
  ws.grain_bonds = c.boulders.grain_bonds;

  const PileLayout pile = pile_layout(c);
  const BoulderFeedSettings feed = feed_settings(c, pile.release_x);
  const double back = upstream_end_x(c);
  ws.remove_outside = true;
  ws.domain.lo = Vec3(back - 0.1, -0.5 * f.width_m - 0.05, -0.2);
  ws.domain.hi = Vec3(f.length_m, 0.5 * f.width_m + 0.05, f.wall_height_m + 1.0);

  // the normal force's time discretisation is a numerical choice: every pair takes the case's
  const LawContext law_context{c.numerics.contact_onset};
  ContactLawTable laws(3, c.contact.boulder_boulder.model(law_context));
  laws.set(kBoulderMaterial, kWallMaterial, c.contact.boulder_wall.model(law_context));
  laws.set(kBoulderMaterial, kDamMaterial, c.contact.boulder_dam.model(law_context));

  Scene scene;
  scene.world = std::make_unique<World>(ws, laws);
  World& w = *scene.world;
  SceneInfo& info = scene.info;

  w.planes() = flume_planes(c);
  info.planes = w.planes().size();

  std::size_t expected = static_cast<std::size_t>(c.boulders.count) + 200;
  w.bodies().reserve(expected);
  if (c.has_dam) {
    DamSettings d = c.dam;
    d.contact_material = kDamMaterial;
    auto dam = build_dam(w, d);
    if (!dam) return dam.error();
    info.structure_cylinders = dam->frame.cylinders;
    info.structure_spheres = dam->frame.spheres;
    info.anchors = dam->frame.anchors;
    info.connect_springs = dam->frame.springs;
    info.members = dam->members;
    info.dam_mass_kg = dam->mass_kg;
    info.clear_gap_m = dam->clear_gap_m;
  }

  // the pile, bottom layer first, rows from the release point upstream
  Random rng(c.seed);
  const BoulderSettings& b = c.boulders;
  const double rho = 1000.0 * b.specific_gravity;
  int placed = 0;
  const int pile_count = b.fed() ? 0 : b.count;
  for (int layer = 0; layer < pile.layers && placed < pile_count; ++layer)
    for (int row = 0; row < pile.rows && placed < pile_count; ++row)
      for (int col = 0; col < pile.per_row && placed < pile_count; ++col) {
        BodyDesc bd;
        bd.kind = BodyKind::kBoulder;
        bd.material = kBoulderMaterial;
        bd.radius = 0.5 * rng.uniform(b.diameter_min_m, b.diameter_max_m);
        bd.density = rho;
        const double room_x = 0.5 * pile.pitch - bd.radius;
        const double room_y = 0.5 * pile.pitch_y - bd.radius;
        bd.position =
            Vec3(pile.release_x - (row + 0.5) * pile.pitch + rng.uniform(-0.5, 0.5) * room_x,
                 -0.5 * f.width_m + (col + 0.5) * pile.pitch_y +
                     rng.uniform(-0.5, 0.5) * std::max(0.0, room_y),
                 (layer + 0.5) * pile.pitch);
        bd.velocity = Vec3(b.initial_velocity_mps, 0.0, 0.0);
        auto id = w.bodies().add(bd);
        if (!id) return id.error();
        ++placed;
        info.pile_height_m = std::max(info.pile_height_m, (layer + 1) * pile.pitch);
      }
  info.boulders = static_cast<std::size_t>(placed);
  info.release_x_m = pile.release_x;
  info.pile_back_x_m = back;
  info.pile_capacity = pile.capacity();
  if (b.fed() && b.count > 0) {
    w.add_boulder_source(std::make_unique<BoulderFeed>(feed, c.seed));
    info.boulders = feed.count;
    info.pile_back_x_m = feed.box_lo.x();
    info.pile_height_m = feed.box_hi.z();
  }

  if (c.flow.enabled) {
    FlowGeometry g;
    g.gravity = c.gravity_mps2;
    g.down = down;
    g.channel_width_m = f.width_m;
    g.length_m = f.length_m;
    g.boulder_diameter_m = c.boulders.diameter_max_m;
    g.has_dam = c.has_dam;
    g.dam_face_x_m = c.has_dam ? c.dam.upstream_face_x_m : f.length_m;
    g.dam_depth_m = c.dam.depth_m;
    g.dam_height_m = c.dam.height_m;
    g.column_diameter_m = c.dam.pipe_diameter_m;
    g.clear_gap_m = c.has_dam ? info.clear_gap_m : 1.0;
    g.front_start_x_m = pile.release_x;
    auto flow = std::make_unique<WaterFlow>(c.flow, g, c.seed);
    scene.flow = flow.get();
    w.add_force_field(std::move(flow));
  }

  info.design = design_loads(c);
  const std::size_t bodies = w.bodies().size();
  // hot and cold columns (~430 B/body), ~6 candidate pairs per body at ~90 B, grid and scratch
  info.memory_estimate_bytes = bodies * (430 + 6 * 90 + 64) + w.springs().size() * 700 + (1u << 20);
  if (Status s = w.prepare(); !s) return s.error();
  return scene;
}

}  // namespace sabodem
