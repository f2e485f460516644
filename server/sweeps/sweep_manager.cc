#include "sabodem/server/sweeps/sweep_manager.h"

#include <google/protobuf/util/time_util.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "sabodem/server/case/case_mapping.h"
#include "sabodem/server/case/proto_json.h"
#include "sabodem/server/store/record_log.h"
#include "sabodem/server/sweeps/sweep_points.h"

namespace sabodem::server {
namespace {

namespace fs = std::filesystem;
using google::protobuf::util::TimeUtil;

constexpr auto kFeedPeriod = std::chrono::milliseconds(250);

// What makes two submissions the same request: the spec without the client's file path.
std::string print_of(v1::SweepSpec spec) {
  spec.clear_base_case_path();
  return deterministic_bytes(spec);
}

std::string point_name(const std::string& base, const ExpandedPoint& p) {
  return (base.empty() ? std::string("sweep") : base) + " [" + labels_text(p.labels) + "]";
}

// The request id a point's job is submitted with: the job manager keeps it, so a restarted server
// finds the job again even when the crash came before sweep.pb stored the job's id.
std::string point_request(const std::string& sweep_id, int k) {
  return sweep_id + ".p" + std::to_string(k);
}

void set_labels(v1::SweepPoint* sp, const ExpandedPoint& p) {
  for (const auto& [f, v] : p.labels) {
    v1::Label* l = sp->add_labels();
    l->set_field(f);
    l->set_value(v);
  }
}

}  // namespace

SweepManager::SweepManager(JobManager& jobs, JobStore& store) : jobs_(jobs), store_(store) {}

SweepManager::~SweepManager() {
  stop();
}

std::string SweepManager::dir_of(const std::string& id) const {
  return store_.data_dir() + "/sweeps/" + id;
}

Status SweepManager::save(const Entry& e) const {
  return write_file_atomic(dir_of(e.record.id()) + "/sweep.pb", e.record.SerializeAsString());
}

Status SweepManager::start() {
  std::error_code ec;
  fs::create_directories(store_.data_dir() + "/sweeps", ec);
  if (ec) return Error{ErrorCode::kIo, "cannot create the sweeps folder: " + ec.message(), ""};
  fs::permissions(store_.data_dir() + "/sweeps", fs::perms::owner_all, fs::perm_options::replace,
                  ec);
  std::vector<std::string> ids;
  for (const auto& d : fs::directory_iterator(store_.data_dir() + "/sweeps", ec))
    if (d.is_directory()) ids.push_back(d.path().filename().string());
  std::sort(ids.begin(), ids.end());  // ids are time-ordered
  std::lock_guard<std::mutex> lock(mu_);
  for (const std::string& id : ids) {
    auto spec_bytes = read_file(dir_of(id) + "/spec.pb");
    auto rec_bytes = read_file(dir_of(id) + "/sweep.pb");
    auto e = std::make_unique<Entry>();
    if (!spec_bytes || !rec_bytes || !e->spec.ParseFromString(*spec_bytes) ||
        !e->record.ParseFromString(*rec_bytes)) {
      spdlog::warn("sweep store: {} cannot be read (submission never acknowledged?); skipped", id);
      continue;
    }
    std::vector<Violation> violations;
    const std::vector<ExpandedPoint> points =
        expand_sweep(e->spec.base().case_(), e->spec.vary(), e->spec.combine(), &violations);
    if (points.size() != static_cast<std::size_t>(e->record.points_size())) {
      e->final = true;
      e->record.set_state(v1::DAMAGED);
      e->record.set_error("its points cannot be made again from spec.pb");
    }
    for (const ExpandedPoint& p : points) e->cases.push_back(p.c);
    e->final = e->final || JobEntry::is_final(e->record.state());
    e->cancel = e->record.cancel_requested();
    if (!e->final) adopt_unrecorded_jobs(*e);
    if (!e->record.request_id().empty()) by_request_[e->record.request_id()] = id;
    order_.push_back(id);
    sweeps_[id] = std::move(e);
  }
  if (!ids.empty()) spdlog::info("sweep store: {} sweeps loaded", sweeps_.size());
  stopping_ = false;
  feeder_ = std::thread([this] { feed(); });
  return {};
}

void SweepManager::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (feeder_.joinable()) feeder_.join();
}

