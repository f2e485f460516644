// A sweep's points: the base case with each combination of its variations' values set, by field
// path, through the case message's reflection (any scalar field of case.proto can be varied, with
// no list of names to keep in step with the proto). Pure functions: the sweep manager runs what
// they return, the tests check them alone.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/server/case/case_mapping.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

// A sweep with more points than this is refused (each point is at least a job).
constexpr std::size_t kMaxSweepPoints = 1000;

struct ExpandedPoint {
  std::vector<std::pair<std::string, std::string>> labels;  // (field, value) per variation
  v1::Case c;
};

// Sets one scalar field of a case from its case-file text ("0.05", "true", "RIGID"). The path
// takes proto or JSON names ("dam.clear_gap_m", "dam.clearGapM"); a list, a message or an
// unknown name is refused naming the path and what is there.
Status set_case_field(v1::Case& c, const std::string& path, const std::string& text);

// The values of a variation as text: its list, or its range first, first + step, ... last
// (within a millionth of a step), each printed with 12 significant digits so that 0.04 + 2 x
// 0.01 reads "0.06".
Result<std::vector<std::string>> variation_values(const v1::Variation& v);

// Every point of a sweep, in order: factorial (the first variation varies slowest) or zipped.
// Problems are violations naming "vary[i]..." (the variation) or "points[k] (labels): field"
// (a value its field cannot take); the result is empty when there is any.
std::vector<ExpandedPoint> expand_sweep(
    const v1::Case& base, const google::protobuf::RepeatedPtrField<v1::Variation>& vary,
    v1::Combine combine, std::vector<Violation>* violations);

// The parts of a text between separators, empty ones kept: "dam.gap_m" by '.', and the client's
// "--vary" specs by ':' and ','.
std::vector<std::string> split_text(const std::string& text, char sep);

// "dam.clear_gap_m=0.05, seed=2"
std::string labels_text(const std::vector<std::pair<std::string, std::string>>& labels);

}  // namespace sabodem::server
