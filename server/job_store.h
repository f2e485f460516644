// Everything a job produces, on disk as it is produced, under <data-dir>/jobs/<id>/:
//   job.pb         the Job record (state, progress, summary), replaced atomically
//   case.json      the normalized case, written once at submission (fsynced before the ack)
//   loads.log      append-only load samples (LoadSample records, CRC framed)
//   snapshots.log  append-only snapshots (SnapshotChunk records, one per snapshot)
//   results/       loads.csv, members.csv, summary.json, vtk/*.vtp, snapshots.pvd (at the end)
// A restarted server finds every job it ever accepted by listing jobs/.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/core/result.h"
#include "sabodem/v1/service.pb.h"
#include "server/record_log.h"

namespace sabodem::server {

class JobFiles {
 public:
  JobFiles(std::string dir, bool writable);
  const std::string& dir() const { return dir_; }
  std::string results_dir() const { return dir_ + "/results"; }
  Status open();  // opens the logs (and results/ when writable)
  RecordLog& loads() { return loads_; }
  RecordLog& snapshots() { return snapshots_; }
  Status save_job(const v1::Job& job);

 private:
  std::string dir_;
  bool writable_;
  RecordLog loads_, snapshots_;
};

class JobStore {
 public:
  explicit JobStore(std::string data_dir) : data_dir_(std::move(data_dir)) {}
  Status open();  // creates the layout
  const std::string& data_dir() const { return data_dir_; }
  std::string job_dir(const std::string& id) const { return data_dir_ + "/jobs/" + id; }

  // Writes case.json and job.pb of a new job, durably, before the submission is acknowledged.
  Status create(const v1::Job& job, const std::string& case_json);
  // Every stored job (their job.pb), in creation order.
  Result<std::vector<v1::Job>> load_all() const;
  Result<std::string> read_case(const std::string& id) const;
  std::string new_id();

 private:
  std::string data_dir_;
  std::uint64_t counter_ = 0;
};

}  // namespace sabodem::server