Result<v1::Sweep> SweepManager::submit(const std::string& request_id, const v1::SweepSpec& spec,
                                       bool validate_only, std::vector<Violation>* violations) {
  std::vector<Violation> local;
  std::vector<Violation>& v = violations ? *violations : local;
  if (!spec.base_case_path().empty())
    v.push_back({"base_case_path",
                 "a sweep file's field: the client reads that file into base before sending"});
  auto base = case_from_spec(spec.base());
  if (!base) {
    v.push_back({"base." + base.error().field, base.error().message});
    return Error{ErrorCode::kInvalidArgument, invalid_argument(v).error_message(), ""};
  }
  // stored and compared with the base as a case message: the same case in other JSON text
  // (spacing, key order) is the same request
  v1::SweepSpec normalized = spec;
  *normalized.mutable_base()->mutable_case_() = *base;
  const std::string print = print_of(normalized);
  if (!validate_only) {
    std::lock_guard<std::mutex> lock(mu_);
    if (auto r = same_request(request_id, print)) return *r;
  }
  std::vector<ExpandedPoint> points = expand_sweep(*base, spec.vary(), spec.combine(), &v);
  if (!v.empty())
    return Error{ErrorCode::kInvalidArgument, invalid_argument(v).error_message(), ""};

  auto e = std::make_unique<Entry>();
  e->spec = std::move(normalized);
  e->record.set_request_id(request_id);
  e->record.set_name(spec.name().empty() ? base->name() : spec.name());
  *e->record.mutable_vary() = spec.vary();
  e->record.set_combine(spec.combine());
  e->record.set_state(v1::QUEUED);
  for (std::size_t k = 0; k < points.size(); ++k) {
    ExpandedPoint& p = points[k];
    p.c.set_name(point_name(e->record.name(), p));
    const Plan plan = jobs_.plan(p.c);
    const std::string at = "points[" + std::to_string(k) + "] (" + labels_text(p.labels) + "): ";
    for (const Violation& x : plan.violations) v.push_back({at + x.field, x.description});
    for (const Error& x : plan.limits) v.push_back({at + x.field, x.message});
    v1::SweepPoint* sp = e->record.add_points();
    sp->set_index(static_cast<int>(k));
    set_labels(sp, p);
    sp->set_state(v1::QUEUED);
    if (plan.violations.empty() && plan.limits.empty())
      *sp->mutable_estimate() = plan.job.estimate();
    e->cases.push_back(p.c);
  }
  if (!v.empty())
    return Error{ErrorCode::kInvalidArgument, invalid_argument(v).error_message(), ""};
  if (validate_only) return e->record;

  std::lock_guard<std::mutex> lock(mu_);
  if (auto r = same_request(request_id, print)) return *r;  // a twin landed meanwhile
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  std::string id;
  do {
    id = "sweep-" + std::to_string(ms) + "-" + std::to_string(counter_++);
  } while (fs::exists(dir_of(id)));
  e->record.set_id(id);
  *e->record.mutable_created() = TimeUtil::GetCurrentTime();
  std::error_code ec;
  fs::create_directories(dir_of(id), ec);
  fs::permissions(dir_of(id), fs::perms::owner_all, fs::perm_options::replace, ec);
  // spec first: a sweep.pb without its spec is never read back (never acknowledged)
  if (Status s = write_file_atomic(dir_of(id) + "/spec.pb", e->spec.SerializeAsString()); !s)
    return s.error();
  if (Status s = save(*e); !s) return s.error();
  if (!request_id.empty()) by_request_[request_id] = id;
  order_.push_back(id);
  Entry& stored = *e;
  sweeps_[id] = std::move(e);
  spdlog::info("sweep {} accepted: {} points", id, stored.record.points_size());
  cv_.notify_all();
  return live(stored);
}

