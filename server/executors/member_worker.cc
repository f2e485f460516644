#include "sabodem/server/executors/member_worker.h"

#include <spdlog/spdlog.h>

#include <csignal>
#include <filesystem>
#include "sabodem/engine/world/worker_team.h"
#include "sabodem/server/case/case_mapping.h"
#include "sabodem/server/executors/local_executor.h"
#include "sabodem/server/jobs/job.h"
#include "sabodem/server/store/record_log.h"

namespace sabodem::server {
namespace {

// The signal handler's way to the one member this process runs (a worker runs exactly one, so a
// global is the whole of its state; set before the handler is installed, cleared after the run).
std::atomic<bool> g_stop{false};
JobEntry* g_entry = nullptr;

// Slurm's scancel and its time limit send SIGTERM first: the member stops at its next step and
// says so in error.txt, rather than die mid-write.
extern "C" void on_term(int) {
  g_stop = true;
  if (g_entry != nullptr) g_entry->cancel = true;
}

int failed(const std::string& dir, const std::string& why) {
  spdlog::error("member: {}", why);
  if (!dir.empty()) (void)write_file_atomic(dir + "/error.txt", why + "\n");
  return 1;
}

}  // namespace

std::string member_dir(const std::string& job_dir, int member) {
  return job_dir + "/members/" + std::to_string(member);
}

int run_member_worker(const MemberWorkerOptions& o) {
  if (o.job_dir.empty() || o.member < 0) {
    spdlog::error("--run-member needs a job directory and --member K >= 0");
    return 2;
  }
  const std::string dir = member_dir(o.job_dir, o.member);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return failed("", "cannot create " + dir + ": " + ec.message());
  std::filesystem::remove(dir + "/error.txt", ec);
  std::filesystem::remove(dir + "/member.bin", ec);
  auto text = read_file(o.job_dir + "/case.json");
  if (!text) return failed(dir, "case.json: " + text.error().to_string());
  auto parsed = parse_case_json(*text);
  if (!parsed) return failed(dir, "case.json: " + parsed.error().to_string());
  std::vector<Violation> violations;
  auto e = std::make_shared<JobEntry>();
  e->settings = to_settings(*parsed, &violations);
  if (!violations.empty())
    return failed(dir,
                  "case.json: " + violations.front().field + ": " + violations.front().description);
  // a member on a batch node starts from its beginning when it runs again (a requeue): its own
  // records are compared as they come, as a resumed local job's are
  e->settings.output.checkpoint_interval_s = 0.0;
  const int members = parsed->ensemble().has_members() ? parsed->ensemble().members() : 1;
  if (o.member >= members)
    return failed(dir, "member " + std::to_string(o.member) + " of a " + std::to_string(members) +
                           "-member ensemble");
  e->ensemble_members = members;
  e->files = std::make_unique<JobFiles>(dir);
  e->job.set_id(std::filesystem::path(o.job_dir).filename().string() + ".m" +
                std::to_string(o.member));
  if (Status s = e->files->open_for_writing(); !s) return failed(dir, s.error().to_string());

  g_entry = e.get();
  std::signal(SIGTERM, on_term);
  std::signal(SIGINT, on_term);
  ServerLimits limits;
  ExecutorJob job;
  job.entry = e;
  job.case_text = *text;
  job.members = members;
  // the cores Slurm gave the task (its affinity mask), as the local executor's core budget
  job.threads = o.threads > 0 ? o.threads : WorkerTeam::cores_available();
  job.limits = &limits;
  job.stopping = &g_stop;
  MembersOutcome ran = LocalExecutor::run_members(job, o.member, o.member + 1);
  for (const auto& log : {e->files->loads_writer(), e->files->snapshots_writer()})
    if (log) (void)log->sync();
  e->files->close();
  g_entry = nullptr;
  if (ran.state != v1::SUCCEEDED || ran.done.size() != 1)
    return failed(dir, v1::JobState_Name(ran.state) + ": " + ran.error);
  MemberOutcome out;
  out.result = ran.done.front();
  out.design = ran.facts.design;
  out.measured = ran.facts.measured;
  out.dt_s = ran.facts.dt_s;
  out.inner_dt_s = ran.facts.inner_dt_s;
  out.inner_steps = ran.facts.inner_steps;
  if (Status s = write_file_atomic(dir + "/member.bin",
                                   encode_member_outcome(out, checkpoint_fingerprint(*text)));
      !s)
    return failed(dir, "member.bin: " + s.error().to_string());
  spdlog::info("member {} of {}: ran to its end ({} steps)", o.member, o.job_dir, out.result.steps);
  return 0;
}

}  // namespace sabodem::server
