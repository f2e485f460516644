#include "sabodem/server/case/case_mapping.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "sabodem/engine/core/version.h"
#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/server/case/field_ranges.h"
#include "sabodem/server/case/proto_json.h"

namespace sabodem::server {
namespace {

// copy a present optional field into the settings
template <class T, class U>
void take(bool has, U value, T& into) {
  if (has) into = static_cast<T>(value);
}

#define TAKE(msg, field, into) take((msg).has_##field(), (msg).field(), into)

void contact_from(const v1::ContactLaw& m, ContactParams& p, PairLaw& law) {
  if (m.law() == v1::HERTZ_MINDLIN) law.law = ContactLawKind::kHertzMindlin;
  if (m.law() == v1::LINEAR_SPRING_DASHPOT) law.law = ContactLawKind::kLinearSpringDashpot;
  TAKE(m, youngs_modulus_pa, law.youngs_modulus_pa);
  TAKE(m, poisson_ratio, law.poisson_ratio);
  TAKE(m, other_youngs_modulus_pa, law.other_youngs_modulus_pa);
  TAKE(m, other_poisson_ratio, law.other_poisson_ratio);
  TAKE(m, restitution, law.restitution);
  TAKE(m, reference_speed_m_per_s, law.reference_speed_m_per_s);
  TAKE(m, normal_stiffness_n_per_m, p.normal_stiffness);
  TAKE(m, tangential_stiffness_n_per_m, p.tangential_stiffness);
  TAKE(m, damping_ratio, p.normal_damping_ratio);
  TAKE(m, damping_rate_per_s, p.normal_damping_rate);
  TAKE(m, tangential_damping_ratio, p.tangential_damping_ratio);
  TAKE(m, friction, p.friction);
  TAKE(m, cohesion_n, p.cohesion);
  TAKE(m, rolling_friction, p.rolling_friction);
  TAKE(m, rolling_stiffness_factor, p.rolling_stiffness_factor);
  TAKE(m, rolling_damping_ratio, p.rolling_damping_ratio);
}

void contact_to(const ContactParams& p, const PairLaw& law, v1::ContactLaw* m) {
  if (law.law == ContactLawKind::kHertzMindlin) {  // a linear pair's case stays as it was
    m->set_law(v1::HERTZ_MINDLIN);
    m->set_youngs_modulus_pa(law.youngs_modulus_pa);
    m->set_poisson_ratio(law.poisson_ratio);
    if (law.other_youngs_modulus_pa > 0.0)
      m->set_other_youngs_modulus_pa(law.other_youngs_modulus_pa);
    if (law.other_poisson_ratio > -1.0) m->set_other_poisson_ratio(law.other_poisson_ratio);
    m->set_restitution(law.restitution);
    m->set_reference_speed_m_per_s(law.reference_speed_m_per_s);
  }
  m->set_normal_stiffness_n_per_m(p.normal_stiffness);
  m->set_tangential_stiffness_n_per_m(p.tangential_stiffness);
  m->set_damping_ratio(p.normal_damping_ratio);
  m->set_damping_rate_per_s(p.normal_damping_rate);
  m->set_tangential_damping_ratio(p.tangential_damping_ratio);
  m->set_friction(p.friction);
  m->set_cohesion_n(p.cohesion);
  m->set_rolling_friction(p.rolling_friction);
  m->set_rolling_stiffness_factor(p.rolling_stiffness_factor);
  m->set_rolling_damping_ratio(p.rolling_damping_ratio);
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// "no such field in flume; did you mean `length_m`?" (the nearest names by edit distance, when
// near enough to be a slip), or the list of the fields there are when none is near.
std::string unknown_field(const std::string& key, const google::protobuf::Descriptor* d,
                          const std::string& prefix) {
  std::size_t best = std::string::npos;
  std::vector<std::string> near;
  std::string all;
  for (int i = 0; i < d->field_count(); ++i) {
    const std::string& name = d->field(i)->name();
    all += (all.empty() ? "" : ", ") + name;
    const std::size_t dist = edit_distance(key, name);
    if (dist < best) {
      best = dist;
      near.clear();
    }
    if (dist == best) near.push_back(name);
  }
  const std::string where =
      prefix.empty() ? "a case" : "`" + prefix.substr(0, prefix.size() - 1) + "`";
  std::string m = "no such field in " + where;
  if (best != std::string::npos && best <= std::max<std::size_t>(2, key.size() / 3)) {
    m += "; did you mean ";
    for (std::size_t i = 0; i < near.size(); ++i)
      m += (i ? (i + 1 == near.size() ? " or " : ", ") : "") + ("`" + near[i] + "`");
    return m + "?";
  }
  return m + " (its fields: " + all + ")";
}

// The case file as strict JSON, with what a person needs to fix it: a syntax error's line and
// column with the line itself and a caret under the spot, and a key given twice (JSON parsers
// keep one of the two silently; protobuf's complains about a "oneof" the file never mentions).
struct StrictJson {
  nlohmann::json value;
  std::string field, error;  // set when the text is not a usable JSON object
};

std::string excerpt(const std::string& text, std::size_t byte) {
  byte = std::min(byte, text.size());
  std::size_t line_start = text.rfind('\n', byte == 0 ? 0 : byte - 1);
  line_start = line_start == std::string::npos ? 0 : line_start + 1;
  if (byte > 0 && byte <= text.size() && line_start == byte && byte == text.size()) {
    // the error is the end of the file: show its last line
    const std::size_t prev = text.rfind('\n', byte >= 2 ? byte - 2 : 0);
    line_start = prev == std::string::npos ? 0 : prev + 1;
  }
  std::size_t line_end = text.find('\n', line_start);
  if (line_end == std::string::npos) line_end = text.size();
  std::string line = text.substr(line_start, std::min<std::size_t>(line_end - line_start, 160));
  std::size_t col = byte > line_start ? byte - line_start : 0;
  col = std::min(col, line.size());
  for (char& c : line)
    if (c == '\t') c = ' ';
  return "\n  " + line + "\n  " + std::string(col > 0 ? col - 1 : 0, ' ') + "^";
}

StrictJson strict_json(const std::string& text) {
  StrictJson out;
  std::vector<std::set<std::string>> keys;  // per open object
  std::vector<std::string> path;            // the keys leading to the open objects
  std::string last_key, duplicate;
  auto cb = [&](int, nlohmann::json::parse_event_t ev, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (ev == E::object_start) {
      keys.emplace_back();
      path.push_back(last_key);
    } else if (ev == E::object_end) {
      if (!keys.empty()) keys.pop_back();
      if (!path.empty()) path.pop_back();
    } else if (ev == E::key) {
      last_key = parsed.get<std::string>();
      if (!keys.empty() && !keys.back().insert(last_key).second && duplicate.empty()) {
        for (std::size_t i = 1; i < path.size(); ++i) duplicate += path[i] + ".";
        duplicate += last_key;
      }
    } else if (ev == E::array_start) {
      path.push_back(last_key);  // objects inside an array are named by the array
      keys.emplace_back();
    } else if (ev == E::array_end) {
      if (!keys.empty()) keys.pop_back();
      if (!path.empty()) path.pop_back();
    }
    return true;
  };
  try {
    out.value = nlohmann::json::parse(text, cb);
  } catch (const nlohmann::json::parse_error& e) {
    // "[json.exception.parse_error.101] parse error at line 2, column 5: syntax error while
    // parsing object - unexpected ..." -> "line 2, column 5: unexpected ..." with the line shown
    std::string m = e.what();
    if (const std::size_t at = m.find(" at line "); at != std::string::npos) m = m.substr(at + 4);
    for (const char* noise :
         {"syntax error while parsing object key - ",
          "syntax error while parsing object separator - ", "syntax error while parsing object - ",
          "syntax error while parsing array - ", "syntax error while parsing value - "})
      if (const std::size_t n = m.find(noise); n != std::string::npos)
        m.erase(n, std::string(noise).size());
    if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
      out.field = "case_json";
      out.error = "empty: a case file is a JSON object, at least {}";
      return out;
    }
    out.field = "case_json";
    out.error = "not valid JSON: " + m + excerpt(text, e.byte);
    return out;
  } catch (const nlohmann::json::exception& e) {
    // the parser's other refusals (a number beyond a double: "number overflow parsing '1e400'")
    std::string m = e.what();
    if (const std::size_t at = m.find("] "); at != std::string::npos) m = m.substr(at + 2);
    out.field = "case_json";
    out.error = "not valid JSON: " + m;
    return out;
  }
  if (!duplicate.empty()) {
    out.field = duplicate;
    out.error = "given twice: each field may appear once (remove one of the two)";
    return out;
  }
  if (!out.value.is_object()) {
    out.field = "case_json";
    out.error = "a case file is a JSON object ({...}), got " + std::string(out.value.type_name());
  }
  return out;
}

// Protobuf's JSON parser is lenient where a case file must not be: it takes "yes" for true. The
// text is therefore read once more as strict JSON and every value held to its field's JSON type
// (proto3 JSON still allows numbers as strings, "NaN" among them: the field checks refuse those).
std::string strict_types(const nlohmann::json& j, const google::protobuf::Descriptor* d,
                         const std::string& prefix) {
  if (!j.is_object()) return "";
  for (const auto& [key, value] : j.items()) {
    const google::protobuf::FieldDescriptor* f = d->FindFieldByName(key);
    if (!f) f = d->FindFieldByCamelcaseName(key);
    if (!f) return prefix + key + ": " + unknown_field(key, d, prefix);
    const std::string path = prefix + f->name();
    auto one = [&](const nlohmann::json& v, const std::string& at) -> std::string {
      if (v.is_null()) return "";
      if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_BOOL && !v.is_boolean())
        return at + ": must be true or false, got " + v.dump();
      if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE)
        return strict_types(v, f->message_type(), at + ".");
      return "";
    };
    if (f->is_repeated() && value.is_array()) {
      for (std::size_t i = 0; i < value.size(); ++i)
        if (std::string e = one(value[i], path + "[" + std::to_string(i) + "]"); !e.empty())
          return e;
    } else if (std::string e = one(value, path); !e.empty()) {
      return e;
    }
  }
  return "";
}

}  // namespace

