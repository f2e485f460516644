// The first gate a case passes: every field that is present is checked on its own, at its own
// path, before any field is combined with another. Numbers must be finite and inside a physical
// range (the field table's, case_fields.h: a field added to the proto without a row fails a unit
// test), enums must be known values, strings bounded, and a binary
// message may carry no field this server does not know. Only a case that passes reaches the
// relational checks (a dam that fits the flume, a step below the stability limit), so those never
// report a NaN or a 1e300 under some other field's name.
#pragma once

#include <google/protobuf/message.h>

#include <string>
#include <vector>

#include "sabodem/server/case/violation.h"

namespace sabodem::server {

// Appends one violation per bad field of `m`, with its path ("dam.material.youngs_modulus_pa").
void check_fields(const google::protobuf::Message& m, std::vector<Violation>* out);

// The offset of the first byte that is not part of well-formed UTF-8, or npos.
std::size_t first_invalid_utf8(const std::string& s);

constexpr std::size_t kMaxNameBytes = 256;
constexpr std::size_t kMaxCaseJsonBytes = 1 << 20;

}  // namespace sabodem::server
