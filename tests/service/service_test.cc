// The gRPC service against a real sabodem-server process on loopback: submit, watch, stream and
// download; resume with from_seq; cancel; a full queue; bad cases of every kind; kill -9 and
// restart; many clients at once, one of them reading nothing.
#include <google/protobuf/util/json_util.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "sabodem/v1/service.grpc.pb.h"
#include "support/service_fixture.h"

namespace sabodem::testing {
namespace {

TEST_F(Service, SubmitWatchStreamDownload) {
  v1::Job job;
  ASSERT_TRUE(submit(small_case(0.3), &job, "first").ok());
  EXPECT_EQ(job.state(), v1::QUEUED);
  EXPECT_GT(job.estimate().steps(), 0);
  EXPECT_GT(job.members_size(), 0);
  // the same request id is the same job (idempotent)
  v1::Job again;
  ASSERT_TRUE(submit(small_case(0.3), &again, "first").ok());
  EXPECT_EQ(again.id(), job.id());

  // watch until it ends: state changes arrive in order
  grpc::ClientContext wc;
  v1::WatchJobRequest wr;
  wr.set_id(job.id());
  auto watch = stub_->WatchJob(&wc, wr);
  v1::JobEvent ev;
  std::vector<v1::JobState> states;
  while (watch->Read(&ev))
    if (states.empty() || states.back() != ev.job().state()) states.push_back(ev.job().state());
  ASSERT_TRUE(watch->Finish().ok());
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back(), v1::SUCCEEDED);

  const v1::Job done = get(job.id());
  const auto samples = stream(job.id(), 0);
  ASSERT_EQ(static_cast<std::int64_t>(samples.size()), done.progress().load_samples());
  for (std::size_t i = 0; i < samples.size(); ++i)
    ASSERT_EQ(samples[i].seq(), static_cast<std::int64_t>(i));
  EXPECT_NEAR(samples.back().t_s(), 0.3, done.summary().dt_s());  // a run ends with a sample

