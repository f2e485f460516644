#include "sabodem/server/case/proto_json.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/util/json_util.h>

#include <charconv>
#include <cstdint>
#include <nlohmann/json.hpp>

namespace sabodem::server {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using Json = nlohmann::ordered_json;

bool is_64bit_integer(const FieldDescriptor* f) {
  return f->cpp_type() == FieldDescriptor::CPPTYPE_INT64 ||
         f->cpp_type() == FieldDescriptor::CPPTYPE_UINT64;
}

// "123" -> 123 (signed or unsigned as the field is); anything else stays as it is
void to_number(Json& v, const FieldDescriptor* f) {
  if (!v.is_string()) return;
  const std::string& s = v.get_ref<const std::string&>();
  if (f->cpp_type() == FieldDescriptor::CPPTYPE_INT64) {
    std::int64_t n = 0;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
    if (ec == std::errc() && end == s.data() + s.size()) v = n;
  } else {
    std::uint64_t n = 0;
    auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
    if (ec == std::errc() && end == s.data() + s.size()) v = n;
  }
}

void numbers(Json& j, const Descriptor* d);

void value(Json& v, const FieldDescriptor* f) {
  if (is_64bit_integer(f)) {
    to_number(v, f);
  } else if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE && v.is_object()) {
    // well-known types (Timestamp: an RFC 3339 string) are not objects and are left alone
    numbers(v, f->message_type());
  }
}

void numbers(Json& j, const Descriptor* d) {
  for (auto& [key, v] : j.items()) {
    const FieldDescriptor* f = d->FindFieldByName(key);  // printed with the proto names
    if (!f) continue;
    if (f->is_map()) {
      const FieldDescriptor* mv = f->message_type()->map_value();
      if (v.is_object())
        for (auto& [k, e] : v.items()) value(e, mv);
    } else if (f->is_repeated()) {
      if (v.is_array())
        for (Json& e : v) value(e, f);
    } else {
      value(v, f);
    }
  }
}

}  // namespace

std::string proto_to_json(const google::protobuf::Message& m, ProtoJsonOptions o) {
  google::protobuf::util::JsonPrintOptions opt;
  opt.preserve_proto_field_names = true;
  opt.always_print_primitive_fields = o.always_print_primitive;
  std::string text;
  (void)google::protobuf::util::MessageToJsonString(m, &text, opt);
  Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded()) return text;  // cannot happen for the printer's own output
  numbers(j, m.GetDescriptor());
  return o.pretty ? j.dump(2) : j.dump();
}

std::string deterministic_bytes(const google::protobuf::Message& m) {
  std::string out;
  {
    google::protobuf::io::StringOutputStream raw(&out);
    google::protobuf::io::CodedOutputStream coded(&raw);
    coded.SetSerializationDeterministic(true);
    m.SerializeToCodedStream(&coded);
  }
  return out;
}

}  // namespace sabodem::server
