#include "sabodem/server/executors/local_executor.h"

#include <google/protobuf/util/time_util.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>

#include "sabodem/engine/core/state_archive.h"
#include "sabodem/engine/observe/load_history.h"
#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/server/jobs/job.h"
#include "sabodem/server/store/record_log.h"

namespace sabodem::server {
namespace {

using Clock = std::chrono::steady_clock;

google::protobuf::Timestamp now_ts() {
  return google::protobuf::util::TimeUtil::GetCurrentTime();
}

v1::LoadSample to_proto(const Sample& s, const Structure& st, std::int64_t seq, int member) {
  v1::LoadSample out;
  out.set_seq(seq);
  out.set_t_s(s.time_s);
  out.set_load_total_n(s.loads.total_n);
  out.set_load_contact_n(s.loads.contact_n);
  out.set_load_shear_n(s.loads.shear_n);
  out.set_load_cell_n(s.loads.load_cell_n);
  if (s.loads.has_load_cell_filtered) out.set_load_cell_filtered_n(s.loads.load_cell_filtered_n);
  out.set_structure_contacts(static_cast<std::int32_t>(s.structure_contacts));
  out.set_boulders(static_cast<std::int32_t>(s.boulders));
  out.set_passed_boulders(static_cast<std::int32_t>(s.removed_downstream));
  out.set_kinetic_energy_j(s.kinetic_energy_j);
  out.set_ensemble_member(member);
  const Vec3& dir = st.load_direction;
  for (std::size_t m = 0; m < s.loads.members.size(); ++m) {
    const MemberLoad& ml = s.loads.members[m];
    v1::MemberSample* x = out.add_members();
    x->set_member(static_cast<std::int32_t>(m));
    x->set_contact_n(ml.contact.dot(dir));
    x->set_shear_n(ml.shear.dot(dir));
    x->set_axial_n(ml.axial.dot(dir));
    x->set_max_moment_nm(ml.max_moment_nm);
    x->set_max_stress_pa(ml.max_stress_pa);
    x->set_utilisation(ml.utilisation);
  }
  return out;
}

v1::SnapshotChunk to_proto(const Snapshot& s, std::int64_t index) {
  v1::SnapshotChunk out;
  out.set_index(index);
  out.set_t_s(s.time_s);
  out.set_chunk(0);
  out.set_chunks(1);
  for (std::size_t i = 0; i < s.id.size(); ++i) {
    out.add_ids(s.id[i]);
    out.add_kinds(s.kind[i] == static_cast<std::uint8_t>(BodyKind::kBoulder) ? 0 : 1);
    out.add_shapes(s.shape[i]);
    for (int c = 0; c < 3; ++c) {
      out.add_positions(static_cast<float>(s.position[i][c]));
      out.add_velocities(static_cast<float>(s.velocity[i][c]));
      out.add_axes(static_cast<float>(s.axis[i][c]));
    }
    out.add_radii(static_cast<float>(s.radius[i]));
    out.add_half_lengths(static_cast<float>(s.half_length[i]));
  }
  for (const ElementLoad& el : s.element) {
    out.add_element_members(el.member);
    out.add_element_member_kinds(static_cast<std::uint32_t>(el.member_kind));
    for (int c = 0; c < 3; ++c) out.add_element_contact_forces(static_cast<float>(el.contact[c]));
    out.add_element_axial_forces_n(static_cast<float>(el.axial_n));
    out.add_element_bending_moments_nm(static_cast<float>(el.bending_nm));
    out.add_element_axial_stresses_pa(static_cast<float>(el.stress.axial_pa));
    out.add_element_bending_stresses_pa(static_cast<float>(el.stress.bending_pa));
    out.add_element_utilisations(static_cast<float>(el.utilisation));
  }
  return out;
}

// Boulders the dam holds at the end, and those that went past it.
void count_boulders(const World& w, const CaseSettings& c, std::int64_t& trapped,
                    std::int64_t& passed) {
  trapped = 0;
  passed = static_cast<std::int64_t>(w.removed_downstream());
  if (!c.has_dam) return;
  const BodyStore& b = w.bodies();
  const double back = c.dam.upstream_face_x_m + c.dam.depth_m;
  for (std::size_t i = b.boulder_begin(); i < b.size(); ++i) {
    // a multi-sphere grain counts once, by its first member
    if (b.grain[i] >= 0 && b.grain[i] != static_cast<std::int32_t>(b.id[i])) continue;
    const double x = b.position[i].x();
    if (x > back) {
      ++passed;
    } else if (x > c.dam.upstream_face_x_m - 1.0 &&
               b.velocity[i].norm() < c.flow.capture_speed_mps) {
      ++trapped;
    }
  }
}

// The engine's run, seen from the job: samples and snapshots go to the store as they come, and
// the job's progress is refreshed a few times a second. Never waits on a reader.
// Where a job's checkpoints go and what they carry besides the running member's state.
struct CheckpointTarget {
  std::string path;         // checkpoint.bin in the job's directory; empty: no checkpoints
  std::string fingerprint;  // the case and the build (job_checkpoint.h)
  const std::vector<MemberResult>* done = nullptr;
};

class JobObserver : public Observer {
 public:
  // Records go to the logs from `next_load` and `next_snapshot` on. A resumed run passes the
  // records its first attempt wrote after its checkpoint: those are compared, not written again.
  JobObserver(std::shared_ptr<JobEntry> e, const Structure& st, const ServerLimits& lim, int member,
              int members, double end_time, double dt, std::size_t next_load,
              std::size_t next_snapshot, CheckpointTarget target)
      : e_(std::move(e)),
        loads_(e_->files->loads_writer()),
        snapshots_(e_->files->snapshots_writer()),
        st_(st),
        lim_(lim),
        member_(member),
        members_(members),
        end_time_(end_time),
        dt_(dt),
        next_load_(next_load),
        next_snapshot_(next_snapshot),
        target_(std::move(target)),
        t0_(Clock::now()),
        last_(t0_),
        last_sync_(t0_) {}

