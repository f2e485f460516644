#include "server/slurm_executor.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <sstream>
#include <thread>

#include "server/job_manager.h"
#include "server/member_worker.h"
#include "server/record_log.h"
#include "server/subprocess.h"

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

// What Slurm says of each task of an array: task id (4711_0) -> state, reason.
struct TaskState {
  std::string state, reason;
};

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

MembersOutcome SlurmExecutor::run(const ExecutorJob& job) {
  JobEntry& e = *job.entry;
  const std::string id = e.job.id();
  const std::string dir = e.files->dir();
  const int members = job.members;
  auto ended = [](v1::JobState state, std::string error) {
    MembersOutcome out;
    out.state = state;
    out.error = std::move(error);
    return out;
  };
  std::string batch;
  {
    std::lock_guard<std::mutex> lock(e.mu);
    if (e.job.executor().name() == "slurm") batch = e.job.executor().batch_job_id();
  }

  // ---- submit the array (unless the job's tasks were submitted before the server restarted) --
  if (batch.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(dir + "/members", ec);  // another executor's attempt
    for (auto log : {e.files->loads_writer(), e.files->snapshots_writer()})
      if (Status s = log->truncate(0); !s) return ended(v1::FAILED, s.error().to_string());
    for (int k = 0; k < members; ++k) std::filesystem::create_directories(member_dir(dir, k), ec);
    if (ec) return ended(v1::FAILED, "cannot create " + dir + "/members: " + ec.message());
    const std::string script_path = dir + "/member.sbatch";
    std::string script = "#!/bin/sh\n# one ensemble member of sabodem job " + id +
                         " (written by sabodem-server)\nexec " + shell_word(o_.worker) +
                         " --run-member " + shell_word(dir) +
                         " --member \"$SLURM_ARRAY_TASK_ID\" --threads " +
                         std::to_string(std::max(1, o_.cpus_per_task)) + "\n";
    if (Status s = write_file_atomic(script_path, script); !s)
      return ended(v1::FAILED, s.error().to_string());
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
    if (!r) return ended(v1::FAILED, "sbatch: " + r.error().message);
    if (r->exit_code != 0)
      return ended(v1::FAILED, "sbatch refused the job (exit " + std::to_string(r->exit_code) +
                                   "): " + first_line(r->err));
    batch = first_line(r->out);
    batch = batch.substr(0, batch.find(';'));  // "4711;cluster" on a multi-cluster setup
    if (batch.empty()) return ended(v1::FAILED, "sbatch printed no job id: " + r->out);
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

  // ---- follow the tasks: Slurm's states, the members' files, their records into the job's ----
  const std::shared_ptr<RecordLog> loads = e.files->loads_writer();
  const std::shared_ptr<RecordLog> snaps = e.files->snapshots_writer();
  std::vector<MemberFiles> files(static_cast<std::size_t>(members));
  std::vector<int> unknown_polls(static_cast<std::size_t>(members), 0);
  // records copied: members before `copy_member` wholly, `copied` of it
  int copy_member = 0;
  std::size_t copied = 0, snaps_copied = snaps->size();
  bool positioned = false;
  int settle_polls = 0;  // polls since every member ended, waiting for Slurm to say so
  double last_t = 0.0;
  const double end_time = e.settings.output.end_time_s;

  auto open_log = [&](int k, const char* name) -> Result<std::shared_ptr<RecordLog>> {
    auto log = std::make_shared<RecordLog>();
    if (Status s = log->open(member_dir(dir, k) + "/" + name, false); !s) return s.error();
    return log;
  };
  // the whole records of a log another process may be writing (a torn last record is not
  // damage yet: it is being written)
  auto whole = [](const RecordLog& l, bool finished) {
    if (finished || l.damage().empty()) return l.size();
    return std::min(l.size(), l.damage().front().first_record);
  };

  for (;;) {
    if (e.cancel) {
      if (job.stopping->load()) {
        MembersOutcome out =
            ended(v1::INTERRUPTED, "the server stopped; the job's Slurm tasks (array " + batch +
                                       ") run on and the server follows them again when it starts");
        out.resume_on_start = true;
        return out;
      }
      auto r = run_process({command("scancel"), batch});
      if (!r || r->exit_code != 0)
        spdlog::warn("job {}: scancel {}: {}", id, batch,
                     r ? first_line(r->err) : r.error().message);
      return ended(v1::CANCELLED, "cancelled (scancel " + batch + ")");
    }

    // Slurm's view of every task of the array (squeue keeps ended tasks for MinJobAge)
    std::map<std::string, TaskState> slurm;
    auto q = run_process(
        {command("squeue"), "-h", "-r", "--states=all", "-j", batch, "-o", "%i|%T|%r"}, 30.0);
    const bool queried = q && q->exit_code == 0;
    if (queried) {
      std::istringstream in(q->out);
      std::string line;
      while (std::getline(in, line)) {
        const auto a = line.find('|'), b = line.find('|', a + 1);
        if (a == std::string::npos || b == std::string::npos) continue;
        slurm[trimmed(line.substr(0, a))] = {trimmed(line.substr(a + 1, b - a - 1)),
                                             trimmed(line.substr(b + 1))};
      }
    } else {
      spdlog::warn("job {}: squeue: {}", id,
                   q ? first_line(q->err) : std::string(q.error().message));
    }

    // each member: ran (member.bin), failed (error.txt, or Slurm ended it without either)
    bool changed = false;
    for (int k = 0; k < members; ++k) {
      MemberFiles& f = files[static_cast<std::size_t>(k)];
      if (f.finished || f.failed) continue;
      const std::string md = member_dir(dir, k);
      const std::string task = batch + "_" + std::to_string(k);
      if (std::filesystem::exists(md + "/member.bin")) {
        f.finished = changed = true;
        continue;
      }
      auto it = slurm.find(task);
      if (auto err = read_file(md + "/error.txt");
          err && it != slurm.end() && slurm_state_final(it->second.state)) {
        f.failed = changed = true;
        f.error = "member " + std::to_string(k) + " (Slurm task " + task + ", " + it->second.state +
                  "): " + first_line(*err);
      } else if (it != slurm.end() && slurm_state_final(it->second.state)) {
        // ended by Slurm (scancel, time limit, node failure, preemption) before the worker
        // wrote either file: give it a moment to have been writing member.bin
        if (++unknown_polls[static_cast<std::size_t>(k)] >= 2) {
          f.failed = changed = true;
          f.error = "member " + std::to_string(k) + ": Slurm task " + task + " ended " +
                    it->second.state +
                    (it->second.reason.empty() || it->second.reason == "None"
                         ? std::string()
                         : " (" + it->second.reason + ")") +
                    " without a result";
        }
      } else if (queried && it == slurm.end()) {
        // Slurm no longer knows the task and it left nothing: after a minute, it is lost
        if (++unknown_polls[static_cast<std::size_t>(k)] * o_.poll_s >= 60.0) {
          f.failed = changed = true;
          f.error = "member " + std::to_string(k) + ": Slurm no longer knows task " + task +
                    " and it left no result";
        }
      } else {
        unknown_polls[static_cast<std::size_t>(k)] = 0;
      }
    }

    // ---- records into the job's logs, member after member ----
    if (!positioned) {
      // after a restart the job's logs hold what was copied before: members wholly, one part
      std::size_t left = loads->size();
      while (copy_member < members) {
        auto l = open_log(copy_member, "loads.log");
        const std::size_t n = l ? (*l)->size() : 0;
        if (!files[static_cast<std::size_t>(copy_member)].finished || left < n) break;
        left -= n;
        ++copy_member;
      }
      copied = left;
      positioned = true;
    }
    while (copy_member < members) {
      const MemberFiles& f = files[static_cast<std::size_t>(copy_member)];
      auto l = open_log(copy_member, "loads.log");
      if (!l) break;
      const std::size_t n = whole(**l, f.finished);
      bool bad = false;
      while (copied < n) {
        auto batch_records = (*l)->read(copied, 256);
        if (!batch_records || batch_records->empty()) break;
        for (const std::string& rec : *batch_records) {
          v1::LoadSample s;
          if (!s.ParseFromString(rec)) {
            bad = true;
            break;
          }
          s.set_seq(static_cast<std::int64_t>(loads->size()));  // the job's own sequence
          last_t = s.t_s();
          if (Status st = loads->append(s.SerializeAsString()); !st)
            return ended(v1::FAILED, "loads.log: " + st.error().to_string());
          ++copied;
          changed = true;
        }
        if (bad) break;
      }
      if (bad)
        return ended(v1::FAILED, "member " + std::to_string(copy_member) +
                                     ": a record of its loads.log is not a load sample");
      if (!f.finished || copied < n) break;
      ++copy_member;
      copied = 0;
    }
    // snapshots are the first member's, verbatim
    if (auto l = open_log(0, "snapshots.log"); l) {
      const std::size_t n = whole(**l, files[0].finished);
      while (snaps_copied < n) {
        auto recs = (*l)->read(snaps_copied, 16);
        if (!recs || recs->empty()) break;
        for (const std::string& rec : *recs) {
          if (Status st = snaps->append(rec); !st)
            return ended(v1::FAILED, "snapshots.log: " + st.error().to_string());
          ++snaps_copied;
          changed = true;
        }
      }
    }

    // ---- the record: tasks and progress ----
    int done_members = 0, over = 0;
    for (const MemberFiles& f : files) {
      done_members += f.finished ? 1 : 0;
      over += f.finished || f.failed ? 1 : 0;
    }
    {
      std::lock_guard<std::mutex> lock(e.mu);
      v1::ExecutorRun* x = e.job.mutable_executor();
      bool states_changed = false;
      for (v1::ExecutorTask& t : *x->mutable_tasks()) {
        const MemberFiles& f = files[static_cast<std::size_t>(t.member())];
        auto it = slurm.find(t.task_id());
        if (it != slurm.end() &&
            (t.state() != it->second.state || t.reason() != it->second.reason)) {
          t.set_state(it->second.state);
          t.set_reason(it->second.reason);
          states_changed = true;
        }
        if (t.finished() != f.finished) {
          t.set_finished(f.finished);
          states_changed = true;
        }
      }
      v1::Progress* p = e.job.mutable_progress();
      p->set_load_samples(static_cast<std::int64_t>(loads->size()));
      p->set_snapshots(static_cast<std::int64_t>(snaps->size()));
      p->set_end_time_s(end_time);
      p->set_ensemble_member(std::min(copy_member, members - 1));
      p->set_sim_time_s(last_t);
      const double running =
          copy_member < members && end_time > 0 ? std::min(1.0, last_t / end_time) : 0.0;
      p->set_fraction(std::min(1.0, (std::max(done_members, copy_member) + running) / members));
      if (states_changed) (void)e.files->save_job(e.job);
      if (changed || states_changed) {
        ++e.version;
        e.changed.notify_all();
      }
    }
    if (changed) (void)loads->sync();

    if (over == members && (copy_member == members || done_members < members)) {
      // a member writes its result before its process exits: the job's record keeps Slurm's
      // final word for every task (COMPLETED, not the RUNNING of a moment before), for up to
      // half a minute of polls
      bool slurm_final = true;
      for (int k = 0; k < members; ++k) {
        auto it = slurm.find(batch + "_" + std::to_string(k));
        slurm_final = slurm_final && (it == slurm.end() || slurm_state_final(it->second.state));
      }
      if (!queried || slurm_final || ++settle_polls * o_.poll_s >= 30.0) break;
    }
    const auto wake = Clock::now() + std::chrono::milliseconds(static_cast<long>(o_.poll_s * 1000));
    while (Clock::now() < wake && !e.cancel)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }

  // ---- every task ended ----
  std::string failures;
  for (const MemberFiles& f : files)
    if (f.failed) failures += (failures.empty() ? "" : "; ") + f.error;
  if (!failures.empty()) return ended(v1::FAILED, failures);
  MembersOutcome out;
  const std::string fingerprint = checkpoint_fingerprint(job.case_text);
  for (int k = 0; k < members; ++k) {
    auto bytes = read_file(member_dir(dir, k) + "/member.bin");
    auto m =
        bytes ? decode_member_outcome(*bytes, fingerprint) : Result<MemberOutcome>(bytes.error());
    if (!m)
      return ended(v1::FAILED,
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