Result<v1::Case> parse_case_json(const std::string& text) {
  if (text.size() > kMaxCaseJsonBytes)
    return Error::invalid("case_json", "at most " + std::to_string(kMaxCaseJsonBytes) +
                                           " bytes, got " + std::to_string(text.size()));
  if (std::size_t bad = first_invalid_utf8(text); bad != std::string::npos)
    return Error::invalid("case_json", "not UTF-8 text: byte " + std::to_string(bad) +
                                           " starts no valid UTF-8 sequence");
  const StrictJson strict = strict_json(text);
  if (!strict.error.empty()) return Error::invalid(strict.field, strict.error);
  if (std::string e = strict_types(strict.value, v1::Case::descriptor(), ""); !e.empty()) {
    const std::size_t colon = e.find(": ");
    return Error::invalid(e.substr(0, colon), e.substr(colon + 2));
  }
  v1::Case c;
  google::protobuf::util::JsonParseOptions opt;
  opt.ignore_unknown_fields = false;
  const auto st = google::protobuf::util::JsonStringToMessage(text, &c, opt);
  if (!st.ok()) {
    std::string msg(st.message());
    // the parser's messages are terse ("Unexpected token."): say what file it is about
    return Error::invalid("case_json",
                          "not a valid case file (proto3 JSON of sabodem.v1.Case): " + msg);
  }
  return c;
}

