#include "sabodem/server/api/simulation_service.h"

#include "sabodem/engine/core/version.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <optional>

#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/server/api/bearer_token.h"
#include "sabodem/server/case/case_mapping.h"
#include "sabodem/server/jobs/load_follower.h"
#include "sabodem/server/store/record_log.h"

namespace sabodem::server {
namespace {

constexpr auto kPoll = std::chrono::milliseconds(500);

bool valid_id(const std::string& id) {
  if (id.empty() || id.size() > 128) return false;
  for (char c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')) return false;
  return true;
}

// "ipv4:127.0.0.1:5678" -> "ipv4:127.0.0.1": a client is its address, not its connection
std::string client_of(const grpc::ServerContext* ctx) {
  const std::string peer = ctx->peer();
  const std::size_t colon = peer.rfind(':');
  const std::size_t first = peer.find(':');
  return colon != std::string::npos && colon != first ? peer.substr(0, colon) : peer;
}

// Element e of a stored snapshot into the chunk that carries its structure entry.
void copy_element(const v1::SnapshotChunk& full, int e, v1::SnapshotChunk& c) {
  c.add_element_members(full.element_members(e));
  if (e < full.element_member_kinds_size())
    c.add_element_member_kinds(full.element_member_kinds(e));
  for (int d = 0; d < 3 && 3 * e + d < full.element_contact_forces_size(); ++d)
    c.add_element_contact_forces(full.element_contact_forces(3 * e + d));
  if (e < full.element_axial_forces_n_size())
    c.add_element_axial_forces_n(full.element_axial_forces_n(e));
  if (e < full.element_bending_moments_nm_size())
    c.add_element_bending_moments_nm(full.element_bending_moments_nm(e));
  if (e < full.element_axial_stresses_pa_size())
    c.add_element_axial_stresses_pa(full.element_axial_stresses_pa(e));
  if (e < full.element_bending_stresses_pa_size())
    c.add_element_bending_stresses_pa(full.element_bending_stresses_pa(e));
  if (e < full.element_utilisations_size())
    c.add_element_utilisations(full.element_utilisations(e));
}

}  // namespace

class SimulationService::StreamSlot {
 public:
  StreamSlot(SimulationService& s, std::string client) : s_(s), client_(std::move(client)) {}
  ~StreamSlot() {
    std::lock_guard<std::mutex> lock(s_.streams_mu_);
    --s_.streams_;
    if (--s_.streams_by_client_[client_] == 0) s_.streams_by_client_.erase(client_);
  }

 private:
  SimulationService& s_;
  std::string client_;
};

int SimulationService::open_streams() {
  std::lock_guard<std::mutex> lock(streams_mu_);
  return streams_;
}

grpc::Status SimulationService::take_stream(grpc::ServerContext* ctx,
                                            std::unique_ptr<StreamSlot>* slot) {
  const std::string client = client_of(ctx);
  std::lock_guard<std::mutex> lock(streams_mu_);
  if (streams_ >= options_.max_streams)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "this server has " + std::to_string(streams_) + " streams open, its limit (" +
                std::to_string(options_.max_streams) + "); retry later"};
  int& mine = streams_by_client_[client];
  if (mine >= options_.max_streams_per_client)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            client + " has " + std::to_string(mine) + " streams open, the limit per client (" +
                std::to_string(options_.max_streams_per_client) + "); close some first"};
  ++mine;
  ++streams_;
  *slot = std::make_unique<StreamSlot>(*this, client);
  return grpc::Status::OK;
}

SimulationService::SimulationService(JobManager& jobs, SweepManager& sweeps, ServiceOptions options)
    : jobs_(jobs), sweeps_(sweeps), options_(std::move(options)) {}

grpc::Status SimulationService::authorize(grpc::ServerContext* ctx) const {
  if (options_.bearer_token.empty()) return grpc::Status::OK;
  const auto& md = ctx->client_metadata();
  auto it = md.find("authorization");
  if (it == md.end() ||
      !bearer_matches(std::string(it->second.data(), it->second.size()), options_.bearer_token))
    return {grpc::StatusCode::UNAUTHENTICATED,
            "missing or wrong bearer token (send 'authorization: Bearer <token>')"};
  return grpc::Status::OK;
}

