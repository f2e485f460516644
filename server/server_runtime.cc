#include "server/server_runtime.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include <fstream>
#include <sstream>

#include "server/record_log.h"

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
  if (c.workers < 1 || c.workers > 64)
    return Error::invalid("--workers", "must be in [1, 64], got " + std::to_string(c.workers));
  if (c.limits.cores < 0 || c.limits.cores > 4096)
    return Error::invalid("--cores", "must be 0 (all this process may use) or in [1, 4096], got " +
                                         std::to_string(c.limits.cores));
  return {};
}

Status ServerRuntime::start(const ServerConfig& c) {
  if (Status s = check_listen(c); !s) return s;
  ServiceOptions so;
  if (!c.token_file.empty()) {
    auto t = read_file(c.token_file);
    if (!t) return Error::invalid("--token-file", t.error().message);
    so.bearer_token = trim(*t);
    if (so.bearer_token.empty()) return Error::invalid("--token-file", "the file is empty");
  }
  store_ = std::make_unique<JobStore>(c.data_dir);
  jobs_ = std::make_unique<JobManager>(*store_, c.limits, c.workers);
  if (Status s = jobs_->start(); !s) return s;
  service_ = std::make_unique<SimulationService>(*jobs_, so);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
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
  b.SetMaxReceiveMessageSize(16 << 20);
  grpc::ResourceQuota quota("sabodem");
  quota.SetMaxThreads(256);
  b.SetResourceQuota(quota);
  server_ = b.BuildAndStart();
  if (!server_) return Error{ErrorCode::kIo, "cannot listen on " + c.listen, "--listen"};
  if (!c.listen.empty() && port_ == 0)
    return Error{ErrorCode::kIo, "cannot listen on " + c.listen, "--listen"};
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
  if (server_) {
    server_->GetHealthCheckService()->SetServingStatus(false);
    server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  }
  if (jobs_) jobs_->stop();
}

ServerRuntime::~ServerRuntime() {
  shutdown();
}

}  // namespace sabodem::server