std::string case_json_with_provenance(const std::string& text) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return text;
  j["provenance"] = {{"sabodem_version", version()}, {"git_revision", git_revision()}};
  return j.dump(2) + "\n";
}

namespace {
// The paper's case, the defaults every derived value is measured against (made once).
const CaseSettings& paper_defaults() {
  static const CaseSettings paper = paper_flume_case();
  return paper;
}
}  // namespace

std::vector<std::string> case_notes(const v1::Case& c, const CaseSettings& s) {
  std::vector<std::string> notes;
  char buf[256];
  const v1::Figures& fg = c.figures();
  if (!(fg.has_load_after_front_s() && fg.has_plateau_from_s() && fg.has_plateau_to_s()) &&
      std::abs(s.boulders.diameter_max_m - paper_defaults().boulders.diameter_max_m) > 1e-12) {
    std::snprintf(buf, sizeof(buf),
                  "figures: load at front + %.3g s, plateau over front + %.3g to %.3g s (the "
                  "paper's 1, 3, 5 s scaled by sqrt(boulders.diameter_max_m / 0.04 m))",
                  s.figures.load_after_front_s, s.figures.plateau_from_s, s.figures.plateau_to_s);
    notes.push_back(buf);
  }
  if (!c.has_dam()) {
    notes.push_back(
        "no dam in the case: no dam load is computed (the loads are 0 and the design load is "
        "the guideline's for the paper's dam height); \"dam\": {} gives the paper's dam");
    return notes;
  }
  const v1::Dam& d = c.dam();
  if (!d.has_upstream_face_x_m() && c.flume().has_length_m()) {
    std::snprintf(buf, sizeof(buf),
                  "dam.upstream_face_x_m = %.4g m: as far from the flume's end as the paper's dam "
                  "(flume.length_m %.4g m)",
                  s.dam.upstream_face_x_m, s.flume.length_m);
    notes.push_back(buf);
  }
  if (!d.has_width_m() && c.flume().has_width_m()) {
    std::snprintf(buf, sizeof(buf),
                  "dam.width_m = %.4g m: the flume's width %.4g m less the paper's wall clearance",
                  s.dam.width_m, s.flume.width_m);
    notes.push_back(buf);
  }
  if (d.has_clear_gap_m() && d.clear_gap_m() > 0.0 && !d.has_columns_per_face()) {
    std::snprintf(buf, sizeof(buf),
                  "dam.columns_per_face = %d: as many as fit dam.width_m %.4g m at "
                  "dam.clear_gap_m %.4g m (built width %.4g m)",
                  s.dam.columns_per_face, s.dam.width_m, d.clear_gap_m(),
                  (s.dam.columns_per_face - 1) * (d.clear_gap_m() + s.dam.pipe_diameter_m) +
                      s.dam.pipe_diameter_m);
    notes.push_back(buf);
  } else if (!(d.has_clear_gap_m() && d.clear_gap_m() > 0.0) && s.dam.columns_per_face > 1) {
    std::snprintf(buf, sizeof(buf),
                  "dam.clear_gap_m = %.4g m: %d columns per face spread over dam.width_m %.4g m",
                  (s.dam.width_m - s.dam.pipe_diameter_m) / (s.dam.columns_per_face - 1) -
                      s.dam.pipe_diameter_m,
                  s.dam.columns_per_face, s.dam.width_m);
    notes.push_back(buf);
  }
  return notes;
}

