#include "sabodem/server/executors/slurm_executor.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <sstream>
#include <thread>

#include "sabodem/server/executors/member_copier.h"
#include "sabodem/server/executors/member_worker.h"
#include "sabodem/server/executors/subprocess.h"
#include "sabodem/server/jobs/job.h"
#include "sabodem/server/store/record_log.h"

namespace sabodem::server {
namespace {

using Clock = std::chrono::steady_clock;

// A shell word: the job script runs the worker with paths that may hold anything.
std::string shell_word(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

std::string first_line(const std::string& s) {
  return trimmed(s.substr(0, s.find('\n')));
}

// Where one member stands, as its files say.
struct MemberFiles {
  bool finished = false;  // member.bin written: it ran to its end, its logs are whole
  bool failed = false;    // error.txt, or Slurm ended it without a result
  std::string error;
};

}  // namespace

bool slurm_state_final(const std::string& s) {
  static const char* kFinal[] = {"COMPLETED", "FAILED",       "CANCELLED",     "TIMEOUT",
                                 "NODE_FAIL", "PREEMPTED",    "OUT_OF_MEMORY", "BOOT_FAIL",
                                 "DEADLINE",  "SPECIAL_EXIT", "REVOKED"};
  for (const char* f : kFinal)
    if (s.rfind(f, 0) == 0) return true;  // "CANCELLED by 0" as sacct writes it
  return false;
}

Result<std::vector<std::string>> read_sbatch_args(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  std::vector<std::string> out;
  std::istringstream in(*text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    line = trimmed(line);
    if (line.empty() || line[0] == '#') continue;
    for (const char* own : {"--array", "--output", "--error", "--job-name", "--parsable", "--wrap",
                            "-a", "-o", "-e", "-J"}) {
      const std::string o = own;
      if (line == o || line.rfind(o + "=", 0) == 0 || (o.size() == 2 && line.rfind(o, 0) == 0))
        return Error{ErrorCode::kInvalidArgument,
                     path + " line " + std::to_string(n) + ": " + o +
                         " is set by the Slurm executor itself (it follows its tasks by them)",
                     "slurm-sbatch-args"};
    }
    out.push_back(line);
  }
  return out;
}

SlurmExecutor::SlurmExecutor(SlurmOptions options) : o_(std::move(options)) {}

std::string SlurmExecutor::command(const std::string& name) const {
  return o_.bin_dir.empty() ? name : o_.bin_dir + "/" + name;
}

bool SlurmExecutor::runs_on_without_server(const v1::Job& job) const {
  return job.executor().name() == "slurm" && !job.executor().batch_job_id().empty();
}

static MembersOutcome failed_outcome(v1::JobState state, std::string error) {
  MembersOutcome out;
  out.state = state;
  out.error = std::move(error);
  return out;
}

Result<std::string> SlurmExecutor::submit_array(JobEntry& e, int members) const {
  const std::string id = e.job.id();
  const std::string dir = e.files->dir();
  std::error_code ec;
  std::filesystem::remove_all(dir + "/members", ec);  // another executor's attempt
  for (auto log : {e.files->loads_writer(), e.files->snapshots_writer()})
    if (Status s = log->truncate(0); !s) return s.error();
  for (int k = 0; k < members; ++k) std::filesystem::create_directories(member_dir(dir, k), ec);
  if (ec) return Error{ErrorCode::kIo, "cannot create " + dir + "/members: " + ec.message(), ""};
  const std::string script_path = dir + "/member.sbatch";
  const std::string script = "#!/bin/sh\n# one ensemble member of sabodem job " + id +
                             " (written by sabodem-server)\nexec " + shell_word(o_.worker) +
                             " --run-member " + shell_word(dir) +
                             " --member \"$SLURM_ARRAY_TASK_ID\" --threads " +
                             std::to_string(std::max(1, o_.cpus_per_task)) + "\n";
  if (Status s = write_file_atomic(script_path, script); !s) return s.error();
  std::vector<std::string> argv = {command("sbatch"),
                                   "--parsable",
                                   "--array=0-" + std::to_string(members - 1),
                                   "--job-name=sabodem-" + id,
                                   "--output=" + dir + "/members/%a/slurm.out",
                                   "--chdir=" + dir,
                                   "--cpus-per-task=" + std::to_string(o_.cpus_per_task)};
  if (!o_.partition.empty()) argv.push_back("--partition=" + o_.partition);
  if (!o_.account.empty()) argv.push_back("--account=" + o_.account);
  if (!o_.time.empty()) argv.push_back("--time=" + o_.time);
  for (const std::string& a : o_.extra_args) argv.push_back(a);
  argv.push_back(script_path);
  auto r = run_process(argv);
  if (!r) return Error{ErrorCode::kInternal, "sbatch: " + r.error().message, ""};
  if (r->exit_code != 0)
    return Error{
        ErrorCode::kInternal,
        "sbatch refused the job (exit " + std::to_string(r->exit_code) + "): " + first_line(r->err),
        ""};
  std::string batch = first_line(r->out);
  batch = batch.substr(0, batch.find(';'));  // "4711;cluster" on a multi-cluster setup
  if (batch.empty()) return Error{ErrorCode::kInternal, "sbatch printed no job id: " + r->out, ""};
  return batch;
}

std::shared_ptr<const SlurmExecutor::TaskBoard> SlurmExecutor::read_tasks(
    const std::string& batch) {
  // one squeue for every array this server follows, at most twice a poll: 64 followed jobs cost
  // slurmctld one query, not 64. One query at a time, run without the lock; the jobs that ask
  // meanwhile take its answer.
  std::unique_lock<std::mutex> lock(queue_mu_);
  const auto max_age = std::chrono::duration<double>(0.5 * o_.poll_s);
  for (;;) {
    if (queue_->batches.count(batch) > 0 && Clock::now() - queue_at_ < max_age) return queue_;
    if (!querying_) break;
    queue_done_.wait(lock);
  }
  querying_ = true;
  std::set<std::string> asked = {batch};
  for (const auto& [b, n] : followed_) asked.insert(b);
  lock.unlock();

  std::string ids;
  for (const std::string& b : asked) ids += (ids.empty() ? "" : ",") + b;
  auto answer = std::make_shared<TaskBoard>();
  TaskBoard& board = *answer;
  auto q = run_process({command("squeue"), "-h", "-r", "--states=all", "-j", ids, "-o", "%i|%T|%r"},
                       30.0);
  // squeue asked for one array Slurm has forgotten (purged after MinJobAge) exits 1 with
  // "Invalid job id specified": an answer, that it knows no such task
  const bool forgotten =
      q && q->exit_code != 0 && q->err.find("Invalid job id") != std::string::npos;
  board.queried = q && (q->exit_code == 0 || forgotten);
  if (board.queried) {
    std::istringstream in(q->out);
    std::string line;
    while (std::getline(in, line)) {
      const auto a = line.find('|'), b = line.find('|', a + 1);
      if (a == std::string::npos || b == std::string::npos) continue;
      board.tasks[trimmed(line.substr(0, a))] = {trimmed(line.substr(a + 1, b - a - 1)),
                                                 trimmed(line.substr(b + 1))};
    }
  } else {
    board.error = q ? first_line(q->err) : std::string(q.error().message);
  }
  board.batches = std::move(asked);  // a failed query is kept as long: no query storm

  lock.lock();
  queue_ = std::move(answer);
  queue_at_ = Clock::now();  // the answer's age counts from when it came
  querying_ = false;
  queue_done_.notify_all();
  return queue_;
}

SlurmExecutor::Following::Following(SlurmExecutor& x, std::string batch)
    : x_(x), batch_(std::move(batch)) {
  std::lock_guard<std::mutex> lock(x_.queue_mu_);
  ++x_.followed_[batch_];
}

SlurmExecutor::Following::~Following() {
  std::lock_guard<std::mutex> lock(x_.queue_mu_);
  if (--x_.followed_[batch_] <= 0) x_.followed_.erase(batch_);
}

namespace {

// Where one member stands, as its files and Slurm say.
struct MemberState {
  bool finished = false;  // member.bin written: it ran to its end, its logs are whole
  bool failed = false;    // error.txt, or Slurm ended it without a result
  int unknown_polls = 0;  // polls Slurm called it ended (or forgot it) with neither file there
  std::string error;
};

// Member k's state from its files and Slurm's word for task `task`; true when it changed.
bool update_member(MemberState& f, int k, const std::string& md, const std::string& task,
                   const SlurmExecutor::TaskBoard& board, double poll_s) {
  if (f.finished || f.failed) return false;
  if (std::filesystem::exists(md + "/member.bin")) return f.finished = true;
  auto it = board.tasks.find(task);
  const bool ended = it != board.tasks.end() && slurm_state_final(it->second.state);
  if (auto err = read_file(md + "/error.txt"); err && ended) {
    f.error = "member " + std::to_string(k) + " (Slurm task " + task + ", " + it->second.state +
              "): " + first_line(*err);
    return f.failed = true;
  }
  if (ended) {
    // ended by Slurm (scancel, time limit, node failure, preemption) before the worker wrote
    // either file: give it a moment to have been writing member.bin
    if (++f.unknown_polls < 2) return false;
    f.error = "member " + std::to_string(k) + ": Slurm task " + task + " ended " +
              it->second.state +
              (it->second.reason.empty() || it->second.reason == "None"
                   ? std::string()
                   : " (" + it->second.reason + ")") +
              " without a result";
    return f.failed = true;
  }
  if (board.queried && it == board.tasks.end()) {
    // Slurm no longer knows the task and it left nothing: after a minute, it is lost
    if (++f.unknown_polls * poll_s < 60.0) return false;
    f.error = "member " + std::to_string(k) + ": Slurm no longer knows task " + task +
              " and it left no result";
    return f.failed = true;
  }
  f.unknown_polls = 0;
  return false;
}

}  // namespace

MembersOutcome SlurmExecutor::run(const ExecutorJob& job) {
  JobEntry& e = *job.entry;
  const std::string id = e.job.id();
  const std::string dir = e.files->dir();
  const int members = job.members;
  std::string batch;
  {
    std::lock_guard<std::mutex> lock(e.mu);
    if (e.job.executor().name() == "slurm") batch = e.job.executor().batch_job_id();
  }

  if (batch.empty()) {
    auto submitted = submit_array(e, members);
    if (!submitted) return failed_outcome(v1::FAILED, submitted.error().message);
    batch = *submitted;
    std::lock_guard<std::mutex> lock(e.mu);
    v1::ExecutorRun* x = e.job.mutable_executor();
    x->set_name("slurm");
    x->set_batch_job_id(batch);
    x->clear_tasks();
    for (int k = 0; k < members; ++k) {
      v1::ExecutorTask* t = x->add_tasks();
      t->set_member(k);
      t->set_task_id(batch + "_" + std::to_string(k));
      t->set_state("PENDING");
    }
    // the array's id is on disk before anything else happens: a restart follows it again
    if (Status s = e.files->save_job(e.job); !s)
      spdlog::warn("job {}: Slurm job {} submitted, job.pb not written: {}", id, batch,
                   s.error().message);
    ++e.version;
    e.changed.notify_all();
    spdlog::info("job {}: Slurm job array {} ({} tasks)", id, batch, members);
  } else {
    spdlog::info("job {}: following its Slurm job array {} again", id, batch);
  }
  const Following following(*this, batch);

  // ---- follow the tasks: Slurm's states, the members' files, their records into the job's ----
  const std::shared_ptr<RecordLog> loads = e.files->loads_writer();
  const std::shared_ptr<RecordLog> snaps = e.files->snapshots_writer();
  MemberCopier copier(dir, members, loads, snaps);
  std::vector<MemberState> states(static_cast<std::size_t>(members));
  std::vector<std::string> task_ids, dirs;  // Slurm's name of member k's task; its directory
  for (int k = 0; k < members; ++k) {
    task_ids.push_back(batch + "_" + std::to_string(k));
    dirs.push_back(member_dir(dir, k));
  }
  int settle_polls = 0;  // polls since every member ended, waiting for Slurm to say so
  const double end_time = e.settings.output.end_time_s;
  for (;;) {
    if (e.cancel) {
      if (job.stopping->load()) {
        MembersOutcome out = failed_outcome(
            v1::INTERRUPTED, "the server stopped; the job's Slurm tasks (array " + batch +
                                 ") run on and the server follows them again when it starts");
        out.resume_on_start = true;
        return out;
      }
      auto r = run_process({command("scancel"), batch});
      if (!r || r->exit_code != 0)
        spdlog::warn("job {}: scancel {}: {}", id, batch,
                     r ? first_line(r->err) : r.error().message);
      return failed_outcome(v1::CANCELLED, "cancelled (scancel " + batch + ")");
    }

    const std::shared_ptr<const TaskBoard> answer = read_tasks(batch);
    const TaskBoard& board = *answer;
    if (!board.queried) spdlog::warn("job {}: squeue: {}", id, board.error);
    bool changed = false;
    std::vector<bool> finished(static_cast<std::size_t>(members));
    int done_members = 0, over = 0;
    for (int k = 0; k < members; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      MemberState& f = states[kk];
      changed |= update_member(f, k, dirs[kk], task_ids[kk], board, o_.poll_s);
      finished[kk] = f.finished;
      done_members += f.finished ? 1 : 0;
      over += f.finished || f.failed ? 1 : 0;
    }
    auto copied = copier.copy(finished);
    if (!copied) return failed_outcome(v1::FAILED, copied.error().message);
    changed |= *copied;

    // ---- the record: tasks and progress ----
    {
      std::lock_guard<std::mutex> lock(e.mu);
      v1::ExecutorRun* x = e.job.mutable_executor();
      bool states_changed = false;
      for (v1::ExecutorTask& t : *x->mutable_tasks()) {
        auto it = board.tasks.find(t.task_id());
        if (it != board.tasks.end() &&
            (t.state() != it->second.state || t.reason() != it->second.reason)) {
          t.set_state(it->second.state);
          t.set_reason(it->second.reason);
          states_changed = true;
        }
        const bool f = states[static_cast<std::size_t>(t.member())].finished;
        if (t.finished() != f) {
          t.set_finished(f);
          states_changed = true;
        }
      }
      const int copying = copier.member();
      const double last_t = copier.last_t();
      v1::Progress* p = e.job.mutable_progress();
      p->set_load_samples(static_cast<std::int64_t>(loads->size()));
      p->set_snapshots(static_cast<std::int64_t>(snaps->size()));
      p->set_end_time_s(end_time);
      p->set_ensemble_member(std::min(copying, members - 1));
      p->set_sim_time_s(last_t);
      const double running =
          copying < members && end_time > 0 ? std::min(1.0, last_t / end_time) : 0.0;
      p->set_fraction(std::min(1.0, (std::max(done_members, copying) + running) / members));
      if (states_changed) (void)e.files->save_job(e.job);
      if (changed || states_changed) {
        ++e.version;
        e.changed.notify_all();
      }
    }
    if (changed) (void)loads->sync();

    if (over == members && (copier.member() == members || done_members < members)) {
      // a member writes its result before its process exits: the job's record keeps Slurm's
      // final word for every task (COMPLETED, not the RUNNING of a moment before), for up to
      // half a minute of polls
      bool slurm_final = true;
      for (const std::string& task : task_ids) {
        auto it = board.tasks.find(task);
        slurm_final =
            slurm_final && (it == board.tasks.end() || slurm_state_final(it->second.state));
      }
      if (!board.queried || slurm_final || ++settle_polls * o_.poll_s >= 30.0) break;
    }
    const auto wake = Clock::now() + std::chrono::milliseconds(static_cast<long>(o_.poll_s * 1000));
    while (Clock::now() < wake && !e.cancel)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  // ---- every task ended ----
  std::string failures;
  for (const MemberState& f : states)
    if (f.failed) failures += (failures.empty() ? "" : "; ") + f.error;
  if (!failures.empty()) return failed_outcome(v1::FAILED, failures);
  MembersOutcome out;
  const std::string fingerprint = checkpoint_fingerprint(job.case_text);
  for (int k = 0; k < members; ++k) {
    auto bytes = read_file(dirs[static_cast<std::size_t>(k)] + "/member.bin");
    auto m =
        bytes ? decode_member_outcome(*bytes, fingerprint) : Result<MemberOutcome>(bytes.error());
    if (!m)
      return failed_outcome(v1::FAILED,
                            "member " + std::to_string(k) + ": member.bin: " + m.error().message);
    out.done.push_back(m->result);
    if (k == members - 1) {  // the facts of the last member, as the local executor reports them
      out.facts.design = m->design;
      out.facts.measured = m->measured;
      out.facts.dt_s = m->dt_s;
      out.facts.inner_dt_s = m->inner_dt_s;
      out.facts.inner_steps = m->inner_steps;
    }
  }
  return out;
}

}  // namespace sabodem::server
