// Runs a command (no shell: argv as given) and collects what it prints, with a time limit. The
// Slurm executor's sbatch, squeue and scancel calls.
#pragma once

#include <string>
#include <vector>

#include "sabodem/engine/core/result.h"

namespace sabodem::server {

struct ProcessResult {
  int exit_code = -1;  // the command's exit status; 128 + N when signal N ended it
  std::string out, err;
};

// Refused (kIo) when the command cannot be started or outlives `timeout_s` (it is then
// killed); its exit code, whatever it is, is the caller's to judge.
Result<ProcessResult> run_process(const std::vector<std::string>& argv, double timeout_s = 30.0);

}  // namespace sabodem::server
