#include "sabodem/server/jobs/job_manager.h"

#include <google/protobuf/util/time_util.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>

#include "sabodem/engine/core/version.h"
#include "sabodem/engine/observe/load_history.h"
#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/engine/world/worker_team.h"
#include "sabodem/server/case/case_mapping.h"
#include "sabodem/server/case/proto_json.h"
#include "sabodem/server/jobs/ensemble_summary.h"
#include "sabodem/server/store/job_checkpoint.h"
#include "sabodem/server/store/result_files.h"

namespace sabodem::server {
namespace {

using Clock = std::chrono::steady_clock;
using google::protobuf::util::TimeUtil;

google::protobuf::Timestamp now_ts() {
  return TimeUtil::GetCurrentTime();
}

}  // namespace

Derived derive(const Scene& scene, const CaseSettings& c, int members) {
  Derived d;
  const double dt = scene.world->dt();
  const double end = c.output.end_time_s;
  d.steps = std::ceil(end / dt) * members;
  d.samples = (std::floor(end / c.output.sample_interval_s) + 1) * members;
  // a snapshot at most every step, whatever the interval asks
  const double steps_one = std::ceil(end / dt);
  d.checkpoints =
      c.output.checkpoint_interval_s > 0.0
          ? std::min(std::floor(end / c.output.checkpoint_interval_s), steps_one) * members
          : 0.0;
  d.snapshots = c.output.snapshot_interval_s > 0.0
                    ? std::min(std::floor(end / c.output.snapshot_interval_s), steps_one) + 1
                    : 0.0;
  // record sizes as LoadSample and SnapshotChunk encode them (8 bytes of frame each): a sample
  // ~70 bytes and ~50 per dam member, a snapshot ~50 bytes per element and ~45 more per dam
  // element (member, kind, contact force, spring forces, stresses, utilisation)
  const double members_of_dam = static_cast<double>(scene.world->structure().members.size());
  const double dam_elements =
      static_cast<double>(scene.info.structure_cylinders + scene.info.structure_spheres);
  const double elements = static_cast<double>(scene.info.boulders) + dam_elements;
  d.stored_bytes = d.samples * (78.0 + 50.0 * members_of_dam) +
                   d.snapshots * (24.0 + 50.0 * elements + 45.0 * dam_elements);
  return d;
}

void fill_estimate(const Scene& scene, const CaseSettings& c, int members, v1::RunEstimate* est) {
  const World& w = *scene.world;
  const TimeStepReport& ts = w.time_step();
  est->set_boulders(static_cast<std::int64_t>(scene.info.boulders));
  est->set_structure_elements(
      static_cast<std::int64_t>(scene.info.structure_cylinders + scene.info.structure_spheres));
  est->set_connect_springs(static_cast<std::int64_t>(scene.info.connect_springs));
  est->set_time_step_s(ts.dt_s);
  est->set_critical_step_s(ts.critical_s);
  est->set_limited_by(ts.limited_by);
  est->set_margin(ts.margin);
  est->set_inner_time_step_s(ts.inner_dt_s);
  est->set_inner_steps(ts.inner_steps);
  est->set_inner_critical_step_s(ts.inner_critical_s);
  est->set_inner_limited_by(ts.inner_limited_by);
  est->set_inner_margin(ts.inner_margin);
  est->set_multi_rate(ts.multi_rate);
  est->set_threads(w.threads());
  const Derived d = derive(scene, c, members);
  est->set_steps(d.steps < 9e18 ? static_cast<std::int64_t>(d.steps) : -1);
  est->set_samples(d.samples < 9e18 ? static_cast<std::int64_t>(d.samples) : -1);
  est->set_snapshots(d.snapshots < 9e18 ? static_cast<std::int64_t>(d.snapshots) : -1);
  est->set_checkpoints(d.checkpoints < 9e18 ? static_cast<std::int64_t>(d.checkpoints) : -1);
  est->set_stored_bytes(d.stored_bytes < 9e18 ? static_cast<std::int64_t>(d.stored_bytes) : -1);
  est->set_memory_bytes(static_cast<std::int64_t>(scene.info.memory_estimate_bytes));
  est->set_design_load_n(scene.info.design.sediment_load_n);
  est->set_fluid_force_n(scene.info.design.fluid_force_n);
  est->set_design_convention(scene.info.design.convention);
  est->set_ensemble_members(members);
  est->set_measured_by(!c.has_dam || c.dam.rigid            ? "eq20"
                       : c.dam.support == DamSupport::kHung ? "load_cell"
                                                            : "eq23");
}

JobManager::JobManager(JobStore& store, ServerLimits limits, int workers,
                       std::unique_ptr<Executor> executor)
    : store_(store),
      limits_(limits),
      executor_(std::move(executor)),
      workers_(std::max(1, workers)) {}

JobManager::~JobManager() {
  stop();
}

namespace {

// What the logs of a job that stopped mid-run hold: its counts come from there, not from the
// last progress record (written a few times a second, and not at all at a crash).
void counts_from_logs(JobEntry& e, const std::string& id) {
  v1::Progress* p = e.job.mutable_progress();
  for (const char* name : {"loads.log", "snapshots.log"}) {
    const bool loads = std::string(name) == "loads.log";
    auto log = loads ? e.files->loads() : e.files->snapshots();
    if (!log) {
      e.job.set_state(v1::DAMAGED);
      e.job.set_error(std::string(name) + ": " + log.error().message);
      spdlog::error("job {}: {}", id, e.job.error());
      continue;
    }
    const RecordLog& l = **log;
    if (loads) {
      p->set_load_samples(static_cast<std::int64_t>(l.size()));
      if (l.size() > 0) {
        auto last = l.read(l.size() - 1, 1);
        v1::LoadSample ls;
        if (last && !last->empty() && ls.ParseFromString(last->front())) {
          p->set_sim_time_s(ls.t_s());
          const int members = std::max(1, e.ensemble_members);
          const double end = p->end_time_s() > 0 ? p->end_time_s() : e.settings.output.end_time_s;
          if (end > 0)
            p->set_fraction(
                std::min(1.0, (ls.ensemble_member() * end + ls.t_s()) / (members * end)));
        }
      }
    } else {
      p->set_snapshots(static_cast<std::int64_t>(l.size()));
    }
    // each damaged stretch once, in the record and in the log
    for (const LogDamage& d : l.damage()) {
      bool known = false;
      for (const v1::DataLoss& k : e.job.data_loss())
        known = known || (k.file() == name && k.offset() == static_cast<std::int64_t>(d.offset));
      if (known) continue;
      v1::DataLoss* x = e.job.add_data_loss();
      x->set_file(name);
      x->set_offset(static_cast<std::int64_t>(d.offset));
      x->set_bytes(static_cast<std::int64_t>(d.bytes));
      x->set_first_record(static_cast<std::int64_t>(d.first_record));
      x->set_lost_records(1);
      x->set_detail(d.detail);
      spdlog::error(
          "job {}: {} damaged at byte {} ({} bytes, {}): the record after #{} is lost, the rest "
          "is read as stored",
          id, name, d.offset, d.bytes, d.detail, d.first_record);
    }
  }
}

}  // namespace

Status JobManager::start() {
  if (Status s = store_.open(); !s) return s;
  auto jobs = store_.load_all();
  if (!jobs) return jobs.error();
  for (StoredJob& stored : *jobs) {
    v1::Job& job = stored.job;
    auto e = std::make_shared<JobEntry>();
    e->files = std::make_unique<JobFiles>(store_.job_dir(job.id()));
    e->job = job;
    if (!stored.damaged) {
      auto text = store_.read_case(job.id());
      auto parsed = text ? parse_case_json(*text) : Result<v1::Case>(text.error());
      if (parsed) {
        e->settings = to_settings(*parsed, nullptr);
        e->settings.max_elements = limits_.max_elements;
        e->ensemble_members = parsed->ensemble().has_members() ? parsed->ensemble().members() : 1;
      } else if (job.state() == v1::QUEUED || job.state() == v1::RUNNING ||
                 job.state() == v1::INTERRUPTED) {
        // nothing to run (or resume) it from
        e->job.set_state(v1::FAILED);
        e->job.set_error("stored case unreadable: " + parsed.error().to_string());
      }
      if (e->job.state() == v1::RUNNING && executor_->runs_on_without_server(e->job)) {
        // its members ran on without the server (Slurm tasks): it is followed again, not
        // resumed from a checkpoint, and it was no crash of the job's
        e->job.set_state(v1::QUEUED);
        spdlog::info("job {}: its {} tasks ran on while the server was away; followed again",
                     job.id(), executor_->name());
      }
      const bool crashed = e->job.state() == v1::RUNNING;
      if (crashed || (e->job.state() == v1::INTERRUPTED && e->job.resume_on_start())) {
        // The server died (RUNNING) or stopped (INTERRUPTED, to resume) while it ran: what it
        // stored stays, and the job goes on from its checkpoint - unless it has been running at
        // too many crashes to be innocent of them.
        if (crashed) e->job.set_crashes(e->job.crashes() + 1);
        e->job.set_resume_on_start(false);
        if (limits_.resume_on_start && e->job.crashes() <= limits_.max_crashes) {
          e->job.set_state(v1::QUEUED);
          e->job.set_resumes(e->job.resumes() + 1);
          e->job.set_error("");
          e->job.clear_finished();
          spdlog::info("job {}: {}; it resumes from its last checkpoint", job.id(),
                       crashed ? "the server stopped unexpectedly while it ran"
                               : "the server stopped while it ran");
        } else {
          e->job.set_state(v1::INTERRUPTED);
          e->job.set_error(
              !limits_.resume_on_start
                  ? "the server stopped while the job ran (ResumeJob, or sabodem resume, runs it "
                    "on)"
                  : "the server stopped unexpectedly " + std::to_string(e->job.crashes()) +
                        " times while the job ran: not resumed by itself (ResumeJob, or sabodem "
                        "resume, runs it on)");
          if (!e->job.has_finished()) *e->job.mutable_finished() = now_ts();
        }
      }
      // every log is read once: a damaged record is reported now, not when someone streams it
      counts_from_logs(*e, job.id());
      if (!(e->job.SerializeAsString() == job.SerializeAsString())) {
        std::lock_guard<std::mutex> lock(e->mu);
        save(*e);
      }
      if (e->job.state() == v1::QUEUED) queue_.push_back(e);
    }
    if (e->job.state() == v1::SUCCEEDED && e->job.resumes() == 0)
      wall_model_.observe(e->job.estimate(), e->job.summary().wall_s());
    jobs_[job.id()] = e;
    order_.push_back(job.id());
    if (!e->job.request_id().empty()) by_request_[e->job.request_id()] = job.id();
  }
  spdlog::info("job store {}: {} jobs, {} queued", store_.data_dir(), order_.size(), queue_.size());
  enforce_retention();
  for (int i = 0; i < workers_; ++i) threads_.emplace_back([this] { worker(); });
  return {};
}

void JobManager::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    for (auto& [id, e] : jobs_) e->cancel = true;  // running jobs stop at their next step
  }
  queue_cv_.notify_all();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
}

