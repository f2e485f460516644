#include "sabodem/server/case/case_schema.h"

#include <google/protobuf/descriptor.h>

#include <cctype>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "sabodem/engine/core/version.h"
#include "sabodem/server/case/case_fields.h"
#include "sabodem/server/case/field_ranges.h"
#include "sabodem/v1/case.pb.h"

namespace sabodem::server {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using Json = nlohmann::ordered_json;

// Beyond 2^53 a double no longer holds every integer: such a bound says nothing useful.
constexpr double kExactIntegers = 9007199254740992.0;

void bounds(const FieldDescriptor* f, bool integer, Json& s) {
  const FieldRange* r = find_range(f->full_name());
  if (!r) return;
  auto put = [&](const char* closed, const char* open, double v, bool is_open) {
    if (!std::isfinite(v) || (integer && std::fabs(v) >= kExactIntegers)) return;
    if (integer) {
      s[is_open ? open : closed] = static_cast<std::int64_t>(v);
    } else {
      s[is_open ? open : closed] = v;
    }
  };
  put("minimum", "exclusiveMinimum", r->lo, r->lo_open);
  put("maximum", "exclusiveMaximum", r->hi, r->hi_open);
}

Json scalar(const FieldDescriptor* f) {
  Json s;
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
    case FieldDescriptor::CPPTYPE_FLOAT:
      s["type"] = "number";
      bounds(f, false, s);
      break;
    case FieldDescriptor::CPPTYPE_INT32:
    case FieldDescriptor::CPPTYPE_INT64:
    case FieldDescriptor::CPPTYPE_UINT32:
    case FieldDescriptor::CPPTYPE_UINT64:
      s["type"] = "integer";
      if (f->cpp_type() == FieldDescriptor::CPPTYPE_UINT32 ||
          f->cpp_type() == FieldDescriptor::CPPTYPE_UINT64)
        s["minimum"] = 0;
      bounds(f, true, s);
      break;
    case FieldDescriptor::CPPTYPE_BOOL:
      s["type"] = "boolean";
      break;
    case FieldDescriptor::CPPTYPE_STRING:
      s["type"] = "string";
      s["maxLength"] = kMaxNameBytes;
      break;
    case FieldDescriptor::CPPTYPE_ENUM: {
      s["type"] = "string";
      Json names = Json::array();
      for (int i = 0; i < f->enum_type()->value_count(); ++i)
        names.push_back(f->enum_type()->value(i)->name());
      s["enum"] = names;
      break;
    }
    case FieldDescriptor::CPPTYPE_MESSAGE:
      s["$ref"] = "#/$defs/" + f->message_type()->full_name();
      break;
  }
  return s;
}

// The field table's row for a proto field, wherever it stands (the first path to it: for the
// ContactLaw messages, contact.all's).
const CaseField* row_of(const FieldDescriptor* f) {
  static const std::map<std::string, const CaseField*> rows = [] {
    std::map<std::string, const CaseField*> m;
    for (const CaseField& r : case_fields())
      if (!r.chain.empty()) m.emplace(r.chain.back()->full_name(), &r);
    return m;
  }();
  auto it = rows.find(f->full_name());
  return it == rows.end() ? nullptr : it->second;
}

// What an editor shows on hover: the meaning, the unit, the default (also as "default").
void describe(const FieldDescriptor* f, Json& s) {
  const CaseField* r = row_of(f);
  if (!r) return;
  std::string text = r->doc;
  if (!r->unit.empty() && r->unit != "1") text += " [" + r->unit + "]";
  for (const auto& [name, meaning] : r->values) text += "; " + name + ": " + meaning;
  const std::string def = default_text(*r);
  if (!def.empty()) {
    text += ". Default: " + def;
    const Json j = Json::parse(def, nullptr, false);
    if (!j.is_discarded()) s["default"] = j;
  }
  s["description"] = text;
}

void define(const Descriptor* d, Json& defs, std::set<std::string>& done) {
  if (!done.insert(d->full_name()).second) return;
  Json props = Json::object();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    Json s = scalar(f);
    if (f->is_repeated()) s = Json{{"type", "array"}, {"items", s}};
    describe(f, s);
    props[f->name()] = s;
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) define(f->message_type(), defs, done);
  }
  Json m = {{"type", "object"}, {"additionalProperties", false}, {"properties", props}};
  if (d != v1::Case::descriptor()) defs[d->full_name()] = m;
}

}  // namespace

