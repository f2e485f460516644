#include "sabodem/server/sweeps/sweep_points.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace sabodem::server {
namespace {

namespace pb = google::protobuf;

const pb::FieldDescriptor* field_named(const pb::Descriptor* d, const std::string& name) {
  if (const pb::FieldDescriptor* f = d->FindFieldByName(name)) return f;
  return d->FindFieldByCamelcaseName(name);  // the JSON name (lowerCamelCase)
}

std::string field_names(const pb::Descriptor* d) {
  std::string out;
  for (int i = 0; i < d->field_count(); ++i) out += (i ? ", " : "") + d->field(i)->name();
  return out;
}

// The field in `field`, the problem in `message` (to_string() joins them).
Error bad(const std::string& path, const std::string& message) {
  return Error::invalid(path, message);
}

// A JSON scalar's text as a number: the whole text, finite.
bool number_of(const std::string& text, double* out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

// A value the field cannot take is the point's problem; a path that names no scalar field is
// the variation's.
bool path_ok(const Status& s) {
  return s.error().message.rfind("must be", 0) == 0;
}

std::string unquoted(const std::string& text) {
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"')
    return text.substr(1, text.size() - 2);
  return text;
}

}  // namespace

std::vector<std::string> split_text(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = text.find(sep, start);
    parts.push_back(text.substr(start, at - start));
    if (at == std::string::npos) return parts;
    start = at + 1;
  }
}

Status set_case_field(v1::Case& c, const std::string& path, const std::string& text) {
  if (path.empty()) return bad("field", "empty: name a case field such as dam.clear_gap_m");
  pb::Message* m = &c;
  const std::vector<std::string> parts = split_text(path, '.');
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const pb::Descriptor* d = m->GetDescriptor();
    const pb::FieldDescriptor* f = field_named(d, parts[i]);
    if (!f)
      return bad(
          path, "no field '" + parts[i] + "' in " + d->name() + " (it has " + field_names(d) + ")");
    const pb::Reflection* r = m->GetReflection();
    if (f->is_repeated())
      return bad(path, "'" + parts[i] + "' is a list; a sweep varies one scalar field");
    const bool last = i + 1 == parts.size();
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (last)
        return bad(path, "'" + parts[i] + "' is a message; name one of its fields (" +
                             field_names(f->message_type()) + ")");
      m = r->MutableMessage(m, f);
      continue;
    }
    if (!last) return bad(path, "'" + parts[i] + "' is a scalar with no fields below it");
    double v = 0.0;
    auto integral = [&](double lo, double hi) -> Status {
      if (!number_of(text, &v) || v != std::floor(v) || v < lo || v > hi)
        return bad(path, "must be an integer in [" + std::to_string(static_cast<long long>(lo)) +
                             ", " + std::to_string(static_cast<unsigned long long>(hi)) +
                             "], got '" + text + "'");
      return {};
    };
    switch (f->cpp_type()) {
      case pb::FieldDescriptor::CPPTYPE_DOUBLE:
      case pb::FieldDescriptor::CPPTYPE_FLOAT:
        if (!number_of(text, &v)) return bad(path, "must be a finite number, got '" + text + "'");
        if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_DOUBLE)
          r->SetDouble(m, f, v);
        else
          r->SetFloat(m, f, static_cast<float>(v));
        return {};
      case pb::FieldDescriptor::CPPTYPE_INT32:
        if (Status s = integral(std::numeric_limits<std::int32_t>::min(),
                                std::numeric_limits<std::int32_t>::max());
            !s)
          return s;
        r->SetInt32(m, f, static_cast<std::int32_t>(v));
        return {};
      case pb::FieldDescriptor::CPPTYPE_INT64:
        if (Status s = integral(-9.0e15, 9.0e15); !s) return s;  // exact in a double
        r->SetInt64(m, f, static_cast<std::int64_t>(v));
        return {};
      case pb::FieldDescriptor::CPPTYPE_UINT32:
        if (Status s = integral(0, std::numeric_limits<std::uint32_t>::max()); !s) return s;
        r->SetUInt32(m, f, static_cast<std::uint32_t>(v));
        return {};
      case pb::FieldDescriptor::CPPTYPE_UINT64:
        if (Status s = integral(0, 9.0e15); !s) return s;
        r->SetUInt64(m, f, static_cast<std::uint64_t>(v));
        return {};
      case pb::FieldDescriptor::CPPTYPE_BOOL:
        if (text != "true" && text != "false")
          return bad(path, "must be true or false, got '" + text + "'");
        r->SetBool(m, f, text == "true");
        return {};
      case pb::FieldDescriptor::CPPTYPE_STRING:
        r->SetString(m, f, unquoted(text));
        return {};
      case pb::FieldDescriptor::CPPTYPE_ENUM: {
        const pb::EnumValueDescriptor* e = f->enum_type()->FindValueByName(unquoted(text));
        if (!e) {
          std::string names;
          for (int k = 0; k < f->enum_type()->value_count(); ++k)
            names += (k ? ", " : "") + f->enum_type()->value(k)->name();
          return bad(path, "must be one of " + names + ", got '" + text + "'");
        }
        r->SetEnum(m, f, e);
        return {};
      }
      case pb::FieldDescriptor::CPPTYPE_MESSAGE:
        break;
    }
  }
  return bad(path, "cannot be set");
}

