// The field table (server/case/case_fields.h) against the proto it describes: every field of a
// case has its row, and every field, set alone to a value that is not its default, goes through
// the engine's settings and back and arrives where it was set, moving nothing else but what the
// mapping's documented rules derive from it. A row that is missing, or bound to the wrong
// settings member, or a give that forgets to write, fails here.
#include <google/protobuf/descriptor.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "sabodem/engine/contact/pair_contact.h"
#include "sabodem/server/case/case_fields.h"
#include "sabodem/server/case/case_mapping.h"
#include "sabodem/server/case/field_ranges.h"

namespace sabodem::server {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// Every field of a case as a path ("dam.material.density_kg_m3"), messages included.
void paths(const Descriptor* d, const std::string& prefix, std::vector<std::string>* out) {
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    out->push_back(prefix + f->name());
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE)
      paths(f->message_type(), prefix + f->name() + ".", out);
  }
}

// The message holding `path`'s field in `m`, made on the way, and the field.
std::pair<Message*, const FieldDescriptor*> mutable_at(Message& m, const std::string& path) {
  Message* at = &m;
  std::size_t from = 0;
  for (;;) {
    const std::size_t dot = path.find('.', from);
    const FieldDescriptor* f = at->GetDescriptor()->FindFieldByName(path.substr(from, dot - from));
    if (!f) return {nullptr, nullptr};
    if (dot == std::string::npos) return {at, f};
    at = at->GetReflection()->MutableMessage(at, f);
    from = dot + 1;
  }
}

// `path`'s value in `m` as JSON text; "absent" when it (or a message on the way) is not set.
std::string value_at(const Message& m, const std::string& path) {
  const Message* at = &m;
  std::size_t from = 0;
  for (;;) {
    const std::size_t dot = path.find('.', from);
    const FieldDescriptor* f = at->GetDescriptor()->FindFieldByName(path.substr(from, dot - from));
    if (!f) return "no such field";
    const Reflection* r = at->GetReflection();
    if (f->is_repeated() ? r->FieldSize(*at, f) == 0 : !r->HasField(*at, f)) return "absent";
    if (dot != std::string::npos) {
      at = &r->GetMessage(*at, f);
      from = dot + 1;
      continue;
    }
    nlohmann::json j;
    if (f->is_repeated()) {
      j = nlohmann::json::array();
      for (int i = 0; i < r->FieldSize(*at, f); ++i) j.push_back(r->GetRepeatedDouble(*at, f, i));
      return j.dump();
    }
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
        return nlohmann::json(r->GetDouble(*at, f)).dump();
      case FieldDescriptor::CPPTYPE_INT32:
        return std::to_string(r->GetInt32(*at, f));
      case FieldDescriptor::CPPTYPE_UINT64:
        return std::to_string(r->GetUInt64(*at, f));
      case FieldDescriptor::CPPTYPE_BOOL:
        return r->GetBool(*at, f) ? "true" : "false";
      case FieldDescriptor::CPPTYPE_STRING:
        return nlohmann::json(r->GetString(*at, f)).dump();
      case FieldDescriptor::CPPTYPE_ENUM:
        return r->GetEnum(*at, f)->name();
      default:
        return "?";
    }
  }
}