  auto files = download(job.id());
  for (const char* f : {"loads.csv", "members.csv", "summary.json", "snapshots.pvd", "case.json"})
    EXPECT_TRUE(files.count(f)) << f;
  // loads.csv: header + one line per sample
  const std::string& csv = files["loads.csv"];
  EXPECT_EQ(csv.rfind("t_s,load_total_n,load_contact_n,load_shear_n,load_cell_n", 0), 0u);
  EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), samples.size() + 1);
  for (const char* key : {"peak_load_n", "design_load_n", "trapped_boulders", "passed_boulders",
                          "dt_s", "steps", "load_after_front_s", "plateau_from_s", "plateau_to_s"})
    EXPECT_NE(files["summary.json"].find(std::string("\"") + key + "\""), std::string::npos) << key;
  // a figure is there, or absent with the reason (this run ends 0.3 s in: before any plateau)
  const v1::Summary& sm = done.summary();
  EXPECT_FALSE(sm.has_plateau_load_n());
  auto absent = [&](const std::string& f) {
    return std::any_of(sm.absent().begin(), sm.absent().end(),
                       [&](const v1::AbsentFigure& a) { return a.figure() == f; });
  };
  EXPECT_TRUE(absent("plateau_load_n")) << sm.DebugString();
  EXPECT_TRUE(absent("design_ratio"));
  EXPECT_EQ(sm.has_front_arrival_s(), sm.front_arrived());
  for (const char* key : {"front_arrival_s", "load_after_front_n", "plateau_load_n",
                          "plateau_by_method_n", "design_ratio"})
    EXPECT_NE(files["summary.json"].find(std::string("\"") + key + "\""), std::string::npos) << key;
  // the file is the case's answer alone: the wall time is in the job record, not in it
  EXPECT_EQ(files["summary.json"].find("wall_s"), std::string::npos);
  EXPECT_GT(done.summary().wall_s(), 0.0);
  // and it names the build that made it, as the server does
  v1::GetServerInfoRequest ir;
  v1::ServerInfo info;
  ASSERT_TRUE(stub_->GetServerInfo(ctx().get(), ir, &info).ok());
  EXPECT_FALSE(info.version().empty());
  EXPECT_EQ(info.executor(), "local");
  char host[256] = {};
  ASSERT_EQ(::gethostname(host, sizeof(host) - 1), 0);
  EXPECT_EQ(info.host(), host);
  EXPECT_GT(info.max_steps(), 0);
  EXPECT_EQ(done.summary().sabodem_version(), info.version());
  EXPECT_EQ(done.summary().git_revision(), info.git_revision());
  EXPECT_NE(files["summary.json"].find("\"sabodem_version\": \"" + info.version() + "\""),
            std::string::npos);
  // the results' case.json is the case as submitted plus the build that ran it, and runs again
  // as it is (provenance is ignored on input)
  v1::Case ran;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(files["case.json"], &ran).ok())
      << files["case.json"];
  EXPECT_EQ(ran.provenance().sabodem_version(), info.version());
  EXPECT_EQ(ran.provenance().git_revision(), info.git_revision());
  EXPECT_EQ(ran.name(), "small");
  EXPECT_DOUBLE_EQ(ran.output().end_time_s(), 0.3);
  v1::ValidateCaseRequest rerun;
  rerun.mutable_spec()->set_case_json(files["case.json"]);
  v1::ValidateCaseResponse verdict;
  ASSERT_TRUE(stub_->ValidateCase(ctx().get(), rerun, &verdict).ok());
  EXPECT_TRUE(verdict.valid());
  EXPECT_GT(done.summary().peak_load_n(), 0.0);
  // the wall-time estimate: first from the measured constants, then corrected by this job, so
  // the same case is now estimated at what it took here
  EXPECT_GT(job.estimate().wall_estimate_s(), 0.0);
  EXPECT_NE(job.estimate().wall_estimate_basis().find("no job with"), std::string::npos);
  const v1::RunEstimate& again_est = verdict.estimate();
  EXPECT_NE(again_est.wall_estimate_basis().find("the last 1 job this server ran"),
            std::string::npos)
      << again_est.wall_estimate_basis();
  EXPECT_NEAR(again_est.wall_estimate_s(), done.summary().wall_s(),
              1e-9 + 1e-6 * done.summary().wall_s());
}

TEST_F(Service, ResumeWithFromSeqLosesAndDuplicatesNothing) {
  v1::Job job;
  ASSERT_TRUE(submit(small_case(0.6), &job).ok());
  wait_for(job.id(), [](const v1::Job& j) { return j.progress().load_samples() > 20; });
  // a client reads 37 samples while the job runs, drops the connection, and comes back
  const auto first = stream(job.id(), 0, 37);
  ASSERT_GE(first.size(), 37u);
  const std::int64_t resume = first.back().seq() + 1;
  const auto rest = stream(job.id(), resume);
  std::vector<std::int64_t> seqs;
  for (const auto& s : first) seqs.push_back(s.seq());
  for (const auto& s : rest) seqs.push_back(s.seq());
  const v1::Job done = wait_for(job.id(), final);
  ASSERT_EQ(done.state(), v1::SUCCEEDED);
  ASSERT_EQ(static_cast<std::int64_t>(seqs.size()), done.progress().load_samples());
  for (std::size_t i = 0; i < seqs.size(); ++i) ASSERT_EQ(seqs[i], static_cast<std::int64_t>(i));
  // and the same for a finished job
  const auto tail = stream(job.id(), 100);
  ASSERT_FALSE(tail.empty());
  EXPECT_EQ(tail.front().seq(), 100);
  EXPECT_EQ(tail.back().seq(), done.progress().load_samples() - 1);
}