std::shared_ptr<JobEntry> SimulationService::job_or(const std::string& id, grpc::Status* st) {
  if (!valid_id(id)) {
    *st = {grpc::StatusCode::INVALID_ARGUMENT, "id: not a job id: '" + id.substr(0, 64) + "'"};
    return nullptr;
  }
  auto e = jobs_.find(id);
  if (!e) *st = {grpc::StatusCode::NOT_FOUND, "no job " + id};
  return e;
}

grpc::Status SimulationService::ValidateCase(grpc::ServerContext* ctx,
                                             const v1::ValidateCaseRequest* req,
                                             v1::ValidateCaseResponse* resp) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  auto c = case_from_spec(req->spec());
  if (!c) {
    resp->set_valid(false);
    v1::FieldViolation* v = resp->add_violations();
    v->set_field(c.error().field);
    v->set_description(c.error().message);
    return grpc::Status::OK;  // a dry run reports problems; it does not fail
  }
  Plan p = jobs_.plan(*c);
  std::vector<Violation> violations = p.violations;
  for (const Error& e : p.limits) violations.push_back({e.field, e.message});
  if (violations.empty()) *resp->mutable_estimate() = p.job.estimate();
  const CaseSettings& settings = p.settings;
  for (const Violation& x : violations) {
    v1::FieldViolation* v = resp->add_violations();
    v->set_field(x.field);
    v->set_description(x.description);
  }
  resp->set_valid(violations.empty());
  *resp->mutable_normalized() = to_proto(settings);
  *resp->mutable_normalized()->mutable_ensemble() = c->ensemble();
  return grpc::Status::OK;
}

grpc::Status SimulationService::SubmitCase(grpc::ServerContext* ctx,
                                           const v1::SubmitCaseRequest* req, v1::Job* resp) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  if (req->request_id().size() > 200)
    return {grpc::StatusCode::INVALID_ARGUMENT, "request_id: at most 200 characters"};
  auto c = case_from_spec(req->spec());
  if (!c) return to_grpc_status(c.error());
  std::vector<Violation> violations;
  auto sub = jobs_.submit(req->request_id(), *c, &violations);
  if (!sub) return violations.empty() ? to_grpc_status(sub.error()) : invalid_argument(violations);
  *resp = sub->job;
  return grpc::Status::OK;
}

grpc::Status SimulationService::GetJob(grpc::ServerContext* ctx, const v1::GetJobRequest* req,
                                       v1::Job* resp) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  grpc::Status st;
  auto e = job_or(req->id(), &st);
  if (!e) return st;
  *resp = e->snapshot();
  return grpc::Status::OK;
}

grpc::Status SimulationService::ListJobs(grpc::ServerContext* ctx, const v1::ListJobsRequest* req,
                                         v1::ListJobsResponse* resp) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  if (req->page_size() < 0 || req->page_size() > 500)
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "page_size: must be in [0, 500], got " + std::to_string(req->page_size())};
  const int size = req->page_size() == 0 ? 50 : req->page_size();
  std::size_t start = 0;
  if (!req->page_token().empty()) {
    try {
      start = std::stoull(req->page_token());
    } catch (...) {
      return {grpc::StatusCode::INVALID_ARGUMENT, "page_token: not a token from ListJobs"};
    }
  }
  const auto all = jobs_.list();
  for (std::size_t i = start; i < all.size() && resp->jobs_size() < size; ++i) {
    v1::Job j = all[i]->snapshot();
    j.clear_members();  // listing stays small; GetJob has the details
    j.clear_submitted_case();
    *resp->add_jobs() = std::move(j);
  }
  if (start + static_cast<std::size_t>(resp->jobs_size()) < all.size())
    resp->set_next_page_token(std::to_string(start + resp->jobs_size()));
  return grpc::Status::OK;
}

template <class Act, class Out>
grpc::Status SimulationService::on_job(grpc::ServerContext* ctx, const std::string& id, Act&& act,
                                       Out* resp) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  grpc::Status st;
  if (!job_or(id, &st)) return st;
  auto r = act();
  if (!r) return to_grpc_status(r.error());
  *resp = std::move(*r);
  return grpc::Status::OK;
}