  void on_sample(const Sample& s) override {
    if (failed_) return;
    history.add(s);
    RecordLog& log = *loads_;
    const auto seq = static_cast<std::int64_t>(next_load_);
    if (Status st =
            put(log, next_load_, to_proto(s, st_, seq, member_).SerializeAsString(), "loads.log");
        !st) {
      fail(st.error().to_string());
      return;
    }
    check_bytes();
    const auto now = Clock::now();
    if (now - last_sync_ > std::chrono::seconds(1)) {
      (void)log.sync();
      last_sync_ = now;
    }
    if (now - last_ > std::chrono::milliseconds(250)) {
      last_ = now;
      publish(s);
    } else {
      std::lock_guard<std::mutex> lock(e_->mu);
      e_->job.mutable_progress()->set_load_samples(seq + 1);
      ++e_->version;
      e_->changed.notify_all();  // streams of loads wake up; a notify never blocks
    }
  }

  void on_snapshot(const Snapshot& s) override {
    if (failed_ || member_ != 0) return;  // snapshots of the first ensemble member
    RecordLog& log = *snapshots_;
    const auto index = static_cast<std::int64_t>(next_snapshot_);
    if (Status st =
            put(log, next_snapshot_, to_proto(s, index).SerializeAsString(), "snapshots.log");
        !st) {
      fail(st.error().to_string());
      return;
    }
    check_bytes();
    std::lock_guard<std::mutex> lock(e_->mu);
    e_->job.mutable_progress()->set_snapshots(index + 1);
    ++e_->version;
    e_->changed.notify_all();
  }

  void on_checkpoint(const World& w) override {
    if (!failed_) checkpoint(w);
  }