TEST_F(Service, CancelStopsARunningJob) {
  v1::Job job;
  ASSERT_TRUE(submit(small_case(20.0), &job).ok());
  wait_for(job.id(), [](const v1::Job& j) { return j.progress().load_samples() > 5; });
  v1::CancelJobRequest req;
  req.set_id(job.id());
  v1::Job resp;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(stub_->CancelJob(ctx().get(), req, &resp).ok());
  const v1::Job done = wait_for(job.id(), final, 10);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(done.state(), v1::CANCELLED);
  std::printf("cancelled within %.3f s of the request (sample interval 0.002 s simulated)\n", took);
  EXPECT_LT(took, 5.0);
}

TEST_F(Service, FullQueueIsResourceExhausted) {
  server_.reset();
  start({"--workers", "1", "--max-queue", "2"});
  v1::Job running, q1, q2, extra;
  ASSERT_TRUE(submit(small_case(30.0), &running).ok());
  wait_for(running.id(), [](const v1::Job& j) { return j.state() == v1::RUNNING; });
  ASSERT_TRUE(submit(small_case(30.0), &q1).ok());
  ASSERT_TRUE(submit(small_case(30.0), &q2).ok());
  const grpc::Status st = submit(small_case(30.0), &extra);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
  for (const v1::Job* j : {&q1, &q2, &running}) {
    v1::CancelJobRequest req;
    req.set_id(j->id());
    v1::Job r;
    EXPECT_TRUE(stub_->CancelJob(ctx().get(), req, &r).ok());
  }
  // a cancelled queued job ends at once
  EXPECT_EQ(get(q1.id()).state(), v1::CANCELLED);
}

struct BadCase {
  const char* what;
  std::string json;
  const char* field;
};

std::vector<BadCase> bad_cases() {
  const std::string dam = R"("dam": {"upstream_face_x_m": 1.0},)";
  return {
      {"malformed JSON", R"({"name": "x", "flume": {)", "case_json"},
      {"not JSON at all", "garbage <<< ### >>> no case here", "case_json"},
      {"empty case", "", "case_json"},
      {"unknown field", R"({"flume": {"lenght_m": 4}})", "flume.lenght_m"},
      {"duplicate key", R"({"flume": {"length_m": 4, "length_m": 5}})", "flume.length_m"},
      {"wrong type", R"({"boulders": {"count": "many"}})", "case_json"},
      {"negative diameter", R"({"boulders": {"diameter_min_m": -0.03}})",
       "boulders.diameter_min_m"},
      {"zero flume width", R"({"flume": {"width_m": 0}})", "flume.width_m"},
      {"negative flume length", R"({"flume": {"length_m": -4.35}})", "flume.length_m"},
      {"NaN depth", R"({"flow": {"depth_m": "NaN"}})", "flow.depth_m"},
      {"infinite velocity", R"({"flow": {"mean_velocity_mps": "Infinity"}})",
       "flow.mean_velocity_mps"},
      {"dam wider than the flume", R"({"dam": {"width_m": 0.4}})", "dam.width_m"},
      {"dam taller than the walls", R"({"flume": {"wall_height_m": 0.2}, "dam": {}})",
       "dam.height_m"},
      {"dam outside the flume", R"({"dam": {"upstream_face_x_m": 4.3}})", "dam.upstream_face_x_m"},
      {"columns overlap", R"({"dam": {"columns_per_face": 30}})", "dam.columns_per_face"},
      {"pipe wall too thick", R"({"dam": {"wall_thickness_m": 0.01}})", "dam.wall_thickness_m"},
      {"beam levels out of order", R"({"dam": {"beam_levels": [0.7, 0.3, 1.0]}})",
       "dam.beam_levels"},
      {"time step above the stability limit", R"({"dam": {}, "numerics": {"time_step_s": 0.001}})",
       "numerics.time_step_s"},
      {"particle count above the limit", R"({"boulders": {"count": 5000000}})", "boulders.count"},
      {"boulders larger than the flume", R"({"boulders": {"diameter_max_m": 0.6}})",
       "boulders.diameter_max_m"},
      {"diameters inverted", R"({"boulders": {"diameter_min_m": 0.05, "diameter_max_m": 0.04}})",
       "boulders.diameter_max_m"},
      {"negative count", R"({"boulders": {"count": -5}})", "boulders.count"},
      {"slope too steep", R"({"flume": {"slope_deg": 75}})", "flume.slope_deg"},
      {"release point outside the flume", R"({"dam": {}, "boulders": {"release_distance_m": 9}})",
       "boulders.release_distance_m"},
      {"negative friction", R"({"contact": {"all": {"friction": -0.1}}})", "contact.all.friction"},
      {"zero normal stiffness", R"({"contact": {"boulder_wall": {"normal_stiffness_n_per_m": 0}}})",
       "contact.boulder_wall.normal_stiffness_n_per_m"},
      {"negative end time", R"({"output": {"end_time_s": -1}})", "output.end_time_s"},
      {"zero sample interval", R"({"output": {"sample_interval_s": 0}})",
       "output.sample_interval_s"},
      {"ensemble too large", R"({"ensemble": {"members": 1000}})", "ensemble.members"},
      {"trapping domain longer than the flume", R"({"dam": {}, "flow": {"trapping_length_m": 10}})",
       "flow.trapping_length_m"},
      {"wall friction above internal friction", R"({"design": {"wall_friction_deg": 50}})",
       "design.wall_friction_deg"},
  };
}

