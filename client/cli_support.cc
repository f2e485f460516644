#include "sabodem/client/cli_support.h"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include "sabodem/client/exit_codes.h"
#include "sabodem/server/case/proto_json.h"

namespace sabodem::cli {

namespace fs = std::filesystem;

std::atomic<bool> g_interrupted{false};

bool is_final(v1::JobState s) {
  return s == v1::SUCCEEDED || s == v1::FAILED || s == v1::CANCELLED || s == v1::INTERRUPTED ||
         s == v1::DAMAGED;
}

std::string json_of(const google::protobuf::Message& m, bool pretty) {
  return server::proto_to_json(m, {.pretty = pretty});
}

int fail(int code, const std::string& msg) {
  std::cerr << "sabodem: " << msg << "\n";
  return code;
}

bool read_text(const std::string& path, std::string* out, std::string* err) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *err = "cannot read " + path;
    return false;
  }
  std::ostringstream os;
  os << in.rdbuf();
  *out = os.str();
  return true;
}

int state_exit(v1::JobState s) {
  switch (s) {
    case v1::SUCCEEDED:
      return kOk;
    case v1::FAILED:
      return kJobFailed;
    case v1::CANCELLED:
      return kJobCancelled;
    case v1::INTERRUPTED:
      return kJobInterrupted;
    default:
      return kError;
  }
}

std::string random_request_id() {
  std::random_device rd;
  std::mt19937_64 g(rd());
  std::ostringstream os;
  os << "cli-" << std::hex << g() << g();
  return os.str();
}

int download_results(Connection& c, const std::string& id, const std::string& dir,
                     std::size_t* files) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return fail(kError, "cannot create " + dir + ": " + ec.message());
  v1::DownloadResultRequest req;
  req.set_id(id);
  auto ctx = c.context();
  auto reader = c.stub().DownloadResult(ctx.get(), req);
  v1::FileChunk chunk;
  std::ofstream out;
  std::string current;
  *files = 0;
  while (reader->Read(&chunk)) {
    if (chunk.file() != current) {
      // never write outside the results folder, whatever the server says
      const fs::path rel(chunk.file());
      if (rel.is_absolute() || rel.lexically_normal().string().rfind("..", 0) == 0)
        return fail(kError, "refusing result path " + chunk.file());
      current = chunk.file();
      const fs::path p = fs::path(dir) / rel;
      fs::create_directories(p.parent_path(), ec);
      out.close();
      out.open(p, std::ios::binary | std::ios::trunc);
      if (!out) return fail(kError, "cannot write " + p.string());
      ++*files;
    }
    out.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
  }
  out.close();
  const grpc::Status st = reader->Finish();
  if (!st.ok()) return fail(exit_code_for(st), explain(st, c.where()));
  return kOk;
}

}  // namespace sabodem::cli