Plan JobManager::plan(const v1::Case& c) const {
  Plan p;
  p.violations = validate(c, &p.settings);
  if (!p.violations.empty()) return p;
  p.settings.max_elements = limits_.max_elements;
  for (const Error& e : validate_case(p.settings)) {
    if (e.code == ErrorCode::kLimitExceeded)
      p.limits.push_back(e);
    else
      p.violations.push_back({e.field, e.message});
  }
  if (!p.violations.empty() || !p.limits.empty()) return p;
  apply_core_budget(p.settings);
  p.members = c.ensemble().has_members() ? c.ensemble().members() : 1;
  auto scene = build_case(p.settings);  // the time step and its margin need the built scene
  if (!scene) {
    p.violations.push_back({scene.error().field, scene.error().message});
    return p;
  }
  const double dt = scene->world->dt();
  if (!(dt > 0.0 && std::isfinite(dt))) {
    p.violations.push_back(
        {"numerics.time_step_s",
         "the case gives a step of " + std::to_string(dt) + " s: not a usable time step"});
    return p;
  }
  const Derived d = derive(*scene, p.settings, p.members);
  auto too_many = [&](double n, double limit, const std::string& field, const std::string& what,
                      const std::string& hint) {
    if (std::isfinite(n) && n <= limit) return;
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.4g", n);
    p.limits.push_back(
        Error{ErrorCode::kLimitExceeded,
              "the case needs " + std::string(buf) + " " + what + "; this server allows at most " +
                  std::to_string(static_cast<long long>(limit)) + " per job (" + hint + ")",
              field});
  };
  too_many(d.steps, static_cast<double>(limits_.max_steps), "output.end_time_s", "steps",
           "raise numerics.time_step_s or lower output.end_time_s");
  too_many(d.snapshots, static_cast<double>(limits_.max_snapshots), "output.snapshot_interval_s",
           "snapshots", "raise output.snapshot_interval_s");
  too_many(d.checkpoints, static_cast<double>(limits_.max_checkpoints),
           "output.checkpoint_interval_s", "checkpoints", "raise output.checkpoint_interval_s");
  too_many(d.stored_bytes, static_cast<double>(limits_.max_output_bytes),
           c.output().has_snapshot_interval_s() ? "output.snapshot_interval_s"
                                                : "output.sample_interval_s",
           "stored bytes", "raise output.snapshot_interval_s or output.sample_interval_s");
  too_many(static_cast<double>(scene->info.memory_estimate_bytes),
           static_cast<double>(limits_.max_memory_bytes), "boulders.count", "bytes of memory",
           "fewer boulders or dam elements");
  fill_estimate(*scene, p.settings, p.members, p.job.mutable_estimate());
  for (const std::string& n : case_notes(c, p.settings)) p.job.mutable_estimate()->add_notes(n);
  const WallTimeModel::Estimate wall = wall_model_.estimate(p.job.estimate());
  p.job.mutable_estimate()->set_wall_estimate_s(wall.seconds);
  p.job.mutable_estimate()->set_wall_estimate_basis(wall.basis);
  for (std::size_t m = 0; m < scene->world->structure().members.size(); ++m) {
    const Member& mem = scene->world->structure().members[m];
    v1::MemberInfo* mi = p.job.add_members();
    mi->set_index(static_cast<std::int32_t>(m));
    mi->set_name(mem.name);
    mi->set_kind(to_string(mem.kind));
    mi->set_elements(static_cast<std::int32_t>(mem.elements.size()));
  }
  return p;
}

