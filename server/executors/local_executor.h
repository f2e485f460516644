// The local executor: the job's members run one after another in the server's worker thread,
// written to the job's logs as they come, with a checkpoint every checkpoint_interval_s from
// which a job interrupted by a stop or a crash goes on (bitwise the run that was never
// interrupted: docs/api.md, "What survives which fault").
#pragma once

#include "sabodem/server/jobs/executor.h"

namespace sabodem::server {

class LocalExecutor : public Executor {
 public:
  std::string name() const override { return "local"; }
  MembersOutcome run(const ExecutorJob& job) override;
  // Members [first, last) of the job's ensemble (seed + member each), from its checkpoint when
  // one is stored. A Slurm task runs one member so (`sabodem-server --run-member`).
  static MembersOutcome run_members(const ExecutorJob& job, int first, int last);
};

}  // namespace sabodem::server