grpc::Status SimulationService::CancelJob(grpc::ServerContext* ctx, const v1::CancelJobRequest* req,
                                          v1::Job* resp) {
  return on_job(
      ctx, req->id(), [&] { return jobs_.cancel(req->id()); }, resp);
}

grpc::Status SimulationService::ResumeJob(grpc::ServerContext* ctx, const v1::ResumeJobRequest* req,
                                          v1::Job* resp) {
  return on_job(
      ctx, req->id(), [&] { return jobs_.resume(req->id()); }, resp);
}

grpc::Status SimulationService::GetServerInfo(grpc::ServerContext* ctx,
                                              const v1::GetServerInfoRequest*,
                                              v1::ServerInfo* resp) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  const ServerLimits& l = jobs_.limits();
  resp->set_version(version());
  resp->set_git_revision(git_revision());
  resp->set_executor(jobs_.executor().name());
  char host[256] = {};
  if (::gethostname(host, sizeof(host) - 1) == 0) resp->set_host(host);
  resp->set_workers(jobs_.workers());
  // a Slurm member runs on the cores sbatch gave it, not on this server's
  const int executor_cores = jobs_.executor().cores_per_member();
  resp->set_cores_per_job(executor_cores > 0 ? executor_cores : jobs_.core_budget());
  resp->set_max_queue(static_cast<std::int64_t>(l.max_queue));
  resp->set_max_elements(static_cast<std::int64_t>(l.max_elements));
  resp->set_max_steps(l.max_steps);
  resp->set_max_wall_s(l.max_wall_s);
  resp->set_max_output_bytes(static_cast<std::int64_t>(l.max_output_bytes));
  resp->set_max_snapshots(l.max_snapshots);
  resp->set_max_memory_bytes(static_cast<std::int64_t>(l.max_memory_bytes));
  resp->set_max_checkpoints(l.max_checkpoints);
  resp->set_resume_on_start(l.resume_on_start);
  resp->set_max_crashes(l.max_crashes);
  return grpc::Status::OK;
}

grpc::Status SimulationService::DeleteJob(grpc::ServerContext* ctx, const v1::DeleteJobRequest* req,
                                          v1::DeleteJobResponse* resp) {
  auto act = [&]() -> Result<v1::DeleteJobResponse> {
    auto freed = jobs_.remove(req->id());
    if (!freed) return freed.error();
    v1::DeleteJobResponse r;
    r.set_id(req->id());
    r.set_freed_bytes(static_cast<std::int64_t>(*freed));
    return r;
  };
  return on_job(ctx, req->id(), act, resp);
}

grpc::Status SimulationService::WatchJob(grpc::ServerContext* ctx, const v1::WatchJobRequest* req,
                                         grpc::ServerWriter<v1::JobEvent>* writer) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  std::unique_ptr<StreamSlot> slot;
  if (auto st = take_stream(ctx, &slot); !st.ok()) return st;
  grpc::Status st;
  auto e = job_or(req->id(), &st);
  if (!e) return st;
  std::uint64_t seen = ~0ull;
  auto last_sent = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  for (;;) {
    v1::JobEvent ev;
    bool final = false;
    {
      std::unique_lock<std::mutex> lock(e->mu);
      // progress at most twice a second; state changes at once
      e->changed.wait_for(lock, kPoll, [&] {
        return e->version != seen && (JobEntry::is_final(e->job.state()) ||
                                      std::chrono::steady_clock::now() - last_sent >= kPoll);
      });
      if (e->version == seen && !JobEntry::is_final(e->job.state())) {
        if (ctx->IsCancelled() || shutting_down_) return grpc::Status::OK;
        continue;
      }
      seen = e->version;
      *ev.mutable_job() = e->job;
      final = JobEntry::is_final(e->job.state());
    }
    ev.mutable_job()->clear_members();
    if (!writer->Write(ev)) return grpc::Status::OK;  // the client went away
    last_sent = std::chrono::steady_clock::now();
    if (final || ctx->IsCancelled() || shutting_down_) return grpc::Status::OK;
  }
}

