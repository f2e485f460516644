#include "sabodem/server/case/field_ranges.h"

#include "sabodem/server/case/case_fields.h"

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
    const FieldRange* r = find_range(f->full_name());  // the field table's (case_fields.h)
    for (int i = 0; i < n; ++i) {
      const double v = number(rf, m, f, i);
      const std::string at = f->is_repeated() ? path + "[" + std::to_string(i) + "]" : path;
      if (!std::isfinite(v))
        out->push_back({at, "must be a finite number, got " + FieldRange::number(v)});
      else if (r && !r->contains(v))
        out->push_back({at, r->rule() + ", got " + FieldRange::number(v)});
      else if (!r)
        out->push_back({at,
                        "has no range on this server (report this: the server is out of "
                        "step with its proto)"});
    }
  }
}

}  // namespace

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
