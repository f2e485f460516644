#include "sabodem/server/case/case_schema.h"

#include <google/protobuf/descriptor.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "sabodem/engine/core/version.h"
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

void define(const Descriptor* d, Json& defs, std::set<std::string>& done) {
  if (!done.insert(d->full_name()).second) return;
  Json props = Json::object();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    Json s = scalar(f);
    if (f->is_repeated()) s = Json{{"type", "array"}, {"items", s}};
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
       "paper's 1/40 flume values (case.proto's comments); `sabodem validate` checks the "
       "relations between fields that a schema cannot."},
      {"type", "object"},
      {"additionalProperties", false},
  };
  Json props = Json::object();
  for (int i = 0; i < v1::Case::descriptor()->field_count(); ++i) {
    const FieldDescriptor* f = v1::Case::descriptor()->field(i);
    Json s = scalar(f);
    if (f->is_repeated()) s = Json{{"type", "array"}, {"items", s}};
    props[f->name()] = s;
  }
  root["properties"] = props;
  root["$defs"] = defs;
  return root.dump(2) + "\n";
}

}  // namespace sabodem::server
