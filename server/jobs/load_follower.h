// A job's load samples read in order from a sequence number, for as long as the job runs: the
// writer's log while it writes (a view opened while the job was queued would not see what the
// writer adds later), and once the job is final a read-only view opened after its end (a job
// that ran and ended between two reads is never missed). StreamLoads follows one
// job with it, WatchSweep every point of a sweep.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/server/jobs/job.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

class LoadFollower {
 public:
  static Result<LoadFollower> open(std::shared_ptr<JobEntry> job, std::size_t from_seq);
  // At most `max` samples from the position on (none: nothing new yet); kIo on a record that
  // does not parse (the streams answer DATA_LOSS).
  Result<std::vector<v1::LoadSample>> next(std::size_t max, bool with_members);
  std::size_t position() const { return next_; }
  // Every sample the log holds has been read.
  bool at_end() const { return next_ >= held_->size(); }

 private:
  std::shared_ptr<JobEntry> job_;
  std::shared_ptr<RecordLog> held_;
  std::size_t next_ = 0;
  bool complete_ = false;  // held_ was opened after the job ended: it holds every record
};

}  // namespace sabodem::server