Result<std::vector<std::string>> variation_values(const v1::Variation& v) {
  const bool has_range = v.has_range();
  if (has_range == (v.values_size() > 0))
    return Error{ErrorCode::kInvalidArgument, "give either values or a range (not both)", "values"};
  if (!has_range) return std::vector<std::string>(v.values().begin(), v.values().end());
  const v1::Range& r = v.range();
  if (!std::isfinite(r.first()) || !std::isfinite(r.last()))
    return Error{ErrorCode::kInvalidArgument, "first and last must be finite numbers", "range"};
  if (!(r.step() > 0.0) || !std::isfinite(r.step()))
    return Error{ErrorCode::kInvalidArgument, "must be > 0, got " + std::to_string(r.step()),
                 "range.step"};
  if (r.last() < r.first())
    return Error{ErrorCode::kInvalidArgument, "must be >= range.first", "range.last"};
  const double n = std::floor((r.last() - r.first()) / r.step() + 1e-6) + 1.0;
  if (n > static_cast<double>(kMaxSweepPoints))
    return Error{ErrorCode::kLimitExceeded,
                 std::to_string(static_cast<long long>(n)) + " values, at most " +
                     std::to_string(kMaxSweepPoints),
                 "range"};
  std::vector<std::string> out;
  for (int i = 0; i < static_cast<int>(n); ++i) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.12g", r.first() + i * r.step());
    out.emplace_back(buf);
  }
  return out;
}

std::string labels_text(const std::vector<std::pair<std::string, std::string>>& labels) {
  std::string out;
  for (const auto& [f, v] : labels) out += (out.empty() ? "" : ", ") + f + "=" + v;
  return out;
}

std::vector<ExpandedPoint> expand_sweep(
    const v1::Case& base, const google::protobuf::RepeatedPtrField<v1::Variation>& vary,
    v1::Combine combine, std::vector<Violation>* violations) {
  std::vector<std::vector<std::string>> values;
  const std::size_t before = violations->size();
  if (vary.empty())
    violations->push_back({"vary", "a sweep needs at least one variation (field and values)"});
  for (int i = 0; i < vary.size(); ++i) {
    const std::string at = "vary[" + std::to_string(i) + "]";
    for (int j = 0; j < i; ++j)
      if (vary[j].field() == vary[i].field())
        violations->push_back({at + ".field", "'" + vary[i].field() + "' is varied twice"});
    // the path alone, on a scratch case: a wrong name is one violation, not one per point
    v1::Case scratch;
    if (Status s = set_case_field(scratch, vary[i].field(), "0"); !s && !path_ok(s))
      violations->push_back({at + ".field", s.error().to_string()});
    auto vals = variation_values(vary[i]);
    if (!vals) {
      violations->push_back({at + "." + vals.error().field, vals.error().message});
      values.emplace_back();
      continue;
    }
    if (vals->empty()) violations->push_back({at + ".values", "no values"});
    values.push_back(*vals);
  }
  if (violations->size() > before) return {};

  std::size_t count = 1;
  if (combine == v1::ZIP) {
    count = values[0].size();
    for (std::size_t i = 1; i < values.size(); ++i)
      if (values[i].size() != count)
        violations->push_back({"vary[" + std::to_string(i) + "]",
                               "zip needs equal lengths: " + std::to_string(values[i].size()) +
                                   " values here, " + std::to_string(count) + " in vary[0]"});
  } else {
    for (const auto& v : values) {
      count *= v.size();
      if (count > kMaxSweepPoints) break;
    }
  }
  if (count > kMaxSweepPoints)
    violations->push_back(
        {"vary", "more than " + std::to_string(kMaxSweepPoints) + " points; split the sweep"});
  if (violations->size() > before) return {};

  std::vector<ExpandedPoint> points;
  points.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    ExpandedPoint p;
    p.c = base;
    std::size_t rest = k;
    std::vector<std::size_t> pick(values.size());
    for (std::size_t i = values.size(); i-- > 0;) {  // the last variation varies fastest
      pick[i] = combine == v1::ZIP ? k : rest % values[i].size();
      if (combine != v1::ZIP) rest /= values[i].size();
    }
    for (std::size_t i = 0; i < values.size(); ++i)
      p.labels.emplace_back(vary[static_cast<int>(i)].field(), values[i][pick[i]]);
    for (std::size_t i = 0; i < values.size(); ++i)
      if (Status s = set_case_field(p.c, p.labels[i].first, p.labels[i].second); !s)
        violations->push_back({"points[" + std::to_string(k) + "] (" + labels_text(p.labels) +
                                   "): " + p.labels[i].first,
                               s.error().message});
    points.push_back(std::move(p));
  }
  if (violations->size() > before) return {};
  return points;
}

}  // namespace sabodem::server
