// The fixture of the service tests: a real sabodem-server process on loopback with its own data
// directory, a stub, and the calls every test makes (submit, get, wait, stream, download).
#pragma once

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "sabodem/v1/service.grpc.pb.h"
#include "support/server_process.h"

namespace sabodem::testing {

using v1::Simulation;

// The BadRequest detail of a status: field -> description.
inline std::map<std::string, std::string> field_violations(const grpc::Status& st) {
  std::map<std::string, std::string> out;
  google::rpc::Status rich;
  if (!rich.ParseFromString(st.error_details())) return out;
  for (const auto& any : rich.details()) {
    google::rpc::BadRequest br;
    if (any.UnpackTo(&br))
      for (const auto& v : br.field_violations()) out[v.field()] = v.description();
  }
  return out;
}

inline std::string server_binary() {
  return SABODEM_SERVER_BINARY;
}

// A quick case: a coarse default dam, a few dozen boulders thrown at it, no water (unless
// `extra` says otherwise). checkpoint_s >= 0: output.checkpoint_interval_s.
inline std::string small_case(double end_time_s, int boulders = 30, const std::string& extra = "",
                              double checkpoint_s = -1.0) {
  std::ostringstream os;
  os << R"({"name": "small", "seed": 3,
  "flume": {"length_m": 1.4, "wall_height_m": 0.4},
  "dam": {"upstream_face_x_m": 1.0, "column_elements": 4, "beam_elements": 1},
  "boulders": {"count": )"
     << boulders << R"(, "release_distance_m": 0.4, "initial_velocity_mps": 2.0},
  "flow": {"enabled": false},
  "output": {"end_time_s": )"
     << end_time_s << R"(, "sample_interval_s": 0.002, "snapshot_interval_s": 0.05)";
  if (checkpoint_s >= 0.0) os << R"(, "checkpoint_interval_s": )" << checkpoint_s;
  os << "}" << extra << "}";
  return os.str();
}

class Service : public ::testing::Test {
 protected:
  void SetUp() override { start({}); }
  void start(std::vector<std::string> extra) {
    dir_ = temp_dir("service");
    server_ = std::make_unique<ServerProcess>(server_binary(), dir_, extra);
    ASSERT_TRUE(server_->start()) << "sabodem-server did not start; see " << dir_ << "/server.log";
    connect();
  }
  void connect() {
    channel_ = fresh_channel(server_->address());
    stub_ = Simulation::NewStub(channel_);
  }
  // A call's context: a deadline, and the bearer token when the test's server wants one.
  std::unique_ptr<grpc::ClientContext> ctx(double seconds = 60) const {
    auto c = std::make_unique<grpc::ClientContext>();
    c->set_deadline(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(static_cast<long>(seconds * 1000)));
    authorize(*c);
    return c;
  }
  void authorize(grpc::ClientContext& c) const {
    if (!bearer_token_.empty()) c.AddMetadata("authorization", "Bearer " + bearer_token_);
  }
  grpc::Status submit(const std::string& json, v1::Job* job, const std::string& rid = "") {
    v1::SubmitCaseRequest req;
    req.set_request_id(rid);
    req.mutable_spec()->set_case_json(json);
    return stub_->SubmitCase(ctx().get(), req, job);
  }
  v1::Job get(const std::string& id) {
    v1::GetJobRequest req;
    req.set_id(id);
    v1::Job job;
    EXPECT_TRUE(stub_->GetJob(ctx().get(), req, &job).ok());
    return job;
  }
  v1::Sweep get_sweep(const std::string& id) {
    v1::GetSweepRequest req;
    req.set_id(id);
    v1::Sweep s;
    EXPECT_TRUE(stub_->GetSweep(ctx().get(), req, &s).ok());
    return s;
  }
  v1::Job wait_for(const std::string& id, std::function<bool(const v1::Job&)> done,
                   double timeout_s = 120) {
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
    v1::Job j;
    while (std::chrono::steady_clock::now() < end) {
      j = get(id);
      if (done(j)) return j;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << "timed out waiting on " << id << " (state " << v1::JobState_Name(j.state())
                  << ")";
    return j;
  }
  static bool final(const v1::Job& j) {
    return j.state() == v1::SUCCEEDED || j.state() == v1::FAILED || j.state() == v1::CANCELLED ||
           j.state() == v1::INTERRUPTED || j.state() == v1::DAMAGED;
  }
  // Every sample from from_seq on; stops after `stop_after` samples when > 0.
  std::vector<v1::LoadSample> stream(const std::string& id, std::int64_t from, int stop_after = 0) {
    grpc::ClientContext c;
    authorize(c);
    v1::StreamLoadsRequest req;
    req.set_id(id);
    req.set_from_seq(from);
    req.set_max_batch(50);
    auto reader = stub_->StreamLoads(&c, req);
    std::vector<v1::LoadSample> out;
    v1::LoadBatch b;
    while (reader->Read(&b)) {
      for (const auto& s : b.samples()) out.push_back(s);
      if (stop_after > 0 && static_cast<int>(out.size()) >= stop_after) {
        c.TryCancel();  // the client goes away mid-stream
        break;
      }
      if (b.end_of_stream()) break;
    }
    reader->Finish();
    return out;
  }
  std::map<std::string, std::string> download(const std::string& id) {
    grpc::ClientContext c;
    authorize(c);
    v1::DownloadResultRequest req;
    req.set_id(id);
    auto reader = stub_->DownloadResult(&c, req);
    std::map<std::string, std::string> files;
    v1::FileChunk chunk;
    while (reader->Read(&chunk)) files[chunk.file()] += chunk.data();
    EXPECT_TRUE(reader->Finish().ok());
    return files;
  }

  std::string dir_;
  std::string bearer_token_;  // sent with every call when set (a server with --token-file)
  std::unique_ptr<ServerProcess> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<Simulation::Stub> stub_;
};

}  // namespace sabodem::testing
