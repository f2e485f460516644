// Where the CLI's requests go: a remote sabodem-server (--server or SABODEM_SERVER), or, when none
// is named, a server started inside this process on the local data directory. Both are reached
// through the same generated stub, so a local run and a remote run take the same path.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "sabodem/v1/service.grpc.pb.h"

namespace sabodem::server {
class ServerRuntime;
}

namespace sabodem::cli {

struct ConnectionOptions {
  std::string server;      // HOST:PORT; empty: in-process
  std::string data_dir;    // in-process store; empty: $SABODEM_DATA_DIR or ~/.local/share/sabodem
  std::string token_file;  // bearer token (or $SABODEM_TOKEN)
  std::string tls_ca;      // PEM of the CA that signed the server's certificate: use TLS
  int workers = 1;
};

class Connection {
 public:
  explicit Connection(ConnectionOptions o);
  ~Connection();
  // Connects (or starts the in-process server); false with a message when it cannot.
  bool open(std::string* error);
  v1::Simulation::Stub& stub() { return *stub_; }
  // A context carrying the token, with a deadline for unary calls (0: none).
  std::unique_ptr<grpc::ClientContext> context(double deadline_s = 0.0) const;
  bool in_process() const { return options_.server.empty(); }
  const std::string& where() const { return where_; }
  // The standard health service's answer for the whole server (grpc.health.v1.Health/Check,
  // service ""): "SERVING", "NOT_SERVING", ... or the failed call's status.
  grpc::Status health(std::string* serving_status);

 private:
  ConnectionOptions options_;
  std::string token_;
  std::string where_;
  std::unique_ptr<server::ServerRuntime> local_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Simulation::Stub> stub_;
};

// Exit code for a failed RPC, and a message that says what to do.
int exit_code_for(const grpc::Status& s);
std::string explain(const grpc::Status& s, const std::string& where);

}  // namespace sabodem::cli
