#include "sabodem/server/case/field_ranges.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/unknown_field_set.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_map>

namespace sabodem::server {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

constexpr bool kOpen = true, kClosed = false;

// The ranges are physical, not the paper's: wide enough for any flume, model or prototype dam
// a designer would simulate, narrow enough that a step, a mass or a count derived from them
// stays a finite double. Relations between fields are the engine's validate_case.
const std::vector<FieldRange> kRanges = {
    {"sabodem.v1.Case.seed", 0, 1.8446744073709552e19, kClosed, kClosed},
    {"sabodem.v1.Case.gravity_mps2", 0, 100, kOpen, kOpen},
    {"sabodem.v1.Flume.length_m", 0, 1000, kOpen, kClosed},
    {"sabodem.v1.Flume.width_m", 0, 100, kOpen, kClosed},
    {"sabodem.v1.Flume.wall_height_m", 0, 100, kOpen, kClosed},
    {"sabodem.v1.Flume.slope_deg", 0, 60, kClosed, kOpen},
    {"sabodem.v1.Material.youngs_modulus_pa", 1e4, 1e13, kClosed, kClosed},
    {"sabodem.v1.Material.shear_modulus_pa", 1e4, 1e13, kClosed, kClosed},
    {"sabodem.v1.Material.density_kg_m3", 10, 1e5, kClosed, kClosed},
    {"sabodem.v1.Material.yield_stress_pa", 0, 1e11, kOpen, kClosed},
    {"sabodem.v1.Dam.upstream_face_x_m", 0, 1000, kOpen, kClosed},
    {"sabodem.v1.Dam.centre_y_m", -50, 50, kClosed, kClosed},
    {"sabodem.v1.Dam.height_m", 0, 100, kOpen, kClosed},
    {"sabodem.v1.Dam.width_m", 0, 100, kOpen, kClosed},
    {"sabodem.v1.Dam.depth_m", 0, 100, kOpen, kClosed},
    {"sabodem.v1.Dam.columns_per_face", 2, 50, kClosed, kClosed},
    {"sabodem.v1.Dam.clear_gap_m", 0, 100, kClosed, kClosed},
    {"sabodem.v1.Dam.beam_levels", 0, 1, kOpen, kClosed},
    {"sabodem.v1.Dam.pipe_diameter_m", 0, 10, kOpen, kClosed},
    {"sabodem.v1.Dam.wall_thickness_m", 0, 5, kClosed, kClosed},
    {"sabodem.v1.Dam.column_elements", 2, 200, kClosed, kClosed},
    {"sabodem.v1.Dam.beam_elements", 1, 200, kClosed, kClosed},
    {"sabodem.v1.Dam.damping_ratio", 0, 1, kClosed, kClosed},
    {"sabodem.v1.Dam.load_cell_stiffness_n_per_m", 0, 1e12, kOpen, kClosed},
    {"sabodem.v1.Dam.load_cell_rotational_stiffness_nm_per_rad", 0, 1e12, kOpen, kClosed},
    {"sabodem.v1.Dam.base_clearance_m", 0, 10, kClosed, kClosed},
    {"sabodem.v1.Boulders.count", 0, 2000000, kClosed, kClosed},
    {"sabodem.v1.Boulders.diameter_min_m", 0, 100, kOpen, kClosed},
    {"sabodem.v1.Boulders.diameter_max_m", 0, 100, kOpen, kClosed},
    {"sabodem.v1.Boulders.specific_gravity", 0, 30, kOpen, kOpen},
    {"sabodem.v1.Boulders.release_distance_m", 0, 1000, kOpen, kClosed},
    {"sabodem.v1.Boulders.lattice_spacing_factor", 1, 5, kClosed, kClosed},
    {"sabodem.v1.Boulders.initial_velocity_mps", -50, 50, kClosed, kClosed},
    {"sabodem.v1.Boulders.supply_duration_s", 0, 3600, kClosed, kClosed},
    {"sabodem.v1.Boulders.grain_members", 1, 4, kClosed, kClosed},
    {"sabodem.v1.Boulders.grain_aspect_ratio", 1, 2, kOpen, kClosed},
    {"sabodem.v1.Boulders.grain_bond_stiffness_n_per_m", 0, 1e12, kOpen, kClosed},
    {"sabodem.v1.Boulders.grain_bond_damping_ratio", 0, 10, kClosed, kClosed},
    {"sabodem.v1.Boulders.supply_height_m", 0, 100, kClosed, kClosed},
    {"sabodem.v1.Flow.mean_velocity_mps", 0, 50, kClosed, kClosed},
    {"sabodem.v1.Flow.depth_m", 0, 100, kOpen, kClosed},
    {"sabodem.v1.Flow.drag_coefficient", 0, 10, kClosed, kClosed},
    {"sabodem.v1.Flow.water_density_kg_m3", 0, 5000, kOpen, kOpen},
    {"sabodem.v1.Flow.trapping_length_m", 0, 1000, kOpen, kClosed},
    {"sabodem.v1.Flow.section_coefficient", 0, 10, kClosed, kClosed},
    {"sabodem.v1.Flow.column_angle_deg", 0, 180, kClosed, kClosed},
    {"sabodem.v1.Flow.capture_speed_mps", 0, 50, kClosed, kClosed},
    {"sabodem.v1.Flow.update_interval_s", 0, 10, kOpen, kClosed},
    {"sabodem.v1.Flow.deposit_drag_factor", 0, 1, kClosed, kClosed},
    {"sabodem.v1.Flow.water_viscosity_pa_s", 0, 100, kOpen, kClosed},
    // a contact spring stiffer than 1e12 N/m would need a step below 1e-9 s for a 30 mm boulder
    {"sabodem.v1.ContactLaw.normal_stiffness_n_per_m", 0, 1e12, kOpen, kClosed},
    {"sabodem.v1.ContactLaw.tangential_stiffness_n_per_m", 0, 1e12, kClosed, kClosed},
    {"sabodem.v1.ContactLaw.damping_ratio", 0, 10, kClosed, kClosed},
    {"sabodem.v1.ContactLaw.damping_rate_per_s", 0, 1e9, kClosed, kClosed},
    {"sabodem.v1.ContactLaw.tangential_damping_ratio", 0, 10, kClosed, kClosed},
    {"sabodem.v1.ContactLaw.friction", 0, 10, kClosed, kClosed},
    {"sabodem.v1.ContactLaw.cohesion_n", 0, 1e9, kClosed, kClosed},
    {"sabodem.v1.ContactLaw.rolling_friction", 0, 10, kClosed, kClosed},
    {"sabodem.v1.ContactLaw.rolling_stiffness_factor", 0, 1e3, kOpen, kClosed},
    {"sabodem.v1.ContactLaw.rolling_damping_ratio", 0, 10, kClosed, kClosed},
    {"sabodem.v1.ContactLaw.youngs_modulus_pa", 1e4, 1e13, kClosed, kClosed},
    {"sabodem.v1.ContactLaw.poisson_ratio", -1, 0.5, kOpen, kClosed},
    {"sabodem.v1.ContactLaw.other_youngs_modulus_pa", 1e4, 1e13, kClosed, kClosed},
    {"sabodem.v1.ContactLaw.other_poisson_ratio", -1, 0.5, kOpen, kClosed},
    {"sabodem.v1.ContactLaw.restitution", 1e-3, 1, kClosed, kClosed},
    {"sabodem.v1.ContactLaw.reference_speed_m_per_s", 0, 1e3, kOpen, kClosed},
    {"sabodem.v1.Numerics.time_step_s", 0, 1, kClosed, kOpen},
    {"sabodem.v1.Numerics.contact_step_fraction", 0, 1, kOpen, kClosed},
    {"sabodem.v1.Numerics.spring_step_fraction", 0, 1, kOpen, kClosed},
    {"sabodem.v1.Numerics.skin_m", 0, 1, kClosed, kOpen},
    {"sabodem.v1.Numerics.max_overlap_fraction", 0, 1, kOpen, kClosed},
    {"sabodem.v1.Numerics.threads", 0, 256, kClosed, kClosed},
    {"sabodem.v1.Numerics.inner_steps", 0, 100000, kClosed, kClosed},
    {"sabodem.v1.Output.end_time_s", 0, 3600, kOpen, kClosed},
    {"sabodem.v1.Output.sample_interval_s", 0, 3600, kOpen, kClosed},
    {"sabodem.v1.Output.snapshot_interval_s", 0, 3600, kClosed, kClosed},
    {"sabodem.v1.Output.checkpoint_interval_s", 0, 3600, kClosed, kClosed},
    {"sabodem.v1.Output.load_cell_filter_hz", 0, 1e4, kClosed, kClosed},
    {"sabodem.v1.Figures.load_after_front_s", 0, 3600, kOpen, kClosed},
    {"sabodem.v1.Figures.plateau_from_s", 0, 3600, kClosed, kClosed},
    {"sabodem.v1.Figures.plateau_to_s", 0, 3600, kOpen, kClosed},
    {"sabodem.v1.Design.internal_friction_deg", 0, 90, kOpen, kOpen},
    {"sabodem.v1.Design.unit_weight_n_m3", 0, 1e6, kOpen, kClosed},
    {"sabodem.v1.Design.wall_friction_deg", 0, 90, kClosed, kOpen},
    {"sabodem.v1.Design.deposit_height_m", 0, 100, kClosed, kClosed},
    {"sabodem.v1.Design.width_m", 0, 100, kClosed, kClosed},
    {"sabodem.v1.Design.debris_unit_weight_n_m3", 0, 1e6, kClosed, kClosed},
    {"sabodem.v1.Design.flow_depth_m", 0, 100, kClosed, kClosed},
    {"sabodem.v1.Design.flow_velocity_mps", 0, 50, kClosed, kClosed},
    {"sabodem.v1.Ensemble.members", 1, 64, kClosed, kClosed},
};

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string rule(const FieldRange& r) {
  return std::string("must be in ") + (r.lo_open ? "(" : "[") + num(r.lo) + ", " + num(r.hi) +
         (r.hi_open ? ")" : "]");
}

bool inside(const FieldRange& r, double v) {
  const bool above = r.lo_open ? v > r.lo : v >= r.lo;
  const bool below = r.hi_open ? v < r.hi : v <= r.hi;
  return above && below;
}

double number(const Reflection* rf, const Message& m, const FieldDescriptor* f, int i) {
  const bool rep = f->is_repeated();
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
      return rep ? rf->GetRepeatedDouble(m, f, i) : rf->GetDouble(m, f);
    case FieldDescriptor::CPPTYPE_FLOAT:
      return rep ? rf->GetRepeatedFloat(m, f, i) : rf->GetFloat(m, f);
    case FieldDescriptor::CPPTYPE_INT32:
      return rep ? rf->GetRepeatedInt32(m, f, i) : rf->GetInt32(m, f);
    case FieldDescriptor::CPPTYPE_INT64:
      return static_cast<double>(rep ? rf->GetRepeatedInt64(m, f, i) : rf->GetInt64(m, f));
    case FieldDescriptor::CPPTYPE_UINT32:
      return rep ? rf->GetRepeatedUInt32(m, f, i) : rf->GetUInt32(m, f);
    case FieldDescriptor::CPPTYPE_UINT64:
      return static_cast<double>(rep ? rf->GetRepeatedUInt64(m, f, i) : rf->GetUInt64(m, f));
    default:
      return 0.0;
  }
}

