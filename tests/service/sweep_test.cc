// Sweeps through a real sabodem-server: every point runs as a job and streams its loads under
// its variation's labels; the point's results are those of the same case submitted alone; a
// bad value is refused naming the point and the field, with nothing stored; a cancelled sweep
// leaves nothing running, and stays cancelled through a kill -9 (its remaining points are not
// fed, a job submitted just before the crash and never recorded is found and cancelled); a sweep
// takes only half the queue; a kill -9 loses no point.
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <iterator>
#include <set>

#include "support/service_fixture.h"

namespace sabodem::testing {
namespace {

class Sweeps : public Service {
 protected:
  // A base case and one variation per (field, values).
  v1::SubmitSweepRequest sweep_of(
      const std::string& base, std::vector<std::pair<std::string, std::vector<std::string>>> vary,
      const std::string& rid = "") {
    v1::SubmitSweepRequest req;
    req.set_request_id(rid);
    req.mutable_sweep()->set_name("test sweep");
    req.mutable_sweep()->mutable_base()->set_case_json(base);
    for (const auto& [field, values] : vary) {
      v1::Variation* v = req.mutable_sweep()->add_vary();
      v->set_field(field);
      for (const std::string& x : values) v->add_values(x);
    }
    return req;
  }
  grpc::Status submit_sweep(const v1::SubmitSweepRequest& req, v1::Sweep* out) {
    return stub_->SubmitSweep(ctx().get(), req, out);
  }
  v1::Sweep wait_sweep(const std::string& id, std::function<bool(const v1::Sweep&)> done,
                       double timeout_s = 120) {
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
    v1::Sweep s;
    while (std::chrono::steady_clock::now() < end) {
      s = get_sweep(id);
      if (done(s)) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << "timed out waiting on " << id << " (" << v1::JobState_Name(s.state()) << ")";
    return s;
  }
  // WatchSweep with loads to its end: every event to on_event; the stream's status.
  grpc::Status watch_sweep(const std::string& id,
                           const std::function<void(const v1::SweepEvent&)>& on_event) {
    grpc::ClientContext c;
    authorize(c);
    v1::WatchSweepRequest req;
    req.set_id(id);
    req.set_with_loads(true);
    auto reader = stub_->WatchSweep(&c, req);
    v1::SweepEvent ev;
    while (reader->Read(&ev)) on_event(ev);
    return reader->Finish();
  }
  static bool sweep_final(const v1::Sweep& s) {
    v1::Job j;
    j.set_state(s.state());
    return final(j);
  }
};

TEST_F(Sweeps, EveryPointRunsAndStreamsItsLoadsUnderItsLabels) {
  v1::Sweep s;
  ASSERT_TRUE(
      submit_sweep(
          sweep_of(small_case(0.25), {{"dam.clear_gap_m", {"0.04", "0.06"}}, {"seed", {"2"}}}), &s)
          .ok());
  ASSERT_EQ(s.points_size(), 2);
  EXPECT_EQ(s.points(1).labels(0).value(), "0.06");
  EXPECT_EQ(s.points(1).labels(1).value(), "2");

  std::map<int, std::int64_t> samples;  // by point
  std::map<int, std::int64_t> next_seq;
  std::set<int> seen_running;
  v1::Sweep last;
  const grpc::Status watched = watch_sweep(s.id(), [&](const v1::SweepEvent& ev) {
    if (ev.has_sweep()) {
      last = ev.sweep();
      for (const v1::SweepPoint& p : last.points())
        if (p.state() == v1::RUNNING) seen_running.insert(p.index());
    }
    for (const v1::PointLoads& pl : ev.loads()) {
      ASSERT_EQ(pl.labels_size(), 2);
      EXPECT_EQ(pl.labels(0).field(), "dam.clear_gap_m");
      for (const v1::LoadSample& x : pl.samples()) {
        EXPECT_EQ(x.seq(), next_seq[pl.point()]) << "point " << pl.point();  // none lost
        next_seq[pl.point()] = x.seq() + 1;
      }
      samples[pl.point()] += pl.samples_size();
    }
  });
  ASSERT_TRUE(watched.ok());
  EXPECT_EQ(last.state(), v1::SUCCEEDED);
  EXPECT_FALSE(seen_running.empty());  // streamed while the points ran, not only at the end
  for (const v1::SweepPoint& p : last.points()) {
    EXPECT_EQ(p.state(), v1::SUCCEEDED);
    const v1::Job j = get(p.job_id());
    EXPECT_EQ(samples[p.index()], j.progress().load_samples()) << "point " << p.index();
    EXPECT_NE(j.name().find("dam.clear_gap_m=" + p.labels(0).value()), std::string::npos);
    bool absent_said = false;  // a figure is there, or absent with its reason
    for (const v1::AbsentFigure& a : p.summary().absent())
      absent_said |= a.figure() == "trapped_fraction" && !a.reason().empty();
    EXPECT_TRUE(p.summary().has_trapped_fraction() || absent_said);
  }

  // a point is the case it stands for: submitted alone, the same files byte for byte
  v1::Job alone;
  std::string same = small_case(0.25);
  auto put = [&](const std::string& from, const std::string& to) {
    const std::size_t at = same.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    same.replace(at, from.size(), to);
  };
  put(R"("seed": 3)", R"("seed": 2)");
  put(R"("beam_elements": 1})", R"("beam_elements": 1, "clear_gap_m": 0.06})");
  ASSERT_TRUE(submit(same, &alone).ok());
  wait_for(alone.id(), final);
  const auto want = download(last.points(1).job_id());
  const auto got = download(alone.id());
  for (const char* f : {"summary.json", "loads.csv", "ensemble.csv"}) {
    ASSERT_TRUE(want.count(f) && got.count(f)) << f;
    EXPECT_EQ(want.at(f), got.at(f)) << f;
  }
}

// Points so short that each runs and ends between two of the stream's looks: a point's log
// first opened while its job was queued must still give every sample.
TEST_F(Sweeps, PointsThatRunBetweenTwoLooksStreamEverySample) {
  v1::Sweep s;
  ASSERT_TRUE(
      submit_sweep(sweep_of(small_case(0.04, 10), {{"seed", {"1", "2", "3", "4"}}}), &s).ok());
  std::map<int, std::int64_t> samples;
  ASSERT_TRUE(watch_sweep(s.id(), [&](const v1::SweepEvent& ev) {
                if (ev.has_sweep()) s = ev.sweep();
                for (const v1::PointLoads& pl : ev.loads())
                  samples[pl.point()] += pl.samples_size();
              }).ok());
  ASSERT_EQ(s.state(), v1::SUCCEEDED);
  for (const v1::SweepPoint& p : s.points())
    EXPECT_EQ(samples[p.index()], get(p.job_id()).progress().load_samples()) << p.index();
}

TEST_F(Sweeps, ABadValueIsRefusedNamingThePointAndFieldAndNothingIsStored) {
  v1::Sweep s;
  grpc::Status st =
      submit_sweep(sweep_of(small_case(0.2), {{"dam.clear_gap_m", {"0.05", "-0.01"}}}), &s);
  ASSERT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  const auto v = field_violations(st);
  bool named = false;
  for (const auto& [field, why] : v)
    named |= field.rfind("points[1] (dam.clear_gap_m=-0.01): dam.clear_gap_m", 0) == 0;
  EXPECT_TRUE(named) << st.error_message();
  st = submit_sweep(sweep_of(small_case(0.2), {{"dam.gap", {"0.05"}}}), &s);
  ASSERT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(field_violations(st).count("vary[0].field")) << st.error_message();
  st = submit_sweep(sweep_of(R"({"name": )", {{"seed", {"1"}}}), &s);
  ASSERT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  v1::SubmitSweepRequest dry = sweep_of(small_case(0.2), {{"seed", {"1", "2", "3"}}});
  dry.set_validate_only(true);
  ASSERT_TRUE(submit_sweep(dry, &s).ok());
  EXPECT_EQ(s.points_size(), 3);
  EXPECT_GT(s.points(0).estimate().steps(), 0);
  EXPECT_TRUE(s.id().empty());

  v1::ListSweepsResponse sweeps;
  ASSERT_TRUE(stub_->ListSweeps(ctx().get(), v1::ListSweepsRequest(), &sweeps).ok());
  EXPECT_EQ(sweeps.sweeps_size(), 0);
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub_->ListJobs(ctx().get(), v1::ListJobsRequest(), &jobs).ok());
  EXPECT_EQ(jobs.jobs_size(), 0);
}

TEST_F(Sweeps, TheSameRequestIdIsTheSameSweep) {
  v1::Sweep a, b, c;
  const auto req = sweep_of(small_case(0.1), {{"seed", {"1", "2"}}}, "rid-1");
  ASSERT_TRUE(submit_sweep(req, &a).ok());
  ASSERT_TRUE(submit_sweep(req, &b).ok());
  EXPECT_EQ(a.id(), b.id());
  const grpc::Status st = submit_sweep(sweep_of(small_case(0.1), {{"seed", {"3"}}}, "rid-1"), &c);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::ALREADY_EXISTS);
  wait_sweep(a.id(), sweep_final);
}

TEST_F(Sweeps, ACancelledSweepLeavesNothingRunning) {
  v1::Sweep s;
  ASSERT_TRUE(
      submit_sweep(sweep_of(small_case(5.0, 60), {{"seed", {"1", "2", "3", "4"}}}), &s).ok());
  wait_sweep(s.id(), [](const v1::Sweep& x) { return x.state() == v1::RUNNING; });
  v1::CancelSweepRequest req;
  req.set_id(s.id());
  ASSERT_TRUE(stub_->CancelSweep(ctx().get(), req, &s).ok());
  s = wait_sweep(s.id(), sweep_final, 60);
  EXPECT_EQ(s.state(), v1::CANCELLED);
  for (const v1::SweepPoint& p : s.points()) EXPECT_EQ(p.state(), v1::CANCELLED) << p.index();
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub_->ListJobs(ctx().get(), v1::ListJobsRequest(), &jobs).ok());
  for (const v1::Job& j : jobs.jobs()) EXPECT_TRUE(final(j)) << j.id();
}

