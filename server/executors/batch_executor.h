// What every batch scheduler's executor does the same way. A job's ensemble members run as the
// tasks of one batch submission (a Slurm job array, a Kubernetes Indexed Job), each task a
// `sabodem-server --run-member JOB_DIR --member K` process writing its own logs in the data
// directory, which the server and every node share. This base:
//   - submits once, and keeps the batch's id in the job record before anything else happens, so
//     a server that stops or crashes while the tasks run follows them again when it starts;
//   - polls the scheduler with one query for every batch this server follows (64 followed jobs
//     cost the scheduler one query a poll, not 64), and reads each member's files (member.bin:
//     its result; error.txt: its failure);
//   - copies the members' records into the job's logs in member order (MemberCopier), so that
//     StreamLoads, WatchSweep, the results and the dashboard read the job as a local one;
//   - maps a task the scheduler ended without a result (cancelled, out of time or memory, a node
//     lost) to its member's failure, with the scheduler's word;
//   - cancels the batch when the user cancels the job, and leaves it running when the server
//     stops.
// A scheduler is a subclass that gives its name, its commands (submit, query, cancel), its
// task ids and which of its state words are final (SlurmExecutor; docs/architecture.md, "How to
// add an executor").
#pragma once

#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "sabodem/server/jobs/executor.h"

namespace sabodem::server {

struct JobEntry;

struct BatchOptions {
  std::string worker;   // the program tasks run (`--run-member`): this server's own binary
  int threads = 1;      // step threads a member runs on (the cores the scheduler gives a task)
  double poll_s = 1.0;  // the scheduler and the members' files are read this often
};

class BatchExecutor : public Executor {
 public:
  // What the scheduler says of the tasks of the batches this server follows.
  struct TaskState {
    std::string state, reason;
  };
  struct TaskBoard {
    std::map<std::string, TaskState> tasks;  // task id -> its state, and why
    std::set<std::string> batches;           // the batches asked about
    bool queried = false;                    // the scheduler answered
    std::string error;                       // why not
  };

  MembersOutcome run(const ExecutorJob& job) final;
  bool runs_on_without_server(const v1::Job& job) const final;
  int cores_per_member() const final { return options_.threads; }

 protected:
  explicit BatchExecutor(BatchOptions options);

  // ---- what a scheduler gives ----
  // Its name in messages ("Slurm") and the word for one submission ("job array").
  virtual std::string scheduler() const = 0;
  virtual std::string batch_noun() const = 0;
  // Submits `members` tasks for the job in `dir` (members/<k>/ made, the job's logs empty), task
  // k running `member_command(dir, K)` with K the scheduler's index variable; the batch's id.
  virtual Result<std::string> submit(const std::string& job_id, const std::string& dir,
                                     int members) = 0;
  // The state of every task of `batches`, in one query.
  virtual TaskBoard query(const std::set<std::string>& batches) = 0;
  virtual Status cancel(const std::string& batch) = 0;
  // Whether a state word means the task has ended (unknown words: still running).
  virtual bool final_state(const std::string& state) const = 0;
  // Member k's task id in the scheduler's own words ("4711_3").
  virtual std::string task_id(const std::string& batch, int member) const = 0;

  // The shell line a task runs: the worker for member `member_expr` (a shell word, "$VAR") of
  // the job in `dir`, on the member's threads.
  std::string member_command(const std::string& dir, const std::string& member_expr) const;
  const BatchOptions& options() const { return options_; }
  // The first line of a command's output, trimmed.
  static std::string first_line(const std::string& s);

 private:
  // The scheduler's word on `batch`'s tasks: one query shared by every job this server follows
  // (the same board for all of them until the next query: shared, not copied per job and poll).
  std::shared_ptr<const TaskBoard> read_tasks(const std::string& batch);
  Result<std::string> start(JobEntry& e, int members);
  // `batch` is in the shared query while its Following lives.
  class Following {
   public:
    Following(BatchExecutor& x, std::string batch);
    ~Following();
    Following(const Following&) = delete;
    Following& operator=(const Following&) = delete;

   private:
    BatchExecutor& x_;
    std::string batch_;
  };

  BatchOptions options_;
  std::mutex queue_mu_;
  std::condition_variable queue_done_;   // a query has answered
  bool querying_ = false;                // a query is under way
  std::map<std::string, int> followed_;  // batches being followed -> followers
  std::shared_ptr<const TaskBoard> queue_ = std::make_shared<TaskBoard>();
  std::chrono::steady_clock::time_point queue_at_{};
};

}  // namespace sabodem::server
