// The executors' parts that need no cluster: sbatch argument files, Slurm's state words, a
// member's result file, and running a command.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "sabodem/server/executors/local_executor.h"
#include "sabodem/server/executors/slurm_executor.h"
#include "sabodem/server/executors/subprocess.h"
#include "sabodem/server/store/job_checkpoint.h"

namespace sabodem::server {
namespace {

std::string temp_file(const std::string& name, const std::string& text) {
  // the process id: two build trees' tests may run on one machine at once
  const auto p = std::filesystem::temp_directory_path() /
                 ("sabodem-unit-" + std::to_string(::getpid()) + "-" + name);
  std::ofstream(p) << text;
  return p.string();
}

TEST(SbatchArgs, OneALineWithCommentsAndBlanksSkipped) {
  const auto path = temp_file("sbatch-ok", "# site settings\n--qos=normal\n\n  --mem=4G  \n");
  auto args = read_sbatch_args(path);
  ASSERT_TRUE(args) << args.error().to_string();
  EXPECT_EQ(*args, (std::vector<std::string>{"--qos=normal", "--mem=4G"}));
}

TEST(SbatchArgs, WhatTheExecutorSetsItselfIsRefusedNamingTheLine) {
  for (const char* own : {"--array=0-3", "--output=x", "-o x", "--job-name=y", "--parsable"}) {
    const auto path = temp_file("sbatch-bad", std::string("--qos=normal\n") + own + "\n");
    auto args = read_sbatch_args(path);
    ASSERT_FALSE(args) << own;
    EXPECT_EQ(args.error().field, "slurm-sbatch-args");
    EXPECT_NE(args.error().message.find("line 2"), std::string::npos) << args.error().message;
  }
  EXPECT_FALSE(read_sbatch_args("/nonexistent/sbatch-args"));
}

TEST(SlurmStates, EndedAndStillToEnd) {
  for (const char* s : {"COMPLETED", "FAILED", "CANCELLED", "CANCELLED by 0", "TIMEOUT",
                        "NODE_FAIL", "PREEMPTED", "OUT_OF_MEMORY", "BOOT_FAIL", "DEADLINE"})
    EXPECT_TRUE(slurm_state_final(s)) << s;
  for (const char* s : {"PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED", "REQUEUED",
                        "RESIZING", "SOMETHING_NEW"})
    EXPECT_FALSE(slurm_state_final(s)) << s;
}

// ServerInfo.cores_per_job: a Slurm member runs on --slurm-cpus-per-task cores, a local one on the
// server's core budget (0 here: the job manager's)
TEST(Executors, CoresPerMemberAreSlurmsOrTheServersBudget) {
  SlurmOptions o;
  o.cpus_per_task = 4;
  EXPECT_EQ(SlurmExecutor(o).cores_per_member(), 4);
  EXPECT_EQ(LocalExecutor().cores_per_member(), 0);
}

TEST(MemberOutcomeFile, RoundTripsAndRefusesAnotherBuildOrDamage) {
  MemberOutcome m;
  m.result.summary.peak_load_n = 45.5;
  m.result.trapped = 900;
  m.result.passed = 13;
  m.result.steps = 123456;
  m.design.sediment_load_n = 34.2;
  m.design.convention = "Coulomb, delta = 2/3 phi";
  m.measured = MeasuredLoad::kTotal;
  m.dt_s = 2.5e-5;
  m.inner_dt_s = 1.25e-5;
  m.inner_steps = 2;
  const std::string f = checkpoint_fingerprint("{\"name\": \"a\"}");
  const std::string bytes = encode_member_outcome(m, f);
  auto back = decode_member_outcome(bytes, f);
  ASSERT_TRUE(back) << back.error().to_string();
  EXPECT_EQ(back->result.summary.peak_load_n, 45.5);
  EXPECT_EQ(back->result.trapped, 900);
  EXPECT_EQ(back->result.passed, 13);
  EXPECT_EQ(back->result.steps, 123456);
  EXPECT_EQ(back->design.sediment_load_n, 34.2);
  EXPECT_EQ(back->design.convention, m.design.convention);
  EXPECT_EQ(back->measured, MeasuredLoad::kTotal);
  EXPECT_EQ(back->dt_s, 2.5e-5);
  EXPECT_EQ(back->inner_steps, 2);
  // another case (or build): refused as such
  auto other = decode_member_outcome(bytes, checkpoint_fingerprint("{\"name\": \"b\"}"));
  ASSERT_FALSE(other);
  EXPECT_EQ(other.error().code, ErrorCode::kFailedPrecondition);
  // a flipped bit, a cut, a checkpoint in its place
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  EXPECT_FALSE(decode_member_outcome(flipped, f));
  EXPECT_FALSE(decode_member_outcome(bytes.substr(0, bytes.size() - 9), f));
  EXPECT_FALSE(decode_member_outcome(encode_checkpoint(JobCheckpoint{}, f), f));
}

TEST(RunProcess, OutputExitCodeTimeLimitAndAMissingProgram) {
  auto r = run_process({"sh", "-c", "echo out; echo err >&2; exit 3"});
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->exit_code, 3);
  EXPECT_EQ(r->out, "out\n");
  EXPECT_EQ(r->err, "err\n");
  auto slow = run_process({"sleep", "10"}, 0.3);
  ASSERT_FALSE(slow);
  EXPECT_NE(slow.error().message.find("did not finish"), std::string::npos);
  auto missing = run_process({"/nonexistent/sbatch"});
  EXPECT_FALSE(missing);
}

}  // namespace
}  // namespace sabodem::server
