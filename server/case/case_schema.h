// The JSON Schema (draft 2020-12) of a case file, made from the proto descriptors of
// sabodem.v1.Case and the field table (server/case/case_fields.h), so an editor that reads it
// (VS Code's json.schemas, a CI linter, python3-jsonschema) knows every field, its type, its enum
// values, its physical range, its meaning, unit and default, and refuses an unknown field as the
// server does.
// `sabodem schema` prints it. The schema is stricter than the wire in two ways a person writing
// a file never notices: proto field names only (not their lowerCamelCase twins) and numbers as
// JSON numbers (not in strings).
#pragma once

#include <string>

namespace sabodem::server {

std::string case_json_schema();
// The field reference for people (docs/case-reference.md): a table per message of every field's
// type, unit, default, range and meaning, from the same table.
std::string case_field_reference_markdown();

}  // namespace sabodem::server
