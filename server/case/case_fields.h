// Every field of a case file, said once: its path, unit, range, one line of meaning, and where it
// lands in the engine's CaseSettings. The mapping reads the table in both directions
// (case_mapping: to_settings, to_proto), the first gate checks ranges against it (field_ranges),
// the JSON Schema (case_schema) and the field reference (`sabodem schema --markdown`,
// docs/case-reference.md) print it with each field's default, which is the engine's own
// (CaseSettings' initialisers, read through the same rows). A contact law's fields come from the
// law (contact/contact_law.h, LawField): the table lists them under each of contact.all,
// contact.boulder_boulder, contact.boulder_wall and contact.boulder_dam.
//
// Adding a field: its line in case.proto, its row in case_fields.cc, its member in the engine's
// settings (docs/architecture.md, "How to add a case field"). A unit test sets every field of
// sabodem.v1.Case, one at a time, to a value that is not its default, maps it to settings and back,
// and checks that it arrives and that nothing else moves (CaseFields.EveryFieldArrives...).
#pragma once

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sabodem/engine/core/field_range.h"
#include "sabodem/engine/scene/case_settings.h"
#include "sabodem/server/case/violation.h"

namespace sabodem::server {

struct CaseField {
  enum class Kind {
    kValue,    // a scalar, a list or an enum, mapped into CaseSettings
    kGroup,    // a message: its row holds its meaning; its fields have rows of their own
    kWritten,  // written by the server, ignored when given (provenance)
  };
  std::string path{};  // "flow.depth_m"; a group's own row: "flow"
  Kind kind = Kind::kValue;
  std::string unit{};                 // "m", "1" (a pure number), "" (not a quantity)
  std::optional<FieldRange> range{};  // numbers only
  std::string doc{};                  // one line of meaning
  std::vector<std::pair<std::string, std::string>> values{};      // an enum's names and meanings
  std::vector<const google::protobuf::FieldDescriptor*> chain{};  // Case -> ... -> the field

  // A present field of `parent` (the field's own message) into the settings.
  std::function<void(const google::protobuf::Message& parent,
                     const google::protobuf::FieldDescriptor* f, CaseSettings& s,
                     std::vector<Violation>* violations)>
      take{};
  // The settings' value into `parent`; may leave the field unset (not the pair's law's input, an
  // absent value). Empty: the field is not written back (contact.all, provenance).
  std::function<void(const CaseSettings& s, google::protobuf::Message& parent,
                     const google::protobuf::FieldDescriptor* f)>
      give{};
};

// Every row, in the order the mapping applies them (contact.all before the pairs it stands for).
const std::vector<CaseField>& case_fields();
// The row of a path ("dam.beam_levels"; list indices are dropped: "x[3].y" is "x.y").
const CaseField* find_case_field(std::string_view path);
// The range of a numeric proto field wherever it stands (full name: "sabodem.v1.Flume.length_m"):
// the one range every path to it shares.
const FieldRange* find_range(const std::string& full_name);

// The engine's default of a row as a case file writes it ("4.35", "[0.5, 1]", "\"HUNG\"", or ""
// when the row has none of its own).
std::string default_text(const CaseField& row);

}  // namespace sabodem::server
