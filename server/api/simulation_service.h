// The gRPC handlers of sabodem.v1.Simulation. Thin: they validate, enqueue, read the job store
// and wait on a job's condition variable; no simulation step ever runs on an RPC thread. A slow
// or vanished reader only holds its own handler thread: the engine writes to the store and
// notifies, it never waits for a stream.
#pragma once

#include <map>
#include <mutex>

#include <atomic>
#include <string>

#include "sabodem/server/jobs/job_manager.h"
#include "sabodem/server/sweeps/sweep_manager.h"
#include "sabodem/v1/service.grpc.pb.h"

namespace sabodem::server {

struct ServiceOptions {
  std::string bearer_token;                         // empty: no authentication
  std::size_t max_snapshot_chunk_bytes = 1u << 20;  // well under the 4 MiB message limit
  int max_load_batch = 1000;
  // Open streams (WatchJob, StreamLoads, StreamSnapshots, DownloadResult) in all and per client
  // address. Each holds a thread of the server's pool while open; the pool is sized above the
  // budget so that unary calls are always served.
  int max_streams = 128;
  int max_streams_per_client = 32;
};

class SimulationService final : public v1::Simulation::Service {
 public:
  SimulationService(JobManager& jobs, SweepManager& sweeps, ServiceOptions options);
  // Ends every open stream (server shutdown).
  void shutdown() { shutting_down_ = true; }
  int open_streams();  // the metrics endpoint's gauge

  grpc::Status ValidateCase(grpc::ServerContext*, const v1::ValidateCaseRequest*,
                            v1::ValidateCaseResponse*) override;
  grpc::Status SubmitCase(grpc::ServerContext*, const v1::SubmitCaseRequest*, v1::Job*) override;
  grpc::Status GetJob(grpc::ServerContext*, const v1::GetJobRequest*, v1::Job*) override;
  grpc::Status ListJobs(grpc::ServerContext*, const v1::ListJobsRequest*,
                        v1::ListJobsResponse*) override;
  grpc::Status CancelJob(grpc::ServerContext*, const v1::CancelJobRequest*, v1::Job*) override;
  grpc::Status DeleteJob(grpc::ServerContext*, const v1::DeleteJobRequest*,
                         v1::DeleteJobResponse*) override;
  grpc::Status ResumeJob(grpc::ServerContext*, const v1::ResumeJobRequest*, v1::Job*) override;
  grpc::Status GetServerInfo(grpc::ServerContext*, const v1::GetServerInfoRequest*,
                             v1::ServerInfo*) override;
  grpc::Status WatchJob(grpc::ServerContext*, const v1::WatchJobRequest*,
                        grpc::ServerWriter<v1::JobEvent>*) override;
  grpc::Status StreamLoads(grpc::ServerContext*, const v1::StreamLoadsRequest*,
                           grpc::ServerWriter<v1::LoadBatch>*) override;
  grpc::Status StreamSnapshots(grpc::ServerContext*, const v1::StreamSnapshotsRequest*,
                               grpc::ServerWriter<v1::SnapshotChunk>*) override;
  grpc::Status DownloadResult(grpc::ServerContext*, const v1::DownloadResultRequest*,
                              grpc::ServerWriter<v1::FileChunk>*) override;
  grpc::Status SubmitSweep(grpc::ServerContext*, const v1::SubmitSweepRequest*,
                           v1::Sweep*) override;
  grpc::Status GetSweep(grpc::ServerContext*, const v1::GetSweepRequest*, v1::Sweep*) override;
  grpc::Status ListSweeps(grpc::ServerContext*, const v1::ListSweepsRequest*,
                          v1::ListSweepsResponse*) override;
  grpc::Status CancelSweep(grpc::ServerContext*, const v1::CancelSweepRequest*,
                           v1::Sweep*) override;
  grpc::Status WatchSweep(grpc::ServerContext*, const v1::WatchSweepRequest*,
                          grpc::ServerWriter<v1::SweepEvent>*) override;

 private:
  grpc::Status authorize(grpc::ServerContext* ctx) const;
  std::shared_ptr<JobEntry> job_or(const std::string& id, grpc::Status* st);
  // A call on one job: authorised, the id well formed and known, then `act` (which returns the
  // manager's Result) answered into *resp.
  template <class Act, class Out>
  grpc::Status on_job(grpc::ServerContext* ctx, const std::string& id, Act&& act, Out* resp);
  class StreamSlot;
  friend class StreamSlot;
  // A stream's place in the budget, or RESOURCE_EXHAUSTED.
  grpc::Status take_stream(grpc::ServerContext* ctx, std::unique_ptr<StreamSlot>* slot);
  std::mutex streams_mu_;
  int streams_ = 0;
  std::map<std::string, int> streams_by_client_;

  // A call on one sweep: authorised, the id well formed, then `act` answered into *resp.
  template <class Act>
  grpc::Status on_sweep(grpc::ServerContext* ctx, const std::string& id, Act&& act,
                        v1::Sweep* resp);

  JobManager& jobs_;
  SweepManager& sweeps_;
  ServiceOptions options_;
  std::atomic<bool> shutting_down_{false};
};

}  // namespace sabodem::server
