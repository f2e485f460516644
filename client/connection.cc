#include "sabodem/client/connection.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <grpcpp/generic/generic_stub.h>

#include "sabodem/client/exit_codes.h"
#include "sabodem/server/app/server_runtime.h"

namespace sabodem::cli {
namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream os;
  os << in.rdbuf();
  std::string s = os.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}
std::string default_data_dir() {
  if (const char* d = std::getenv("SABODEM_DATA_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_DATA_HOME"); x && *x) return std::string(x) + "/sabodem";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.local/share/sabodem";
  return "./sabodem-data";
}
}  // namespace

Connection::Connection(ConnectionOptions o) : options_(std::move(o)) {
  if (options_.server.empty())
    if (const char* s = std::getenv("SABODEM_SERVER"); s && *s) options_.server = s;
  if (!options_.token_file.empty()) {
    token_ = slurp(options_.token_file);
  } else if (const char* t = std::getenv("SABODEM_TOKEN"); t && *t) {
    token_ = t;
  }
}

Connection::~Connection() {
  stub_.reset();
  channel_.reset();
  if (local_) local_->shutdown();
}

bool Connection::open(std::string* error) {
  if (options_.server.empty()) {
    server::ServerConfig c;
    c.listen = "";  // no socket: only the in-process channel
    c.data_dir = options_.data_dir.empty() ? default_data_dir() : options_.data_dir;
    c.workers = options_.workers;
    // A server that lives as long as one command must not take up the jobs an earlier command
    // left behind (`sabodem list` would run them while it lists): they stay INTERRUPTED until
    // `sabodem resume` asks for one.
    c.limits.resume_on_start = false;
    local_ = std::make_unique<server::ServerRuntime>();
    if (Status st = local_->start(c); !st) {
      *error = "cannot start the in-process server: " + st.error().to_string();
      return false;
    }
    channel_ = local_->in_process_channel();
    where_ = "in-process server (data in " + c.data_dir + ")";
  } else {
    std::shared_ptr<grpc::ChannelCredentials> creds = grpc::InsecureChannelCredentials();
    if (!options_.tls_ca.empty()) {
      grpc::SslCredentialsOptions o;
      o.pem_root_certs = slurp(options_.tls_ca);
      creds = grpc::SslCredentials(o);
    }
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(16 << 20);
    // after a server restart, reconnect instead of reusing a pooled dead connection
    args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    channel_ = grpc::CreateCustomChannel(options_.server, creds, args);
    where_ = options_.server;
    if (!channel_->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(5))) {
      *error = "no sabodem-server answers at " + options_.server +
               " (is it running? check --server / SABODEM_SERVER)";
      return false;
    }
  }
  stub_ = v1::Simulation::NewStub(channel_);
  return true;
}

grpc::Status Connection::health(std::string* serving_status) {
  // Called through the generic stub: the request is the empty HealthCheckRequest (zero bytes),
  // the reply one enum field (tag 1, varint), so no health.proto is compiled in for it.
  grpc::GenericStub generic(channel_);
  auto ctx = context(10);
  grpc::Slice empty("");
  grpc::ByteBuffer request(&empty, 1), response;
  grpc::CompletionQueue cq;
  auto call = generic.PrepareUnaryCall(ctx.get(), "/grpc.health.v1.Health/Check", request, &cq);
  call->StartCall();
  grpc::Status st;
  call->Finish(&response, &st, reinterpret_cast<void*>(1));
  void* tag = nullptr;
  bool ok = false;
  cq.Next(&tag, &ok);
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
  if (!st.ok()) return st;
  std::vector<grpc::Slice> slices;
  std::string bytes;
  if (response.Dump(&slices).ok())
    for (auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  // proto3 leaves a 0 (UNKNOWN) out: empty bytes
  const int status = bytes.size() == 2 && bytes[0] == '\x08' ? bytes[1] : 0;
  static const char* const kNames[] = {"UNKNOWN", "SERVING", "NOT_SERVING", "SERVICE_UNKNOWN"};
  *serving_status = status >= 0 && status <= 3 ? kNames[status] : "UNKNOWN";
  return grpc::Status::OK;
}

std::unique_ptr<grpc::ClientContext> Connection::context(double deadline_s) const {
  auto ctx = std::make_unique<grpc::ClientContext>();
  if (!token_.empty()) ctx->AddMetadata("authorization", "Bearer " + token_);
  if (deadline_s > 0.0)
    ctx->set_deadline(std::chrono::system_clock::now() +
                      std::chrono::milliseconds(static_cast<long>(deadline_s * 1000)));
  return ctx;
}

int exit_code_for(const grpc::Status& s) {
  switch (s.error_code()) {
    case grpc::StatusCode::OK:
      return kOk;
    case grpc::StatusCode::INVALID_ARGUMENT:
      return kInvalidCase;
    case grpc::StatusCode::NOT_FOUND:
      return kNotFound;
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return kBusy;
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return kUnreachable;
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED:
      return kUnauthenticated;
    case grpc::StatusCode::ALREADY_EXISTS:
    case grpc::StatusCode::FAILED_PRECONDITION:
      return kConflict;
    default:
      return kError;
  }
}

std::string explain(const grpc::Status& s, const std::string& where) {
  std::string m = s.error_message();
  switch (s.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
      return "the server at " + where + " is unreachable: " + m;
    case grpc::StatusCode::UNAUTHENTICATED:
      return m + " (give --token-file or set SABODEM_TOKEN)";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return m + " (the server is busy or a limit was hit)";
    default:
      return m;
  }
}

}  // namespace sabodem::cli
