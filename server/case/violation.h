// A problem with a request, named by its field ("flow.depth_m: must be > 0, got -0.1"), and the
// one place where the server's errors become grpc::Status: every handler converts at the edge
// with these two, so a client always gets the same code and google.rpc details for the same
// kind of error.
#pragma once

#include <grpcpp/support/status.h>

#include <string>
#include <vector>

#include "sabodem/engine/core/result.h"

namespace sabodem::server {

struct Violation {
  std::string field;
  std::string description;
};

grpc::Status to_grpc_status(const Error& e);
// INVALID_ARGUMENT with a google.rpc.BadRequest detail holding every violation; the message
// lists them too unless one is given.
grpc::Status invalid_argument(const std::vector<Violation>& v, const std::string& message = "");

}  // namespace sabodem::server
