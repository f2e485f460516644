// The Slurm executor on a real Slurm (ctest label "slurm"): munged, slurmctld and slurmd on this
// machine (tests/slurm/slurm_cluster.sh), a sabodem-server with --executor slurm. Every member
// runs as a task of its job's array and streams while it runs; the results equal the same sweep
// run by the local executor byte for byte; a cancelled sweep leaves no task; a task killed by
// scancel fails its member with Slurm's word and the others finish; a server killed while the
// tasks run follows them again when it starts, without submitting them twice.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <set>

#include "support/service_fixture.h"

namespace sabodem::testing {
namespace {

std::string g_cluster;   // the cluster's directory ("" : none)
std::string g_skip_why;  // why there is none

std::string run_output(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[512];
  while (std::fgets(buf, sizeof(buf), p) != nullptr) out += buf;
  ::pclose(p);
  return out;
}

// Slurm's state of each task of an array, as squeue writes them: "7_0" -> "RUNNING"
std::map<std::string, std::string> squeue(const std::string& batch) {
  std::map<std::string, std::string> out;
  std::istringstream in(
      run_output("squeue -h -r --states=all -j " + batch + " -o '%i|%T' 2>/dev/null"));
  std::string line;
  while (std::getline(in, line)) {
    const auto bar = line.find('|');
    if (bar != std::string::npos) out[line.substr(0, bar)] = line.substr(bar + 1);
  }
  return out;
}

// The first line where two texts differ, both versions ("" when they are the same).
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb;
  for (int n = 1;; ++n) {
    const bool ga = static_cast<bool>(std::getline(ia, la));
    const bool gb = static_cast<bool>(std::getline(ib, lb));
    if (!ga && !gb) return "";
    if (!ga || !gb || la != lb)
      return "line " + std::to_string(n) + ": slurm '" + la + "', local '" + lb + "'";
  }
}

class Slurm : public Service {
 public:
  static void SetUpTestSuite() {
    g_cluster = temp_dir("slurm-cluster");
    const int rc =
        std::system((std::string(SABODEM_SOURCE_DIR) + "/tests/slurm/slurm_cluster.sh start " +
                     g_cluster + " > " + g_cluster + "/start.log 2>&1")
                        .c_str());
    if (!WIFEXITED(rc) || WEXITSTATUS(rc) != 0) {
      g_skip_why = "no Slurm here (slurm_cluster.sh exit " +
                   std::to_string(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1) + ", see " + g_cluster +
                   "/start.log)";
      g_cluster.clear();
      return;
    }
    ::setenv("SLURM_CONF", (g_cluster + "/slurm.conf").c_str(), 1);
  }
  static void TearDownTestSuite() {
    if (g_cluster.empty()) return;
    (void)std::system(
        (std::string(SABODEM_SOURCE_DIR) + "/tests/slurm/slurm_cluster.sh stop " + g_cluster)
            .c_str());
  }