class SweepsInASmallQueue : public Sweeps {
 protected:
  void SetUp() override { start({"--max-queue", "2"}); }
};

TEST_F(SweepsInASmallQueue, PointsWaitForRoomAndLeaveHalfTheQueueToOthers) {
  v1::Sweep s;
  ASSERT_TRUE(submit_sweep(sweep_of(small_case(0.6), {{"seed", {"1", "2", "3"}}}), &s).ok());
  // each point runs for a second or more: while the first runs and the second waits in the
  // queue, the third has no room
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  s = get_sweep(s.id());
  int waiting = 0;
  for (const v1::SweepPoint& p : s.points()) waiting += p.job_id().empty() ? 1 : 0;
  EXPECT_GE(waiting, 1);  // one running, one queued at most: the rest wait in the sweep
  v1::Job single;
  EXPECT_TRUE(submit(small_case(0.1), &single).ok());  // room beside the sweep
  // one point after the other: 3.5 s here natively, 160-220 s under the sanitizers
  s = wait_sweep(s.id(), sweep_final, 600);
  EXPECT_EQ(s.state(), v1::SUCCEEDED);
  EXPECT_EQ(wait_for(single.id(), final).state(), v1::SUCCEEDED);
}

// One job at a time and one point in the queue at a time: what runs and what waits is known.
class SweepsOnOneWorker : public Sweeps {
 protected:
  const std::vector<std::string> flags_{"--max-queue", "2", "--workers", "1"};
  void SetUp() override { start(flags_); }
};