std::optional<Result<v1::Sweep>> SweepManager::same_request(const std::string& request_id,
                                                            const std::string& print) {
  if (request_id.empty()) return std::nullopt;
  auto it = by_request_.find(request_id);
  if (it == by_request_.end()) return std::nullopt;
  Entry& old = *sweeps_[it->second];
  if (print_of(old.spec) != print)
    return Result<v1::Sweep>(Error{ErrorCode::kAlreadyExists,
                                   "request_id '" + request_id + "' was used for sweep " +
                                       it->second + " with a different sweep; use a new request id",
                                   it->second});
  return Result<v1::Sweep>(live(old));
}

v1::Sweep SweepManager::live(const Entry& e) {
  v1::Sweep s = e.record;
  if (e.final) return s;
  int running = 0, finals = 0, succeeded = 0, started = 0;
  for (int k = 0; k < s.points_size(); ++k) {
    v1::SweepPoint& p = *s.mutable_points(k);
    if (k == e.submitting) {
      ++started;  // its job is being made: neither waiting nor ended
    } else if (!p.job_id().empty()) {
      ++started;
      if (auto je = jobs_.find(p.job_id())) {
        const v1::Job j = je->snapshot();
        p.set_state(j.state());
        *p.mutable_progress() = j.progress();
        if (j.has_summary()) *p.mutable_summary() = j.summary();
        p.set_error(j.error());
      } else if (!JobEntry::is_final(p.state())) {
        p.set_state(v1::DAMAGED);
        p.set_error("its job " + p.job_id() + " is gone (deleted)");
      }
    } else if (e.cancel && !JobEntry::is_final(p.state())) {
      p.set_state(v1::CANCELLED);
    }
    if (p.state() == v1::RUNNING) ++running;
    if (JobEntry::is_final(p.state())) ++finals;
    if (p.state() == v1::SUCCEEDED) ++succeeded;
  }
  const int n = s.points_size();
  if (finals == n) {
    s.set_state(e.cancel ? v1::CANCELLED : succeeded == n ? v1::SUCCEEDED : v1::FAILED);
    if (s.state() == v1::FAILED)
      s.set_error(std::to_string(n - succeeded) + " of " + std::to_string(n) +
                  " points did not succeed (each point says why)");
  } else {
    s.set_state(running > 0 || finals > 0 || started > 0 ? v1::RUNNING : v1::QUEUED);
    if (e.cancel) s.set_state(v1::RUNNING);  // until the cancelled jobs have stopped
  }
  return s;
}

Result<v1::Sweep> SweepManager::get(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = sweeps_.find(id);
  if (it == sweeps_.end()) return Error{ErrorCode::kNotFound, "no sweep " + id, "id"};
  return live(*it->second);
}

std::vector<v1::Sweep> SweepManager::list() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<v1::Sweep> out;
  for (const std::string& id : order_) {
    v1::Sweep s = live(*sweeps_[id]);
    for (v1::SweepPoint& p : *s.mutable_points()) p.clear_summary();
    out.push_back(std::move(s));
  }
  return out;
}

Result<v1::Sweep> SweepManager::cancel(const std::string& id) {
  std::vector<std::string> jobs;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = sweeps_.find(id);
    if (it == sweeps_.end()) return Error{ErrorCode::kNotFound, "no sweep " + id, "id"};
    Entry& e = *it->second;
    // every point already ended (the feeder has not yet marked the sweep final): it stays as it
    // ended, as a finished job does
    if (v1::Sweep now = live(e); e.final || JobEntry::is_final(now.state())) return now;
    e.cancel = true;
    // stored, so a restart neither feeds the remaining points nor leaves the jobs running; the
    // cancel holds in memory even when the store cannot take it (the error says so)
    e.record.set_cancel_requested(true);
    if (Status s = save(e); !s)
      spdlog::error("sweep {}: the cancel is not stored: {}", id, s.error().to_string());
    for (const v1::SweepPoint& p : e.record.points())
      if (!p.job_id().empty()) jobs.push_back(p.job_id());
  }
  for (const std::string& j : jobs) (void)jobs_.cancel(j);  // a finished job stays as it ended
  cv_.notify_all();
  return get(id);
}