Result<JobManager::Submitted> JobManager::submit(const std::string& request_id, const v1::Case& c,
                                                 std::vector<Violation>* violations) {
  const std::string print = deterministic_bytes(c);
  // AIP-155: the same request id is the same request only with the same case
  auto same_request = [&]() -> std::optional<Result<Submitted>> {
    if (request_id.empty()) return std::nullopt;
    auto it = by_request_.find(request_id);
    if (it == by_request_.end()) return std::nullopt;
    v1::Job existing = jobs_[it->second]->snapshot();
    if (existing.submitted_case() != print)
      return Result<Submitted>(Error{ErrorCode::kAlreadyExists,
                                     "request_id '" + request_id + "' was used for job " +
                                         existing.id() +
                                         " with a different case; use a new request id for a new "
                                         "case (or the same case to get that job back)",
                                     existing.id()});
    return Result<Submitted>(Submitted{existing, true});
  };
  std::unique_lock<std::mutex> lock(mu_);
  if (auto r = same_request()) return *r;
  if (queue_.size() >= limits_.max_queue)
    return Error{
        ErrorCode::kLimitExceeded,
        "the job queue is full (" + std::to_string(limits_.max_queue) + " queued); retry later",
        ""};
  lock.unlock();

  Plan p = plan(c);
  if (!p.violations.empty()) {
    if (violations) *violations = p.violations;
    // every problem, each with its field path, in one message
    return Error{ErrorCode::kInvalidArgument, invalid_argument(p.violations).error_message(), ""};
  }
  if (!p.limits.empty()) return p.limits.front();
  v1::Job job = std::move(p.job);

  lock.lock();
  if (auto r = same_request()) return *r;  // a twin request may have landed meanwhile
  if (queue_.size() >= limits_.max_queue)
    return Error{ErrorCode::kLimitExceeded, "the job queue is full; retry later", ""};
  job.set_id(store_.new_id());
  job.set_request_id(request_id);
  job.set_name(p.settings.name);
  job.set_state(v1::QUEUED);
  job.set_submitted_case(print);
  *job.mutable_created() = now_ts();
  job.mutable_progress()->set_end_time_s(p.settings.output.end_time_s);
  v1::Case normalized = to_proto(p.settings);
  *normalized.mutable_ensemble() = c.ensemble();
  if (Status s = store_.create(job, case_to_json(normalized)); !s) return s.error();
  auto e = std::make_shared<JobEntry>();
  e->job = job;
  e->settings = p.settings;
  e->ensemble_members = p.members;
  e->files = std::make_unique<JobFiles>(store_.job_dir(job.id()));
  jobs_[job.id()] = e;
  order_.push_back(job.id());
  if (!request_id.empty()) by_request_[request_id] = job.id();
  queue_.push_back(e);
  lock.unlock();
  queue_cv_.notify_one();
  spdlog::info("job {} queued: '{}', {} steps, dt {:.3g} s", job.id(), job.name(),
               job.estimate().steps(), job.estimate().time_step_s());
  return Submitted{job, false};
}