std::string case_json_schema() {
  Json defs = Json::object();
  std::set<std::string> done;
  define(v1::Case::descriptor(), defs, done);
  Json root = {
      {"$schema", "https://json-schema.org/draft/2020-12/schema"},
      {"title", "sabodem case file (sabodem.v1.Case, sabodem " + std::string(version()) + ")"},
      {"description",
       "A DEM case of a debris flow against a steel open Sabo dam. Absent fields take the "
       "paper's 1/40 flume values (each field's default); `sabodem validate` checks the "
       "relations between fields that a schema cannot."},
      {"type", "object"},
      {"additionalProperties", false},
  };
  Json props = Json::object();
  for (int i = 0; i < v1::Case::descriptor()->field_count(); ++i) {
    const FieldDescriptor* f = v1::Case::descriptor()->field(i);
    Json s = scalar(f);
    if (f->is_repeated()) s = Json{{"type", "array"}, {"items", s}};
    describe(f, s);
    props[f->name()] = s;
  }
  root["properties"] = props;
  root["$defs"] = defs;
  return root.dump(2) + "\n";
}

namespace {

std::string type_of(const FieldDescriptor* f) {
  std::string t;
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_MESSAGE:
      t = "object";
      break;
    case FieldDescriptor::CPPTYPE_ENUM:
      t = "enum";
      break;
    default:
      t = f->type_name();
  }
  return f->is_repeated() ? "list of " + t : t;
}

std::string range_text(const CaseField& r) {
  if (!r.range) return "";
  std::string lo = FieldRange::number(r.range->lo), hi = FieldRange::number(r.range->hi);
  return std::string(r.range->lo_open ? "(" : "[") + lo + ", " + hi +
         (r.range->hi_open ? ")" : "]");
}

std::string cell(std::string s) {
  for (std::size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.replace(i, 1, "\\|");
  return s;
}

}  // namespace

std::string case_field_reference_markdown() {
  std::ostringstream md;
  md << "# Case file reference\n\n"
        "Every field of a case file with its type, unit, default, range and meaning, printed by "
        "`sabodem schema --markdown` from the field table (`server/case/case_fields.cc`, and each "
        "contact law's own fields; ctest `docs.case_reference_is_current` fails when this page "
        "differs). A case file is the proto3 JSON of `sabodem.v1.Case`; an absent field takes "
        "its default (the paper's 1/40 flume). Ranges are the first check each field passes on "
        "its own; `sabodem validate` also checks the relations between fields. A guide: "
        "docs/cases.md.\n";
  // each message's own fields, in the table's order; the three contact pairs share contact.all's
  std::vector<std::string> order = {""};
  std::map<std::string, std::vector<const CaseField*>> fields;
  std::map<std::string, std::string> docs;
  for (const CaseField& r : case_fields()) {
    if (r.chain.empty()) continue;
    const std::size_t dot = r.path.rfind('.');
    const std::string parent = dot == std::string::npos ? "" : r.path.substr(0, dot);
    const bool pair = parent.rfind("contact.boulder_", 0) == 0;
    if (!pair) fields[parent].push_back(&r);
    if (r.chain.back()->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      order.push_back(r.path);
      docs[r.path] = r.doc;
    }
  }
  for (const std::string& group : order) {
    std::string doc = docs[group];
    if (!doc.empty()) doc[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(doc[0])));
    md << "\n## " << (group.empty() ? "The case" : "`" + group + "`") << "\n\n";
    if (group.rfind("contact.boulder_", 0) == 0) {
      md << doc
         << ": the fields of `contact.all`, for this pair alone (a field given here takes "
            "the place of `contact.all`'s).\n";
      continue;
    }
    if (!doc.empty()) md << doc << ".\n\n";
    md << "| field | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
    for (const CaseField* r : fields[group]) {
      std::string meaning = r->doc;
      for (const auto& [name, m] : r->values) meaning += "; `" + name + "`: " + m;
      if (r->chain.back()->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) meaning = "below";
      if (r->kind == CaseField::Kind::kWritten) meaning += " (written by the server)";
      const std::string def = default_text(*r);
      md << "| `" << r->path.substr(group.empty() ? 0 : group.size() + 1) << "` | "
         << type_of(r->chain.back()) << " | " << cell(r->unit) << " | "
         << (def.empty() ? "" : "`" + def + "`") << " | " << range_text(*r) << " | "
         << cell(meaning) << " |\n";
    }
  }
  return md.str();
}

}  // namespace sabodem::server
