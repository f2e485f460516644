#include "server/job_store.h"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <system_error>

namespace sabodem::server {
namespace fs = std::filesystem;

JobFiles::JobFiles(std::string dir, bool writable) : dir_(std::move(dir)), writable_(writable) {}

Status JobFiles::open() {
  if (writable_) {
    std::error_code ec;
    fs::create_directories(results_dir(), ec);
    if (ec)
      return Error{ErrorCode::kIo, "cannot create " + results_dir() + ": " + ec.message(), ""};
  }
  if (Status s = loads_.open(dir_ + "/loads.log", writable_); !s) return s;
  return snapshots_.open(dir_ + "/snapshots.log", writable_);
}

Status JobFiles::save_job(const v1::Job& job) {
  return write_file_atomic(dir_ + "/job.pb", job.SerializeAsString());
}

Status JobStore::open() {
  std::error_code ec;
  fs::create_directories(data_dir_ + "/jobs", ec);
  if (ec) return Error{ErrorCode::kIo, "cannot create " + data_dir_ + "/jobs: " + ec.message(), ""};
  return {};
}

std::string JobStore::new_id() {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  // time-ordered, unique within this process; a restart sees the clock moved on
  for (;;) {
    const std::string id = "job-" + std::to_string(ms) + "-" + std::to_string(counter_++);
    if (!fs::exists(job_dir(id))) return id;
  }
}

Status JobStore::create(const v1::Job& job, const std::string& case_json) {
  const std::string dir = job_dir(job.id());
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Error{ErrorCode::kIo, "cannot create " + dir + ": " + ec.message(), ""};
  if (Status s = write_file_atomic(dir + "/case.json", case_json); !s) return s;
  return write_file_atomic(dir + "/job.pb", job.SerializeAsString());
}

Result<std::vector<v1::Job>> JobStore::load_all() const {
  std::vector<v1::Job> jobs;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(data_dir_ + "/jobs", ec)) {
    if (!entry.is_directory()) continue;
    auto text = read_file(entry.path().string() + "/job.pb");
    if (!text) continue;  // a directory whose job.pb never landed: the job was never acknowledged
    v1::Job job;
    if (!job.ParseFromString(*text)) continue;
    jobs.push_back(std::move(job));
  }
  if (ec) return Error{ErrorCode::kIo, "cannot list " + data_dir_ + "/jobs: " + ec.message(), ""};
  std::sort(jobs.begin(), jobs.end(), [](const v1::Job& a, const v1::Job& b) {
    if (a.created().seconds() != b.created().seconds())
      return a.created().seconds() < b.created().seconds();
    if (a.created().nanos() != b.created().nanos())
      return a.created().nanos() < b.created().nanos();
    return a.id() < b.id();
  });
  return jobs;
}

Result<std::string> JobStore::read_case(const std::string& id) const {
  return read_file(job_dir(id) + "/case.json");
}

}  // namespace sabodem::server