grpc::Status SimulationService::StreamLoads(grpc::ServerContext* ctx,
                                            const v1::StreamLoadsRequest* req,
                                            grpc::ServerWriter<v1::LoadBatch>* writer) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  std::unique_ptr<StreamSlot> slot;
  if (auto st = take_stream(ctx, &slot); !st.ok()) return st;
  grpc::Status st;
  auto e = job_or(req->id(), &st);
  if (!e) return st;
  if (req->from_seq() < 0) return {grpc::StatusCode::INVALID_ARGUMENT, "from_seq: must be >= 0"};
  if (req->max_batch() < 0 || req->max_batch() > options_.max_load_batch)
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "max_batch: must be in [0, " + std::to_string(options_.max_load_batch) + "]"};
  const std::size_t batch =
      req->max_batch() == 0 ? 200 : static_cast<std::size_t>(req->max_batch());
  auto follower = LoadFollower::open(e, static_cast<std::size_t>(req->from_seq()));
  if (!follower) return to_grpc_status(follower.error());
  // Memory per stream is one batch: samples are read from the store as the reader takes them.
  for (;;) {
    if (ctx->IsCancelled() || shutting_down_) return grpc::Status::OK;
    const bool final = e->finished();  // read before the log: nothing lands after a final state
    auto got = follower->next(batch, req->with_members());
    if (!got) return {grpc::StatusCode::DATA_LOSS, got.error().message};
    if (!got->empty()) {
      v1::LoadBatch out;
      for (v1::LoadSample& x : *got) *out.add_samples() = std::move(x);
      const bool done = final && follower->at_end();
      out.set_end_of_stream(done);
      out.set_state(e->snapshot().state());
      if (!writer->Write(out)) return grpc::Status::OK;
      if (done) return grpc::Status::OK;
      continue;
    }
    if (final || req->no_follow()) {
      v1::LoadBatch out;
      out.set_end_of_stream(final);
      out.set_state(e->snapshot().state());
      writer->Write(out);
      return grpc::Status::OK;
    }
    std::unique_lock<std::mutex> lock(e->mu);
    e->changed.wait_for(lock, kPoll);
  }
}

grpc::Status SimulationService::StreamSnapshots(grpc::ServerContext* ctx,
                                                const v1::StreamSnapshotsRequest* req,
                                                grpc::ServerWriter<v1::SnapshotChunk>* writer) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  std::unique_ptr<StreamSlot> slot;
  if (auto st = take_stream(ctx, &slot); !st.ok()) return st;
  grpc::Status st;
  auto e = job_or(req->id(), &st);
  if (!e) return st;
  if (req->from_index() < 0 || req->every_nth() < 0)
    return {grpc::StatusCode::INVALID_ARGUMENT, "from_index and every_nth: must be >= 0"};
  const std::size_t every = req->every_nth() == 0 ? 1 : static_cast<std::size_t>(req->every_nth());
  std::size_t next = static_cast<std::size_t>(req->from_index());
  std::shared_ptr<RecordLog> held;
  for (;;) {
    if (ctx->IsCancelled() || shutting_down_) return grpc::Status::OK;
    const bool final = e->finished();
    if (auto w = e->files->snapshots_writer(); w && w != held) {
      held = w;
    } else if (!held) {
      auto opened = e->files->snapshots();
      if (!opened) return to_grpc_status(opened.error());
      held = *opened;
    }
    RecordLog& log = *held;
    const std::size_t stored = log.size();
    if (next < stored) {
      // a slow reader skips ahead to the newest snapshot on the decimation grid (snapshots may
      // be dropped for it; loads never are)
      if (!final && stored - next > 4 * every) next = next + ((stored - 1 - next) / every) * every;
      auto rec = log.read(next, 1);
      if (!rec || rec->empty()) return {grpc::StatusCode::DATA_LOSS, "cannot read snapshot"};
      v1::SnapshotChunk full;
      if (!full.ParseFromString(rec->front()))
        return {grpc::StatusCode::DATA_LOSS, "corrupt snapshot record"};
      // chunks well under the message limit: ~40 bytes per element
      const int n = full.ids_size();
      const int per = std::max<int>(1, static_cast<int>(options_.max_snapshot_chunk_bytes / 48));
      const int chunks = std::max(1, (n + per - 1) / per);
      // the element fields follow the structure entries: a running count says which are whose
      const bool has_elements = full.element_members_size() > 0;
      int element = 0;
      for (int k = 0; k < chunks; ++k) {
        v1::SnapshotChunk c;
        c.set_index(full.index());
        c.set_t_s(full.t_s());
        c.set_chunk(k);
        c.set_chunks(chunks);
        for (int i = k * per; i < std::min(n, (k + 1) * per); ++i) {
          if (has_elements && full.kinds(i) == 1 && element < full.element_members_size()) {
            copy_element(full, element++, c);
          }
          c.add_ids(full.ids(i));
          c.add_kinds(full.kinds(i));
          c.add_shapes(full.shapes(i));
          for (int d = 0; d < 3; ++d) {
            c.add_positions(full.positions(3 * i + d));
            c.add_velocities(full.velocities(3 * i + d));
            c.add_axes(full.axes(3 * i + d));
          }
          c.add_radii(full.radii(i));
          c.add_half_lengths(full.half_lengths(i));
        }
        if (!writer->Write(c)) return grpc::Status::OK;
      }
      next += every;
      continue;
    }
    if (final || req->no_follow()) {
      v1::SnapshotChunk end;
      end.set_end_of_stream(true);
      end.set_index(static_cast<std::int64_t>(next));
      writer->Write(end);
      return grpc::Status::OK;
    }
    std::unique_lock<std::mutex> lock(e->mu);
    e->changed.wait_for(lock, kPoll);
  }
}

