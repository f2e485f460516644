// The Slurm executor: a job's ensemble members run as the tasks of one Slurm job array
// (`sbatch --array=0-(M-1)`), each task `sabodem-server --run-member JOB_DIR --member K` writing
// its own logs in the data directory, which must be a file system the server and every node
// share (docs/operations.md, "Running jobs on Slurm"). The server follows those logs and copies
// their records into the job's, in member order, so that StreamLoads, WatchSweep, results and
// the dashboard read a Slurm job as they read a local one; it maps Slurm's task states onto the
// job's and cancels with scancel. The tasks run on when the server stops or crashes: the job
// record holds the array's id, and the server follows the tasks again when it starts.
#pragma once

#include <algorithm>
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

struct SlurmOptions {
  std::string partition, account, time;  // sbatch --partition, --account, --time ("" : Slurm's)
  int cpus_per_task = 1;                 // sbatch --cpus-per-task; the member's step threads
  std::vector<std::string> extra_args;   // more sbatch arguments (--slurm-sbatch-args FILE)
  std::string worker;   // the program tasks run (`--run-member`): this server's own binary
  double poll_s = 1.0;  // squeue and the members' logs are read this often
  std::string bin_dir;  // where sbatch, squeue, scancel are ("": on PATH)
};

// Reads --slurm-sbatch-args FILE: one argument a line, blank lines and # comments skipped.
// Refused: an unreadable file, or an argument the executor sets itself (--array, --output,
// --job-name, --parsable, --wrap), which would break how it follows its tasks.
Result<std::vector<std::string>> read_sbatch_args(const std::string& path);

// Slurm's word for a task's state, as the job sees it: still to run or running (false), or
// ended (true). Unknown words count as running (a newer Slurm's).
bool slurm_state_final(const std::string& state);

class SlurmExecutor : public Executor {
 public:
  explicit SlurmExecutor(SlurmOptions options);
  std::string name() const override { return "slurm"; }
  MembersOutcome run(const ExecutorJob& job) override;
  bool runs_on_without_server(const v1::Job& job) const override;
  int cores_per_member() const override { return std::max(1, o_.cpus_per_task); }

  // What squeue says of the tasks of the arrays this server follows.
  struct TaskState {
    std::string state, reason;
  };
  struct TaskBoard {
    std::map<std::string, TaskState> tasks;  // task id (4711_0) -> state, reason
    std::set<std::string> batches;           // the arrays asked about
    bool queried = false;                    // squeue answered
    std::string error;                       // why not
  };

 private:
  std::string command(const std::string& name) const;
  // sbatch of the job's array (members/, member.sbatch); the array's id.
  Result<std::string> submit_array(JobEntry& e, int members) const;
  // squeue's word on `batch`'s tasks: one query shared by every job this server follows (the
  // same board for all of them until the next query: shared, not copied per job and poll).
  std::shared_ptr<const TaskBoard> read_tasks(const std::string& batch);
  // `batch` is in the shared query while its Following lives.
  class Following {
   public:
    Following(SlurmExecutor& x, std::string batch);
    ~Following();
    Following(const Following&) = delete;
    Following& operator=(const Following&) = delete;

   private:
    SlurmExecutor& x_;
    std::string batch_;
  };

  SlurmOptions o_;
  std::mutex queue_mu_;
  std::condition_variable queue_done_;   // a query has answered
  bool querying_ = false;                // a squeue is under way
  std::map<std::string, int> followed_;  // arrays being followed -> followers
  std::shared_ptr<const TaskBoard> queue_ = std::make_shared<TaskBoard>();
  std::chrono::steady_clock::time_point queue_at_{};
};

}  // namespace sabodem::server
