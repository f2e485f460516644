// The server's state for Prometheus (--metrics-listen HOST:PORT): GET /metrics answers the text
// exposition format (version 0.0.4) that `promtool check metrics` accepts. Plain HTTP on a port
// of its own, apart from the gRPC port: scrapers speak HTTP/1.1, and the figures (counts, rates,
// bytes) say nothing about any case, so the endpoint carries no token.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "sabodem/engine/core/result.h"
#include "sabodem/server/api/http_listener.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

// One scrape's figures, read when the scrape arrives.
struct MetricsSample {
  std::map<v1::JobState, int> jobs_by_state;  // states absent count 0
  std::size_t queue_depth = 0;
  int workers = 0;
  double steps_per_s = 0;  // the running jobs' together
  int streams_open = 0;
  std::uint64_t stored_bytes = 0;  // every file under the data directory
  double start_time_s = 0;         // Unix time the server started
};

// The exposition text of a sample, every metric with its HELP and TYPE lines.
std::string prometheus_text(const MetricsSample& m);

class MetricsEndpoint {
 public:
  // Listens on HOST:PORT (port 0: any free one, see port()); `sample` runs once per scrape on
  // the endpoint's thread. Errors name --metrics-listen.
  Status start(const std::string& listen, std::function<MetricsSample()> sample);
  int port() const { return http_.port(); }
  void stop() { http_.stop(); }

 private:
  HttpListener http_;
};

}  // namespace sabodem::server