TEST_F(SweepsOnOneWorker, ACancelOutlivesAKilledServer) {
  // one point in the queue at a time (half of 2): point 0 starts, point 1 waits in the queue,
  // points 2 and 3 wait in the sweep when the cancel comes, and the server is killed at once
  v1::Sweep s;
  ASSERT_TRUE(
      submit_sweep(sweep_of(small_case(5.0, 60), {{"seed", {"1", "2", "3", "4"}}}), &s).ok());
  wait_sweep(s.id(), [](const v1::Sweep& x) {
    return x.points_size() == 4 && x.points(0).state() == v1::RUNNING;
  });
  v1::CancelSweepRequest req;
  req.set_id(s.id());
  ASSERT_TRUE(stub_->CancelSweep(ctx().get(), req, &s).ok());
  EXPECT_TRUE(s.cancel_requested());
  server_->kill(SIGKILL);
  server_ = std::make_unique<ServerProcess>(server_binary(), dir_, flags_);
  ASSERT_TRUE(server_->start());
  connect();
  s = wait_sweep(s.id(), sweep_final, 120);
  EXPECT_EQ(s.state(), v1::CANCELLED);
  EXPECT_TRUE(s.cancel_requested());
  for (const v1::SweepPoint& p : s.points()) {
    EXPECT_EQ(p.state(), v1::CANCELLED) << p.index();
    // the restarted server fed nothing more (a forgotten cancel would have run points 2 and 3)
    if (p.index() >= 2) {
      EXPECT_TRUE(p.job_id().empty()) << p.index() << ": " << p.job_id();
    }
  }
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub_->ListJobs(ctx().get(), v1::ListJobsRequest(), &jobs).ok());
  for (const v1::Job& j : jobs.jobs()) EXPECT_TRUE(final(j)) << j.id();
}

