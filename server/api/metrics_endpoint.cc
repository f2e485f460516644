#include "sabodem/server/api/metrics_endpoint.h"

#include <httplib.h>

#include <cmath>
#include <sstream>

#include "sabodem/engine/core/version.h"

namespace sabodem::server {
namespace {

// label values: backslash, double quote and newline escaped (the exposition format's rule)
std::string label_value(const std::string& v) {
  std::string out;
  for (const char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

void family(std::ostringstream& os, const char* name, const char* type, const char* help) {
  os << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n';
}

}  // namespace

std::string prometheus_text(const MetricsSample& m) {
  std::ostringstream os;
  os.precision(17);
  family(os, "sabodem_build_info", "gauge", "The build serving (value 1): version, git revision.");
  os << "sabodem_build_info{version=\"" << label_value(version()) << "\",git_revision=\""
     << label_value(git_revision()) << "\"} 1\n";
  family(os, "sabodem_start_time_seconds", "gauge", "When the server started, Unix time.");
  os << "sabodem_start_time_seconds " << m.start_time_s << '\n';
  family(os, "sabodem_jobs", "gauge", "Jobs in the store, by state.");
  const auto* states = v1::JobState_descriptor();
  for (int i = 0; i < states->value_count(); ++i) {
    const auto* v = states->value(i);
    if (v->number() == 0) continue;  // JOB_STATE_UNSPECIFIED is never a job's state
    auto it = m.jobs_by_state.find(static_cast<v1::JobState>(v->number()));
    os << "sabodem_jobs{state=\"" << v->name() << "\"} "
       << (it == m.jobs_by_state.end() ? 0 : it->second) << '\n';
  }
  family(os, "sabodem_queue_depth", "gauge", "Jobs waiting for a worker.");
  os << "sabodem_queue_depth " << m.queue_depth << '\n';
  family(os, "sabodem_workers", "gauge", "Jobs that run at once (--workers).");
  os << "sabodem_workers " << m.workers << '\n';
  family(os, "sabodem_steps_per_second", "gauge",
         "Time steps per second of the running jobs, summed (0 when none runs).");
  os << "sabodem_steps_per_second " << (std::isfinite(m.steps_per_s) ? m.steps_per_s : 0.0) << '\n';
  family(os, "sabodem_streams_open", "gauge",
         "Open server streams: WatchJob, StreamLoads, StreamSnapshots, DownloadResult.");
  os << "sabodem_streams_open " << m.streams_open << '\n';
  family(os, "sabodem_stored_bytes", "gauge", "Bytes in the files of the job store.");
  os << "sabodem_stored_bytes " << m.stored_bytes << '\n';
  return os.str();
}

Status MetricsEndpoint::start(const std::string& listen, std::function<MetricsSample()> sample) {
  return http_.start(listen, "--metrics-listen", [sample = std::move(sample)](httplib::Server& s) {
    s.set_read_timeout(5, 0);
    s.set_write_timeout(5, 0);
    s.Get("/metrics", [sample](const httplib::Request&, httplib::Response& res) {
      res.set_content(prometheus_text(sample()), "text/plain; version=0.0.4; charset=utf-8");
    });
  });
}

}  // namespace sabodem::server