grpc::Status SimulationService::DownloadResult(grpc::ServerContext* ctx,
                                               const v1::DownloadResultRequest* req,
                                               grpc::ServerWriter<v1::FileChunk>* writer) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  std::unique_ptr<StreamSlot> slot;
  if (auto st = take_stream(ctx, &slot); !st.ok()) return st;
  grpc::Status st;
  auto e = job_or(req->id(), &st);
  if (!e) return st;
  const v1::Job job = e->snapshot();
  if (job.state() != v1::SUCCEEDED)
    return {grpc::StatusCode::FAILED_PRECONDITION, "job " + job.id() + " is " +
                                                       v1::JobState_Name(job.state()) +
                                                       ": results exist once it has succeeded"};
  std::vector<std::string> files;
  for (const std::string& f : job.result_files())
    if (req->file().empty() || f == req->file()) files.push_back(f);
  if (files.empty())
    return {grpc::StatusCode::NOT_FOUND,
            "file: '" + req->file() + "' is not a result of " + job.id()};
  const std::string dir = e->files->results_dir();
  std::string buf(256 * 1024, '\0');
  for (const std::string& f : files) {
    std::ifstream in(dir + "/" + f, std::ios::binary);
    if (!in) return {grpc::StatusCode::DATA_LOSS, "result file missing: " + f};
    in.seekg(0, std::ios::end);
    const std::int64_t size = in.tellg();
    in.seekg(0);
    std::int64_t off = 0;
    do {
      in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
      const std::streamsize got = in.gcount();
      v1::FileChunk c;
      c.set_file(f);
      c.set_offset(off);
      c.set_size(size);
      c.set_data(buf.data(), static_cast<std::size_t>(got));
      off += got;
      c.set_last(off >= size);
      if (!writer->Write(c)) return grpc::Status::OK;
      if (ctx->IsCancelled()) return grpc::Status::OK;
    } while (off < size);
  }
  return grpc::Status::OK;
}

// ---- sweeps ----

template <class Act>
grpc::Status SimulationService::on_sweep(grpc::ServerContext* ctx, const std::string& id, Act&& act,
                                         v1::Sweep* resp) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  if (!valid_id(id) || !SweepManager::is_sweep_id(id))
    return {grpc::StatusCode::INVALID_ARGUMENT, "id: not a sweep id: '" + id.substr(0, 64) + "'"};
  auto r = act();
  if (!r) return to_grpc_status(r.error());
  *resp = std::move(*r);
  return grpc::Status::OK;
}

