// The JSON Schema (draft 2020-12) of a case file, made from the proto descriptors of
// sabodem.v1.Case and the server's own range table (server/case/field_ranges.h), so an editor that
// reads it (VS Code's json.schemas, a CI linter, python3-jsonschema) knows every field, its type,
// its enum values and its physical range, and refuses an unknown field as the server does.
// `sabodem schema` prints it. The schema is stricter than the wire in two ways a person writing
// a file never notices: proto field names only (not their lowerCamelCase twins) and numbers as
// JSON numbers (not in strings).
#pragma once

#include <string>

namespace sabodem::server {

std::string case_json_schema();

}  // namespace sabodem::server
