#include "sabodem/engine/scene/dam_builder.h"

#include <cmath>
#include <sstream>
#include <string>

namespace sabodem {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

Status positive(double v, const char* field) {
  if (v > 0.0 && std::isfinite(v)) return {};
  return Error::invalid(field, "must be > 0, got " + num(v));
}

// Names built through a stream: GCC 12 warns falsely on "literal" + std::to_string (PR105329).
template <class... T>
std::string cat(const T&... parts) {
  std::ostringstream os;
  (os << ... << parts);
  return os.str();
}

double column_spacing(const DamSettings& s) {
  if (s.columns_per_face < 2) return 0.0;
  if (s.clear_gap_m > 0.0) return s.clear_gap_m + s.pipe_diameter_m;
  return (s.width_m - s.pipe_diameter_m) / (s.columns_per_face - 1);
}

}  // namespace

Status validate_dam(const DamSettings& s) {
  for (auto [v, f] : {std::pair{s.height_m, "dam.height_m"},
                      {s.width_m, "dam.width_m"},
                      {s.depth_m, "dam.depth_m"},
                      {s.pipe_diameter_m, "dam.pipe_diameter_m"},
                      {s.material.youngs_modulus_pa, "dam.material.youngs_modulus_pa"},
                      {s.material.shear_modulus_pa, "dam.material.shear_modulus_pa"},
                      {s.material.density_kg_m3, "dam.material.density_kg_m3"},
                      {s.load_cell_stiffness_n_per_m, "dam.load_cell_stiffness_n_per_m"},
                      {s.load_cell_rotational_stiffness_nm_per_rad,
                       "dam.load_cell_rotational_stiffness_nm_per_rad"}})
    if (Status st = positive(v, f); !st) return st;
  if (!std::isfinite(s.upstream_face_x_m) || !std::isfinite(s.base_z_m) ||
      !std::isfinite(s.centre_y_m))
    return Error::invalid("dam.upstream_face_x_m", "position must be finite");
  if (s.columns_per_face < 2 || s.columns_per_face > 50)
    return Error::invalid("dam.columns_per_face",
                          "must be in [2, 50], got " + std::to_string(s.columns_per_face));
  if (s.wall_thickness_m < 0.0 || 2.0 * s.wall_thickness_m >= s.pipe_diameter_m)
    return Error::invalid(
        "dam.wall_thickness_m",
        "must be 0 (solid) or less than half the pipe diameter, got " + num(s.wall_thickness_m));
  if (s.depth_m < 2.0 * s.pipe_diameter_m)
    return Error::invalid("dam.depth_m", "must be at least two pipe diameters (" +
                                             num(2.0 * s.pipe_diameter_m) + " m), got " +
                                             num(s.depth_m));
  if (s.clear_gap_m < 0.0) return Error::invalid("dam.clear_gap_m", "must be >= 0");
  const double gap = column_spacing(s) - s.pipe_diameter_m;
  if (!(gap > 0.0))
    return Error::invalid(s.clear_gap_m > 0.0 ? "dam.clear_gap_m" : "dam.columns_per_face",
                          "columns overlap: the clear gap would be " + num(gap) + " m");
  if (s.height_m < 2.0 * s.pipe_diameter_m)
    return Error::invalid("dam.height_m", "must be at least two pipe diameters");
  if (s.beam_levels.empty())
    return Error::invalid("dam.beam_levels", "needs at least one level (1.0 is the top)");
  double prev = 0.0;
  for (double f : s.beam_levels) {
    if (!(f > prev && f <= 1.0))
      return Error::invalid("dam.beam_levels",
                            "must be increasing fractions of the height in (0, 1], got " + num(f));
    prev = f;
  }
  if (std::abs(s.beam_levels.back() - 1.0) > 1e-12)
    return Error::invalid("dam.beam_levels", "the last level must be the top (1.0)");
  if (s.column_elements < 2 || s.column_elements > 200)
    return Error::invalid("dam.column_elements",
                          "must be in [2, 200], got " + std::to_string(s.column_elements));
  if (s.beam_elements < 1 || s.beam_elements > 200)
    return Error::invalid("dam.beam_elements",
                          "must be in [1, 200], got " + std::to_string(s.beam_elements));
  if (s.column_elements < static_cast<int>(s.beam_levels.size()) + 1)
    return Error::invalid(
        "dam.column_elements",
        "must be at least one per storey (" + std::to_string(s.beam_levels.size() + 1) + ")");
  if (!(s.damping_ratio >= 0.0 && s.damping_ratio <= 1.0))
    return Error::invalid("dam.damping_ratio", "must be in [0, 1], got " + num(s.damping_ratio));
  if (s.base_clearance_m < 0.0) return Error::invalid("dam.base_clearance_m", "must be >= 0");
  return {};
}