std::shared_ptr<JobEntry> JobManager::find(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second;
}

std::shared_ptr<JobEntry> JobManager::find_by_request(const std::string& request_id) {
  if (request_id.empty()) return nullptr;
  std::lock_guard<std::mutex> lock(mu_);
  auto it = by_request_.find(request_id);
  if (it == by_request_.end()) return nullptr;
  auto j = jobs_.find(it->second);
  return j == jobs_.end() ? nullptr : j->second;
}

std::vector<std::shared_ptr<JobEntry>> JobManager::list() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::shared_ptr<JobEntry>> out;
  for (const std::string& id : order_) out.push_back(jobs_[id]);
  return out;
}

Result<v1::Job> JobManager::cancel(const std::string& id) {
  std::shared_ptr<JobEntry> e = find(id);
  if (!e) return Error{ErrorCode::kNotFound, "no job " + id, "id"};
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = std::find(queue_.begin(), queue_.end(), e);
    if (it != queue_.end()) {  // never started: cancelled right here
      queue_.erase(it);
      finish(e, v1::CANCELLED, "cancelled before it started");
      return e->snapshot();
    }
  }
  e->cancel = true;  // a running job stops at its next step
  return e->snapshot();
}

JobManager::Stats JobManager::stats() {
  Stats s;
  std::vector<std::shared_ptr<JobEntry>> all;
  {
    std::lock_guard<std::mutex> lock(mu_);
    s.queued = queue_.size();
    all.reserve(jobs_.size());
    for (const auto& [id, e] : jobs_) all.push_back(e);
  }
  for (const auto& e : all) {
    std::lock_guard<std::mutex> lock(e->mu);
    ++s.by_state[e->job.state()];
    if (e->job.state() == v1::RUNNING) s.steps_per_s += e->job.progress().steps_per_s();
  }
  return s;
}

