// One of the server's plain HTTP listeners (--metrics-listen, --http-listen): HOST:PORT checked,
// a cpp-httplib server bound and served on a thread of its own, stopped and joined on stop().
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "sabodem/engine/core/result.h"

namespace httplib {
class Server;
}

namespace sabodem::server {

struct HttpAddress {
  std::string host;  // brackets around an IPv6 host removed
  int port = 0;      // 0: any free one
};

// A port of digits in [0, 65535] after the last colon, a host before it. Errors name `flag`.
Result<HttpAddress> parse_http_listen(const std::string& listen, const char* flag);

class HttpListener {
 public:
  HttpListener();
  ~HttpListener();  // stop()
  // `setup` adds the routes and timeouts; then HOST:PORT is bound (port 0: any free one, see
  // port()) and served. Errors name `flag`.
  Status start(const std::string& listen, const char* flag,
               const std::function<void(httplib::Server&)>& setup);
  int port() const { return port_; }
  void stop();

 private:
  std::unique_ptr<httplib::Server> http_;
  std::thread thread_;
  int port_ = 0;
};

}  // namespace sabodem::server
