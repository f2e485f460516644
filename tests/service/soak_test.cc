// Soak: kill -9 the server at 50 random moments while clients submit, jobs run and readers
// stream, restarting it each time on the same data directory. After every restart: every
// acknowledged job is listed, every sample a reader was sent is still stored and identical, and
// every finished job's results are byte-identical to their first download. Jobs the kills
// interrupt resume from their checkpoints (one every 0.05 s of simulated time); at the end every
// job has succeeded and its results are byte-identical to those of its case run once more
// without a kill.
#include <gtest/gtest.h>

#include <random>

#include "support/service_fixture.h"

namespace sabodem::testing {
namespace {

class Soak : public Service {
 protected:
  // A job may be running at many of the kills: none of them is the job's fault here.
  void SetUp() override { start({"--max-crashes", "1000"}); }
};

double soak_end_time(int k) {
  return 0.1 + 0.1 * k;
}

TEST_F(Soak, FiftyKillsLoseNothingAcknowledged) {
  std::mt19937 rng(20261218);
  std::map<std::string, std::vector<std::string>> acknowledged;  // job -> samples sent, as bytes
  std::map<std::string, std::map<std::string, std::string>> results;  // first download
  std::set<std::string> jobs;
  std::map<std::string, int> case_of;  // job -> which of the six cases
  int submitted = 0, streamed = 0, checked_samples = 0;
  for (int round = 0; round < 50; ++round) {
    // some work: a submission or two, and a reader on a random job
    const int action = static_cast<int>(rng() % 3);
    if (action != 2 || jobs.empty()) {
      v1::Job job;
      const int k = static_cast<int>(rng() % 6);
      if (submit(small_case(soak_end_time(k), 30, "", 0.05), &job, "soak-" + std::to_string(round))
              .ok()) {
        jobs.insert(job.id());
        case_of[job.id()] = k;
        ++submitted;
      }
    }
    if (!jobs.empty()) {
      auto it = jobs.begin();
      std::advance(it, static_cast<long>(rng() % jobs.size()));
      auto got = stream(*it, 0, 1 + static_cast<int>(rng() % 200));
      auto& ack = acknowledged[*it];
      for (std::size_t i = ack.size(); i < got.size(); ++i)
        ack.push_back(got[i].SerializeAsString());
      ++streamed;
    }
    for (const std::string& id : jobs) {
      if (results.count(id)) continue;
      if (get(id).state() == v1::SUCCEEDED) results[id] = download(id);
    }
    // every fifth round lets the newest job finish first, so that finished results exist to
    // compare (a job shorter than the kill interval would otherwise never end)
    if (round % 5 == 4 && !jobs.empty()) {
      const std::string newest = *jobs.rbegin();
      wait_for(newest, final, 120);
      for (const std::string& id : jobs)
        if (!results.count(id) && get(id).state() == v1::SUCCEEDED) results[id] = download(id);
    }
    // the kill, at a random moment of whatever is going on
    std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 700));
    server_->kill(SIGKILL);
    ASSERT_TRUE(server_->start()) << "round " << round << ": see " << dir_ << "/server.log";
    connect();

    v1::ListJobsRequest lr;
    lr.set_page_size(500);
    v1::ListJobsResponse list;
    ASSERT_TRUE(stub_->ListJobs(ctx().get(), lr, &list).ok());
    std::set<std::string> listed;
    for (const auto& j : list.jobs()) listed.insert(j.id());
    for (const std::string& id : jobs) ASSERT_EQ(listed.count(id), 1u) << "lost job " << id;
    for (const auto& [id, ack] : acknowledged) {
      const auto now = stream(id, 0);
      ASSERT_GE(now.size(), ack.size()) << "round " << round << ": samples of " << id << " lost";
      for (std::size_t i = 0; i < ack.size(); ++i)
        ASSERT_EQ(now[i].SerializeAsString(), ack[i]) << id << " sample " << i << " changed";
      checked_samples += static_cast<int>(ack.size());
    }
    for (const auto& [id, files] : results)
      ASSERT_EQ(download(id), files) << "round " << round << ": results of " << id << " changed";
  }
  // every job ends, and as its case ends when nothing interrupts it
  std::map<int, std::map<std::string, std::string>> uninterrupted;
  int resumed = 0, crashes = 0;
  for (const std::string& id : jobs) {
    const v1::Job j = wait_for(id, final, 300);
    ASSERT_EQ(j.state(), v1::SUCCEEDED) << id << ": " << j.error();
    resumed += j.resumes() > 0;
    crashes += j.crashes();
    const int k = case_of.count(id) ? case_of[id] : -1;
    if (k < 0) continue;  // acknowledged, but the client never heard which job it was
    if (!uninterrupted.count(k)) {
      v1::Job ref;
      ASSERT_TRUE(submit(small_case(soak_end_time(k), 30, "", 0.05), &ref).ok());
      ASSERT_EQ(wait_for(ref.id(), final).state(), v1::SUCCEEDED);
      uninterrupted[k] = download(ref.id());
    }
    ASSERT_TRUE(download(id) == uninterrupted[k])
        << id << " (resumed " << j.resumes() << " times) differs from its case run uninterrupted";
  }
  std::printf(
      "50 kills: %d jobs submitted, %zu finished and re-downloaded after each, %d streams, "
      "%d acknowledged samples re-checked; %d jobs resumed after %d crashes in all, each "
      "byte-identical to its case run uninterrupted\n",
      submitted, results.size(), streamed, checked_samples, resumed, crashes);
  EXPECT_GT(results.size(), 5u);
  EXPECT_GT(resumed, 5);
}

}  // namespace
}  // namespace sabodem::testing
