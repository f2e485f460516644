// The one bearer token of a server (--token-file), as gRPC and the dashboard check it.
#pragma once

#include <string>

namespace sabodem::server {

// Whether an `authorization` value is "Bearer <token>". Compares without an early exit, so the
// time taken says nothing about how much of a guess was right.
bool bearer_matches(const std::string& authorization, const std::string& token);

}  // namespace sabodem::server
