#include "sabodem/server/jobs/load_follower.h"

#include "sabodem/server/store/record_log.h"

namespace sabodem::server {

Result<LoadFollower> LoadFollower::open(std::shared_ptr<JobEntry> job, std::size_t from_seq) {
  // ended before the view is opened: the view holds every record
  const bool ended = job->finished() && !job->files->writing();
  auto opened = job->files->loads();
  if (!opened) return opened.error();
  LoadFollower f;
  f.job_ = std::move(job);
  f.held_ = *opened;
  f.next_ = from_seq;
  f.complete_ = ended;
  return f;
}

Result<std::vector<v1::LoadSample>> LoadFollower::next(std::size_t max, bool with_members) {
  // the job's state before its writer: a final state comes before the writer closes, so a final
  // job without a writer has every record in the file
  const bool final = job_->finished();
  if (auto w = job_->files->loads_writer()) {
    if (w != held_) held_ = w;
  } else if (final && !complete_) {
    // the view held may have been opened while the job was queued, and the job may have run and
    // ended between two calls: a view opened now sees all it wrote
    auto view = job_->files->loads();
    if (!view) return view.error();
    held_ = *view;
    complete_ = true;
  }
  auto recs = held_->read(next_, max);
  if (!recs) return recs.error();
  std::vector<v1::LoadSample> out(recs->size());
  for (std::size_t i = 0; i < recs->size(); ++i) {
    if (!out[i].ParseFromString((*recs)[i]))
      return Error{ErrorCode::kIo, "corrupt load record " + std::to_string(next_ + i), ""};
    if (!with_members) out[i].clear_members();
  }
  next_ += recs->size();
  return out;
}

}  // namespace sabodem::server
