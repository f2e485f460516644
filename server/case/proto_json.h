// Messages as JSON for people and scripts (`--output json`, summary.json): proto3 JSON with the
// proto field names, except that 64-bit integers are JSON numbers. Proto3's mapping writes them
// as strings (JavaScript's numbers hold 53 bits); every 64-bit figure here is a count (steps,
// samples, boulders, bytes) far below 2^53, and a script should not have to int() them.
#pragma once

#include <google/protobuf/message.h>

#include <string>

namespace sabodem::server {

struct ProtoJsonOptions {
  bool pretty = true;                   // two-space indentation; false: one line
  bool always_print_primitive = false;  // fields at their default value too
};

std::string proto_to_json(const google::protobuf::Message& m, ProtoJsonOptions o = {});

// The message's deterministic binary form (map entries sorted): equal messages, equal bytes, so
// that a resubmitted request can be compared with the first one.
std::string deterministic_bytes(const google::protobuf::Message& m);

}  // namespace sabodem::server
