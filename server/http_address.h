// HOST:PORT of one of the server's plain HTTP listeners (--metrics-listen, --http-listen).
#pragma once

#include <string>

#include "engine/core/result.h"

namespace sabodem::server {

struct HttpAddress {
  std::string host;  // brackets around an IPv6 host removed
  int port = 0;      // 0: any free one
};

// A port of digits in [0, 65535] after the last colon, a host before it. Errors name `flag`.
Result<HttpAddress> parse_http_listen(const std::string& listen, const char* flag);

}  // namespace sabodem::server