// A value for the field that differs from `was` (its default in the normalized case, as JSON
// text) and lies inside its range; set into `m`. Returns it as value_at would read it.
std::string set_other_value(Message& m, const CaseField& row, const std::string& was) {
  // (named, not a structured binding: Clang 14 cannot capture one in the lambda below)
  const std::pair<Message*, const FieldDescriptor*> place = mutable_at(m, row.path);
  Message* at = place.first;
  const FieldDescriptor* f = place.second;
  const Reflection* r = at->GetReflection();
  const FieldRange range = row.range.value_or(FieldRange{});
  auto pick = [&](double d, double step) {
    const bool whole = f->cpp_type() != FieldDescriptor::CPPTYPE_DOUBLE;
    const std::vector<double> tries =
        whole ? std::vector<double>{d + step, d - step, range.lo, range.hi}
              : std::vector<double>{
                    d * 1.5,  d * 0.5, d + step, d - step, 0.5 * (range.lo + range.hi),
                    range.lo, range.hi};
    for (double v : tries)
      if (std::isfinite(v) && v != d && range.contains(v)) return v;
    ADD_FAILURE() << row.path << ": no value other than " << d << " inside its range";
    return d;
  };
  const double d = was == "absent" ? NAN : std::atof(was.c_str());
  if (f->is_repeated()) {
    r->AddDouble(at, f, pick(0.5, 0.25));
  } else {
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
        r->SetDouble(at, f,
                     std::isnan(d) ? pick(range.lo > 0 ? range.lo * 10 : 0.3, 0.1) : pick(d, 1.0));
        break;
      case FieldDescriptor::CPPTYPE_INT32:
        r->SetInt32(at, f, static_cast<int>(pick(std::isnan(d) ? 0 : d, 1.0)));
        break;
      case FieldDescriptor::CPPTYPE_UINT64:
        r->SetUInt64(at, f, static_cast<std::uint64_t>(std::isnan(d) ? 7 : d + 6));
        break;
      case FieldDescriptor::CPPTYPE_BOOL:
        r->SetBool(at, f, was != "true");
        break;
      case FieldDescriptor::CPPTYPE_STRING:
        r->SetString(at, f, "reflection");
        break;
      case FieldDescriptor::CPPTYPE_ENUM:
        for (int i = 0; i < f->enum_type()->value_count(); ++i) {
          const auto* e = f->enum_type()->value(i);
          if (e->number() != 0 && e->name() != was) {
            r->SetEnum(at, f, e);
            break;
          }
        }
        break;
      default:
        ADD_FAILURE() << row.path << ": a field of no kind the test knows";
    }
  }
  return value_at(m, row.path);
}

// What the mapping derives from a field, besides the field itself (case_mapping.cc,
// derive_absent; a ContactLaw's `all`).
std::set<std::string> derived_from(const std::string& path) {
  static const std::map<std::string, std::set<std::string>> rules = {
      {"flume.length_m", {"dam.upstream_face_x_m"}},
      {"flume.width_m", {"dam.width_m"}},
      {"dam.clear_gap_m", {"dam.columns_per_face"}},
      {"boulders.diameter_max_m",
       {"figures.load_after_front_s", "figures.plateau_from_s", "figures.plateau_to_s"}},
  };
  auto it = rules.find(path);
  return it == rules.end() ? std::set<std::string>{} : it->second;
}

const char* const kPairs[] = {"boulder_boulder", "boulder_wall", "boulder_dam"};

TEST(CaseFields, EveryFieldOfACaseHasOneRowAndEveryRowAField) {
  std::vector<std::string> all;
  paths(v1::Case::descriptor(), "", &all);
  for (const std::string& p : all) EXPECT_NE(find_case_field(p), nullptr) << p << " has no row";
  std::set<std::string> seen;
  for (const CaseField& row : case_fields()) {
    EXPECT_FALSE(row.chain.empty()) << row.path << " names no field of sabodem.v1.Case";
    EXPECT_TRUE(seen.insert(row.path).second) << row.path << " has two rows";
    EXPECT_FALSE(row.doc.empty()) << row.path << " has no meaning";
    if (row.chain.empty()) continue;
    const FieldDescriptor* f = row.chain.back();
    const bool number = f->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE ||
                        f->cpp_type() == FieldDescriptor::CPPTYPE_INT32 ||
                        f->cpp_type() == FieldDescriptor::CPPTYPE_UINT64;
    EXPECT_EQ(number, row.range.has_value()) << row.path << ": a number has a range, nothing else";
    if (row.kind == CaseField::Kind::kValue && f->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE) {
      EXPECT_TRUE(row.take) << row.path << " is never read";
    }
  }
  EXPECT_EQ(seen.size(), all.size());
  // a law's own field is read by the laws that have it; every ContactLaw field is some law's
  const Descriptor* law = v1::ContactLaw::descriptor();
  for (int i = 0; i < law->field_count(); ++i)
    if (law->field(i)->name() != "law") {
      EXPECT_NE(find_law_field(law->field(i)->name()), nullptr)
          << "ContactLaw." << law->field(i)->name() << " is no law's input";
    }
}

