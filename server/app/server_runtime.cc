#include "sabodem/server/app/server_runtime.h"

#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include <sys/stat.h>

#include <cmath>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sabodem/server/api/http_listener.h"
#include "sabodem/server/executors/local_executor.h"
#include "sabodem/server/store/record_log.h"

namespace sabodem::server {
namespace {

bool is_loopback(const std::string& listen) {
  const std::string host = listen.substr(0, listen.rfind(':'));
  return host == "127.0.0.1" || host == "localhost" || host == "[::1]" || host == "::1" ||
         listen.rfind("unix:", 0) == 0;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

Status check_listen(const ServerConfig& c) {
  if (c.listen.empty()) return {};
  if (c.listen.find(':') == std::string::npos)
    return Error::invalid("--listen", "must be HOST:PORT, got '" + c.listen + "'");
  const bool tls = !c.tls_cert_file.empty() && !c.tls_key_file.empty();
  if (c.tls_cert_file.empty() != c.tls_key_file.empty())
    return Error::invalid("--tls-cert", "--tls-cert and --tls-key go together");
  if (!is_loopback(c.listen) && !(tls && !c.token_file.empty()) && !c.insecure)
    return Error::invalid("--listen",
                          "'" + c.listen +
                              "' is not loopback: give --tls-cert/--tls-key and --token-file, or "
                              "--insecure (inside a cluster behind a mesh)");
  if (!c.http_listen.empty()) {
    auto http = parse_http_listen(c.http_listen, "--http-listen");
    if (!http) return http.error();
    // The dashboard shows every job and serves its results over plain HTTP: a token sent to it
    // from another machine would travel in clear, so off loopback it takes --insecure (a TLS
    // proxy or a mesh in front, docs/operations.md), as gRPC without TLS does. The token, when
    // there is one, is still required.
    if (!is_loopback(c.http_listen) && !c.insecure)
      return Error::invalid("--http-listen", "'" + c.http_listen +
                                                 "' is not loopback: the dashboard speaks plain "
                                                 "HTTP; put a TLS proxy in front and give "
                                                 "--insecure, or listen on loopback");
  }
  if (c.workers < 1 || c.workers > 64)
    return Error::invalid("--workers", "must be in [1, 64], got " + std::to_string(c.workers));
  if (c.max_streams < 1 || c.max_streams > 10000)
    return Error::invalid("--max-streams",
                          "must be in [1, 10000], got " + std::to_string(c.max_streams));
  if (c.max_streams_per_client < 1 || c.max_streams_per_client > c.max_streams)
    return Error::invalid("--max-streams-per-client", "must be in [1, --max-streams], got " +
                                                          std::to_string(c.max_streams_per_client));
  if (c.limits.max_crashes < 0 || c.limits.max_crashes > 1000)
    return Error::invalid("--max-crashes",
                          "must be in [0, 1000], got " + std::to_string(c.limits.max_crashes));
  if (c.limits.keep_days < 0 || !std::isfinite(c.limits.keep_days))
    return Error::invalid("--keep-days", "must be >= 0 (0: keep forever)");
  if (c.limits.cores < 0 || c.limits.cores > 4096)
    return Error::invalid("--cores", "must be 0 (all this process may use) or in [1, 4096], got " +
                                         std::to_string(c.limits.cores));
  return {};
}

Status ServerRuntime::start(const ServerConfig& c) {
  if (Status s = check_listen(c); !s) return s;
  ServiceOptions so;
  if (!c.token_file.empty()) {
    struct stat st {};
    if (::stat(c.token_file.c_str(), &st) != 0)
      return Error::invalid("--token-file", "cannot read " + c.token_file);
    if ((st.st_mode & 0077) != 0) {
      char mode[8];
      std::snprintf(mode, sizeof(mode), "%04o", static_cast<unsigned>(st.st_mode & 07777));
      return Error::invalid("--token-file", c.token_file + " may be read by others (mode " + mode +
                                                "): chmod 600 it");
    }
    auto t = read_file(c.token_file);
    if (!t) return Error::invalid("--token-file", t.error().message);
    so.bearer_token = trim(*t);
    if (so.bearer_token.empty()) return Error::invalid("--token-file", "the file is empty");
  }
  std::unique_ptr<Executor> executor;
  if (c.executor == "slurm") {
    SlurmOptions so_slurm = c.slurm;
    if (!c.slurm_sbatch_args_file.empty()) {
      auto args = read_sbatch_args(c.slurm_sbatch_args_file);
      if (!args) return Error::invalid("--slurm-sbatch-args", args.error().message);
      so_slurm.extra_args = *args;
    }
    if (so_slurm.cpus_per_task < 1) return Error::invalid("--slurm-cpus-per-task", "at least 1");
    if (so_slurm.worker.empty()) {
      std::error_code ec;
      so_slurm.worker = std::filesystem::read_symlink("/proc/self/exe", ec).string();
      if (ec) return Error::invalid("--slurm-worker", "cannot find this program: " + ec.message());
    }
    executor = std::make_unique<SlurmExecutor>(so_slurm);
  } else if (c.executor == "local") {
    executor = std::make_unique<LocalExecutor>();
  } else {
    return Error::invalid("--executor", "\"" + c.executor + "\": local or slurm");
  }
  // the Slurm tasks find their job by its path, which must be the same on every node (a shared
  // file system mounted alike): the data directory is made absolute
  std::string data_dir = c.data_dir;
  if (c.executor == "slurm") {
    std::error_code ec;
    data_dir = std::filesystem::absolute(c.data_dir, ec).lexically_normal().string();
    if (ec) return Error::invalid("--data-dir", ec.message());
  }
  store_ = std::make_unique<JobStore>(data_dir);
  jobs_ = std::make_unique<JobManager>(*store_, c.limits, c.workers, std::move(executor));
  if (Status s = jobs_->start(); !s) return s;
  sweeps_ = std::make_unique<SweepManager>(*jobs_, *store_);
  if (Status s = sweeps_->start(); !s) return s;
  so.max_streams = c.max_streams;
  so.max_streams_per_client = c.max_streams_per_client;
  service_ = std::make_unique<SimulationService>(*jobs_, *sweeps_, so);

  // Health stays open (probes carry no token). Reflection is not served: gRPC's reflection
  // service cannot sit behind the token (it registers itself when linked, outside the service's
  // checks), and it would describe the API to anyone; the files in proto/ are its description.
  grpc::EnableDefaultHealthCheckService(true);
  grpc::ServerBuilder b;
  if (!c.listen.empty()) {
    std::shared_ptr<grpc::ServerCredentials> creds = grpc::InsecureServerCredentials();
    if (!c.tls_cert_file.empty()) {
      auto cert = read_file(c.tls_cert_file);
      auto key = read_file(c.tls_key_file);
      if (!cert) return Error::invalid("--tls-cert", cert.error().message);
      if (!key) return Error::invalid("--tls-key", key.error().message);
      grpc::SslServerCredentialsOptions opt;
      opt.pem_key_cert_pairs.push_back({*key, *cert});
      creds = grpc::SslServerCredentials(opt);
    }
    b.AddListeningPort(c.listen, creds, &port_);
  }
  b.RegisterService(service_.get());
  // a hostile client cannot make the server buffer huge messages
  // (a case is at most 1 MiB of JSON; nothing a client sends comes near 4 MiB)
  b.SetMaxReceiveMessageSize(4 << 20);
  // Every open stream holds a thread: the pool has room for the whole stream budget and as many
  // threads again for unary calls, so a server full of streams still answers GetJob.
  grpc::ResourceQuota quota("sabodem");
  quota.SetMaxThreads(2 * so.max_streams + 64);
  b.SetResourceQuota(quota);
  server_ = b.BuildAndStart();
  if (!server_) return Error{ErrorCode::kIo, "cannot listen on " + c.listen, "--listen"};
  if (!c.listen.empty() && port_ == 0)
    return Error{ErrorCode::kIo, "cannot listen on " + c.listen, "--listen"};
  if (!c.metrics_listen.empty()) {
    const double started =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    metrics_ = std::make_unique<MetricsEndpoint>();
    Status s = metrics_->start(c.metrics_listen, [this, started, dir = c.data_dir] {
      MetricsSample m;
      const JobManager::Stats js = jobs_->stats();
      m.jobs_by_state = js.by_state;
      m.queue_depth = js.queued;
      m.steps_per_s = js.steps_per_s;
      m.workers = jobs_->workers();
      m.streams_open = service_->open_streams();
      m.stored_bytes = JobStore::bytes_under(dir);
      m.start_time_s = started;
      return m;
    });
    if (!s) return s;
    spdlog::info("metrics on http://{}/metrics (port {})", c.metrics_listen, metrics_->port());
  }
  if (!c.http_listen.empty()) {
    dashboard_ = std::make_unique<HttpDashboard>(*jobs_, so.bearer_token);
    if (Status s = dashboard_->start(c.http_listen); !s) return s;
    spdlog::info("dashboard on http://{}/ (port {}){}", c.http_listen, dashboard_->port(),
                 so.bearer_token.empty() ? "" : ", the page asks for the token");
  }
  server_->GetHealthCheckService()->SetServingStatus(true);
  if (!c.listen.empty())
    spdlog::info("sabodem-server listening on {} (port {}), data in {}", c.listen, port_,
                 c.data_dir);
  return {};
}

std::shared_ptr<grpc::Channel> ServerRuntime::in_process_channel() {
  return server_->InProcessChannel(grpc::ChannelArguments());
}

void ServerRuntime::wait() {
  if (server_) server_->Wait();
}

void ServerRuntime::shutdown() {
  if (down_) return;
  down_ = true;
  if (service_) service_->shutdown();
  if (server_) server_->GetHealthCheckService()->SetServingStatus(false);
  // The running jobs first: each stops at its next step and is checkpointed there, so that what
  // a stop costs is one step, not the calls' grace period of simulation thrown away.
  if (sweeps_) sweeps_->stop();  // feeds no more points into a stopping queue
  if (jobs_) jobs_->stop();
  if (server_) server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  if (metrics_) metrics_->stop();
  if (dashboard_) dashboard_->stop();
}

ServerRuntime::~ServerRuntime() {
  shutdown();
}

}  // namespace sabodem::server