  // Writes the checkpoint of this moment. A checkpoint that cannot be written is logged and the
  // run goes on: the last one stays (the worst case is more to redo after a crash).
  void checkpoint(const World& w) {
    if (target_.path.empty()) return;
    const auto t0 = Clock::now();
    // the records a checkpoint counts must be on disk before it is
    for (RecordLog* log : {loads_.get(), snapshots_.get()}) {
      if (Status s = log->sync(); !s) {
        spdlog::warn("job {}: no checkpoint at t = {} s: {}", e_->job.id(), w.time(),
                     s.error().message);
        return;
      }
    }
    JobCheckpoint c;
    c.member = member_;
    c.done = *target_.done;
    c.load_records = next_load_;
    c.snapshot_records = next_snapshot_;
    c.sim_time_s = w.time();
    c.step = w.steps();
    ArchiveWriter h;
    history.save_state(h);
    c.history = h.take();
    ArchiveWriter ws;
    w.save_state(ws);
    c.world = ws.take();
    const std::string bytes = encode_checkpoint(c, target_.fingerprint);
    if (Status s = write_file_atomic(target_.path, bytes); !s) {
      spdlog::warn("job {}: no checkpoint at t = {} s: {}", e_->job.id(), w.time(),
                   s.error().message);
      return;
    }
    checkpoint_s += std::chrono::duration<double>(Clock::now() - t0).count();
    ++checkpoints;
    checkpoint_bytes = bytes.size();
    std::lock_guard<std::mutex> lock(e_->mu);
    v1::CheckpointInfo* info = e_->job.mutable_checkpoint();
    info->set_ensemble_member(member_);
    info->set_sim_time_s(w.time());
    info->set_step(w.steps());
    info->set_bytes(static_cast<std::int64_t>(bytes.size()));
    *info->mutable_written() = now_ts();
    info->set_load_samples(static_cast<std::int64_t>(next_load_));
    // the record says where the job would go on from, also after a crash
    if (Status s = e_->files->save_job(e_->job); !s)
      spdlog::warn("job {}: checkpoint written, job.pb not: {}", e_->job.id(), s.error().message);
    ++e_->version;
  }

  bool failed() const { return failed_; }
  const std::string& failure() const { return failure_; }
  std::size_t next_load() const { return next_load_; }
  std::size_t next_snapshot() const { return next_snapshot_; }
  LoadHistory history;
  // written so far, the wall time spent on them, the size of the last
  int checkpoints = 0;
  double checkpoint_s = 0.0;
  std::size_t checkpoint_bytes = 0;

 private:
  // Appends a record, or, for one the log already holds (a resumed run passing what its first
  // attempt wrote), checks that it is the same bytes: a resumed run that is not the original
  // fails here rather than leave a log that is half one run and half another.
  static Status put(RecordLog& log, std::size_t& next, const std::string& payload,
                    const char* name) {
    if (next < log.size()) {
      auto stored = log.read(next, 1);
      if (!stored) return stored.error();
      if (stored->empty() || stored->front() != payload)
        return Error{ErrorCode::kInternal,
                     std::string(name) + " record " + std::to_string(next) +
                         " differs from the one stored before the job was interrupted: the "
                         "resumed run is not the original (another build?)",
                     ""};
      ++next;
      return {};
    }
    if (Status s = log.append(payload); !s) return s;
    ++next;
    return {};
  }

  void publish(const Sample& s) {
    const double wall = std::chrono::duration<double>(Clock::now() - t0_).count();
    const double rate = wall > 0.0 ? static_cast<double>(s.step) / wall : 0.0;
    const double total_sim = end_time_ * members_;
    const double done_sim = end_time_ * member_ + s.time_s;
    std::lock_guard<std::mutex> lock(e_->mu);
    v1::Progress* p = e_->job.mutable_progress();
    p->set_sim_time_s(s.time_s);
    p->set_end_time_s(end_time_);
    p->set_fraction(total_sim > 0.0 ? done_sim / total_sim : 0.0);
    p->set_steps(s.step);
    p->set_steps_per_s(rate);
    p->set_eta_s(rate > 0.0 ? (total_sim - done_sim) / dt_ / rate : 0.0);
    p->set_load_samples(static_cast<std::int64_t>(loads_->size()));
    p->set_ensemble_member(member_);
    ++e_->version;
    e_->changed.notify_all();
  }
  void check_bytes() {
    const std::uint64_t bytes = loads_->bytes() + snapshots_->bytes();
    if (lim_.max_output_bytes > 0 && bytes > lim_.max_output_bytes)
      fail("output limit of " + std::to_string(lim_.max_output_bytes) + " bytes reached");
  }
  void fail(const std::string& why) {
    failed_ = true;
    failure_ = why;
    e_->cancel = true;  // stops the engine at its next step
  }

