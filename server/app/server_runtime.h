// Starting and stopping a server: the standalone sabodem-server and the in-process server the
// CLI uses when no --server is given (same service, same store, an in-process channel instead of
// a socket).
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "sabodem/engine/core/result.h"
#include "sabodem/server/api/http_dashboard.h"
#include "sabodem/server/api/metrics_endpoint.h"
#include "sabodem/server/api/simulation_service.h"
#include "sabodem/server/executors/slurm_executor.h"
#include "sabodem/server/jobs/job_manager.h"
#include "sabodem/server/store/job_store.h"

namespace sabodem::server {

struct ServerConfig {
  std::string listen = "127.0.0.1:50051";  // empty: no socket (in-process only)
  std::string data_dir = "./sabodem-data";
  int workers = 1;
  ServerLimits limits;
  std::string tls_cert_file, tls_key_file;  // both: TLS
  std::string token_file;                   // a bearer token clients must send
  bool insecure = false;                    // allow a non-loopback address without TLS and token
  int max_streams = 128;                    // open streams in all
  int max_streams_per_client = 32;          // open streams per client address
  std::string metrics_listen;               // HOST:PORT of the Prometheus endpoint; empty: none
  std::string http_listen;                  // HOST:PORT of the dashboard; empty: none
  std::string executor = "local";           // "local" or "slurm"
  SlurmOptions slurm;                       // with executor "slurm"
  std::string slurm_sbatch_args_file;       // more sbatch arguments, one a line
};

// Checks the listening rules: without TLS and a token, only loopback unless insecure; the
// dashboard (plain HTTP) on a non-loopback address only with a token or --insecure.
Status check_listen(const ServerConfig& c);

class ServerRuntime {
 public:
  Status start(const ServerConfig& config);
  int port() const { return port_; }
  int metrics_port() const { return metrics_ ? metrics_->port() : 0; }
  int http_port() const { return dashboard_ ? dashboard_->port() : 0; }
  std::shared_ptr<grpc::Channel> in_process_channel();
  void wait();      // until shutdown()
  void shutdown();  // stops streams, the gRPC server and the workers (running jobs: interrupted)
  ~ServerRuntime();

 private:
  std::unique_ptr<JobStore> store_;
  std::unique_ptr<JobManager> jobs_;
  std::unique_ptr<SweepManager> sweeps_;
  std::unique_ptr<SimulationService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<MetricsEndpoint> metrics_;
  std::unique_ptr<HttpDashboard> dashboard_;
  int port_ = 0;
  bool down_ = false;
};

}  // namespace sabodem::server