grpc::Status SimulationService::SubmitSweep(grpc::ServerContext* ctx,
                                            const v1::SubmitSweepRequest* req, v1::Sweep* resp) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  if (req->request_id().size() > 160)
    return {grpc::StatusCode::INVALID_ARGUMENT, "request_id: at most 160 characters"};
  std::vector<Violation> violations;
  auto r = sweeps_.submit(req->request_id(), req->sweep(), req->validate_only(), &violations);
  if (!r) return violations.empty() ? to_grpc_status(r.error()) : invalid_argument(violations);
  *resp = std::move(*r);
  return grpc::Status::OK;
}

grpc::Status SimulationService::GetSweep(grpc::ServerContext* ctx, const v1::GetSweepRequest* req,
                                         v1::Sweep* resp) {
  return on_sweep(
      ctx, req->id(), [&] { return sweeps_.get(req->id()); }, resp);
}

grpc::Status SimulationService::CancelSweep(grpc::ServerContext* ctx,
                                            const v1::CancelSweepRequest* req, v1::Sweep* resp) {
  return on_sweep(
      ctx, req->id(), [&] { return sweeps_.cancel(req->id()); }, resp);
}

grpc::Status SimulationService::ListSweeps(grpc::ServerContext* ctx, const v1::ListSweepsRequest*,
                                           v1::ListSweepsResponse* resp) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  for (v1::Sweep& s : sweeps_.list()) *resp->add_sweeps() = std::move(s);
  return grpc::Status::OK;
}

grpc::Status SimulationService::WatchSweep(grpc::ServerContext* ctx,
                                           const v1::WatchSweepRequest* req,
                                           grpc::ServerWriter<v1::SweepEvent>* writer) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  std::unique_ptr<StreamSlot> slot;
  if (auto st = take_stream(ctx, &slot); !st.ok()) return st;
  if (!valid_id(req->id()) || !SweepManager::is_sweep_id(req->id()))
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "id: not a sweep id: '" + req->id().substr(0, 64) + "'"};
  for (std::int64_t f : req->from_seq())
    if (f < 0) return {grpc::StatusCode::INVALID_ARGUMENT, "from_seq: must be >= 0"};
  std::vector<std::optional<LoadFollower>> followers;
  std::string sent;  // the last sweep record sent
  constexpr std::size_t kBatch = 500;
  for (;;) {
    if (ctx->IsCancelled() || shutting_down_) return grpc::Status::OK;
    auto sweep = sweeps_.get(req->id());
    if (!sweep) return to_grpc_status(sweep.error());
    const bool final = JobEntry::is_final(sweep->state());  // before the logs, as StreamLoads
    v1::SweepEvent ev;
    if (std::string now = sweep->SerializeAsString(); now != sent) {
      *ev.mutable_sweep() = *sweep;
      sent = std::move(now);
    }
    bool more = false;  // samples left in some log after this round's batch
    if (req->with_loads()) {
      followers.resize(static_cast<std::size_t>(sweep->points_size()));
      for (const v1::SweepPoint& p : sweep->points()) {
        const std::size_t k = static_cast<std::size_t>(p.index());
        if (p.job_id().empty() || k >= followers.size()) continue;
        if (!followers[k]) {
          auto e = jobs_.find(p.job_id());
          if (!e) continue;  // deleted: its loads are gone
          const std::int64_t from = p.index() < req->from_seq_size() ? req->from_seq(p.index()) : 0;
          auto f = LoadFollower::open(e, static_cast<std::size_t>(from));
          if (!f) return {grpc::StatusCode::DATA_LOSS, f.error().message};
          followers[k].emplace(std::move(*f));
        }
        auto got = followers[k]->next(kBatch, false);
        if (!got) return {grpc::StatusCode::DATA_LOSS, got.error().message};
        if (!followers[k]->at_end()) more = true;
        if (got->empty()) continue;
        v1::PointLoads* pl = ev.add_loads();
        pl->set_point(p.index());
        *pl->mutable_labels() = p.labels();
        for (v1::LoadSample& x : *got) *pl->add_samples() = std::move(x);
      }
    }
    if ((ev.has_sweep() || ev.loads_size() > 0) && !writer->Write(ev)) return grpc::Status::OK;
    if (final && !more) return grpc::Status::OK;
    if (!more) sweeps_.wait_for_change(kPoll);
  }
}

}  // namespace sabodem::server
