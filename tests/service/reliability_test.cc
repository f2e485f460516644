// Reliability against a real sabodem-server: each numbered failure of issue 12 as it was
// reproduced (nonsense accepted, output explosion, exhaustion, silent loss after faults,
// idempotency, protocol edges, auth), now refused or survived.
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "support/service_fixture.h"

namespace sabodem::testing {
namespace {

namespace fs = std::filesystem;

// The shipped small case with one field replaced (a JSON fragment merged at the top level).
std::string with(const std::string& section, const std::string& body) {
  std::string c = small_case(0.2);
  const std::string key = "\"" + section + "\": {";
  const auto at = c.find(key);
  if (at == std::string::npos) return c.substr(0, c.size() - 1) + ", " + key + body + "}}";
  return c.insert(at + key.size(), body + ", ");
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

class Reliability : public Service {};

TEST_F(Reliability, NonsenseIsRefusedAtTheFieldItselfWithBadRequestDetails) {
  struct Bad {
    std::string json, field;
  };
  const std::vector<Bad> bad = {
      {with("dam", R"("material": {"youngs_modulus_pa": 1e300})"),
       "dam.material.youngs_modulus_pa"},
      {small_case(0.2, 30, R"(, "contact": {"boulder_dam": {"normal_stiffness_n_per_m": 1e300}})"),
       "contact.boulder_dam.normal_stiffness_n_per_m"},
      {with("dam", R"("wall_thickness_m": "NaN")"), "dam.wall_thickness_m"},
      {with("dam", R"("clear_gap_m": "NaN")"), "dam.clear_gap_m"},
      {with("dam", R"("base_clearance_m": "NaN")"), "dam.base_clearance_m"},
      {with("dam", R"("material": {"yield_stress_pa": -1})"), "dam.material.yield_stress_pa"},
      {replaced(small_case(0.2), R"("wall_height_m": 0.4)", R"("wall_height_m": 1e300)"),
       "flume.wall_height_m"},
      {with("dam", R"("rigid": "yes")"), "dam.rigid"},
      {with("dam", R"("beam_levels": [0.5, "Infinity"])"), "dam.beam_levels[1]"},
  };
  for (const Bad& b : bad) {
    v1::Job job;
    const grpc::Status st = submit(b.json, &job);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << b.field << ": " << st.error_message();
    const auto fv = field_violations(st);
    EXPECT_EQ(fv.count(b.field), 1u) << b.field << ": " << st.error_message();
    // the dry run says the same, and its estimate is never nonsense
    v1::ValidateCaseRequest vr;
    vr.mutable_spec()->set_case_json(b.json);
    v1::ValidateCaseResponse resp;
    ASSERT_TRUE(stub_->ValidateCase(ctx().get(), vr, &resp).ok());
    EXPECT_FALSE(resp.valid()) << b.field;
    ASSERT_GE(resp.violations_size(), 1) << b.field;
    EXPECT_EQ(resp.violations(0).field(), b.field);
    EXPECT_GE(resp.estimate().steps(), 0);
  }
}

TEST_F(Reliability, OutputIsBoundedAndTheEstimateMatchesWhatIsStored) {
  v1::Job job;
  // 5 s at a snapshot every step: ~10^5 snapshots, over the 10^4 a job may store
  const grpc::Status st = submit(replaced(small_case(5.0), R"("snapshot_interval_s": 0.05)",
                                          R"("snapshot_interval_s": 1e-12)"),
                                 &job);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
  EXPECT_NE(st.error_message().find("snapshots"), std::string::npos) << st.error_message();
  // a checkpoint every step is refused the same way, naming the field
  const grpc::Status ck = submit(small_case(5.0, 30, "", 1e-9), &job);
  EXPECT_EQ(ck.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << ck.error_message();
  EXPECT_NE(ck.error_message().find("output.checkpoint_interval_s"), std::string::npos)
      << ck.error_message();
  // an accepted case: stored bytes within a factor 1.5 of the estimate
  ASSERT_TRUE(submit(small_case(0.4), &job).ok());
  const v1::Job done = wait_for(job.id(), final);
  ASSERT_EQ(done.state(), v1::SUCCEEDED) << done.error();
  const std::string d = dir_ + "/jobs/" + job.id();
  const double stored =
      static_cast<double>(fs::file_size(d + "/loads.log") + fs::file_size(d + "/snapshots.log"));
  const double est = static_cast<double>(done.estimate().stored_bytes());
  std::printf("stored %.0f bytes, estimated %.0f\n", stored, est);
  EXPECT_GT(est, stored / 1.5);
  EXPECT_LT(est, stored * 1.5);
}

TEST_F(Reliability, IdleStreamsHitABudgetAndUnaryCallsAreStillServed) {
  server_.reset();
  start({"--max-streams", "40", "--max-streams-per-client", "20"});
  v1::Job job;
  ASSERT_TRUE(submit(small_case(20.0), &job).ok());
  std::vector<std::unique_ptr<grpc::ClientContext>> ctxs;
  std::vector<std::unique_ptr<grpc::ClientReader<v1::LoadBatch>>> idle;
  for (int i = 0; i < 20; ++i) {  // from far ahead: they wait, holding a slot each
    ctxs.push_back(std::make_unique<grpc::ClientContext>());
    v1::StreamLoadsRequest r;
    r.set_id(job.id());
    r.set_from_seq(1000000000);
    idle.push_back(stub_->StreamLoads(ctxs.back().get(), r));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  {
    grpc::ClientContext c;
    v1::StreamLoadsRequest r;
    r.set_id(job.id());
    auto extra = stub_->StreamLoads(&c, r);
    v1::LoadBatch b;
    EXPECT_FALSE(extra->Read(&b));
    const grpc::Status st = extra->Finish();
    EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
  }
  // unary calls: served
  v1::ListJobsRequest lr;
  v1::ListJobsResponse list;
  EXPECT_TRUE(stub_->ListJobs(ctx(10).get(), lr, &list).ok());
  EXPECT_EQ(get(job.id()).id(), job.id());
  v1::ValidateCaseRequest vr;
  vr.mutable_spec()->set_case_json(small_case(0.1));
  v1::ValidateCaseResponse vresp;
  EXPECT_TRUE(stub_->ValidateCase(ctx(10).get(), vr, &vresp).ok());
  for (auto& c : ctxs) c->TryCancel();
  for (auto& r : idle) r->Finish();
  v1::CancelJobRequest cr;
  cr.set_id(job.id());
  v1::Job cj;
  EXPECT_TRUE(stub_->CancelJob(ctx().get(), cr, &cj).ok());
}

TEST_F(Reliability, LongStringsAreRefusedFinishedJobsHoldNoFdsAndJobsCanBeDeleted) {
  v1::Job job;
  grpc::Status st = submit(R"({"name": ")" + std::string(300, 'x') + R"("})", &job);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(field_violations(st).count("name"), 1u) << st.error_message();
  st = submit(R"({"name": ")" + std::string(5 << 20, 'x') + R"("})", &job);
  EXPECT_NE(st.error_code(), grpc::StatusCode::OK);

  auto fds = [&] {
    std::size_t n = 0;
    for (auto it = fs::directory_iterator("/proc/" + std::to_string(server_->pid()) + "/fd");
         it != fs::directory_iterator(); ++it)
      ++n;
    return n;
  };
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(submit(small_case(0.05), &job).ok());
    ids.push_back(job.id());
    ASSERT_EQ(wait_for(job.id(), final).state(), v1::SUCCEEDED);
  }
  const std::size_t before = fds();
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(submit(small_case(0.05), &job).ok());
    ids.push_back(job.id());
    ASSERT_EQ(wait_for(job.id(), final).state(), v1::SUCCEEDED);
    (void)stream(job.id(), 0);  // a reader opens its own view and closes it
  }
  EXPECT_LE(fds(), before + 1) << "finished jobs keep file descriptors open";

  // delete: a finished job goes, with its files; a running one is refused
  v1::DeleteJobRequest dr;
  dr.set_id(ids[0]);
  v1::DeleteJobResponse dresp;
  ASSERT_TRUE(stub_->DeleteJob(ctx().get(), dr, &dresp).ok());
  EXPECT_GT(dresp.freed_bytes(), 0);
  EXPECT_FALSE(fs::exists(dir_ + "/jobs/" + ids[0]));
  v1::GetJobRequest gr;
  gr.set_id(ids[0]);
  v1::Job gone;
  EXPECT_EQ(stub_->GetJob(ctx().get(), gr, &gone).error_code(), grpc::StatusCode::NOT_FOUND);
  ASSERT_TRUE(submit(small_case(30.0), &job).ok());
  wait_for(job.id(), [](const v1::Job& j) { return j.state() == v1::RUNNING; });
  dr.set_id(job.id());
  EXPECT_EQ(stub_->DeleteJob(ctx().get(), dr, &dresp).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  v1::CancelJobRequest cr;
  cr.set_id(job.id());
  v1::Job cj;
  ASSERT_TRUE(stub_->CancelJob(ctx().get(), cr, &cj).ok());
  wait_for(job.id(), final);
  EXPECT_TRUE(stub_->DeleteJob(ctx().get(), dr, &dresp).ok());
}

TEST_F(Reliability, RetentionKeepsTheNewestFinishedJobs) {
  server_.reset();
  start({"--keep-jobs", "2"});
  std::vector<std::string> ids;
  for (int i = 0; i < 4; ++i) {
    v1::Job job;
    ASSERT_TRUE(submit(small_case(0.05), &job).ok());
    ids.push_back(job.id());
    ASSERT_EQ(wait_for(job.id(), final).state(), v1::SUCCEEDED);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  v1::ListJobsRequest lr;
  v1::ListJobsResponse list;
  ASSERT_TRUE(stub_->ListJobs(ctx().get(), lr, &list).ok());
  ASSERT_EQ(list.jobs_size(), 2);
  EXPECT_EQ(list.jobs(0).id(), ids[2]);
  EXPECT_EQ(list.jobs(1).id(), ids[3]);
  EXPECT_FALSE(fs::exists(dir_ + "/jobs/" + ids[0]));
}

TEST_F(Reliability, DamageIsReportedNeverTruncatedAndOneBadJobStopsNothing) {
  v1::Job a, b, c;
  ASSERT_TRUE(submit(small_case(0.3), &a).ok());
  ASSERT_EQ(wait_for(a.id(), final).state(), v1::SUCCEEDED);
  ASSERT_TRUE(submit(small_case(0.1), &b).ok());
  ASSERT_EQ(wait_for(b.id(), final).state(), v1::SUCCEEDED);
  ASSERT_TRUE(submit(small_case(0.1), &c).ok());
  ASSERT_EQ(wait_for(c.id(), final).state(), v1::SUCCEEDED);
  const auto samples = stream(a.id(), 0);
  ASSERT_GT(samples.size(), 100u);
  server_->kill(SIGTERM);
  // a: one byte flipped in the middle of loads.log; b: job.pb garbage; c: snapshots.log a dir
  const std::string la = dir_ + "/jobs/" + a.id() + "/loads.log";
  const auto size_a = fs::file_size(la);
  {
    std::fstream f(la, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size_a / 2));
    const char x = static_cast<char>(f.peek());
    f.put(static_cast<char>(x ^ 0x5A));
  }
  std::ofstream(dir_ + "/jobs/" + b.id() + "/job.pb", std::ios::trunc) << "garbage, not a job";
  const std::string sc = dir_ + "/jobs/" + c.id() + "/snapshots.log";
  fs::remove(sc);
  fs::create_directory(sc);
  ASSERT_TRUE(server_->start()) << "one bad job stopped the server; see " << dir_ << "/server.log";
  connect();
  const v1::Job ra = get(a.id());
  EXPECT_EQ(ra.state(), v1::SUCCEEDED);
  ASSERT_EQ(ra.data_loss_size(), 1);
  EXPECT_EQ(ra.data_loss(0).file(), "loads.log");
  EXPECT_EQ(fs::file_size(la), size_a);  // never truncated
  const auto after = stream(a.id(), 0);
  EXPECT_EQ(after.size(), samples.size() - 1);  // the damaged record only
  EXPECT_EQ(get(b.id()).state(), v1::DAMAGED);
  const v1::Job rc = get(c.id());
  EXPECT_EQ(rc.state(), v1::DAMAGED);
  EXPECT_NE(rc.error().find("snapshots.log"), std::string::npos) << rc.error();
  std::ifstream log(dir_ + "/server.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("loads.log damaged at byte"), std::string::npos);
  // and the server still takes work
  v1::Job d;
  ASSERT_TRUE(submit(small_case(0.05), &d).ok());
  EXPECT_EQ(wait_for(d.id(), final).state(), v1::SUCCEEDED);
}

TEST_F(Reliability, StateThatCannotBeWrittenIsRetriedAndAnInterruptedJobCountsFromItsLogs) {
  v1::Job job;
  ASSERT_TRUE(submit(small_case(30.0), &job).ok());
  wait_for(job.id(), [](const v1::Job& j) { return j.progress().load_samples() > 20; });
  // job.pb cannot be replaced while its temporary is a directory (as on a full disk)
  const std::string tmp = dir_ + "/jobs/" + job.id() + "/job.pb.tmp";
  fs::create_directory(tmp);
  v1::CancelJobRequest cr;
  cr.set_id(job.id());
  v1::Job cj;
  ASSERT_TRUE(stub_->CancelJob(ctx().get(), cr, &cj).ok());
  EXPECT_EQ(wait_for(job.id(), final).state(), v1::CANCELLED);
  fs::remove(tmp);
  std::this_thread::sleep_for(std::chrono::seconds(6));  // the retry runs every 5 s
  server_->kill(SIGKILL);
  ASSERT_TRUE(server_->start());
  connect();
  EXPECT_EQ(get(job.id()).state(), v1::CANCELLED) << "the retried state did not land";

  // killed mid-run, and not resumed (--no-resume): the counts come from what the logs hold
  ASSERT_TRUE(submit(small_case(30.0), &job).ok());
  wait_for(job.id(), [](const v1::Job& j) { return j.progress().load_samples() > 40; });
  server_->kill(SIGKILL);
  server_ = std::make_unique<ServerProcess>(server_binary(), dir_,
                                            std::vector<std::string>{"--no-resume"});
  ASSERT_TRUE(server_->start());
  connect();
  const v1::Job j = get(job.id());
  EXPECT_EQ(j.state(), v1::INTERRUPTED);
  const auto samples = stream(job.id(), 0);
  EXPECT_EQ(j.progress().load_samples(), static_cast<std::int64_t>(samples.size()));
  EXPECT_GT(j.progress().fraction(), 0.0);
}

TEST_F(Reliability, TheSameRequestIdWithADifferentCaseIsAlreadyExists) {
  v1::Job first, again;
  ASSERT_TRUE(submit(small_case(0.1), &first, "design-7").ok());
  ASSERT_TRUE(submit(small_case(0.1), &again, "design-7").ok());
  EXPECT_EQ(again.id(), first.id());
  const grpc::Status st = submit(small_case(0.2), &again, "design-7");
  EXPECT_EQ(st.error_code(), grpc::StatusCode::ALREADY_EXISTS) << st.error_message();
  EXPECT_NE(st.error_message().find(first.id()), std::string::npos);
  google::rpc::Status rich;
  ASSERT_TRUE(rich.ParseFromString(st.error_details()));
  google::rpc::ResourceInfo info;
  ASSERT_EQ(rich.details_size(), 1);
  ASSERT_TRUE(rich.details(0).UnpackTo(&info));
  EXPECT_EQ(info.resource_name(), first.id());
}

TEST_F(Reliability, ProtocolEdgesAreInvalidArgumentWithTheReason) {
  v1::Job job;
  grpc::Status st = submit("{\"name\": \"\xff\xfe\"}", &job);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("case_json: not UTF-8"), std::string::npos)
      << st.error_message();
  // a binary Case with a field this server does not know
  v1::Case c;
  c.set_name("unknown field");
  c.mutable_output()->set_end_time_s(0.1);
  std::string bytes = c.SerializeAsString();
  bytes += std::string("\xa0\x06\x01", 3);  // field 100, varint 1
  v1::SubmitCaseRequest req;
  ASSERT_TRUE(req.mutable_spec()->mutable_case_()->ParseFromString(bytes));
  st = stub_->SubmitCase(ctx().get(), req, &job);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("unknown field number 100"), std::string::npos)
      << st.error_message();
}

TEST_F(Reliability, WithATokenReflectionIsClosedHealthOpenAndTheDataDirPrivate) {
  const std::string token = dir_ + "-token";
  std::ofstream(token) << "s3cret\n";
  fs::permissions(token, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
  server_.reset();
  start({"--token-file", token});
  grpc::GenericStub generic(channel_);
  auto call = [&](const std::string& method, const std::string& payload) {
    grpc::ClientContext gc;
    gc.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    grpc::ByteBuffer out;
    grpc::Slice slice(payload);
    grpc::ByteBuffer in(&slice, 1);
    grpc::Status result;
    std::mutex mu;
    std::condition_variable cv;
    bool done = false;
    generic.UnaryCall(&gc, method, grpc::StubOptions(), &in, &out, [&](grpc::Status s) {
      std::lock_guard<std::mutex> lock(mu);
      result = s;
      done = true;
      cv.notify_one();
    });
    std::unique_lock<std::mutex> lock(mu);
    cv.wait(lock, [&] { return done; });
    return result;
  };
  EXPECT_TRUE(call("/grpc.health.v1.Health/Check", "").ok());
  EXPECT_EQ(call("/sabodem.v1.Simulation/ListJobs", "").error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  // not served at all (it would answer without a token): an unknown method
  EXPECT_EQ(call("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", "").error_code(),
            grpc::StatusCode::UNIMPLEMENTED);
  struct stat st {};
  ASSERT_EQ(::stat((dir_ + "/jobs").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0077, 0u) << "jobs/ readable by others";
}

}  // namespace
}  // namespace sabodem::testing