TEST_F(SweepsOnOneWorker, AJobTheCrashLeftUnrecordedIsCancelledWithItsSweep) {
  // a single job takes the worker, so the sweep's point 0 waits in the queue (and, the queue's
  // half being full, the restarted feeder will not submit it again before the cancel comes)
  v1::Job single;
  ASSERT_TRUE(submit(small_case(30.0, 30), &single).ok());
  wait_for(single.id(), [](const v1::Job& j) { return j.state() == v1::RUNNING; });
  v1::Sweep s;
  ASSERT_TRUE(submit_sweep(sweep_of(small_case(0.5), {{"seed", {"1", "2"}}}), &s).ok());
  s = wait_sweep(s.id(), [](const v1::Sweep& x) {
    return x.points_size() == 2 && !x.points(0).job_id().empty();
  });
  const std::string point_job = s.points(0).job_id();
  server_->kill(SIGKILL);
  // the crash came after the job manager stored point 0's job and before sweep.pb recorded it
  const std::string record = dir_ + "/sweeps/" + s.id() + "/sweep.pb";
  v1::Sweep stored;
  {
    std::ifstream in(record, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_TRUE(stored.ParseFromString(bytes)) << record;
  }
  ASSERT_EQ(stored.points(0).job_id(), point_job);
  stored.mutable_points(0)->clear_job_id();
  {
    std::ofstream out(record, std::ios::binary | std::ios::trunc);
    out << stored.SerializeAsString();
  }
  server_ = std::make_unique<ServerProcess>(server_binary(), dir_, flags_);
  ASSERT_TRUE(server_->start());
  connect();
  v1::CancelSweepRequest req;
  req.set_id(s.id());
  ASSERT_TRUE(stub_->CancelSweep(ctx().get(), req, &s).ok());
  s = wait_sweep(s.id(), sweep_final, 120);
  EXPECT_EQ(s.state(), v1::CANCELLED);
  EXPECT_EQ(s.points(0).job_id(), point_job);  // found by its request id, recorded again
  EXPECT_EQ(wait_for(point_job, final).state(), v1::CANCELLED);
  v1::CancelJobRequest cj;
  cj.set_id(single.id());
  v1::Job ignored;
  EXPECT_TRUE(stub_->CancelJob(ctx().get(), cj, &ignored).ok());
  EXPECT_TRUE(final(wait_for(single.id(), final)));
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(stub_->ListJobs(ctx().get(), v1::ListJobsRequest(), &jobs).ok());
  EXPECT_EQ(jobs.jobs_size(), 2);  // the single job and point 0's: nothing submitted twice
  for (const v1::Job& j : jobs.jobs()) EXPECT_TRUE(final(j)) << j.id();
}

TEST_F(Sweeps, AKilledServerGoesOnWithTheSweep) {
  v1::Sweep s;
  ASSERT_TRUE(submit_sweep(sweep_of(small_case(0.4), {{"seed", {"1", "2"}}}), &s).ok());
  wait_sweep(s.id(), [](const v1::Sweep& x) {
    return x.points_size() > 0 && x.points(0).state() == v1::RUNNING;
  });
  server_->kill(SIGKILL);
  server_ = std::make_unique<ServerProcess>(server_binary(), dir_);
  ASSERT_TRUE(server_->start());
  connect();
  s = wait_sweep(s.id(), sweep_final, 180);
  EXPECT_EQ(s.state(), v1::SUCCEEDED);
  std::set<std::string> jobs;
  for (const v1::SweepPoint& p : s.points()) {
    EXPECT_EQ(p.state(), v1::SUCCEEDED);
    jobs.insert(p.job_id());
  }
  EXPECT_EQ(jobs.size(), 2u);  // one job per point: none submitted twice
}

}  // namespace
}  // namespace sabodem::testing
