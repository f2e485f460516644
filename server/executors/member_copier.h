// The Slurm executor's copier: a job's members write their own logs (members/<k>/loads.log,
// member 0 also snapshots.log) in their own processes; the copier follows them and appends their
// records to the job's logs in member order (member k after member k-1 has finished, each load
// sample re-sequenced to the job's count), so that every reader of a job sees one log whichever
// executor ran it. A member's log is followed incrementally (RecordLog::refresh: each poll reads
// its new bytes only) and read once whole, past any damage, when its member has finished.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/server/store/record_log.h"

namespace sabodem::server {

class MemberCopier {
 public:
  // `loads`, `snapshots`: the job's own logs, open for writing.
  MemberCopier(std::string job_dir, int members, std::shared_ptr<RecordLog> loads,
               std::shared_ptr<RecordLog> snapshots);

  // Copies what the members have written since the last call. `finished[k]`: member k wrote its
  // result, so its logs are whole. The first call after a server restart first finds where the
  // job's logs stand (what was copied before: members wholly, then part of one). Returns whether
  // anything was copied; an error is the job's failure.
  Result<bool> copy(const std::vector<bool>& finished);

  int member() const { return member_; }     // being copied; the member count when all are
  double last_t() const { return last_t_; }  // sim time of the last sample copied

 private:
  // Member k's loads.log (k = -1: member 0's snapshots.log), brought up to date.
  Result<RecordLog*> input(int k, bool finished);

  std::string dir_;
  int members_;
  std::shared_ptr<RecordLog> loads_, snapshots_;
  struct Input {
    std::unique_ptr<RecordLog> log;
    bool whole = false;  // read whole (past damage) after its member finished
  };
  std::vector<Input> loads_in_;
  Input snapshots_in_;
  bool positioned_ = false;
  int member_ = 0;          // members before it are copied wholly
  std::size_t copied_ = 0;  // records of member_'s log copied
  std::size_t snapshots_copied_ = 0;
  double last_t_ = 0.0;
};

}  // namespace sabodem::server