std::size_t JobManager::queued() {
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.size();
}

Result<v1::Job> JobManager::resume(const std::string& id) {
  std::shared_ptr<JobEntry> e = find(id);
  if (!e) return Error{ErrorCode::kNotFound, "no job " + id, "id"};
  std::lock_guard<std::mutex> lock(mu_);
  if (stopping_) return Error{ErrorCode::kFailedPrecondition, "the server is stopping", ""};
  // deleted (DeleteJob, retention) since it was found
  if (auto it = jobs_.find(id); it == jobs_.end() || it->second != e)
    return Error{ErrorCode::kNotFound, "no job " + id, "id"};
  {
    std::lock_guard<std::mutex> job_lock(e->mu);
    if (e->job.state() != v1::INTERRUPTED)
      return Error{ErrorCode::kFailedPrecondition,
                   "job " + id + " is " + v1::JobState_Name(e->job.state()) +
                       ": only an INTERRUPTED job resumes (submit the case again to rerun it)",
                   "id"};
    if (queue_.size() >= limits_.max_queue)
      return Error{ErrorCode::kLimitExceeded,
                   "the queue is full (" + std::to_string(limits_.max_queue) + " jobs)", ""};
    e->job.set_state(v1::QUEUED);
    e->job.set_resumes(e->job.resumes() + 1);
    e->job.set_crashes(0);  // asked for: the count starts again
    e->job.set_resume_on_start(false);
    e->job.set_error("");
    e->job.clear_finished();
    e->cancel = false;
    save(*e);
    ++e->version;
    e->changed.notify_all();
  }
  queue_.push_back(e);
  queue_cv_.notify_one();
  spdlog::info("job {} resumed on request", id);
  return e->snapshot();
}

