#include "sabodem/server/api/http_listener.h"

#include <httplib.h>

#include <algorithm>

namespace sabodem::server {

Result<HttpAddress> parse_http_listen(const std::string& listen, const char* flag) {
  const std::size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0)
    return Error::invalid(flag, "must be HOST:PORT, got '" + listen + "'");
  HttpAddress a;
  a.host = listen.substr(0, colon);
  if (a.host.size() > 2 && a.host.front() == '[' && a.host.back() == ']')
    a.host = a.host.substr(1, a.host.size() - 2);
  const std::string port = listen.substr(colon + 1);
  a.port = -1;
  // digits only, at most five: no sign, no spaces, no overflow in stoi
  if (!port.empty() && port.size() <= 5 &&
      std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; }))
    a.port = std::stoi(port);
  if (a.port < 0 || a.port > 65535)
    return Error::invalid(flag, "port must be in [0, 65535], got '" + port + "'");
  return a;
}

HttpListener::HttpListener() = default;

HttpListener::~HttpListener() {
  stop();
}

Status HttpListener::start(const std::string& listen, const char* flag,
                           const std::function<void(httplib::Server&)>& setup) {
  auto addr = parse_http_listen(listen, flag);
  if (!addr) return addr.error();
  http_ = std::make_unique<httplib::Server>();
  setup(*http_);
  port_ = addr->port == 0 ? http_->bind_to_any_port(addr->host)
                          : (http_->bind_to_port(addr->host, addr->port) ? addr->port : -1);
  if (port_ <= 0) {
    http_.reset();
    port_ = 0;
    return Error{ErrorCode::kIo, "cannot listen on " + listen + " (in use, or not an address here)",
                 flag};
  }
  thread_ = std::thread([this] { http_->listen_after_bind(); });
  return {};
}

void HttpListener::stop() {
  if (http_) http_->stop();
  if (thread_.joinable()) thread_.join();
  http_.reset();
}

}  // namespace sabodem::server
