// Design sweeps: a base case and variations of its fields, each point run as a job of the job
// manager (an ensemble when the case says so). The sweep owns no simulation: it validates every
// point before any runs, feeds points to the job queue as it has room (a sweep takes at most
// half the queue, so single jobs still find room beside it), and reads its points' state from
// their jobs. Stored under <data-dir>/sweeps/<id>/: spec.pb (what was submitted, its base a case
// message) and sweep.pb (points, their jobs, and at the end their final figures), both replaced
// atomically; a restarted server finds them there and goes on feeding.
#pragma once

#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/server/jobs/job_manager.h"
#include "sabodem/server/store/job_store.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

class SweepManager {
 public:
  SweepManager(JobManager& jobs, JobStore& store);
  ~SweepManager();
  Status start();  // loads the stored sweeps; starts feeding
  void stop();

  static bool is_sweep_id(const std::string& id) { return id.rfind("sweep-", 0) == 0; }

  // Validates every point (violations name the point, its variation and the field); when
  // validate_only, answers the points with their estimates and stores nothing. Idempotent on
  // request_id: the same id and spec return that sweep; the same id with another spec is
  // ALREADY_EXISTS.
  Result<v1::Sweep> submit(const std::string& request_id, const v1::SweepSpec& spec,
                           bool validate_only, std::vector<Violation>* violations);
  // The sweep as it is now: each point's state, progress and figures from its job.
  Result<v1::Sweep> get(const std::string& id);
  std::vector<v1::Sweep> list();
  // Cancels the points' jobs; points not yet queued never start.
  Result<v1::Sweep> cancel(const std::string& id);
  // Waits until something may have changed (a point fed, the sweep cancelled) or the timeout.
  void wait_for_change(std::chrono::milliseconds timeout);

 private:
  struct Entry {
    v1::SweepSpec spec;           // as stored: base as a case message
    v1::Sweep record;             // the stored record (no live progress)
    std::vector<v1::Case> cases;  // by point
    bool cancel = false;
    bool final = false;
    // The point whose job the feeder is submitting with mu_ let go (-1: none). It has no job id
    // yet but is not waiting either: live() must not call it cancelled, or a cancelled sweep
    // could read CANCELLED while the job being submitted for it is about to start.
    int submitting = -1;
  };
  v1::Sweep live(const Entry& e);  // mu_ held
  // The sweep an earlier submission with this request id made (mu_ held): nothing for a new id,
  // that sweep for the same spec (`print`), ALREADY_EXISTS for another.
  std::optional<Result<v1::Sweep>> same_request(const std::string& request_id,
                                                const std::string& print);
  void feed();       // the feeder thread
  bool feed_once();  // mu_ held; true when a record changed
  // A cancelled sweep's jobs that have not ended cancelled, again each round: a crash may have
  // lost the first cancel (mu_ held).
  void carry_out_cancel(Entry& e);
  // At load: the jobs of points submitted just before a crash, which sweep.pb never recorded,
  // found by their request ids and recorded, so every later step sees them as any point's job.
  void adopt_unrecorded_jobs(Entry& e);
  Status save(const Entry& e) const;
  std::string dir_of(const std::string& id) const;

  JobManager& jobs_;
  JobStore& store_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::map<std::string, std::unique_ptr<Entry>> sweeps_;
  std::vector<std::string> order_;
  std::map<std::string, std::string> by_request_;
  std::thread feeder_;
  bool stopping_ = false;
  std::uint64_t counter_ = 0;
};

}  // namespace sabodem::server
