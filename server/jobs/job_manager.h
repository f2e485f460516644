// Jobs: a bounded queue, a pool of worker threads that run the engine, cancellation, per-job
// limits. RPC handlers never run a simulation step: they enqueue, read the store, or wait on a
// job's condition variable for news.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sabodem/engine/scene/case_settings.h"
#include "sabodem/server/case/case_mapping.h"
#include "sabodem/server/jobs/executor.h"
#include "sabodem/server/jobs/job.h"
#include "sabodem/server/jobs/wall_time_model.h"
#include "sabodem/server/store/job_store.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem {
struct Scene;
}

namespace sabodem::server {

// What a run of this scene would be: elements, time step and its limit, steps, samples, memory,
// design loads (ValidateCase's estimate and every job's).
void fill_estimate(const Scene& scene, const CaseSettings& c, int members, v1::RunEstimate* est);
// The counts a run implies, in double so that an absurd case shows as a huge (or infinite)
// number to refuse, never as a wrapped integer.
struct Derived {
  double steps = 0, samples = 0, snapshots = 0, stored_bytes = 0, checkpoints = 0;
};
Derived derive(const Scene& scene, const CaseSettings& c, int members);

// What a case becomes before it is accepted: its settings, the job record's estimate and
// members, and every reason to refuse it.
struct Plan {
  CaseSettings settings;
  v1::Job job;
  int members = 1;
  std::vector<Violation> violations;  // INVALID_ARGUMENT
  std::vector<Error> limits;          // RESOURCE_EXHAUSTED: fine as a case, too big here
};

class JobManager {
 public:
  // `executor` runs the jobs' members (the runtime gives it: LocalExecutor, the server's worker
  // threads, or a cluster's; the manager never builds one, so jobs/ stays below executors/).
  JobManager(JobStore& store, ServerLimits limits, int workers, std::unique_ptr<Executor> executor);
  ~JobManager();

  // Loads every stored job (running ones become INTERRUPTED, queued ones queue again) and
  // starts the workers.
  Status start();
  // Stops the workers; running jobs end as INTERRUPTED (the server stopped while they ran).
  void stop();

  struct Submitted {
    v1::Job job;
    bool existing = false;  // the request id was seen before
  };
  // Every check a case must pass, and the estimate of its run (ValidateCase and SubmitCase).
  Plan plan(const v1::Case& c) const;
  // Queues a case. Refused: the plan's violations (in *violations) or limits, a full queue, or a
  // request id already used for a different case (ALREADY_EXISTS naming that job).
  Result<Submitted> submit(const std::string& request_id, const v1::Case& c,
                           std::vector<Violation>* violations = nullptr);
  // Removes a finished job and its files (FAILED_PRECONDITION while queued or running).
  Result<std::uint64_t> remove(const std::string& id);
  std::shared_ptr<JobEntry> find(const std::string& id);
  // The job a submission with this request id made (nullptr: none, or it was removed). A sweep
  // finds here the job it submitted for a point when a crash came before it stored the job's id.
  std::shared_ptr<JobEntry> find_by_request(const std::string& request_id);
  std::vector<std::shared_ptr<JobEntry>> list();
  Result<v1::Job> cancel(const std::string& id);
  // Queues an INTERRUPTED job again (FAILED_PRECONDITION otherwise; RESOURCE_EXHAUSTED when the
  // queue is full): it goes on from its checkpoint.
  Result<v1::Job> resume(const std::string& id);
  const ServerLimits& limits() const { return limits_; }
  int workers() const { return workers_; }
  // Each running job's core budget: the cores over the workers, at least one. A job's
  // numerics.threads 0 takes the budget, a larger request is held to it (the step's threads
  // spin between phases: more threads than cores stall every step, and no result depends on
  // the count).
  int core_budget() const;
  void apply_core_budget(CaseSettings& settings) const;
  JobStore& store() { return store_; }
  const Executor& executor() const { return *executor_; }

  // What the metrics endpoint shows: jobs by state, the queue, and the simulation speed of the
  // running jobs (the sum of their steps per second).
  struct Stats {
    std::map<v1::JobState, int> by_state;
    std::size_t queued = 0;
    double steps_per_s = 0;
  };
  Stats stats();
  std::size_t queued();  // jobs waiting for a worker

 private:
  void worker();
  // A job from the queue to its final state: its members on the executor, then its results.
  void run(const std::shared_ptr<JobEntry>& e);
  // The ensemble's summary and the result files (results/) of a job whose members all ran.
  void export_results(const std::shared_ptr<JobEntry>& e, const ExecutorJob& job,
                      const MembersOutcome& ran);
  void finish(const std::shared_ptr<JobEntry>& e, v1::JobState state, const std::string& error);
  void save(JobEntry& e);  // e.mu held
  void retry_unsaved();
  void enforce_retention();

  JobStore& store_;
  ServerLimits limits_;
  std::unique_ptr<Executor> executor_;
  WallTimeModel wall_model_;  // the estimates' correction, from the jobs finished here
  int workers_;
  std::mutex mu_;
  std::condition_variable queue_cv_;
  std::deque<std::shared_ptr<JobEntry>> queue_;
  std::map<std::string, std::shared_ptr<JobEntry>> jobs_;  // by id
  std::vector<std::string> order_;                         // creation order
  std::map<std::string, std::string> by_request_;          // request id -> job id
  std::vector<std::thread> threads_;
  std::atomic<bool> stopping_{false};  // read by running jobs without mu_
};

}  // namespace sabodem::server