TEST_F(Service, BadCasesGetInvalidArgumentWithTheFieldPathAndTheServerKeepsServing) {
  server_.reset();
  start({"--max-elements", "100000"});
  const auto cases = bad_cases();
  ASSERT_GE(cases.size(), 20u);
  for (const BadCase& bc : cases) {
    v1::Job job;
    const grpc::Status st = submit(bc.json, &job);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << bc.what << ": " << st.error_message();
    EXPECT_NE(st.error_message().find(bc.field), std::string::npos)
        << bc.what << ": '" << st.error_message() << "' does not name " << bc.field;
    // the dry run reports the same problem as a violation with the field path
    v1::ValidateCaseRequest vr;
    vr.mutable_spec()->set_case_json(bc.json);
    v1::ValidateCaseResponse resp;
    ASSERT_TRUE(stub_->ValidateCase(ctx().get(), vr, &resp).ok()) << bc.what;
    EXPECT_FALSE(resp.valid()) << bc.what;
    bool named = false;
    for (const auto& v : resp.violations()) named |= v.field() == bc.field;
    EXPECT_TRUE(named) << bc.what << ": no violation names " << bc.field;
  }
  // a garbage byte stream on the wire: not a protobuf message at all
  grpc::GenericStub generic(channel_);
  grpc::ClientContext gc;
  gc.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  const std::string junk = "\xff\xff\xff\xff\x0f garbage that is no SubmitCaseRequest";
  grpc::Slice slice(junk);
  grpc::ByteBuffer request(&slice, 1), response;
  grpc::CompletionQueue cq;
  auto call = generic.PrepareUnaryCall(&gc, "/sabodem.v1.Simulation/SubmitCase", request, &cq);
  call->StartCall();
  grpc::Status gst;
  call->Finish(&response, &gst, reinterpret_cast<void*>(1));
  void* tag;
  bool ok;
  ASSERT_TRUE(cq.Next(&tag, &ok));
  EXPECT_FALSE(gst.ok()) << "garbage was accepted";
  std::printf("garbage on the wire: %d %s\n", static_cast<int>(gst.error_code()),
              gst.error_message().c_str());
  // ... and the server still serves a good case
  v1::Job good;
  ASSERT_TRUE(submit(small_case(0.1), &good).ok());
  EXPECT_EQ(wait_for(good.id(), final).state(), v1::SUCCEEDED);
  v1::ListJobsRequest lr;
  v1::ListJobsResponse list;
  ASSERT_TRUE(stub_->ListJobs(ctx().get(), lr, &list).ok());
  EXPECT_EQ(list.jobs_size(), 1);  // no bad case became a job
}