Result<FrameDesc> describe_dam(const DamSettings& s) {
  if (Status st = validate_dam(s); !st) return st.error();
  FrameDesc d;
  d.damping_ratio = s.damping_ratio;
  d.contact_material = s.contact_material;
  d.rigid = s.rigid;

  d.load_direction = Vec3::UnitX();
  const int nc = s.columns_per_face;
  const double r = 0.5 * s.pipe_diameter_m;
  const double spacing = column_spacing(s);
  const double span = spacing * (nc - 1);
  const double x_face[2] = {s.upstream_face_x_m + r, s.upstream_face_x_m + s.depth_m - r};
  const double z_top = s.base_z_m + s.height_m - r;  // centre of the top joint spheres
  const double z_foot = s.base_z_m + (s.support == DamSupport::kHung ? s.base_clearance_m : 0.0);
  const int levels = static_cast<int>(s.beam_levels.size());
  auto level_z = [&](int l) {
    return l + 1 == levels ? z_top : z_foot + s.beam_levels[l] * (z_top - z_foot);
  };

  // nodes: per face and column, the foot then each level
  auto node_id = [&](int face, int col, int level /* -1: foot */) {
    return (face * nc + col) * (levels + 1) + (level + 1);
  };
  d.nodes.resize(2 * static_cast<std::size_t>(nc) * static_cast<std::size_t>(levels + 1));
  for (int face = 0; face < 2; ++face)
    for (int c = 0; c < nc; ++c) {
      const double y = s.centre_y_m - 0.5 * span + spacing * c;
      for (int l = -1; l < levels; ++l) {
        FrameNode& n = d.nodes[node_id(face, c, l)];
        n.position = Vec3(x_face[face], y, l < 0 ? z_foot : level_z(l));
        if (l < 0 && s.support == DamSupport::kFixedBase) n.support = NodeSupport::kFixed;
        if (l == levels - 1 && s.support == DamSupport::kHung) n.support = NodeSupport::kHung;
      }
    }
  d.load_cell.stiffness_n_per_m = s.load_cell_stiffness_n_per_m / (2 * nc);
  d.load_cell.rotational_stiffness_nm_per_rad =
      s.load_cell_rotational_stiffness_nm_per_rad / (2 * nc);

  FrameMember proto;
  proto.outer_diameter_m = s.pipe_diameter_m;
  proto.inner_diameter_m =
      s.wall_thickness_m > 0.0 ? s.pipe_diameter_m - 2.0 * s.wall_thickness_m : 0.0;
  proto.material = s.material;
  const char face_tag[2] = {'U', 'D'};
  auto height_mm = [&](int l) { return std::lround(1000.0 * (level_z(l) - s.base_z_m)); };
  for (int face = 0; face < 2; ++face)
    for (int c = 0; c < nc; ++c) {
      FrameMember m = proto;
      m.kind = face == 0 ? MemberKind::kUpstreamColumn : MemberKind::kDownstreamColumn;
      m.name = cat(face_tag[face], c + 1, " column");
      m.from = node_id(face, c, -1);
      m.to = node_id(face, c, levels - 1);
      for (int l = 0; l + 1 < levels; ++l) m.through.push_back(node_id(face, c, l));
      m.elements = s.column_elements;
      d.members.push_back(m);
    }
  for (int l = 0; l < levels; ++l) {
    for (int face = 0; face < 2; ++face)
      for (int c = 0; c + 1 < nc; ++c) {
        FrameMember m = proto;
        m.kind = MemberKind::kBeam;
        m.name =
            cat(face_tag[face], c + 1, '-', face_tag[face], c + 2, " beam @", height_mm(l), " mm");
        m.from = node_id(face, c, l);
        m.to = node_id(face, c + 1, l);
        m.elements = s.beam_elements;
        d.members.push_back(m);
      }
    for (int c = 0; c < nc; ++c) {
      FrameMember m = proto;
      m.kind = MemberKind::kStrut;
      m.name = cat('U', c + 1, "-D", c + 1, " strut @", height_mm(l), " mm");
      m.from = node_id(0, c, l);
      m.to = node_id(1, c, l);
      m.elements = s.beam_elements;
      d.members.push_back(m);
    }
  }
  if (s.side_braces) {
    for (int c : {0, nc - 1})
      for (int l = -1; l + 1 < levels; ++l) {
        FrameMember m = proto;
        m.kind = MemberKind::kBrace;
        m.name = cat("side brace ", c + 1, " storey ", l + 2);
        m.from = node_id(0, c, l);
        m.to = node_id(1, c, l + 1);
        m.elements = s.beam_elements + 1;
        d.members.push_back(m);
      }
  }
  return d;
}

Result<DamReport> build_dam(World& world, const DamSettings& s) {
  auto desc = describe_dam(s);
  if (!desc) return desc.error();
  auto frame = build_frame(world, *desc);
  if (!frame) return frame.error();
  DamReport rep;
  rep.frame = *frame;
  rep.clear_gap_m = column_spacing(s) - s.pipe_diameter_m;
  rep.width_m = column_spacing(s) * (s.columns_per_face - 1) + s.pipe_diameter_m;
  rep.members = desc->members.size();
  const BodyStore& b = world.bodies();
  for (std::size_t i = 0; i < b.size(); ++i)
    if (b.kind[i] == BodyKind::kStructure) rep.mass_kg += b.mass[i];
  return rep;
}

}  // namespace sabodem
