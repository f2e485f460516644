#include "sabodem/server/executors/member_copier.h"

#include "sabodem/server/executors/member_worker.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {
namespace {
Error failure(std::string what) {
  return Error{ErrorCode::kIo, std::move(what), ""};
}
}  // namespace

MemberCopier::MemberCopier(std::string job_dir, int members, std::shared_ptr<RecordLog> loads,
                           std::shared_ptr<RecordLog> snapshots)
    : dir_(std::move(job_dir)),
      members_(members),
      loads_(std::move(loads)),
      snapshots_(std::move(snapshots)),
      loads_in_(static_cast<std::size_t>(members)),
      snapshots_copied_(snapshots_->size()) {}

Result<RecordLog*> MemberCopier::input(int k, bool finished) {
  Input& in = k < 0 ? snapshots_in_ : loads_in_[static_cast<std::size_t>(k)];
  const std::string path =
      member_dir(dir_, std::max(0, k)) + (k < 0 ? "/snapshots.log" : "/loads.log");
  Status s;
  if (!in.log) {
    in.log = std::make_unique<RecordLog>();
    s = finished ? in.log->open(path, false) : in.log->follow(path);
  } else if (finished && !in.whole) {
    s = in.log->open(path, false);  // every record, damaged stretches skipped and reported
  } else if (!finished) {
    s = in.log->refresh();
  }
  if (!s) {
    // read again from the start at the next poll: a log that could not be read must not pass
    // for a whole one with no records (its member's loads would be skipped)
    in.log.reset();
    in.whole = false;
    return s.error();
  }
  in.whole = finished;
  return in.log.get();
}

Result<bool> MemberCopier::copy(const std::vector<bool>& finished) {
  auto done = [&](int k) { return finished[static_cast<std::size_t>(k)]; };
  if (!positioned_) {
    // after a restart the job's logs hold what was copied before: members wholly, one part
    std::size_t left = loads_->size();
    while (member_ < members_ && done(member_)) {
      auto l = input(member_, true);
      if (!l) {  // cannot tell where the job's logs stand yet: again at the next poll
        member_ = 0;
        return false;
      }
      if (left < (*l)->size()) break;
      left -= (*l)->size();
      loads_in_[static_cast<std::size_t>(member_)].log.reset();  // copied: no descriptor kept
      ++member_;
    }
    copied_ = left;
    positioned_ = true;
  }
  bool changed = false;
  while (member_ < members_) {
    auto l = input(member_, done(member_));
    if (!l) break;  // not there yet
    const std::size_t n = (*l)->size();
    while (copied_ < n) {
      auto records = (*l)->read(copied_, 256);
      if (!records || records->empty()) break;  // read again at the next poll
      for (const std::string& rec : *records) {
        v1::LoadSample s;
        if (!s.ParseFromString(rec))
          return failure("member " + std::to_string(member_) +
                         ": a record of its loads.log is not a load sample");
        s.set_seq(static_cast<std::int64_t>(loads_->size()));  // the job's own sequence
        last_t_ = s.t_s();
        if (Status st = loads_->append(s.SerializeAsString()); !st)
          return failure("loads.log: " + st.error().to_string());
        ++copied_;
        changed = true;
      }
    }
    if (!done(member_) || copied_ < n) break;
    loads_in_[static_cast<std::size_t>(member_)].log.reset();  // copied: no descriptor kept
    ++member_;
    copied_ = 0;
  }
  // snapshots are the first member's, verbatim
  if (auto l = input(-1, done(0)); l) {
    const std::size_t n = (*l)->size();
    while (snapshots_copied_ < n) {
      auto records = (*l)->read(snapshots_copied_, 16);
      if (!records || records->empty()) break;
      for (const std::string& rec : *records) {
        if (Status st = snapshots_->append(rec); !st)
          return failure("snapshots.log: " + st.error().to_string());
        ++snapshots_copied_;
        changed = true;
      }
    }
  }
  return changed;
}

}  // namespace sabodem::server