 protected:
  void SetUp() override {
    if (g_cluster.empty()) {
      // CI has Slurm (.ci/run sets SABODEM_REQUIRE_SLURM): there a cluster that does not start
      // is a failure, elsewhere (not root, no slurm-wlm) the tests say why they skip
      if (std::getenv("SABODEM_REQUIRE_SLURM") != nullptr) FAIL() << g_skip_why;
      GTEST_SKIP() << g_skip_why;
    }
    start(slurm_flags());
  }
  static std::vector<std::string> slurm_flags() {
    return {"--executor",     "slurm", "--slurm-cpus-per-task", "1",
            "--slurm-poll-s", "0.2",   "--slurm-time",          "10"};
  }
  // A sweep of the small case over the gap, each point an ensemble of `members`.
  static v1::SubmitSweepRequest gap_sweep(double end_time_s, int members,
                                          const std::vector<std::string>& gaps) {
    v1::SubmitSweepRequest req;
    req.mutable_sweep()->set_name("slurm sweep");
    req.mutable_sweep()->mutable_base()->set_case_json(small_case(
        end_time_s, 30, R"(, "ensemble": {"members": )" + std::to_string(members) + "}"));
    v1::Variation* v = req.mutable_sweep()->add_vary();
    v->set_field("dam.clear_gap_m");
    for (const std::string& g : gaps) v->add_values(g);
    return req;
  }
  v1::Sweep wait_sweep(const std::string& id, double timeout_s = 300) {
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
    v1::Sweep s;
    while (std::chrono::steady_clock::now() < end) {
      s = get_sweep(id);
      v1::Job j;
      j.set_state(s.state());
      if (final(j)) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ADD_FAILURE() << "sweep " << id << " did not end";
    return s;
  }
};

TEST_F(Slurm, EveryMemberIsAnArrayTaskStreamsLiveAndTheResultsAreTheLocalOnesBitForBit) {
  const auto req = gap_sweep(0.6, 2, {"0.04", "0.05", "0.06"});
  v1::Sweep s;
  ASSERT_TRUE(stub_->SubmitSweep(ctx().get(), req, &s).ok());
  ASSERT_EQ(s.points_size(), 3);

  // every point's loads while its tasks run: samples that arrive while the job is RUNNING
  grpc::ClientContext c;
  authorize(c);
  v1::WatchSweepRequest wreq;
  wreq.set_id(s.id());
  wreq.set_with_loads(true);
  auto reader = stub_->WatchSweep(&c, wreq);
  v1::SweepEvent ev;
  std::map<int, int> samples, live;
  std::map<int, std::string> state_of;
  while (reader->Read(&ev)) {
    if (ev.has_sweep())
      for (const v1::SweepPoint& p : ev.sweep().points())
        state_of[p.index()] = v1::JobState_Name(p.state());
    for (const v1::PointLoads& pl : ev.loads()) {
      samples[pl.point()] += pl.samples_size();
      if (state_of[pl.point()] == "RUNNING") live[pl.point()] += pl.samples_size();
    }
  }
  ASSERT_TRUE(reader->Finish().ok());
  s = wait_sweep(s.id());
  ASSERT_EQ(s.state(), v1::SUCCEEDED);
  int live_points = 0;
  std::set<std::string> batches;
  for (const v1::SweepPoint& p : s.points()) {
    const v1::Job j = get(p.job_id());
    ASSERT_EQ(j.state(), v1::SUCCEEDED) << j.error();
    EXPECT_EQ(j.executor().name(), "slurm");
    ASSERT_FALSE(j.executor().batch_job_id().empty());
    batches.insert(j.executor().batch_job_id());
    // Slurm ran each member as a task of the job's array, and says so
    const auto tasks = squeue(j.executor().batch_job_id());
    ASSERT_EQ(j.executor().tasks_size(), 2);
    for (const v1::ExecutorTask& t : j.executor().tasks()) {
      EXPECT_EQ(tasks.count(t.task_id()), 1u) << t.task_id();
      EXPECT_EQ(tasks.count(t.task_id()) ? tasks.at(t.task_id()) : "", "COMPLETED");
      EXPECT_TRUE(t.finished());
    }
    // both members' samples, streamed in full
    EXPECT_EQ(samples[p.index()], j.progress().load_samples());
    EXPECT_GT(j.progress().load_samples(), 2 * 250);
    if (live[p.index()] > 0) ++live_points;
  }
  EXPECT_EQ(batches.size(), 3u);  // an array per point
  EXPECT_GE(live_points, 1) << "no point streamed loads while its tasks ran";

  // the same sweep on the local executor: the same files, byte for byte
  ServerProcess local(server_binary(), temp_dir("slurm-local"));
  ASSERT_TRUE(local.start());
  auto stub = Simulation::NewStub(fresh_channel(local.address()));
  v1::Sweep ls;
  ASSERT_TRUE(stub->SubmitSweep(ctx().get(), req, &ls).ok());
  // wait_sweep's 300 s: a deadline for a hang, not a speed check (60 s ran out on a loaded
  // machine, 2026-12-24)
  for (int k = 0; k < 3000; ++k) {
    v1::GetSweepRequest g;
    g.set_id(ls.id());
    ASSERT_TRUE(stub->GetSweep(ctx().get(), g, &ls).ok());
    if (ls.state() == v1::SUCCEEDED || ls.state() == v1::FAILED) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(ls.state(), v1::SUCCEEDED);
  for (int k = 0; k < 3; ++k) {
    const auto a = download(s.points(k).job_id());
    std::swap(stub_, stub);
    const auto b = download(ls.points(k).job_id());
    std::swap(stub_, stub);
    for (const char* f : {"summary.json", "loads.csv", "ensemble.csv"}) {
      ASSERT_TRUE(a.count(f) && b.count(f)) << f;
      EXPECT_EQ(first_difference(a.at(f), b.at(f)), "") << "point " << k << ": " << f;
    }
  }
}

TEST_F(Slurm, ACancelledSweepLeavesNoTaskRunning) {
  v1::Sweep s;
  ASSERT_TRUE(
      stub_->SubmitSweep(ctx().get(), gap_sweep(30.0, 2, {"0.04", "0.05", "0.06"}), &s).ok());
  // until a task runs
  std::string batch;
  for (int k = 0; k < 300 && batch.empty(); ++k) {
    s = get_sweep(s.id());
    for (const v1::SweepPoint& p : s.points())
      if (!p.job_id().empty()) {
        const v1::Job j = get(p.job_id());
        for (const v1::ExecutorTask& t : j.executor().tasks())
          if (t.state() == "RUNNING") batch = j.executor().batch_job_id();
      }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(batch.empty()) << "no task ran";
  v1::CancelSweepRequest creq;
  creq.set_id(s.id());
  v1::Sweep out;
  ASSERT_TRUE(stub_->CancelSweep(ctx().get(), creq, &out).ok());
  s = wait_sweep(s.id());
  EXPECT_EQ(s.state(), v1::CANCELLED);
  // no task of any of its points pending or running, a moment after
  for (int k = 0; k < 100; ++k) {
    bool live = false;
    for (const v1::SweepPoint& p : s.points()) {
      if (p.job_id().empty()) continue;
      const v1::Job j = get(p.job_id());
      if (j.executor().batch_job_id().empty()) continue;
      for (const auto& [task, state] : squeue(j.executor().batch_job_id()))
        live = live || state == "PENDING" || state == "RUNNING" || state == "COMPLETING";
    }
    if (!live) break;
    ASSERT_LT(k, 99) << "tasks still run after the sweep was cancelled";
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

TEST_F(Slurm, AScancelledTaskFailsItsMemberWithSlurmsWordAndTheOthersFinish) {
  // member 0 short enough to finish, member 1 is killed: two members of one job
  v1::Job job;
  ASSERT_TRUE(submit(small_case(4.0, 30, R"(, "ensemble": {"members": 2})"), &job).ok());
  std::string task1;
  for (int k = 0; k < 300 && task1.empty(); ++k) {
    const v1::Job j = get(job.id());
    for (const v1::ExecutorTask& t : j.executor().tasks())
      if (t.member() == 1 && t.state() == "RUNNING") task1 = t.task_id();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(task1.empty()) << "member 1 never ran";
  ASSERT_EQ(std::system(("scancel " + task1).c_str()), 0);
  const v1::Job j = wait_for(job.id(), final, 300);
  EXPECT_EQ(j.state(), v1::FAILED);
  EXPECT_NE(j.error().find("member 1"), std::string::npos) << j.error();
  EXPECT_NE(j.error().find("CANCELLED"), std::string::npos) << j.error();
  EXPECT_EQ(j.error().find("member 0"), std::string::npos) << j.error();
  ASSERT_EQ(j.executor().tasks_size(), 2);
  EXPECT_TRUE(j.executor().tasks(0).finished());
  EXPECT_EQ(j.executor().tasks(0).state(), "COMPLETED");
  EXPECT_FALSE(j.executor().tasks(1).finished());
}

TEST_F(Slurm, AServerKilledWhileTasksRunFollowsThemAgainWithoutSubmittingTwice) {
  v1::Job job;
  ASSERT_TRUE(submit(small_case(3.0, 30), &job).ok());
  std::string batch;
  for (int k = 0; k < 300; ++k) {
    const v1::Job j = get(job.id());
    if (j.executor().tasks_size() > 0 && j.executor().tasks(0).state() == "RUNNING" &&
        j.progress().load_samples() > 0) {
      batch = j.executor().batch_job_id();
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(batch.empty());
  server_->kill(SIGKILL);
  // the task runs on without the server
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(squeue(batch)[batch + "_0"], "RUNNING");
  ASSERT_TRUE(server_->start());
  connect();
  const v1::Job j = wait_for(job.id(), final, 300);
  ASSERT_EQ(j.state(), v1::SUCCEEDED) << j.error();
  EXPECT_EQ(j.executor().batch_job_id(), batch);  // followed, not submitted again
  EXPECT_EQ(j.crashes(), 0);
  // every sample once, in order
  const auto all = stream(job.id(), 0);
  ASSERT_EQ(static_cast<std::int64_t>(all.size()), j.progress().load_samples());
  for (std::size_t k = 0; k < all.size(); ++k) ASSERT_EQ(all[k].seq(), static_cast<int>(k));
  EXPECT_NEAR(all.back().t_s(), 3.0, 0.01);
}

}  // namespace
}  // namespace sabodem::testing
