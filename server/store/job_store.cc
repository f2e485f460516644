#include "sabodem/server/store/job_store.h"

#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <system_error>
#include <thread>

#include "sabodem/server/case/case_mapping.h"

namespace sabodem::server {
namespace fs = std::filesystem;

namespace {

Status make_private_dirs(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Error{ErrorCode::kIo, "cannot create " + dir + ": " + ec.message(), ""};
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::replace, ec);
  return {};
}

}  // namespace

Status JobFiles::open_for_writing() {
  if (Status s = make_private_dirs(results_dir()); !s) return s;
  auto loads = std::make_shared<RecordLog>();
  auto snaps = std::make_shared<RecordLog>();
  if (Status s = loads->open(dir_ + "/loads.log", true); !s) return s;
  if (Status s = snaps->open(dir_ + "/snapshots.log", true); !s) return s;
  std::lock_guard<std::mutex> lock(mu_);
  loads_ = std::move(loads);
  snapshots_ = std::move(snaps);
  return {};
}

void JobFiles::close() {
  std::lock_guard<std::mutex> lock(mu_);
  loads_.reset();
  snapshots_.reset();
}

bool JobFiles::writing() const {
  std::lock_guard<std::mutex> lock(mu_);
  return loads_ != nullptr;
}

std::shared_ptr<RecordLog> JobFiles::loads_writer() const {
  std::lock_guard<std::mutex> lock(mu_);
  return loads_;
}

std::shared_ptr<RecordLog> JobFiles::snapshots_writer() const {
  std::lock_guard<std::mutex> lock(mu_);
  return snapshots_;
}

Result<std::shared_ptr<RecordLog>> JobFiles::view(const std::shared_ptr<RecordLog>& writer,
                                                  const std::string& name) const {
  if (writer) return writer;
  auto log = std::make_shared<RecordLog>();
  if (Status s = log->open(dir_ + "/" + name, false); !s) return s.error();
  return log;
}

Result<std::shared_ptr<RecordLog>> JobFiles::loads() const {
  return view(loads_writer(), "loads.log");
}

Result<std::shared_ptr<RecordLog>> JobFiles::snapshots() const {
  return view(snapshots_writer(), "snapshots.log");
}

Status JobFiles::save_job(const v1::Job& job) const {
  const std::string bytes = job.SerializeAsString();
  Status s;
  for (int attempt = 0; attempt < 3; ++attempt) {
    if (attempt > 0) std::this_thread::sleep_for(std::chrono::milliseconds(50 * attempt));
    s = write_file_atomic(dir_ + "/job.pb", bytes);
    if (s) return s;
  }
  return s;
}

Status JobStore::open() {
  if (Status s = make_private_dirs(data_dir_ + "/jobs"); !s) return s;
  // removals a crash cut short
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(data_dir_, ec))
    if (entry.path().filename().string().rfind("trash-", 0) == 0) fs::remove_all(entry.path(), ec);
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
  if (Status s = make_private_dirs(dir); !s) return s;
  if (Status s = write_file_atomic(dir + "/case.json", case_json); !s) return s;
  return write_file_atomic(dir + "/job.pb", job.SerializeAsString());
}

Result<std::vector<StoredJob>> JobStore::load_all() const {
  std::vector<StoredJob> jobs;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(data_dir_ + "/jobs", ec)) {
    std::error_code kind;
    if (!entry.is_directory(kind)) continue;
    const std::string id = entry.path().filename().string();
    const std::string pb = entry.path().string() + "/job.pb";
    if (!fs::exists(pb, kind)) {
      // created but never acknowledged (the server died between case.json and job.pb)
      spdlog::warn("job store: {} has no job.pb (never acknowledged); skipped", id);
      continue;
    }
    StoredJob s;
    auto text = read_file(pb);
    if (text && s.job.ParseFromString(*text) && s.job.id() == id) {
      jobs.push_back(std::move(s));
      continue;
    }
    // what can still be said about it: its id, when it was made, its name if case.json reads
    s = StoredJob{};
    s.damaged = true;
    s.job.set_id(id);
    s.job.set_state(v1::DAMAGED);
    s.job.set_error(!text ? "job.pb cannot be read: " + text.error().message
                          : "job.pb is damaged (not a sabodem.v1.Job record of this job)");
    std::error_code t;
    const auto mtime = fs::last_write_time(entry.path(), t);
    if (!t) {
      const auto sys = std::chrono::time_point_cast<std::chrono::nanoseconds>(
          mtime - fs::file_time_type::clock::now() + std::chrono::system_clock::now());
      const auto ns = sys.time_since_epoch().count();
      s.job.mutable_created()->set_seconds(ns / 1000000000);
      s.job.mutable_created()->set_nanos(static_cast<int>(ns % 1000000000));
    }
    if (auto c = read_case(id); c)
      if (auto parsed = parse_case_json(*c); parsed) s.job.set_name(parsed->name());
    spdlog::error("job store: job {} is DAMAGED: {}", id, s.job.error());
    jobs.push_back(std::move(s));
  }
  if (ec) return Error{ErrorCode::kIo, "cannot list " + data_dir_ + "/jobs: " + ec.message(), ""};
  std::sort(jobs.begin(), jobs.end(), [](const StoredJob& x, const StoredJob& y) {
    const v1::Job &a = x.job, &b = y.job;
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

std::uint64_t JobStore::bytes_under(const std::string& dir) {
  std::uint64_t bytes = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    std::error_code k;
    if (it->is_regular_file(k)) bytes += it->file_size(k);
  }
  return bytes;
}

Result<std::uint64_t> JobStore::remove(const std::string& id) {
  const std::string dir = job_dir(id);
  const std::uint64_t bytes = bytes_under(dir);
  std::error_code ec;
  // rename first: a crash halfway through the removal leaves no half job under jobs/
  const std::string trash = data_dir_ + "/trash-" + id;
  fs::rename(dir, trash, ec);
  if (ec) return Error{ErrorCode::kIo, "cannot remove " + dir + ": " + ec.message(), ""};
  fs::remove_all(trash, ec);
  if (ec) spdlog::warn("job store: {} left behind: {}", trash, ec.message());
  return bytes;
}

}  // namespace sabodem::server
