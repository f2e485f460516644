#include "sabodem/server/case/case_mapping.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "sabodem/engine/core/version.h"
#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/server/case/case_fields.h"
#include "sabodem/server/case/field_ranges.h"
#include "sabodem/server/case/proto_json.h"

namespace sabodem::server {
namespace {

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

namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

// The message that holds a row's field in `c`; null when a message on the way is absent.
const Message* parent_in(const v1::Case& c, const CaseField& row) {
  const Message* m = &c;
  for (std::size_t i = 0; i + 1 < row.chain.size(); ++i) {
    if (!m->GetReflection()->HasField(*m, row.chain[i])) return nullptr;
    m = &m->GetReflection()->GetMessage(*m, row.chain[i]);
  }
  return m;
}

bool present(const Message& m, const FieldDescriptor* f) {
  return f->is_repeated() ? m.GetReflection()->FieldSize(m, f) > 0
                          : m.GetReflection()->HasField(m, f);
}

// What the rows leave to a rule: values a case leaves out that follow from the ones it gives.
void derive_absent(const v1::Case& c, CaseSettings& s) {
  const CaseSettings& paper = paper_defaults();
  const v1::Flume& f = c.flume();
  if (c.has_dam()) {
    const v1::Dam& d = c.dam();
    DamSettings& o = s.dam;
    // A flume of other dimensions with the dam's left to the defaults: place and size the dam as
    // the paper's sits in its flume (face 0.15 m before the end, 15 mm from each wall), not at
    // the paper's coordinates, which may lie outside a shorter flume or leave a wide one open.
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
  // The paper's figure times scaled by Froude similarity to the scene's length (its largest
  // boulder): the same physical moment of the flow at any scale (case.proto Figures).
  const double froude = std::isfinite(s.boulders.diameter_max_m) && s.boulders.diameter_max_m > 0.0
                            ? std::sqrt(s.boulders.diameter_max_m / paper.boulders.diameter_max_m)
                            : 1.0;
  const v1::Figures& fg = c.figures();
  if (!fg.has_load_after_front_s()) s.figures.load_after_front_s *= froude;
  if (!fg.has_plateau_from_s()) s.figures.plateau_from_s *= froude;
  if (!fg.has_plateau_to_s()) s.figures.plateau_to_s *= froude;
}

}  // namespace

CaseSettings to_settings(const v1::Case& c, std::vector<Violation>* violations) {
  CaseSettings s = paper_defaults();
  s.has_dam = c.has_dam();
  for (const CaseField& row : case_fields()) {
    if (!row.take || row.chain.empty()) continue;
    const Message* parent = parent_in(c, row);
    if (parent && present(*parent, row.chain.back()))
      row.take(*parent, row.chain.back(), s, violations);
  }
  derive_absent(c, s);
  if (violations && c.ensemble().has_members() &&
      (c.ensemble().members() < 1 || c.ensemble().members() > 64))
    violations->push_back(
        {"ensemble.members", "must be in [1, 64], got " + std::to_string(c.ensemble().members())});
  return s;
}

v1::Case to_proto(const CaseSettings& s) {
  v1::Case c;
  for (const CaseField& row : case_fields()) {
    if (!row.give || row.chain.empty()) continue;
    if (row.chain.front()->name() == "dam" && !s.has_dam) continue;  // no dam: no dam message
    Message* m = &c;
    for (std::size_t i = 0; i + 1 < row.chain.size(); ++i)
      m = m->GetReflection()->MutableMessage(m, row.chain[i]);
    row.give(s, *m, row.chain.back());
  }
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
