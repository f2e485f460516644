// Everything a job produces, on disk as it is produced, under <data-dir>/jobs/<id>/:
//   job.pb         the Job record (state, progress, summary), replaced atomically
//   case.json      the normalized case, written once at submission (fsynced before the ack)
//   loads.log      append-only load samples (LoadSample records, CRC framed)
//   snapshots.log  append-only snapshots (SnapshotChunk records, one per snapshot)
//   results/       loads.csv, members.csv, summary.json, vtk/*.vtp, snapshots.pvd (at the end)
// A restarted server finds every job it ever accepted by listing jobs/. Only the owner may read
// any of it (directories 0700, files 0600): cases and results are a client's data.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/server/store/record_log.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

class JobFiles {
 public:
  explicit JobFiles(std::string dir) : dir_(std::move(dir)) {}
  const std::string& dir() const { return dir_; }
  std::string results_dir() const { return dir_ + "/results"; }
  // The job is about to run: results/ exists and both logs are open for appending (a torn last
  // record, never acknowledged, is cut off).
  Status open_for_writing();
  // The job is final: the writer's file descriptors close. A finished job holds none; a reader
  // opens its own view for as long as it reads.
  void close();
  bool writing() const;
  // The writer's logs (null unless open_for_writing succeeded and close was not called).
  std::shared_ptr<RecordLog> loads_writer() const;
  std::shared_ptr<RecordLog> snapshots_writer() const;
  // A log to read: the writer's while the job runs (it grows), else a read-only view opened now.
  Result<std::shared_ptr<RecordLog>> loads() const;
  Result<std::shared_ptr<RecordLog>> snapshots() const;
  // Replaces job.pb atomically; retried a few times (a full disk may have room a moment later).
  Status save_job(const v1::Job& job) const;

 private:
  Result<std::shared_ptr<RecordLog>> view(const std::shared_ptr<RecordLog>& writer,
                                          const std::string& name) const;
  std::string dir_;
  mutable std::mutex mu_;
  std::shared_ptr<RecordLog> loads_, snapshots_;
};

// What a stored job's record says, or that it could not be read.
struct StoredJob {
  v1::Job job;
  bool damaged = false;  // job.pb unreadable: job has the id (the directory) and the error
};

class JobStore {
 public:
  explicit JobStore(std::string data_dir) : data_dir_(std::move(data_dir)) {}
  Status open();  // creates the layout
  const std::string& data_dir() const { return data_dir_; }
  std::string job_dir(const std::string& id) const { return data_dir_ + "/jobs/" + id; }

  // Writes case.json and job.pb of a new job, durably, before the submission is acknowledged.
  Status create(const v1::Job& job, const std::string& case_json);
  // Every stored job, in creation order; a directory whose job.pb never landed (the submission
  // was never acknowledged) is skipped and logged, one whose job.pb cannot be parsed is DAMAGED.
  Result<std::vector<StoredJob>> load_all() const;
  Result<std::string> read_case(const std::string& id) const;
  // Removes a job's directory; returns the bytes it held.
  Result<std::uint64_t> remove(const std::string& id);
  // Bytes in regular files under a directory (a job's, or the whole store's): what it holds on
  // disk, read from the file system each time.
  static std::uint64_t bytes_under(const std::string& dir);
  std::string new_id();

 private:
  std::string data_dir_;
  std::uint64_t counter_ = 0;
};

}  // namespace sabodem::server
