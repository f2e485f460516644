// One ensemble member of a stored job, run in a process of its own: what a Slurm array task
// (or any batch system's) runs, `sabodem-server --run-member JOB_DIR --member K`. It reads the
// job's case.json, runs member K (seed + K) exactly as the local executor would, and writes
// into JOB_DIR/members/K/: loads.log and snapshots.log (the same records the local executor
// writes into the job's logs), then member.bin (its result, MemberOutcome) once it has run to
// its end, or error.txt naming why it did not. The server follows those files; the member
// needs nothing of the server but the shared directory.
#pragma once

#include <string>

namespace sabodem::server {

struct MemberWorkerOptions {
  std::string job_dir;  // .../jobs/<id>
  int member = 0;
  int threads = 0;  // step threads (0: the cores this process may run on)
};

// The member's directory below a job's: <job_dir>/members/<k>
std::string member_dir(const std::string& job_dir, int member);

// Runs the member; the process's exit code: 0 when it ran (member.bin written), 1 when it
// failed (error.txt), 2 for options that name no job or member. Never throws.
int run_member_worker(const MemberWorkerOptions& options);

}  // namespace sabodem::server