TEST_F(Service, KillNineKeepsFinishedResultsAndResumesTheRunningJob) {
  v1::Job done, running;
  ASSERT_TRUE(submit(small_case(0.2), &done).ok());
  ASSERT_EQ(wait_for(done.id(), final).state(), v1::SUCCEEDED);
  const auto before = download(done.id());
  ASSERT_TRUE(submit(small_case(30.0), &running).ok());
  wait_for(running.id(), [](const v1::Job& j) { return j.progress().load_samples() > 30; });
  const auto before_kill = stream(running.id(), 0, 30);
  server_->kill(SIGKILL);
  ASSERT_TRUE(server_->start());
  connect();
  v1::ListJobsRequest lr;
  v1::ListJobsResponse list;
  const grpc::Status ls = stub_->ListJobs(ctx().get(), lr, &list);
  ASSERT_TRUE(ls.ok()) << ls.error_message() << " (see " << dir_ << "/server.log)";
  ASSERT_EQ(list.jobs_size(), 2);
  EXPECT_EQ(list.jobs(0).id(), done.id());
  EXPECT_EQ(list.jobs(0).state(), v1::SUCCEEDED);
  EXPECT_EQ(list.jobs(1).id(), running.id());
  // taken up again by itself (from its start: 30 s of simulated time, no checkpoint yet)
  EXPECT_TRUE(list.jobs(1).state() == v1::QUEUED || list.jobs(1).state() == v1::RUNNING)
      << v1::JobState_Name(list.jobs(1).state());
  EXPECT_EQ(list.jobs(1).resumes(), 1);
  EXPECT_EQ(list.jobs(1).crashes(), 1);
  // finished results: byte-identical
  EXPECT_EQ(download(done.id()), before);
  // what the killed job stored is still there, in order, and the same
  const auto samples = stream(running.id(), 0, 60);
  ASSERT_GE(samples.size(), 60u);
  for (std::size_t i = 0; i < samples.size(); ++i)
    ASSERT_EQ(samples[i].seq(), static_cast<std::int64_t>(i));
  for (std::size_t i = 0; i < before_kill.size(); ++i)
    ASSERT_EQ(samples[i].SerializeAsString(), before_kill[i].SerializeAsString()) << i;
  v1::CancelJobRequest cr;
  cr.set_id(running.id());
  v1::Job cj;
  EXPECT_TRUE(stub_->CancelJob(ctx().get(), cr, &cj).ok());
}

