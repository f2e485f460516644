// The live dashboard (--http-listen HOST:PORT): a web page that lists the jobs and draws a job's
// load curve while it runs, and the JSON it reads, on a plain HTTP port of its own (cpp-httplib).
//   GET /                          the page (server/api/dashboard/, compiled into the binary)
//   GET /dashboard.js, /dashboard.css
//   GET /api/jobs                  the job list: id, name, state, progress, sim time, created
//   GET /api/jobs/{id}             one job: the list's fields, the design load (Eq. 24), which
//                                  method stands for the measurement, the summary, the ensemble
//   GET /api/jobs/{id}/loads?from=N  the load samples from index N, those StreamLoads sends
//   GET /api/jobs/{id}/files       the results listing
//   GET /api/jobs/{id}/files/{name}  one file of that listing (nothing else can be named)
// With a bearer token (--token-file) every /api request needs `Authorization: Bearer <token>`
// (401 with a JSON error body otherwise), the same token as gRPC's; the page and its script are
// open (they hold nothing of any job) and ask the user for the token. The server never runs a
// simulation step on the dashboard's threads: they read the job records and the stored logs.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <thread>

#include "sabodem/engine/core/result.h"
#include "sabodem/server/api/http_listener.h"

namespace sabodem::server {

class JobManager;

// One file of the page, as the build compiled it in (the generated dashboard_assets.cc).
struct DashboardAsset {
  const char* name;  // "index.html"
  const unsigned char* data;
  std::size_t size;
};
// Every file of server/api/dashboard/ the build embeds, and the name the page is served under; null
// data when there is no such file.
const DashboardAsset* dashboard_asset(const std::string& name);

class HttpDashboard {
 public:
  // bearer_token empty: no authentication (a loopback address, or --insecure).
  HttpDashboard(JobManager& jobs, std::string bearer_token);
  // Listens on HOST:PORT (port 0: any free one, see port()). Errors name --http-listen.
  Status start(const std::string& listen);
  int port() const { return http_.port(); }
  void stop() { http_.stop(); }

 private:
  void routes(httplib::Server& s);
  JobManager& jobs_;
  std::string token_;
  HttpListener http_;
};

}  // namespace sabodem::server
