// One job as the server holds it (JobEntry), and the limits every job is held to
// (ServerLimits): what the job manager, the executors, the followers and the API share, without
// the manager itself.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>

#include "sabodem/engine/scene/case_settings.h"
#include "sabodem/server/store/job_store.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

struct ServerLimits {
  std::size_t max_queue = 16;                   // queued jobs; more is RESOURCE_EXHAUSTED
  std::size_t max_elements = 200000;            // boulders + structure elements per case
  std::int64_t max_steps = 200000000;           // time steps per job (all ensemble members)
  double max_wall_s = 24 * 3600.0;              // per job
  std::uint64_t max_output_bytes = 8ull << 30;  // stored samples and snapshots per job
  std::int64_t max_snapshots = 10000;           // snapshots per job
  std::int64_t max_checkpoints = 10000;  // checkpoints per job (each costs ~ a step per body)
  std::uint64_t max_memory_bytes = 8ull << 30;  // the engine's estimate per job
  int cores = 0;  // cores the jobs share; 0: those this process may run on
  // retention of finished jobs (0: no limit): the newest keep_jobs, none older than keep_days
  std::size_t keep_jobs = 0;
  double keep_days = 0.0;
  // Jobs the server was running when it stopped or crashed go on from their checkpoint when it
  // starts again; one that was running at more than max_crashes crashes stays INTERRUPTED.
  bool resume_on_start = true;
  int max_crashes = 3;
};

// One job as the server holds it: the record, its files, and a condition variable that streams
// wait on. `version` grows with every change a watcher should see.
struct JobEntry {
  std::mutex mu;
  std::condition_variable changed;
  v1::Job job;
  std::uint64_t version = 0;
  std::unique_ptr<JobFiles> files;
  std::atomic<bool> cancel{false};
  CaseSettings settings;
  int ensemble_members = 1;
  bool unsaved = false;  // job.pb could not be written; retried until it is

  v1::Job snapshot() {
    std::lock_guard<std::mutex> lock(mu);
    return job;
  }
  bool finished() {
    std::lock_guard<std::mutex> lock(mu);
    return is_final(job.state());
  }
  static bool is_final(v1::JobState s) {
    return s == v1::SUCCEEDED || s == v1::FAILED || s == v1::CANCELLED || s == v1::INTERRUPTED ||
           s == v1::DAMAGED;
  }
};

}  // namespace sabodem::server