TEST_F(Service, TwentyClientsOneStalledNeitherSlowsTheEngineNorTheOthers) {
  // One engine thread: with two it would take both cores and the test would measure how 20
  // reader threads share the CPU with it, not whether a stalled reader blocks it.
  const std::string one_thread = R"(, "numerics": {"threads": 1})";
  // baseline: the engine's speed with nobody watching
  v1::Job alone;
  ASSERT_TRUE(submit(small_case(1.0, 30, one_thread), &alone).ok());
  const v1::Job a = wait_for(alone.id(), final, 300);
  ASSERT_EQ(a.state(), v1::SUCCEEDED);
  const double base = a.summary().steps() / a.summary().wall_s();

  v1::Job job;
  ASSERT_TRUE(submit(small_case(1.0, 30, one_thread), &job).ok());
  // one client opens a stream and reads nothing (its flow-control window fills up)
  grpc::ClientContext stalled_ctx;
  v1::StreamLoadsRequest sr;
  sr.set_id(job.id());
  sr.set_with_members(true);
  auto stalled = stub_->StreamLoads(&stalled_ctx, sr);
  std::vector<std::thread> readers;
  std::vector<std::size_t> got(19, 0);
  std::vector<std::string> ended(19);  // how each reader's stream ended
  std::atomic<int> gaps{0};
  for (int k = 0; k < 19; ++k)
    readers.emplace_back([&, k] {
      auto stub = Simulation::NewStub(fresh_channel(server_->address()));
      grpc::ClientContext c;
      // 20 channels connect at once beside a busy engine (minutes under the sanitizers): a
      // reader waits for its connection instead of failing the call at the first try
      c.set_wait_for_ready(true);
      // but not forever: a server that died (a sanitizer report aborts it) fails the reader
      c.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(600));
      authorize(c);
      v1::StreamLoadsRequest req;
      req.set_id(job.id());
      req.set_with_members(true);
      auto r = stub->StreamLoads(&c, req);
      v1::LoadBatch b;
      std::int64_t next = 0;
      bool at_end = false;
      while (r->Read(&b)) {
        for (const auto& s : b.samples()) {
          if (s.seq() != next) ++gaps;
          next = s.seq() + 1;
        }
        got[k] = static_cast<std::size_t>(next);
        if (b.end_of_stream()) {
          at_end = true;
          break;
        }
      }
      const grpc::Status st = r->Finish();
      ended[k] = at_end ? "end_of_stream"
                        : "no end_of_stream, status " + std::to_string(st.error_code()) + ": " +
                              st.error_message();
    });
  // the job finishes while the stalled stream is still open and unread: it did not wait for it
  const v1::Job j = wait_for(job.id(), final, 300);
  for (auto& t : readers) t.join();
  ASSERT_EQ(j.state(), v1::SUCCEEDED);
  // the stalled client now reads: the server kept its place (samples come from the store as the
  // reader takes them), so it too gets every sample, in order, and the end of the stream
  std::int64_t stalled_next = 0;
  bool stalled_end = false;
  {
    v1::LoadBatch b;
    while (!stalled_end && stalled->Read(&b)) {
      for (const auto& s : b.samples()) {
        if (s.seq() != stalled_next) ++gaps;
        stalled_next = s.seq() + 1;
      }
      stalled_end = b.end_of_stream();
    }
  }
  stalled_ctx.TryCancel();
  stalled->Finish();
  EXPECT_TRUE(stalled_end);
  EXPECT_EQ(stalled_next, j.progress().load_samples());
  const double with = j.summary().steps() / j.summary().wall_s();
  std::printf(
      "engine: %.0f steps/s alone, %.0f steps/s with 19 readers and 1 stalled client "
      "(%.0f %%)\n",
      base, with, 100.0 * with / base);
  EXPECT_EQ(gaps.load(), 0);
  for (std::size_t k = 0; k < got.size(); ++k)
    EXPECT_EQ(static_cast<std::int64_t>(got[k]), j.progress().load_samples())
        << "reader " << k << ": " << ended[k] << " (see " << dir_ << "/server.log)";
  // A stalled reader must not hold the engine back: checked above without a clock (the job
  // finished while the stalled stream was open and unread; every reader got every sample). The
  // speed ratio is printed for the record, not asserted: it measures how 20 reader threads share
  // 2 cores with the engine, and a loaded machine failed a 40 % floor (39 %) with nothing wrong.
}

TEST_F(Service, HealthCheckAnswersServing) {
  // grpc.health.v1.Health/Check with an empty request; the reply SERVING is the bytes 08 01
  grpc::GenericStub generic(channel_);
  grpc::ClientContext gc;
  gc.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::ByteBuffer request, response;
  grpc::Slice empty("");
  request = grpc::ByteBuffer(&empty, 1);
  grpc::CompletionQueue cq;
  auto call = generic.PrepareUnaryCall(&gc, "/grpc.health.v1.Health/Check", request, &cq);
  call->StartCall();
  grpc::Status st;
  call->Finish(&response, &st, reinterpret_cast<void*>(1));
  void* tag;
  bool ok;
  ASSERT_TRUE(cq.Next(&tag, &ok));
  ASSERT_TRUE(st.ok()) << st.error_message();
  std::vector<grpc::Slice> slices;
  ASSERT_TRUE(response.Dump(&slices).ok());
  std::string bytes;
  for (auto& s : slices) bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  EXPECT_EQ(bytes, std::string("\x08\x01", 2));
}

}  // namespace
}  // namespace sabodem::testing