Result<v1::Case> case_from_spec(const v1::CaseSpec& spec) {
  switch (spec.spec_case()) {
    case v1::CaseSpec::kCase:
      return spec.case_();
    case v1::CaseSpec::kCaseJson:
      return parse_case_json(spec.case_json());
    case v1::CaseSpec::SPEC_NOT_SET:
      break;
  }
  return Error::invalid("spec", "empty: give a case or the text of a case file");
}

CaseSettings to_settings(const v1::Case& c, std::vector<Violation>* violations) {
  CaseSettings s = paper_defaults();
  if (c.has_name()) s.name = c.name();
  if (c.has_seed()) s.seed = c.seed();
  TAKE(c, gravity_mps2, s.gravity_mps2);

  const v1::Flume& f = c.flume();
  TAKE(f, length_m, s.flume.length_m);
  TAKE(f, width_m, s.flume.width_m);
  TAKE(f, wall_height_m, s.flume.wall_height_m);
  TAKE(f, slope_deg, s.flume.slope_deg);

  s.has_dam = c.has_dam();
  if (c.has_dam()) {
    const v1::Dam& d = c.dam();
    DamSettings& o = s.dam;
    TAKE(d, upstream_face_x_m, o.upstream_face_x_m);
    TAKE(d, centre_y_m, o.centre_y_m);
    TAKE(d, height_m, o.height_m);
    TAKE(d, width_m, o.width_m);
    TAKE(d, depth_m, o.depth_m);
    TAKE(d, columns_per_face, o.columns_per_face);
    TAKE(d, clear_gap_m, o.clear_gap_m);
    if (d.beam_levels_size() > 64 && violations)
      violations->push_back(
          {"dam.beam_levels", "at most 64 levels, got " + std::to_string(d.beam_levels_size())});
    if (d.beam_levels_size() > 0)
      o.beam_levels.assign(d.beam_levels().begin(),
                           d.beam_levels().begin() + std::min(d.beam_levels_size(), 64));
    TAKE(d, side_braces, o.side_braces);
    TAKE(d, pipe_diameter_m, o.pipe_diameter_m);
    TAKE(d, wall_thickness_m, o.wall_thickness_m);
    const v1::Material& m = d.material();
    TAKE(m, youngs_modulus_pa, o.material.youngs_modulus_pa);
    TAKE(m, shear_modulus_pa, o.material.shear_modulus_pa);
    TAKE(m, density_kg_m3, o.material.density_kg_m3);
    TAKE(m, yield_stress_pa, o.material.yield_stress_pa);
    TAKE(d, column_elements, o.column_elements);
    TAKE(d, beam_elements, o.beam_elements);
    TAKE(d, damping_ratio, o.damping_ratio);
    if (d.support() == v1::FIXED_BASE) o.support = DamSupport::kFixedBase;
    if (d.support() == v1::HUNG) o.support = DamSupport::kHung;
    TAKE(d, load_cell_stiffness_n_per_m, o.load_cell_stiffness_n_per_m);
    TAKE(d, load_cell_rotational_stiffness_nm_per_rad, o.load_cell_rotational_stiffness_nm_per_rad);
    TAKE(d, base_clearance_m, o.base_clearance_m);
    TAKE(d, rigid, o.rigid);
    // A flume of other dimensions with the dam's left to the defaults: place and size the dam as
    // the paper's sits in its flume (face 0.15 m before the end, 15 mm from each wall), not at
    // the paper's coordinates, which may lie outside a shorter flume or leave a wide one open.
    const CaseSettings& paper = paper_defaults();
    if (!d.has_upstream_face_x_m() && f.has_length_m())
      o.upstream_face_x_m = s.flume.length_m - (paper.flume.length_m - paper.dam.upstream_face_x_m);
    if (!d.has_width_m() && f.has_width_m())
      o.width_m = s.flume.width_m - (paper.flume.width_m - paper.dam.width_m);
    // A gap without a column count: as many columns as fit the dam's width at that gap (what a
    // designer varying the gap means; the width is the dam's, given or the paper's).
    if (d.has_clear_gap_m() && d.clear_gap_m() > 0.0 && !d.has_columns_per_face() &&
        std::isfinite(o.width_m) && std::isfinite(o.pipe_diameter_m) && o.pipe_diameter_m > 0.0) {
      const double fit =
          std::floor((o.width_m - o.pipe_diameter_m) / (d.clear_gap_m() + o.pipe_diameter_m)) + 1.0;
      o.columns_per_face = static_cast<int>(std::clamp(fit, 2.0, 50.0));
    }
  }

  const v1::Boulders& b = c.boulders();
  TAKE(b, count, s.boulders.count);
  TAKE(b, diameter_min_m, s.boulders.diameter_min_m);
  TAKE(b, diameter_max_m, s.boulders.diameter_max_m);
  TAKE(b, specific_gravity, s.boulders.specific_gravity);
  TAKE(b, release_distance_m, s.boulders.release_distance_m);
  TAKE(b, lattice_spacing_factor, s.boulders.lattice_spacing_factor);
  TAKE(b, initial_velocity_mps, s.boulders.initial_velocity_mps);
  TAKE(b, supply_duration_s, s.boulders.supply_duration_s);
  TAKE(b, supply_height_m, s.boulders.supply_height_m);
  TAKE(b, grain_members, s.boulders.grain.members);
  TAKE(b, grain_aspect_ratio, s.boulders.grain.aspect_ratio);
  TAKE(b, grain_bond_stiffness_n_per_m, s.boulders.grain_bonds.stiffness_n_per_m);
  TAKE(b, grain_bond_damping_ratio, s.boulders.grain_bonds.damping_ratio);

  const v1::Flow& w = c.flow();
  FlowSettings& fl = s.flow;
  TAKE(w, enabled, fl.enabled);
  TAKE(w, mean_velocity_mps, fl.mean_velocity_mps);
  TAKE(w, depth_m, fl.depth_m);
  TAKE(w, drag_coefficient, fl.drag_coefficient);
  TAKE(w, water_density_kg_m3, fl.water_density_kg_m3);
  TAKE(w, buoyancy, fl.buoyancy);
  TAKE(w, trapping_length_m, fl.trapping_length_m);
  TAKE(w, section_coefficient, fl.section_coefficient);
  TAKE(w, column_angle_deg, fl.column_angle_deg);
  TAKE(w, capture_speed_mps, fl.capture_speed_mps);
  TAKE(w, turbulence, fl.turbulence);
  TAKE(w, update_interval_s, fl.update_interval_s);
  TAKE(w, advancing_front, fl.advancing_front);
  TAKE(w, drag_on_structure, fl.drag_on_structure);
  TAKE(w, deposit_drag_factor, fl.deposit_drag_factor);
  TAKE(w, voidage_drag, fl.voidage_drag);
  TAKE(w, water_viscosity_pa_s, fl.water_viscosity_pa_s);
  TAKE(w, buoyancy_against_gravity, fl.buoyancy_against_gravity);
  TAKE(w, turbulence_along_flow, fl.turbulence_along_flow);
  TAKE(w, trapping_profile_at_dam_depth, fl.trapping_profile_at_dam_depth);
  TAKE(w, water_over_deposit, fl.water_over_deposit);

  const v1::Contact& ct = c.contact();
  ContactSettings& cs = s.contact;
  for (auto [p, law] : {std::pair{&cs.boulder_boulder, &cs.boulder_boulder_law},
                        std::pair{&cs.boulder_wall, &cs.boulder_wall_law},
                        std::pair{&cs.boulder_dam, &cs.boulder_dam_law}})
    contact_from(ct.all(), *p, *law);
  contact_from(ct.boulder_boulder(), cs.boulder_boulder, cs.boulder_boulder_law);
  contact_from(ct.boulder_wall(), cs.boulder_wall, cs.boulder_wall_law);
  contact_from(ct.boulder_dam(), cs.boulder_dam, cs.boulder_dam_law);

  const v1::Numerics& n = c.numerics();
  NumericsSettings& nu = s.numerics;
  TAKE(n, time_step_s, nu.time_step_s);
  TAKE(n, contact_step_fraction, nu.contact_step_fraction);
  TAKE(n, spring_step_fraction, nu.spring_step_fraction);
  if (n.rotation() == v1::POSTURE_MATRIX) nu.rotation = RotationMethod::kPostureMatrix;
  if (n.contact_onset() == v1::EXACT) nu.contact_onset = ContactOnset::kExact;
  TAKE(n, skin_m, nu.skin_m);
  TAKE(n, max_overlap_fraction, nu.max_overlap_fraction);
  TAKE(n, allow_above_critical, nu.allow_above_critical);
  TAKE(n, boulder_orientation, nu.boulder_orientation);
  TAKE(n, threads, nu.threads);
  TAKE(n, multi_rate, nu.multi_rate);
  TAKE(n, inner_steps, nu.inner_steps);

  const v1::Output& o = c.output();
  TAKE(o, end_time_s, s.output.end_time_s);
  TAKE(o, sample_interval_s, s.output.sample_interval_s);
  TAKE(o, snapshot_interval_s, s.output.snapshot_interval_s);
  TAKE(o, checkpoint_interval_s, s.output.checkpoint_interval_s);
  TAKE(o, load_cell_filter_hz, s.output.load_cell_filter_hz);
  if (o.vtk_frame() == v1::BED) s.output.vtk_world_frame = false;
  if (o.vtk_frame() == v1::WORLD) s.output.vtk_world_frame = true;

  // The paper's figure times scaled by Froude similarity to the scene's length (its largest
  // boulder): the same physical moment of the flow at any scale (case.proto Figures).
  const double froude =
      std::isfinite(s.boulders.diameter_max_m) && s.boulders.diameter_max_m > 0.0
          ? std::sqrt(s.boulders.diameter_max_m / paper_defaults().boulders.diameter_max_m)
          : 1.0;
  SummaryWindows& fw = s.figures;
  fw.load_after_front_s *= froude;
  fw.plateau_from_s *= froude;
  fw.plateau_to_s *= froude;
  const v1::Figures& fg = c.figures();
  TAKE(fg, load_after_front_s, fw.load_after_front_s);
  TAKE(fg, plateau_from_s, fw.plateau_from_s);
  TAKE(fg, plateau_to_s, fw.plateau_to_s);

  const v1::Design& d = c.design();
  TAKE(d, internal_friction_deg, s.design.internal_friction_deg);
  TAKE(d, unit_weight_n_m3, s.design.unit_weight_n_m3);
  TAKE(d, wall_friction_deg, s.design.wall_friction_deg);
  TAKE(d, deposit_height_m, s.design.deposit_height_m);
  TAKE(d, width_m, s.design.width_m);
  TAKE(d, debris_unit_weight_n_m3, s.design.debris_unit_weight_n_m3);
  TAKE(d, flow_depth_m, s.design.flow_depth_m);
  TAKE(d, flow_velocity_mps, s.design.flow_velocity_mps);

  if (violations && c.ensemble().has_members() &&
      (c.ensemble().members() < 1 || c.ensemble().members() > 64))
    violations->push_back(
        {"ensemble.members", "must be in [1, 64], got " + std::to_string(c.ensemble().members())});
  return s;
}

