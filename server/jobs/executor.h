// Where a job's ensemble members run. JobManager keeps the queue, aggregates the members'
// results into the job's summary and exports its files; an Executor runs the members and writes
// their records into the job's logs (loads.log, snapshots.log), in member order, so that every
// stream and every result reads them the same whichever executor ran them.
//
//   local: the server's own worker threads (LocalExecutor), the members one after another;
//   slurm: one Slurm array task per member (SlurmExecutor), each a `sabodem-server --run-member`
//          process writing its own logs in the shared data directory, copied into the job's.
//
// A third (a Kubernetes Indexed Job) is one more class: it runs `--run-member` the same way.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "sabodem/server/jobs/ensemble_summary.h"
#include "sabodem/server/store/job_checkpoint.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

struct JobEntry;
struct ServerLimits;

// What a job gives its executor.
struct ExecutorJob {
  std::shared_ptr<JobEntry> entry;  // its record, files, settings, cancel flag
  std::string case_text;            // case.json as stored (the checkpoints' fingerprint)
  int members = 1;                  // ensemble members
  int threads = 1;                  // step threads a member may use (the core budget)
  const ServerLimits* limits = nullptr;
  const std::atomic<bool>* stopping = nullptr;  // the server stops (cancel is not the user's)
};

// How the members ended. SUCCEEDED: every member ran and `done` holds their results in member
// order; anything else ends the job in that state with `error`.
struct MembersOutcome {
  v1::JobState state = v1::SUCCEEDED;
  std::string error;
  bool resume_on_start = false;  // INTERRUPTED by a server stop: taken up again at start
  std::vector<MemberResult> done;
  RunFacts facts;  // all but wall_s, which the job measures
};

class Executor {
 public:
  virtual ~Executor() = default;
  // "local", "slurm" (ServerInfo.executor)
  virtual std::string name() const = 0;
  // Runs the job's members (from its checkpoint, or where they stand) to their end. Returns
  // early when the job's cancel flag is set: CANCELLED, or INTERRUPTED when the server stops.
  virtual MembersOutcome run(const ExecutorJob& job) = 0;
  // A job the server found RUNNING at start: true when its members run on without the server
  // (Slurm tasks) and run() follows them again, rather than a crash to resume from.
  virtual bool runs_on_without_server(const v1::Job& job) const {
    (void)job;
    return false;
  }
  // The cores a member runs on when the executor, not this server, decides (Slurm's
  // --cpus-per-task); 0: the server's own core budget (ServerInfo.cores_per_job).
  virtual int cores_per_member() const { return 0; }
};

}  // namespace sabodem::server