TEST(CaseFields, EveryFieldArrivesThroughTheSettingsAndBackAndMovesNothingElse) {
  v1::Case base_case;
  base_case.mutable_dam();  // a dam, so that the dam's rows are written back
  std::vector<Violation> v;
  const v1::Case base = to_proto(to_settings(base_case, &v));
  ASSERT_TRUE(v.empty());
  std::vector<std::string> written;  // every path the normalized case can hold
  for (const CaseField& row : case_fields())
    if (row.give) written.push_back(row.path);
  int checked = 0;
  for (const CaseField& row : case_fields()) {
    if (!row.take || row.kind != CaseField::Kind::kValue) continue;
    SCOPED_TRACE(row.path);
    v1::Case c = base_case;
    // where it lands: contact.all.X in each pair's X
    std::vector<std::string> arrives = {row.path};
    std::string pair_prefix;  // the ContactLaw whose law this field may need
    if (row.path.rfind("contact.", 0) == 0) {
      const std::string rest = row.path.substr(8);
      const std::string pair = rest.substr(0, rest.find('.'));
      const std::string name = rest.substr(rest.find('.') + 1);
      pair_prefix = "contact." + pair;
      if (pair == "all") {
        arrives.clear();
        for (const char* p : kPairs) arrives.push_back(std::string("contact.") + p + "." + name);
      }
      // a field the default law does not read arrives under a law that does
      if (const LawFieldInfo* info = find_law_field(name);
          info && info->laws.front() != law_name(0)) {
        auto [at, f] = mutable_at(c, pair_prefix + ".law");
        at->GetReflection()->SetEnum(at, f, f->enum_type()->FindValueByName(info->laws.front()));
      }
    }
    const std::string was = value_at(base, arrives.front());
    const std::string set = set_other_value(c, row, was);
    ASSERT_NE(set, was) << "could not change it";
    std::vector<Violation> violations;
    const v1::Case out = to_proto(to_settings(c, &violations));
    EXPECT_TRUE(violations.empty()) << violations.front().field;
    for (const std::string& p : arrives) EXPECT_EQ(value_at(out, p), set) << "at " << p;
    // and nothing else moved, but what the mapping derives from it (and, under another law, the
    // pair's fields that law does or does not read)
    const std::set<std::string> derived = derived_from(row.path);
    for (const std::string& p : written) {
      if (std::find(arrives.begin(), arrives.end(), p) != arrives.end() || derived.count(p))
        continue;
      const bool law_moved = !pair_prefix.empty() && value_at(c, pair_prefix + ".law") != "absent";
      if (law_moved && (p.rfind(pair_prefix + ".", 0) == 0 ||
                        (pair_prefix == "contact.all" && p.rfind("contact.", 0) == 0)))
        continue;
      EXPECT_EQ(value_at(out, p), value_at(base, p)) << p << " moved";
    }
    ++checked;
  }
  EXPECT_GE(checked, 150);  // every value of a case, the four ContactLaw messages included
}

// A row bound to the wrong member is caught: the test's own check, on a row made wrong here.
TEST(CaseFields, TheArrivalCheckCatchesARowBoundToAnotherMember) {
  const CaseField* depth = find_case_field("flow.depth_m");
  const CaseField* velocity = find_case_field("flow.mean_velocity_mps");
  ASSERT_TRUE(depth && velocity);
  CaseField wrong = *depth;
  wrong.take = velocity->take;  // flow.depth_m written into mean_velocity_mps
  v1::Case c;
  c.mutable_flow()->set_depth_m(0.37);
  CaseSettings s = to_settings(v1::Case{}, nullptr);
  wrong.take(c.flow(), v1::Flow::descriptor()->FindFieldByName("depth_m"), s, nullptr);
  const v1::Case out = to_proto(s);
  EXPECT_NE(value_at(out, "flow.depth_m"), "0.37");
  EXPECT_EQ(value_at(out, "flow.mean_velocity_mps"), "0.37");
}

TEST(CaseFields, DefaultsAreTheEnginesAndEachLawsFieldsCarryItsRange) {
  EXPECT_EQ(default_text(*find_case_field("flume.length_m")), "4.35");
  EXPECT_EQ(default_text(*find_case_field("dam.beam_levels")), "[0.5, 1]");
  EXPECT_EQ(default_text(*find_case_field("dam.support")), "\"HUNG\"");
  EXPECT_EQ(default_text(*find_case_field("contact.all.normal_stiffness_n_per_m")), "1e+06");
  EXPECT_EQ(default_text(*find_case_field("contact.boulder_dam.friction")), "0.466");
  // Hertz-Mindlin's cohesion is held to 0 by the law; the case's first check takes the widest
  const FieldRange* cohesion = find_range("sabodem.v1.ContactLaw.cohesion_n");
  ASSERT_NE(cohesion, nullptr);
  EXPECT_EQ(cohesion->hi, 1e9);
  const CaseField* restitution = find_case_field("contact.boulder_wall.restitution");
  ASSERT_NE(restitution, nullptr);
  EXPECT_NE(restitution->doc.find("HERTZ_MINDLIN"), std::string::npos) << restitution->doc;
}

}  // namespace
}  // namespace sabodem::server
