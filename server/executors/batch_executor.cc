#include "sabodem/server/executors/batch_executor.h"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <thread>

#include "sabodem/server/executors/member_copier.h"
#include "sabodem/server/executors/member_worker.h"
#include "sabodem/server/jobs/job.h"
#include "sabodem/server/store/record_log.h"

namespace sabodem::server {
namespace {

using Clock = std::chrono::steady_clock;

// A shell word: the task's command line holds paths that may hold anything.
std::string shell_word(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

MembersOutcome failed_outcome(v1::JobState state, std::string error) {
  MembersOutcome out;
  out.state = state;
  out.error = std::move(error);
  return out;
}

// Where one member stands, as its files and the scheduler say.
struct MemberState {
  bool finished = false;  // member.bin written: it ran to its end, its logs are whole
  bool failed = false;    // error.txt, or the scheduler ended it without a result
  int unknown_polls = 0;  // polls the scheduler called it ended (or forgot it) with neither file
  std::string error;
};

}  // namespace

std::string BatchExecutor::first_line(const std::string& s) {
  std::string line = s.substr(0, s.find('\n'));
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  std::size_t b = 0;
  while (b < line.size() && line[b] == ' ') ++b;
  return line.substr(b);
}

BatchExecutor::BatchExecutor(BatchOptions options) : options_(std::move(options)) {
  options_.threads = std::max(1, options_.threads);
}

std::string BatchExecutor::member_command(const std::string& dir,
                                          const std::string& member_expr) const {
  return shell_word(options_.worker) + " --run-member " + shell_word(dir) + " --member " +
         member_expr + " --threads " + std::to_string(options_.threads);
}

bool BatchExecutor::runs_on_without_server(const v1::Job& job) const {
  return job.executor().name() == name() && !job.executor().batch_job_id().empty();
}

Result<std::string> BatchExecutor::start(JobEntry& e, int members) {
  const std::string dir = e.files->dir();
  std::error_code ec;
  std::filesystem::remove_all(dir + "/members", ec);  // another executor's attempt
  for (const auto& log : {e.files->loads_writer(), e.files->snapshots_writer()})
    if (Status s = log->truncate(0); !s) return s.error();
  for (int k = 0; k < members; ++k) std::filesystem::create_directories(member_dir(dir, k), ec);
  if (ec) return Error{ErrorCode::kIo, "cannot create " + dir + "/members: " + ec.message(), ""};
  return submit(e.job.id(), dir, members);
}

std::shared_ptr<const BatchExecutor::TaskBoard> BatchExecutor::read_tasks(
    const std::string& batch) {
  // one query for every batch this server follows, at most twice a poll. One query at a time,
  // run without the lock; the jobs that ask meanwhile take its answer.
  std::unique_lock<std::mutex> lock(queue_mu_);
  const auto max_age = std::chrono::duration<double>(0.5 * options_.poll_s);
  for (;;) {
    if (queue_->batches.count(batch) > 0 && Clock::now() - queue_at_ < max_age) return queue_;
    if (!querying_) break;
    queue_done_.wait(lock);
  }
  querying_ = true;
  std::set<std::string> asked = {batch};
  for (const auto& [b, n] : followed_) asked.insert(b);
  lock.unlock();

  auto answer = std::make_shared<TaskBoard>(query(asked));
  answer->batches = std::move(asked);  // a failed query is kept as long: no query storm

  lock.lock();
  queue_ = std::move(answer);
  queue_at_ = Clock::now();  // the answer's age counts from when it came
  querying_ = false;
  queue_done_.notify_all();
  return queue_;
}

BatchExecutor::Following::Following(BatchExecutor& x, std::string batch)
    : x_(x), batch_(std::move(batch)) {
  std::lock_guard<std::mutex> lock(x_.queue_mu_);
  ++x_.followed_[batch_];
}

BatchExecutor::Following::~Following() {
  std::lock_guard<std::mutex> lock(x_.queue_mu_);
  if (--x_.followed_[batch_] <= 0) x_.followed_.erase(batch_);
}

MembersOutcome BatchExecutor::run(const ExecutorJob& job) {
  JobEntry& e = *job.entry;
  const std::string id = e.job.id();
  const std::string dir = e.files->dir();
  const int members = job.members;
  const std::string who = scheduler();
  std::string batch;
  {
    std::lock_guard<std::mutex> lock(e.mu);
    if (e.job.executor().name() == name()) batch = e.job.executor().batch_job_id();
  }

  if (batch.empty()) {
    auto submitted = start(e, members);
    if (!submitted) return failed_outcome(v1::FAILED, submitted.error().message);
    batch = *submitted;
    std::lock_guard<std::mutex> lock(e.mu);
    v1::ExecutorRun* x = e.job.mutable_executor();
    x->set_name(name());
    x->set_batch_job_id(batch);
    x->clear_tasks();
    for (int k = 0; k < members; ++k) {
      v1::ExecutorTask* t = x->add_tasks();
      t->set_member(k);
      t->set_task_id(task_id(batch, k));
      t->set_state("PENDING");
    }
    // the batch's id is on disk before anything else happens: a restart follows it again
    if (Status s = e.files->save_job(e.job); !s)
      spdlog::warn("job {}: {} {} {} submitted, job.pb not written: {}", id, who, batch_noun(),
                   batch, s.error().message);
    ++e.version;
    e.changed.notify_all();
    spdlog::info("job {}: {} {} {} ({} tasks)", id, who, batch_noun(), batch, members);
  } else {
    spdlog::info("job {}: following its {} {} {} again", id, who, batch_noun(), batch);
  }
  const Following following(*this, batch);

  // ---- follow the tasks: the scheduler's states, the members' files, their records ----
  const std::shared_ptr<RecordLog> loads = e.files->loads_writer();
  const std::shared_ptr<RecordLog> snaps = e.files->snapshots_writer();
  MemberCopier copier(dir, members, loads, snaps);
  std::vector<MemberState> states(static_cast<std::size_t>(members));
  std::vector<std::string> task_ids, dirs;  // member k's task; its directory
  for (int k = 0; k < members; ++k) {
    task_ids.push_back(task_id(batch, k));
    dirs.push_back(member_dir(dir, k));
  }
  // member k's state from its files and the scheduler's word; true when it changed
  auto update = [&](int k, const TaskBoard& board) {
    const auto kk = static_cast<std::size_t>(k);
    MemberState& f = states[kk];
    const std::string& task = task_ids[kk];
    if (f.finished || f.failed) return false;
    if (std::filesystem::exists(dirs[kk] + "/member.bin")) return f.finished = true;
    auto it = board.tasks.find(task);
    const bool ended = it != board.tasks.end() && final_state(it->second.state);
    if (auto err = read_file(dirs[kk] + "/error.txt"); err && ended) {
      f.error = "member " + std::to_string(k) + " (" + who + " task " + task + ", " +
                it->second.state + "): " + first_line(*err);
      return f.failed = true;
    }
    if (ended) {
      // ended by the scheduler (a cancel, a time limit, a lost node, preemption) before the
      // worker wrote either file: give it a moment to have been writing member.bin
      if (++f.unknown_polls < 2) return false;
      f.error = "member " + std::to_string(k) + ": " + who + " task " + task + " ended " +
                it->second.state +
                (it->second.reason.empty() || it->second.reason == "None"
                     ? std::string()
                     : " (" + it->second.reason + ")") +
                " without a result";
      return f.failed = true;
    }
    if (board.queried && it == board.tasks.end()) {
      // the scheduler no longer knows the task and it left nothing: after a minute, it is lost
      if (++f.unknown_polls * options_.poll_s < 60.0) return false;
      f.error = "member " + std::to_string(k) + ": " + who + " no longer knows task " + task +
                " and it left no result";
      return f.failed = true;
    }
    f.unknown_polls = 0;
    return false;
  };
  int settle_polls = 0;  // polls since every member ended, waiting for the scheduler to say so
  const double end_time = e.settings.output.end_time_s;
  for (;;) {
    if (e.cancel) {
      if (job.stopping->load()) {
        MembersOutcome out = failed_outcome(
            v1::INTERRUPTED, "the server stopped; the job's " + who + " tasks (" + batch_noun() +
                                 " " + batch +
                                 ") run on and the server follows them again when it starts");
        out.resume_on_start = true;
        return out;
      }
      if (Status s = cancel(batch); !s)
        spdlog::warn("job {}: cancelling {} {} {}: {}", id, who, batch_noun(), batch,
                     s.error().message);
      return failed_outcome(v1::CANCELLED,
                            "cancelled (" + who + " " + batch_noun() + " " + batch + ")");
    }

    const std::shared_ptr<const TaskBoard> answer = read_tasks(batch);
    const TaskBoard& board = *answer;
    if (!board.queried) spdlog::warn("job {}: {}: {}", id, who, board.error);
    bool changed = false;
    std::vector<bool> finished(static_cast<std::size_t>(members));
    int done_members = 0, over = 0;
    for (int k = 0; k < members; ++k) {
      changed |= update(k, board);
      const MemberState& f = states[static_cast<std::size_t>(k)];
      finished[static_cast<std::size_t>(k)] = f.finished;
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
      // a member writes its result before its process exits: the job's record keeps the
      // scheduler's final word for every task (COMPLETED, not the RUNNING of a moment before),
      // for up to half a minute of polls
      bool all_final = true;
      for (const std::string& task : task_ids) {
        auto it = board.tasks.find(task);
        all_final = all_final && (it == board.tasks.end() || final_state(it->second.state));
      }
      if (!board.queried || all_final || ++settle_polls * options_.poll_s >= 30.0) break;
    }
    const auto wake =
        Clock::now() + std::chrono::milliseconds(static_cast<long>(options_.poll_s * 1000));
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