bool is_number(const FieldDescriptor* f) {
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
    case FieldDescriptor::CPPTYPE_FLOAT:
    case FieldDescriptor::CPPTYPE_INT32:
    case FieldDescriptor::CPPTYPE_INT64:
    case FieldDescriptor::CPPTYPE_UINT32:
    case FieldDescriptor::CPPTYPE_UINT64:
      return true;
    default:
      return false;
  }
}

void walk(const Message& m, const std::string& prefix, std::vector<Violation>* out) {
  const Reflection* rf = m.GetReflection();
  const auto& unknown = rf->GetUnknownFields(m);
  for (int i = 0; i < unknown.field_count(); ++i)
    out->push_back(
        {prefix.empty() ? m.GetDescriptor()->name() : prefix.substr(0, prefix.size() - 1),
         "unknown field number " + std::to_string(unknown.field(i).number()) +
             " (not in this server's " + m.GetDescriptor()->full_name() + ")"});
  std::vector<const FieldDescriptor*> fields;
  rf->ListFields(m, &fields);
  for (const FieldDescriptor* f : fields) {
    const std::string path = prefix + f->name();
    const int n = f->is_repeated() ? rf->FieldSize(m, f) : 1;
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      for (int i = 0; i < n; ++i)
        walk(f->is_repeated() ? rf->GetRepeatedMessage(m, f, i) : rf->GetMessage(m, f),
             f->is_repeated() ? path + "[" + std::to_string(i) + "]." : path + ".", out);
      continue;
    }
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_ENUM) {
      for (int i = 0; i < n; ++i) {
        const int v = f->is_repeated() ? rf->GetRepeatedEnumValue(m, f, i) : rf->GetEnumValue(m, f);
        if (!f->enum_type()->FindValueByNumber(v))
          out->push_back(
              {path, "unknown value " + std::to_string(v) + " of " + f->enum_type()->full_name()});
      }
      continue;
    }
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_STRING) {
      const std::string v = rf->GetString(m, f);  // no repeated strings in a case
      if (v.size() > kMaxNameBytes)
        out->push_back({path, "at most " + std::to_string(kMaxNameBytes) + " bytes, got " +
                                  std::to_string(v.size())});
      else if (std::size_t bad = first_invalid_utf8(v); bad != std::string::npos)
        out->push_back({path, "not UTF-8 (byte " + std::to_string(bad) + ")"});
      continue;
    }
    if (!is_number(f)) continue;  // bools: the parser has already held them to true/false
    const FieldRange* r = find_range(f->full_name());
    for (int i = 0; i < n; ++i) {
      const double v = number(rf, m, f, i);
      const std::string at = f->is_repeated() ? path + "[" + std::to_string(i) + "]" : path;
      if (!std::isfinite(v))
        out->push_back({at, "must be a finite number, got " + num(v)});
      else if (r && !inside(*r, v))
        out->push_back({at, rule(*r) + ", got " + num(v)});
      else if (!r)
        out->push_back({at,
                        "has no range on this server (report this: the server is out of "
                        "step with its proto)"});
    }
  }
}

}  // namespace

const std::vector<FieldRange>& field_ranges() {
  return kRanges;
}

const FieldRange* find_range(const std::string& full_name) {
  static const std::unordered_map<std::string, const FieldRange*> index = [] {
    std::unordered_map<std::string, const FieldRange*> m;
    for (const FieldRange& r : kRanges) m.emplace(r.field, &r);
    return m;
  }();
  auto it = index.find(full_name);
  return it == index.end() ? nullptr : it->second;
}

void check_fields(const Message& m, std::vector<Violation>* out) {
  walk(m, "", out);
}

std::size_t first_invalid_utf8(const std::string& s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned c = p[i];
    std::size_t len = 0;
    std::uint32_t cp = 0, min = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      len = 2, cp = c & 0x1F, min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, cp = c & 0x0F, min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, cp = c & 0x07, min = 0x10000;
    } else {
      return i;
    }
    if (i + len > n) return i;
    for (std::size_t k = 1; k < len; ++k) {
      if ((p[i + k] & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (p[i + k] & 0x3F);
    }
    // overlong forms, surrogates and code points past U+10FFFF are not UTF-8
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return i;
    i += len;
  }
  return std::string::npos;
}

}  // namespace sabodem::server