  std::shared_ptr<JobEntry> e_;
  std::shared_ptr<RecordLog> loads_, snapshots_;
  const Structure& st_;
  const ServerLimits& lim_;
  int member_, members_;
  double end_time_, dt_;
  std::size_t next_load_, next_snapshot_;
  CheckpointTarget target_;
  Clock::time_point t0_, last_, last_sync_;
  bool failed_ = false;
  std::string failure_;
};

}  // namespace

MembersOutcome LocalExecutor::run(const ExecutorJob& job) {
  return run_members(job, 0, job.members);
}

MembersOutcome LocalExecutor::run_members(const ExecutorJob& job, int first, int last) {
  JobEntry& e = *job.entry;
  const ServerLimits& limits = *job.limits;
  const auto t0 = Clock::now();
  MembersOutcome result;
  auto ended = [&](v1::JobState state, std::string error) {
    MembersOutcome out;
    out.state = state;
    out.error = std::move(error);
    return out;
  };
  const int members = job.members;
  std::vector<MemberResult>& done = result.done;

  // ---- where to start: the last checkpoint, or the beginning ----
  const std::shared_ptr<RecordLog> loads_log = e.files->loads_writer();
  const std::shared_ptr<RecordLog> snaps_log = e.files->snapshots_writer();
  CheckpointTarget target;
  if (e.settings.output.checkpoint_interval_s > 0.0) {
    target.path = e.files->dir() + "/checkpoint.bin";
    target.fingerprint = checkpoint_fingerprint(job.case_text);
  }
  target.done = &done;
  std::optional<JobCheckpoint> resume;
  bool another_build = false;  // the stored records were written by another build
  const std::string ckpt_path = e.files->dir() + "/checkpoint.bin";
  if (std::filesystem::exists(ckpt_path)) {
    auto bytes = read_file(ckpt_path);
    auto c =
        !bytes ? Result<JobCheckpoint>(bytes.error())
        : target.path.empty()
            ? Result<JobCheckpoint>(Error{ErrorCode::kInvalidArgument, "checkpoints are off", ""})
            : decode_checkpoint(*bytes, target.fingerprint);
    if (c && c->member >= members)
      c = Error{ErrorCode::kInvalidArgument, "member past the end", ""};
    if (c && (c->load_records > loads_log->size() || c->snapshot_records > snaps_log->size()))
      c = Error{ErrorCode::kInvalidArgument,
                "it counts " + std::to_string(c->load_records) + " samples, loads.log holds " +
                    std::to_string(loads_log->size()),
                ""};
    if (c) {
      resume = std::move(*c);
    } else {
      spdlog::warn("job {}: checkpoint not used ({}): the job runs from its start", e.job.id(),
                   c.error().message);
      another_build = c.error().code == ErrorCode::kFailedPrecondition;
    }
  }
  // Records past the starting point are regenerated bit for bit and compared as they come. A
  // damaged log cannot be compared (its indices shift past the damage): the job then runs from
  // its start and writes that log anew, which repairs it - the run is deterministic, so nothing
  // a client has seen changes.
  // Records another build wrote cannot be compared either (its bits may differ): they are
  // replaced.
  const bool damaged = !loads_log->damage().empty() || !snaps_log->damage().empty();
  if (damaged || another_build) {
    spdlog::warn("job {}: {}", e.job.id(),
                 another_build ? "its records were written by another build; it runs again from "
                                 "its start and replaces them"
                               : "its logs hold damage; it runs again from its start and rewrites "
                                 "them");
    resume.reset();
    for (auto [log, name] :
         {std::pair{loads_log.get(), "loads.log"}, {snaps_log.get(), "snapshots.log"}}) {
      if (log->damage().empty() && !another_build) continue;
      if (Status st = log->truncate(0); !st) {
        return ended(v1::FAILED, st.error().to_string());
      }
      // what was lost is written again: the job's record of the loss goes with it
      std::lock_guard<std::mutex> lock(e.mu);
      auto* losses = e.job.mutable_data_loss();
      for (int k = losses->size(); k-- > 0;)
        if (losses->Get(k).file() == name) losses->DeleteSubrange(k, 1);
    }
  }
  std::size_t next_load = resume ? resume->load_records : 0;
  std::size_t next_snap = resume ? resume->snapshot_records : 0;
  int first_member = first;
  if (resume) {
    first_member = resume->member;
    done = resume->done;
    spdlog::info("job {}: resumes from its checkpoint at member {}, t = {} s (step {})", e.job.id(),
                 resume->member, resume->sim_time_s, resume->step);
  } else if (next_load < loads_log->size()) {
    spdlog::info("job {}: runs again from its start ({} samples stored are compared as they come)",
                 e.job.id(), loads_log->size());
  }

  for (int m = first_member; m < last; ++m) {
    CaseSettings s = e.settings;
    s.seed = e.settings.seed + static_cast<std::uint64_t>(m);
    if (s.numerics.threads == 0 || s.numerics.threads > job.threads)
      s.numerics.threads = job.threads;

    auto scene = build_case(s);
    if (!scene) {
      return ended(v1::FAILED, scene.error().to_string());
    }
    World& w = *scene->world;
    result.facts.design = scene->info.design;
    result.facts.measured = !s.has_dam || s.dam.rigid            ? MeasuredLoad::kContact
                            : s.dam.support == DamSupport::kHung ? MeasuredLoad::kLoadCell
                                                                 : MeasuredLoad::kTotal;
    result.facts.dt_s = w.dt();
    result.facts.inner_dt_s = w.time_step().inner_dt_s;
    result.facts.inner_steps = w.time_step().inner_steps;
    JobObserver obs(job.entry, w.structure(), limits, m, members, s.output.end_time_s, w.dt(),
                    next_load, next_snap, target);
    obs.history = LoadHistory(result.facts.measured);
    if (resume && m == resume->member) {
      ArchiveReader wr(resume->world), hr(resume->history);
      Status st = w.load_state(wr);
      if (st) st = obs.history.load_state(hr);
      if (!st) {
        // a checkpoint that passed its checksum and names this build and case but does not load
        // is a bug: say so rather than run on from a state that is not the job's
        return ended(v1::FAILED, "cannot resume from the checkpoint: " + st.error().to_string());
      }
    }
    RunOptions ro;
    ro.end_time_s = s.output.end_time_s;
    ro.sample_interval_s = s.output.sample_interval_s;
    ro.snapshot_interval_s = s.output.snapshot_interval_s;
    ro.checkpoint_interval_s = target.path.empty() ? 0.0 : s.output.checkpoint_interval_s;
    ro.cancel = &e.cancel;
    ro.max_steps = limits.max_steps;
    const double used = std::chrono::duration<double>(Clock::now() - t0).count();
    ro.max_wall_s = std::max(1.0, limits.max_wall_s - used);
    const Status st = w.run(ro, &obs);
    next_load = obs.next_load();
    next_snap = obs.next_snapshot();
    if (obs.failed()) {
      return ended(v1::FAILED, obs.failure());
    }
    if (!st) {
      if (st.error().code == ErrorCode::kCancelled && job.stopping->load()) {
        // the server stops: the state of this very step is the checkpoint, and the job goes on
        // from it when the server starts again (not before the first step: the member's start
        // is its own checkpoint, and the one before stays)
        if (w.steps() > 0) obs.checkpoint(w);
        MembersOutcome out =
            ended(v1::INTERRUPTED,
                  limits.resume_on_start
                      ? "the server stopped while the job ran; it goes on when the server starts"
                      : "the server stopped while the job ran");
        out.resume_on_start = limits.resume_on_start;
        return out;
      }
      if (st.error().code == ErrorCode::kCancelled) return ended(v1::CANCELLED, "cancelled");
      return ended(v1::FAILED, st.error().to_string());
    }
    if (w.steps() == 0) {
      // nothing was simulated: an answer of 0 N would look like a result
      return ended(v1::FAILED, "no time step was taken (end time " +
                                   std::to_string(s.output.end_time_s) + " s, step " +
                                   std::to_string(w.dt()) + " s): nothing was simulated");
    }
    if (obs.checkpoints > 0)
      spdlog::info("job {} member {}: {} checkpoints of {:.2f} MiB, {:.3f} s writing them",
                   e.job.id(), m, obs.checkpoints,
                   static_cast<double>(obs.checkpoint_bytes) / (1 << 20), obs.checkpoint_s);
    MemberResult r;
    r.summary = obs.history.summary(s.figures);
    count_boulders(w, s, r.trapped, r.passed);
    r.steps = w.steps();
    done.push_back(r);
  }
  return result;
}

}  // namespace sabodem::server