void SweepManager::wait_for_change(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, timeout);
}

// One round: the next points of every sweep into the queue while it has room, and the sweeps
// whose points have all ended made final (their figures kept in sweep.pb, so they outlive
// the point jobs' retention).
bool SweepManager::feed_once() {
  bool changed = false;
  const std::size_t room_limit = std::max<std::size_t>(1, jobs_.limits().max_queue / 2);
  // by index: submit() may add a sweep while the lock is let go below
  for (std::size_t i = 0; i < order_.size(); ++i) {
    const std::string id = order_[i];
    Entry& e = *sweeps_[id];  // entries are never removed: the reference stays good
    if (e.final) continue;
    if (e.cancel) carry_out_cancel(e);
    for (int k = 0; k < e.record.points_size() && !e.cancel && !stopping_; ++k) {
      v1::SweepPoint* p = e.record.mutable_points(k);
      if (!p->job_id().empty() || JobEntry::is_final(p->state())) continue;
      if (jobs_.queued() >= room_limit) break;
      const std::string request = point_request(id, k);
      const v1::Case c = e.cases[static_cast<std::size_t>(k)];
      // the job manager's submit builds the point's scene: not under the sweeps' lock
      e.submitting = k;
      mu_.unlock();
      auto sub = jobs_.submit(request, c);
      mu_.lock();
      e.submitting = -1;
      p = e.record.mutable_points(k);  // the record is only changed by this thread
      if (sub) {
        p->set_job_id(sub->job.id());
        if (e.cancel) (void)jobs_.cancel(sub->job.id());
      } else if (sub.error().code == ErrorCode::kLimitExceeded && sub.error().field.empty()) {
        break;  // the queue filled meanwhile: next round
      } else {
        p->set_state(v1::FAILED);
        p->set_error("not queued: " + sub.error().to_string());
      }
      changed = true;
      if (Status s = save(e); !s) spdlog::error("sweep {}: {}", id, s.error().to_string());
    }
    const v1::Sweep now = live(e);
    if (JobEntry::is_final(now.state())) {
      e.record = now;
      *e.record.mutable_finished() = TimeUtil::GetCurrentTime();
      e.final = true;
      changed = true;
      if (Status s = save(e); !s) spdlog::error("sweep {}: {}", id, s.error().to_string());
      spdlog::info("sweep {} {}", id, v1::JobState_Name(now.state()));
    }
  }
  return changed;
}

void SweepManager::carry_out_cancel(Entry& e) {
  // again every round until they end: a job whose cancel a crash lost was taken up again
  for (int k = 0; k < e.record.points_size(); ++k) {
    const v1::SweepPoint& p = e.record.points(k);
    if (k == e.submitting || p.job_id().empty() || JobEntry::is_final(p.state())) continue;
    if (auto je = jobs_.find(p.job_id()); je && !JobEntry::is_final(je->snapshot().state()))
      (void)jobs_.cancel(p.job_id());
  }
}

void SweepManager::adopt_unrecorded_jobs(Entry& e) {
  bool changed = false;
  for (int k = 0; k < e.record.points_size(); ++k) {
    v1::SweepPoint* p = e.record.mutable_points(k);
    if (!p->job_id().empty() || JobEntry::is_final(p->state())) continue;
    auto je = jobs_.find_by_request(point_request(e.record.id(), k));
    if (!je) continue;
    p->set_job_id(je->snapshot().id());
    spdlog::warn("sweep {}: point {} has job {}, which a crash kept out of sweep.pb; recorded",
                 e.record.id(), k, p->job_id());
    changed = true;
  }
  if (changed)
    if (Status s = save(e); !s) spdlog::error("sweep {}: {}", e.record.id(), s.error().to_string());
}

void SweepManager::feed() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stopping_) {
    if (feed_once()) cv_.notify_all();
    cv_.wait_for(lock, kFeedPeriod);
  }
}

}  // namespace sabodem::server