Result<std::uint64_t> JobManager::remove(const std::string& id) {
  std::unique_lock<std::mutex> lock(mu_);
  auto it = jobs_.find(id);
  if (it == jobs_.end()) return Error{ErrorCode::kNotFound, "no job " + id, "id"};
  std::shared_ptr<JobEntry> e = it->second;
  const v1::Job job = e->snapshot();
  if (!JobEntry::is_final(job.state()))
    return Error{
        ErrorCode::kFailedPrecondition,
        "job " + id + " is " + v1::JobState_Name(job.state()) + ": cancel it first, then delete it",
        "id"};
  jobs_.erase(it);
  order_.erase(std::remove(order_.begin(), order_.end(), id), order_.end());
  if (!job.request_id().empty()) by_request_.erase(job.request_id());
  lock.unlock();
  // streams that still hold the entry keep reading through the file descriptors they have
  auto freed = store_.remove(id);
  if (freed) spdlog::info("job {} deleted ({} bytes)", id, *freed);
  return freed;
}

void JobManager::enforce_retention() {
  if (limits_.keep_jobs == 0 && limits_.keep_days <= 0.0) return;
  std::vector<std::string> expired;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const std::int64_t now = now_ts().seconds();
    std::size_t finished = 0;
    for (const std::string& id : order_)
      if (JobEntry::is_final(jobs_[id]->snapshot().state())) ++finished;
    for (const std::string& id : order_) {  // oldest first
      const v1::Job j = jobs_[id]->snapshot();
      if (!JobEntry::is_final(j.state())) continue;
      const std::int64_t at =
          j.finished().seconds() > 0 ? j.finished().seconds() : j.created().seconds();
      const bool too_old = limits_.keep_days > 0.0 && now - at > limits_.keep_days * 86400.0;
      const bool too_many = limits_.keep_jobs > 0 && finished > limits_.keep_jobs;
      if (too_old || too_many) {
        expired.push_back(id);
        --finished;
      }
    }
  }
  for (const std::string& id : expired) {
    if (auto r = remove(id); !r)
      spdlog::warn("retention: job {}: {}", id, r.error().message);
    else
      spdlog::info("retention: job {} removed (--keep-jobs {}, --keep-days {})", id,
                   limits_.keep_jobs, limits_.keep_days);
  }
}

void JobManager::save(JobEntry& e) {
  if (Status s = e.files->save_job(e.job); !s) {
    if (!e.unsaved)
      spdlog::error("job {}: its state ({}) cannot be written: {}; retrying every 5 s", e.job.id(),
                    v1::JobState_Name(e.job.state()), s.error().message);
    e.unsaved = true;
    return;
  }
  if (e.unsaved) spdlog::info("job {}: state written at last", e.job.id());
  e.unsaved = false;
}

void JobManager::retry_unsaved() {
  for (const auto& e : list()) {
    std::lock_guard<std::mutex> lock(e->mu);
    if (e->unsaved) save(*e);
  }
}

