// sabodem-server: the simulation service.
//   sabodem-server --listen 127.0.0.1:50051 --data-dir /var/lib/sabodem --workers 1
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <csignal>
#include <thread>

#include "sabodem/engine/core/version.h"
#include "sabodem/server/app/json_log_formatter.h"
#include "sabodem/server/app/server_runtime.h"
#include "sabodem/server/executors/member_worker.h"

namespace {
std::atomic<int> g_signal{0};
void on_signal(int s) {
  g_signal = s;
}
}  // namespace

int main(int argc, char** argv) {
  sabodem::server::ServerConfig c;
  double max_wall_h = c.limits.max_wall_s / 3600.0;
  CLI::App app{"sabodem-server: DEM simulations of debris flow loads on steel open Sabo dams"};
  app.set_version_flag("--version", std::string("sabodem-server ") + sabodem::version() + " (" +
                                        sabodem::git_revision() + ")");
  app.add_option("--listen", c.listen,
                 "HOST:PORT to listen on (loopback unless TLS+token or --insecure)")
      ->capture_default_str();
  app.add_option("--data-dir", c.data_dir, "where jobs are stored")->capture_default_str();
  app.add_option("--workers", c.workers, "jobs run at once")->capture_default_str();
  app.add_option("--cores", c.limits.cores,
                 "cores the jobs share, each job running on cores / workers threads "
                 "(0: the cores this process may run on)")
      ->capture_default_str();
  app.add_option("--max-queue", c.limits.max_queue, "queued jobs before RESOURCE_EXHAUSTED")
      ->capture_default_str();
  app.add_option("--max-elements", c.limits.max_elements, "elements per case")
      ->capture_default_str();
  app.add_option("--max-steps", c.limits.max_steps, "time steps per job")->capture_default_str();
  app.add_option("--max-wall-hours", max_wall_h, "wall time per job")->capture_default_str();
  app.add_option("--max-output-bytes", c.limits.max_output_bytes, "stored bytes per job")
      ->capture_default_str();
  app.add_option("--max-snapshots", c.limits.max_snapshots, "snapshots per job")
      ->capture_default_str();
  app.add_option("--max-memory-bytes", c.limits.max_memory_bytes, "engine memory per job")
      ->capture_default_str();
  app.add_option("--max-streams", c.max_streams, "open streams in all (beyond: RESOURCE_EXHAUSTED)")
      ->capture_default_str();
  app.add_option("--max-streams-per-client", c.max_streams_per_client,
                 "open streams per client address")
      ->capture_default_str();
  app.add_option("--keep-jobs", c.limits.keep_jobs,
                 "finished jobs kept, oldest removed first (0: all)")
      ->capture_default_str();
  app.add_option("--keep-days", c.limits.keep_days,
                 "finished jobs older than this are removed (0: never)")
      ->capture_default_str();
  bool no_resume = false;
  app.add_flag("--no-resume", no_resume,
               "jobs running when the server stopped stay INTERRUPTED (default: they go on from "
               "their checkpoint)");
  app.add_option("--max-crashes", c.limits.max_crashes,
                 "a job running at more crashes than this is not resumed by itself")
      ->capture_default_str();
  app.add_option("--tls-cert", c.tls_cert_file, "PEM certificate (with --tls-key)");
  app.add_option("--tls-key", c.tls_key_file, "PEM private key");
  app.add_option("--token-file", c.token_file, "file holding the bearer token clients must send");
  app.add_flag("--insecure", c.insecure, "allow a non-loopback address without TLS and a token");
  app.add_option("--metrics-listen", c.metrics_listen,
                 "HOST:PORT of a Prometheus text endpoint, GET /metrics (default: none)");
  app.add_option(
      "--http-listen", c.http_listen,
      "HOST:PORT of the live dashboard, a web page of the jobs and their load curves "
      "(default: none; port 0: any free one; plain HTTP, so loopback unless --insecure)");
  std::string log_format = "text";
  app.add_option("--log-format", log_format, "text: time, level, message; json: one object a line")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  app.add_option("--executor", c.executor,
                 "where jobs run: local (this server's worker threads) or slurm (a Slurm job "
                 "array per job, a task per ensemble member; the data directory must be shared "
                 "with the cluster's nodes at the same path)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  app.add_option("--slurm-partition", c.slurm.partition, "sbatch --partition");
  app.add_option("--slurm-account", c.slurm.account, "sbatch --account");
  app.add_option("--slurm-cpus-per-task", c.slurm.cpus_per_task,
                 "sbatch --cpus-per-task, and each member's step threads")
      ->capture_default_str();
  app.add_option("--slurm-time", c.slurm.time, "sbatch --time (a task's wall time limit)");
  app.add_option("--slurm-sbatch-args", c.slurm_sbatch_args_file,
                 "file of more sbatch arguments, one a line (# comments)");
  app.add_option("--slurm-worker", c.slurm.worker,
                 "the program the tasks run with --run-member (default: this one)");
  app.add_option("--slurm-poll-s", c.slurm.poll_s, "how often squeue and the tasks' logs are read")
      ->capture_default_str();
  sabodem::server::MemberWorkerOptions member;
  app.add_option("--run-member", member.job_dir,
                 "run one ensemble member of the job stored in this directory and exit (what a "
                 "Slurm task runs; with --member)");
  app.add_option("--member", member.member, "the member --run-member runs")->capture_default_str();
  app.add_option("--threads", member.threads, "--run-member's step threads (0: every core)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  c.limits.max_wall_s = max_wall_h * 3600.0;
  c.limits.resume_on_start = !no_resume;

  // logs on stderr, structured enough to grep: time, level, message
  spdlog::set_default_logger(spdlog::stderr_color_mt("sabodem-server"));
  if (log_format == "json")
    spdlog::set_formatter(std::make_unique<sabodem::server::JsonLogFormatter>());
  else
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %l %v");
  if (!member.job_dir.empty()) return sabodem::server::run_member_worker(member);
  if (c.executor == "slurm" && !app.count("--workers")) c.workers = 64;  // jobs followed at once
  sabodem::server::ServerRuntime rt;

  if (auto st = rt.start(c); !st) {
    spdlog::error("{}", st.error().to_string());
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  while (g_signal == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  spdlog::info("signal {}: shutting down (running jobs end as INTERRUPTED)", g_signal.load());
  rt.shutdown();
  return 0;
}