v1::Case to_proto(const CaseSettings& s) {
  v1::Case c;
  c.set_name(s.name);
  c.set_seed(s.seed);
  c.set_gravity_mps2(s.gravity_mps2);
  v1::Flume* f = c.mutable_flume();
  f->set_length_m(s.flume.length_m);
  f->set_width_m(s.flume.width_m);
  f->set_wall_height_m(s.flume.wall_height_m);
  f->set_slope_deg(s.flume.slope_deg);
  if (s.has_dam) {
    const DamSettings& o = s.dam;
    v1::Dam* d = c.mutable_dam();
    d->set_upstream_face_x_m(o.upstream_face_x_m);
    d->set_centre_y_m(o.centre_y_m);
    d->set_height_m(o.height_m);
    d->set_width_m(o.width_m);
    d->set_depth_m(o.depth_m);
    d->set_columns_per_face(o.columns_per_face);
    d->set_clear_gap_m(o.clear_gap_m);
    for (double l : o.beam_levels) d->add_beam_levels(l);
    d->set_side_braces(o.side_braces);
    d->set_pipe_diameter_m(o.pipe_diameter_m);
    d->set_wall_thickness_m(o.wall_thickness_m);
    d->mutable_material()->set_youngs_modulus_pa(o.material.youngs_modulus_pa);
    d->mutable_material()->set_shear_modulus_pa(o.material.shear_modulus_pa);
    d->mutable_material()->set_density_kg_m3(o.material.density_kg_m3);
    d->mutable_material()->set_yield_stress_pa(o.material.yield_stress_pa);
    d->set_column_elements(o.column_elements);
    d->set_beam_elements(o.beam_elements);
    d->set_damping_ratio(o.damping_ratio);
    d->set_support(o.support == DamSupport::kFixedBase ? v1::FIXED_BASE : v1::HUNG);
    d->set_load_cell_stiffness_n_per_m(o.load_cell_stiffness_n_per_m);
    d->set_load_cell_rotational_stiffness_nm_per_rad(o.load_cell_rotational_stiffness_nm_per_rad);
    d->set_base_clearance_m(o.base_clearance_m);
    d->set_rigid(o.rigid);
  }
  v1::Boulders* b = c.mutable_boulders();
  b->set_count(s.boulders.count);
  b->set_diameter_min_m(s.boulders.diameter_min_m);
  b->set_diameter_max_m(s.boulders.diameter_max_m);
  b->set_specific_gravity(s.boulders.specific_gravity);
  b->set_release_distance_m(s.boulders.release_distance_m);
  b->set_lattice_spacing_factor(s.boulders.lattice_spacing_factor);
  b->set_initial_velocity_mps(s.boulders.initial_velocity_mps);
  b->set_supply_duration_s(s.boulders.supply_duration_s);
  b->set_supply_height_m(s.boulders.supply_height_m);
  b->set_grain_members(s.boulders.grain.members);
  b->set_grain_aspect_ratio(s.boulders.grain.aspect_ratio);
  b->set_grain_bond_stiffness_n_per_m(s.boulders.grain_bonds.stiffness_n_per_m);
  b->set_grain_bond_damping_ratio(s.boulders.grain_bonds.damping_ratio);

  v1::Flow* w = c.mutable_flow();
  const FlowSettings& fl = s.flow;
  w->set_enabled(fl.enabled);
  w->set_mean_velocity_mps(fl.mean_velocity_mps);
  w->set_depth_m(fl.depth_m);
  w->set_drag_coefficient(fl.drag_coefficient);
  w->set_water_density_kg_m3(fl.water_density_kg_m3);
  w->set_buoyancy(fl.buoyancy);
  w->set_trapping_length_m(fl.trapping_length_m);
  w->set_section_coefficient(fl.section_coefficient);
  w->set_column_angle_deg(fl.column_angle_deg);
  w->set_capture_speed_mps(fl.capture_speed_mps);
  w->set_turbulence(fl.turbulence);
  w->set_update_interval_s(fl.update_interval_s);
  w->set_advancing_front(fl.advancing_front);
  w->set_drag_on_structure(fl.drag_on_structure);
  w->set_deposit_drag_factor(fl.deposit_drag_factor);
  w->set_voidage_drag(fl.voidage_drag);
  w->set_water_viscosity_pa_s(fl.water_viscosity_pa_s);
  w->set_buoyancy_against_gravity(fl.buoyancy_against_gravity);
  w->set_turbulence_along_flow(fl.turbulence_along_flow);
  w->set_trapping_profile_at_dam_depth(fl.trapping_profile_at_dam_depth);
  w->set_water_over_deposit(fl.water_over_deposit);

  contact_to(s.contact.boulder_boulder, s.contact.boulder_boulder_law,
             c.mutable_contact()->mutable_boulder_boulder());
  contact_to(s.contact.boulder_wall, s.contact.boulder_wall_law,
             c.mutable_contact()->mutable_boulder_wall());
  contact_to(s.contact.boulder_dam, s.contact.boulder_dam_law,
             c.mutable_contact()->mutable_boulder_dam());
  v1::Numerics* n = c.mutable_numerics();
  const NumericsSettings& nu = s.numerics;
  n->set_time_step_s(nu.time_step_s);
  n->set_contact_step_fraction(nu.contact_step_fraction);
  n->set_spring_step_fraction(nu.spring_step_fraction);
  n->set_rotation(nu.rotation == RotationMethod::kPostureMatrix ? v1::POSTURE_MATRIX
                                                                : v1::QUATERNION);
  n->set_contact_onset(nu.contact_onset == ContactOnset::kExact ? v1::EXACT : v1::STEP);
  n->set_skin_m(nu.skin_m);
  n->set_max_overlap_fraction(nu.max_overlap_fraction);
  n->set_allow_above_critical(nu.allow_above_critical);
  n->set_boulder_orientation(nu.boulder_orientation);
  n->set_threads(nu.threads);
  n->set_multi_rate(nu.multi_rate);
  n->set_inner_steps(nu.inner_steps);

  v1::Output* o = c.mutable_output();
  o->set_end_time_s(s.output.end_time_s);
  o->set_sample_interval_s(s.output.sample_interval_s);
  o->set_snapshot_interval_s(s.output.snapshot_interval_s);
  o->set_checkpoint_interval_s(s.output.checkpoint_interval_s);
  o->set_load_cell_filter_hz(s.output.load_cell_filter_hz);
  o->set_vtk_frame(s.output.vtk_world_frame ? v1::WORLD : v1::BED);
  v1::Design* d = c.mutable_design();
  d->set_internal_friction_deg(s.design.internal_friction_deg);
  d->set_unit_weight_n_m3(s.design.unit_weight_n_m3);
  d->set_wall_friction_deg(s.design.wall_friction_deg);
  d->set_deposit_height_m(s.design.deposit_height_m);
  d->set_width_m(s.design.width_m);
  d->set_debris_unit_weight_n_m3(s.design.debris_unit_weight_n_m3);
  d->set_flow_depth_m(s.design.flow_depth_m);
  d->set_flow_velocity_mps(s.design.flow_velocity_mps);
  v1::Figures* fg = c.mutable_figures();
  fg->set_load_after_front_s(s.figures.load_after_front_s);
  fg->set_plateau_from_s(s.figures.plateau_from_s);
  fg->set_plateau_to_s(s.figures.plateau_to_s);
  return c;
}

std::vector<Violation> validate(const v1::Case& c, CaseSettings* out) {
  std::vector<Violation> v;
  check_fields(c, &v);
  if (!v.empty()) {
    // each field alone first: a NaN must not reach a check that combines it with others and
    // names one of those instead
    if (out) *out = to_settings(c, nullptr);
    return v;
  }
  CaseSettings s = to_settings(c, &v);
  for (const Error& e : validate_case(s)) v.push_back({e.field, e.message});
  if (out) *out = s;
  return v;
}

std::string case_to_json(const v1::Case& c) {
  return proto_to_json(c) + "\n";  // the seed a number, as a person writes it
}

}  // namespace sabodem::server