void JobManager::worker() {
  for (;;) {
    std::shared_ptr<JobEntry> e;
    {
      std::unique_lock<std::mutex> lock(mu_);
      const bool woke = queue_cv_.wait_for(lock, std::chrono::seconds(5),
                                           [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      if (!woke) {
        lock.unlock();
        retry_unsaved();
        continue;
      }
      e = queue_.front();
      queue_.pop_front();
    }
    run(e);
    retry_unsaved();
    enforce_retention();
  }
}

void JobManager::finish(const std::shared_ptr<JobEntry>& e, v1::JobState state,
                        const std::string& error) {
  std::lock_guard<std::mutex> lock(e->mu);
  e->job.set_state(state);
  e->job.set_error(error);
  *e->job.mutable_finished() = now_ts();
  if (auto l = e->files->loads_writer()) (void)l->sync();
  if (auto l = e->files->snapshots_writer()) (void)l->sync();
  e->files->close();  // a finished job holds no file descriptor
  const bool drop_checkpoint = state != v1::INTERRUPTED;
  if (drop_checkpoint) e->job.clear_checkpoint();
  save(*e);
  if (drop_checkpoint) {
    // a final job is never resumed: its checkpoint would only hold disk (removed once the final
    // state is on disk, so that a crash in between still finds one to resume from)
    std::error_code ec;
    std::filesystem::remove(e->files->dir() + "/checkpoint.bin", ec);
  }
  ++e->version;
  e->changed.notify_all();
  spdlog::info("job {} {}{}{}", e->job.id(), v1::JobState_Name(state), error.empty() ? "" : ": ",
               error);
}

int JobManager::core_budget() const {
  const int cores = limits_.cores > 0 ? limits_.cores : WorkerTeam::cores_available();
  return std::max(1, cores / std::max(1, workers_));
}

void JobManager::apply_core_budget(CaseSettings& s) const {
  const int budget = core_budget();
  if (s.numerics.threads == 0 || s.numerics.threads > budget) s.numerics.threads = budget;
}

void JobManager::run(const std::shared_ptr<JobEntry>& e) {
  if (e->cancel) {
    if (stopping_) {
      std::lock_guard<std::mutex> lock(e->mu);
      e->job.set_resume_on_start(limits_.resume_on_start);
    }
    finish(e, stopping_ ? v1::INTERRUPTED : v1::CANCELLED, "cancelled before it started");
    return;
  }
  if (Status s = e->files->open_for_writing(); !s) {
    finish(e, v1::FAILED, s.error().to_string());
    return;
  }
  {
    std::lock_guard<std::mutex> lock(e->mu);
    e->job.set_state(v1::RUNNING);
    // a job followed again (its Slurm tasks ran on while the server was away) started then
    if (!e->job.has_started() || e->job.executor().batch_job_id().empty())
      *e->job.mutable_started() = now_ts();
    e->job.mutable_executor()->set_name(executor_->name());
    save(*e);
    ++e->version;
    e->changed.notify_all();
  }
  const auto t0 = Clock::now();
  ExecutorJob job;
  job.entry = e;
  auto text = store_.read_case(e->job.id());
  job.case_text = text ? *text : e->job.submitted_case();
  job.members = std::max(1, e->ensemble_members);
  job.threads = core_budget();
  job.limits = &limits_;
  job.stopping = &stopping_;
  MembersOutcome ran = executor_->run(job);
  if (ran.state != v1::SUCCEEDED) {
    if (ran.resume_on_start) {
      std::lock_guard<std::mutex> lock(e->mu);
      e->job.set_resume_on_start(true);
    }
    finish(e, ran.state, ran.error);
    return;
  }
  ran.facts.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  export_results(e, job, ran);
}

void JobManager::export_results(const std::shared_ptr<JobEntry>& e, const ExecutorJob& job,
                                const MembersOutcome& ran) {
  const RunFacts& facts = ran.facts;
  const std::vector<MemberResult>& done = ran.done;
  const int members = job.members;
  const double wall = facts.wall_s;
  const v1::Summary summary = ensemble_summary(done, facts);
  const std::shared_ptr<RecordLog> loads_log = e->files->loads_writer();
  const std::shared_ptr<RecordLog> snaps_log = e->files->snapshots_writer();

  ResultsInput in;
  in.dir = e->files->results_dir();
  in.loads = loads_log.get();
  in.snapshots = snaps_log.get();
  in.members.assign(e->job.members().begin(), e->job.members().end());
  in.ensemble_members = members;
  in.summary = &summary;
  for (const MemberResult& r : done) in.member_summaries.push_back(member_summary(r, facts));
  if (auto text = store_.read_case(e->job.id())) in.case_text = *text;
  in.settings = &e->settings;
  auto files = write_results(in);
  if (!files) {
    finish(e, v1::FAILED, files.error().to_string());
    return;
  }
  {
    std::lock_guard<std::mutex> lock(e->mu);
    *e->job.mutable_summary() = summary;
    e->job.clear_result_files();
    for (const std::string& f : *files) e->job.add_result_files(f);
    v1::Progress* p = e->job.mutable_progress();
    p->set_fraction(1.0);
    p->set_eta_s(0.0);
    p->set_sim_time_s(e->settings.output.end_time_s);
    // one attempt from start to end: its wall time is the whole run's
    if (e->job.resumes() == 0) wall_model_.observe(e->job.estimate(), wall);
  }
  finish(e, v1::SUCCEEDED, "");
}

}  // namespace sabodem::server
