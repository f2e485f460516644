// The Slurm executor: a job's ensemble members run as the tasks of one Slurm job array
// (`sbatch --array=0-(M-1)`), each task `sabodem-server --run-member JOB_DIR --member K`. What
// every batch scheduler shares (submitting once, following the tasks and their logs, copying the
// records, cancelling, following again after a restart) is BatchExecutor's; this class is
// Slurm's commands (sbatch, squeue, scancel) and its state words. The data directory must be a
// file system the server and every node share (docs/operations.md, "Running jobs on Slurm").
#pragma once

#include <set>
#include <string>
#include <vector>

#include "sabodem/server/executors/batch_executor.h"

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

class SlurmExecutor : public BatchExecutor {
 public:
  explicit SlurmExecutor(SlurmOptions options);
  std::string name() const override { return "slurm"; }

 protected:
  std::string scheduler() const override { return "Slurm"; }
  std::string batch_noun() const override { return "job array"; }
  // sbatch of the job's array (member.sbatch in the job's directory)
  Result<std::string> submit(const std::string& job_id, const std::string& dir,
                             int members) override;
  // one squeue for all of them (-r: a line per array task)
  TaskBoard query(const std::set<std::string>& batches) override;
  Status cancel(const std::string& batch) override;
  bool final_state(const std::string& state) const override { return slurm_state_final(state); }
  std::string task_id(const std::string& batch, int member) const override {
    return batch + "_" + std::to_string(member);
  }

 private:
  std::string command(const std::string& name) const;
  SlurmOptions o_;
};

}  // namespace sabodem::server
