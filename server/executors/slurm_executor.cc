#include "sabodem/server/executors/slurm_executor.h"

#include <sstream>

#include "sabodem/server/executors/subprocess.h"
#include "sabodem/server/store/record_log.h"

namespace sabodem::server {
namespace {

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

}  // namespace

bool slurm_state_final(const std::string& s) {
  static const char* kFinal[] = {"COMPLETED", "FAILED",       "CANCELLED",     "TIMEOUT",
                                 "NODE_FAIL", "PREEMPTED",    "OUT_OF_MEMORY", "BOOT_FAIL",
                                 "DEADLINE",  "SPECIAL_EXIT", "REVOKED"};
  for (const char* f : kFinal)
    if (s.rfind(f, 0) == 0) return true;  // "CANCELLED by 0" as sacct writes it
  return false;
}

Result<std::vector<std::string>> read_sbatch_args(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  std::vector<std::string> out;
  std::istringstream in(*text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    line = trimmed(line);
    if (line.empty() || line[0] == '#') continue;
    for (const char* own : {"--array", "--output", "--error", "--job-name", "--parsable", "--wrap",
                            "-a", "-o", "-e", "-J"}) {
      const std::string o = own;
      if (line == o || line.rfind(o + "=", 0) == 0 || (o.size() == 2 && line.rfind(o, 0) == 0))
        return Error{ErrorCode::kInvalidArgument,
                     path + " line " + std::to_string(n) + ": " + o +
                         " is set by the Slurm executor itself (it follows its tasks by them)",
                     "slurm-sbatch-args"};
    }
    out.push_back(line);
  }
  return out;
}

SlurmExecutor::SlurmExecutor(SlurmOptions options)
    : BatchExecutor({options.worker, options.cpus_per_task, options.poll_s}),
      o_(std::move(options)) {}

std::string SlurmExecutor::command(const std::string& name) const {
  return o_.bin_dir.empty() ? name : o_.bin_dir + "/" + name;
}

Result<std::string> SlurmExecutor::submit(const std::string& job_id, const std::string& dir,
                                          int members) {
  const std::string script_path = dir + "/member.sbatch";
  const std::string script = "#!/bin/sh\n# one ensemble member of sabodem job " + job_id +
                             " (written by sabodem-server)\nexec " +
                             member_command(dir, "\"$SLURM_ARRAY_TASK_ID\"") + "\n";
  if (Status s = write_file_atomic(script_path, script); !s) return s.error();
  std::vector<std::string> argv = {command("sbatch"),
                                   "--parsable",
                                   "--array=0-" + std::to_string(members - 1),
                                   "--job-name=sabodem-" + job_id,
                                   "--output=" + dir + "/members/%a/slurm.out",
                                   "--chdir=" + dir,
                                   "--cpus-per-task=" + std::to_string(o_.cpus_per_task)};
  if (!o_.partition.empty()) argv.push_back("--partition=" + o_.partition);
  if (!o_.account.empty()) argv.push_back("--account=" + o_.account);
  if (!o_.time.empty()) argv.push_back("--time=" + o_.time);
  for (const std::string& a : o_.extra_args) argv.push_back(a);
  argv.push_back(script_path);
  auto r = run_process(argv);
  if (!r) return Error{ErrorCode::kInternal, "sbatch: " + r.error().message, ""};
  if (r->exit_code != 0)
    return Error{
        ErrorCode::kInternal,
        "sbatch refused the job (exit " + std::to_string(r->exit_code) + "): " + first_line(r->err),
        ""};
  std::string batch = first_line(r->out);
  batch = batch.substr(0, batch.find(';'));  // "4711;cluster" on a multi-cluster setup
  if (batch.empty()) return Error{ErrorCode::kInternal, "sbatch printed no job id: " + r->out, ""};
  return batch;
}

BatchExecutor::TaskBoard SlurmExecutor::query(const std::set<std::string>& batches) {
  std::string ids;
  for (const std::string& b : batches) ids += (ids.empty() ? "" : ",") + b;
  TaskBoard board;
  auto q = run_process({command("squeue"), "-h", "-r", "--states=all", "-j", ids, "-o", "%i|%T|%r"},
                       30.0);
  // squeue asked for one array Slurm has forgotten (purged after MinJobAge) exits 1 with
  // "Invalid job id specified": an answer, that it knows no such task
  const bool forgotten =
      q && q->exit_code != 0 && q->err.find("Invalid job id") != std::string::npos;
  board.queried = q && (q->exit_code == 0 || forgotten);
  if (board.queried) {
    std::istringstream in(q->out);
    std::string line;
    while (std::getline(in, line)) {
      const auto a = line.find('|'), b = line.find('|', a + 1);
      if (a == std::string::npos || b == std::string::npos) continue;
      board.tasks[trimmed(line.substr(0, a))] = {trimmed(line.substr(a + 1, b - a - 1)),
                                                 trimmed(line.substr(b + 1))};
    }
  } else {
    board.error = "squeue: " + (q ? first_line(q->err) : std::string(q.error().message));
  }
  return board;
}

Status SlurmExecutor::cancel(const std::string& batch) {
  auto r = run_process({command("scancel"), batch});
  if (!r) return Error{ErrorCode::kInternal, "scancel: " + r.error().message, ""};
  if (r->exit_code != 0) return Error{ErrorCode::kInternal, "scancel: " + first_line(r->err), ""};
  return {};
}

}  // namespace sabodem::server
