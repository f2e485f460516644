// A real sabodem-server process for the service tests: started on a free loopback port with its
// own data directory, killed (SIGTERM or SIGKILL) and restarted on the same directory.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

namespace sabodem::testing {

inline int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  socklen_t len = sizeof(a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

inline std::string temp_dir(const std::string& tag) {
  std::string t =
      (std::filesystem::temp_directory_path() / ("sabodem-" + tag + "-XXXXXX")).string();
  char* d = ::mkdtemp(t.data());
  return d ? std::string(d) : t;
}

// A shell command's exit status (-1: it did not exit) and what it wrote to stdout (and stderr
// when the command says 2>&1).
struct CommandResult {
  int exit_code = -1;
  std::string output;
};
inline CommandResult run_command(const std::string& cmd) {
  CommandResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[512];
  while (std::fgets(buf, sizeof(buf), p)) r.output += buf;
  const int rc = ::pclose(p);
  r.exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return r;
}

// A channel with its own subchannels: gRPC otherwise shares connections between channels to the
// same address in one process, and a channel made after a server restart would inherit the dead
// server's connection for its first call.
inline std::shared_ptr<grpc::Channel> fresh_channel(const std::string& address) {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
}

class ServerProcess {
 public:
  ServerProcess(std::string binary, std::string data_dir, std::vector<std::string> extra = {})
      : binary_(std::move(binary)),
        data_dir_(std::move(data_dir)),
        extra_(std::move(extra)),
        port_(free_port()) {}
  ~ServerProcess() { kill(SIGKILL); }

  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  const std::string& data_dir() const { return data_dir_; }

  // Starts the server and waits until it accepts connections.
  bool start() {
    std::vector<std::string> args = {binary_, "--listen", address(), "--data-dir", data_dir_};
    args.insert(args.end(), extra_.begin(), extra_.end());
    // posix_spawn, not fork: this process already runs gRPC threads, and a forked child that
    // touches malloc before exec can deadlock on a lock another thread held
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string log = data_dir_ + "/server.log";
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND,
                                     0644);
    const int rc = ::posix_spawn(&pid_, binary_.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
      pid_ = -1;
      return false;
    }
    auto ch = fresh_channel(address());
    return ch->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(20));
  }
  void kill(int sig) {
    if (pid_ <= 0) return;
    ::kill(pid_, sig);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }

 private:
  std::string binary_, data_dir_;
  std::vector<std::string> extra_;
  int port_;
  pid_t pid_ = -1;
};

}  // namespace sabodem::testing
