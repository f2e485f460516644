// The edge between the wire and the engine: a proto Case (or its JSON text) becomes engine
// settings, with every problem reported by its field path ("flow.depth_m: must be > 0, got -0.1").
#pragma once

#include <string>
#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/engine/scene/case_settings.h"
#include "sabodem/server/case/violation.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

// Parses a case file's text (proto3 JSON). Unknown fields, wrong types and malformed JSON are
// violations with the parser's position.
Result<v1::Case> parse_case_json(const std::string& text);
Result<v1::Case> case_from_spec(const v1::CaseSpec& spec);

// Proto to settings: absent fields take the engine defaults; present ones are copied as given.
// Checks that only the wire can get wrong (NaN written where a count is meant, lists too long)
// become violations; physical checks are the engine's (validate_case).
CaseSettings to_settings(const v1::Case& c, std::vector<Violation>* violations);
// Settings back to a proto with every field present (ValidateCase's "normalized" case).
v1::Case to_proto(const CaseSettings& s);

// Values the mapping derived because the case left them out, and what a case without a dam
// means, one sentence each (ValidateCase's estimate.notes; `sabodem validate` prints them).
std::vector<std::string> case_notes(const v1::Case& c, const CaseSettings& s);

// All violations of a case: mapping and engine validation together.
std::vector<Violation> validate(const v1::Case& c, CaseSettings* settings_out);

std::string case_to_json(const v1::Case& c);  // pretty, proto field names
// The submitted case file's text with `provenance` set to this build (the rest as given, key
// order kept): the results folder's case.json. Text that is not a JSON object comes back as is.
std::string case_json_with_provenance(const std::string& text);

}  // namespace sabodem::server
