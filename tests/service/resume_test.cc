// Checkpoint and resume against a real sabodem-server: a job the server loses (kill -9, a stop)
// goes on from its last checkpoint and its results - every file of the results folder: loads.csv,
// members.csv, loads_band.csv, summary.json, case.json, the VTK series - are byte-identical to
// those of the same case run without interruption. A damaged checkpoint or log is set aside and
// the job runs from its start, with the same result; a job the server keeps dying under stops
// being resumed by itself.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "sabodem/server/store/record_log.h"
#include "support/service_fixture.h"

namespace sabodem::testing {
namespace {

namespace fs = std::filesystem;

// Two ensemble members with water (turbulence and damming draw random numbers), a checkpoint
// every 0.05 s of simulated time.
std::string resumable_case() {
  std::string c = small_case(0.3, 30, R"(, "ensemble": {"members": 2})", 0.05);
  const std::string dry = R"("flow": {"enabled": false})";
  return c.replace(c.find(dry), dry.size(),
                   R"("flow": {"enabled": true, "advancing_front": false})");
}

class Resume : public Service {
 protected:
  // The same case run from start to end without interruption: what every resumed run must give.
  std::map<std::string, std::string> reference() {
    v1::Job ref;
    EXPECT_TRUE(submit(resumable_case(), &ref).ok());
    EXPECT_EQ(wait_for(ref.id(), final).state(), v1::SUCCEEDED);
    return download(ref.id());
  }
  v1::Job submit_and_wait_for_checkpoint(int member, double after_s) {
    v1::Job job;
    EXPECT_TRUE(submit(resumable_case(), &job).ok());
    return wait_for(job.id(), [&](const v1::Job& j) {
      return final(j) ||
             (j.checkpoint().ensemble_member() == member && j.checkpoint().sim_time_s() > after_s);
    });
  }
  void restart(std::vector<std::string> extra = {}) {
    server_ = std::make_unique<ServerProcess>(server_binary(), dir_, std::move(extra));
    ASSERT_TRUE(server_->start()) << "see " << dir_ << "/server.log";
    connect();
  }
  std::string server_log() const {
    std::ifstream in(dir_ + "/server.log");
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  static void expect_same(const std::map<std::string, std::string>& got,
                          const std::map<std::string, std::string>& want) {
    ASSERT_EQ(got.size(), want.size());
    for (const auto& [name, bytes] : want) {
      ASSERT_TRUE(got.count(name)) << name;
      EXPECT_TRUE(got.at(name) == bytes) << name << " differs from the uninterrupted run's";
    }
  }
  grpc::Status resume(const std::string& id, v1::Job* out) {
    v1::ResumeJobRequest req;
    req.set_id(id);
    return stub_->ResumeJob(ctx().get(), req, out);
  }
};

TEST_F(Resume, KillNineInTheSecondMemberResumesFromTheCheckpointBitwise) {
  const auto want = reference();
  ASSERT_TRUE(want.count("loads_band.csv")) << "an ensemble";
  const v1::Job before = submit_and_wait_for_checkpoint(1, 0.1);
  ASSERT_FALSE(final(before)) << "the job ended before a checkpoint in its second member";
  const auto seen = stream(before.id(), 0, 200);  // samples a client saw before the crash
  server_->kill(SIGKILL);
  restart();
  const v1::Job j = wait_for(before.id(), final);
  ASSERT_EQ(j.state(), v1::SUCCEEDED) << j.error();
  EXPECT_EQ(j.resumes(), 1);
  EXPECT_EQ(j.crashes(), 1);
  expect_same(download(j.id()), want);
  const auto now = stream(j.id(), 0);
  for (std::size_t i = 0; i < seen.size(); ++i)
    ASSERT_EQ(now[i].SerializeAsString(), seen[i].SerializeAsString()) << "sample " << i;
  EXPECT_NE(server_log().find("resumes from its checkpoint at member 1"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ + "/jobs/" + j.id() + "/checkpoint.bin"))
      << "a finished job keeps no checkpoint";
}

TEST_F(Resume, AStopCheckpointsTheJobAndTheNextStartGoesOnFromIt) {
  const auto want = reference();
  const v1::Job before = submit_and_wait_for_checkpoint(0, 0.1);
  ASSERT_FALSE(final(before));
  server_->kill(SIGTERM);  // a clean stop: the job is checkpointed at the step it stopped on
  restart();
  const v1::Job j = wait_for(before.id(), final);
  ASSERT_EQ(j.state(), v1::SUCCEEDED) << j.error();
  EXPECT_EQ(j.resumes(), 1);
  EXPECT_EQ(j.crashes(), 0) << "a stop is not a crash";
  expect_same(download(j.id()), want);
}

TEST_F(Resume, WithNoResumeTheJobWaitsForResumeJob) {
  const auto want = reference();
  const v1::Job before = submit_and_wait_for_checkpoint(0, 0.2);
  ASSERT_FALSE(final(before));
  server_->kill(SIGKILL);
  restart({"--no-resume"});
  v1::Job j = get(before.id());
  EXPECT_EQ(j.state(), v1::INTERRUPTED);
  EXPECT_NE(j.error().find("ResumeJob"), std::string::npos) << j.error();
  v1::Job r;
  const grpc::Status st = resume(j.id(), &r);
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(r.state(), v1::QUEUED);
  j = wait_for(j.id(), final);
  ASSERT_EQ(j.state(), v1::SUCCEEDED) << j.error();
  expect_same(download(j.id()), want);
  // only an INTERRUPTED job resumes
  EXPECT_EQ(resume(j.id(), &r).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(resume("j-does-not-exist", &r).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(Resume, ADamagedCheckpointOrLogIsSetAsideAndTheJobRunsFromItsStart) {
  const auto want = reference();
  const v1::Job before = submit_and_wait_for_checkpoint(0, 0.2);
  ASSERT_FALSE(final(before));
  server_->kill(SIGKILL);
  const std::string jd = dir_ + "/jobs/" + before.id();
  auto flip = [](const std::string& path, double where) {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(0, std::ios::end);
    const auto at = static_cast<std::streamoff>(static_cast<double>(f.tellg()) * where);
    f.seekg(at);
    char c = 0;
    f.get(c);
    f.seekp(at);
    f.put(static_cast<char>(c ^ 0x5a));
  };
  flip(jd + "/checkpoint.bin", 0.5);
  flip(jd + "/loads.log", 0.3);
  restart();
  const v1::Job j = wait_for(before.id(), final);
  ASSERT_EQ(j.state(), v1::SUCCEEDED) << j.error();
  expect_same(download(j.id()), want);
  EXPECT_EQ(j.data_loss_size(), 0) << "the damaged record was written anew";
  const std::string log = server_log();
  EXPECT_NE(log.find("checkpoint not used (checkpoint: checksum mismatch"), std::string::npos);
  EXPECT_NE(log.find("its logs hold damage; it runs again from its start"), std::string::npos);
}

// After an upgrade the stored records may differ in their last bits from what this build
// computes: a checkpoint of another build is refused and the job's records are replaced, never
// compared (which would fail the job) and never mixed.
TEST_F(Resume, ACheckpointOfAnotherBuildReplacesTheRecordsItCounted) {
  const auto want = reference();
  const v1::Job before = submit_and_wait_for_checkpoint(0, 0.2);
  ASSERT_FALSE(final(before));
  server_->kill(SIGKILL);
  const std::string path = dir_ + "/jobs/" + before.id() + "/checkpoint.bin";
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  const auto at = bytes.find("sabodem 0.");
  ASSERT_NE(at, std::string::npos);
  bytes[at + 8] = '9';  // "sabodem 9.x": another version, with a valid checksum
  const std::uint32_t crc = server::crc32(bytes.data(), bytes.size() - 4);
  std::memcpy(&bytes[bytes.size() - 4], &crc, 4);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  restart();
  const v1::Job j = wait_for(before.id(), final);
  ASSERT_EQ(j.state(), v1::SUCCEEDED) << j.error();
  expect_same(download(j.id()), want);
  EXPECT_NE(server_log().find("written by another build; it runs again from its start"),
            std::string::npos);
}

TEST_F(Resume, AJobTheServerKeepsDyingUnderIsNotResumedForever) {
  restart({"--max-crashes", "1"});
  v1::Job job;
  ASSERT_TRUE(submit(small_case(30.0), &job).ok());
  for (int crash = 1; crash <= 2; ++crash) {
    wait_for(job.id(), [](const v1::Job& j) {
      return j.state() == v1::RUNNING && j.progress().load_samples() > 20;
    });
    server_->kill(SIGKILL);
    restart({"--max-crashes", "1"});
  }
  const v1::Job j = get(job.id());
  EXPECT_EQ(j.state(), v1::INTERRUPTED);
  EXPECT_EQ(j.crashes(), 2);
  EXPECT_EQ(j.resumes(), 1);
  EXPECT_NE(j.error().find("2 times"), std::string::npos) << j.error();
}

}  // namespace
}  // namespace sabodem::testing
