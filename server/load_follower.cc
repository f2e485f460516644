#include "server/load_follower.h"

#include "server/record_log.h"

namespace sabodem::server {

Result<LoadFollower> LoadFollower::open(std::shared_ptr<JobEntry> job, std::size_t from_seq) {
  auto opened = job->files->loads();
  if (!opened) return opened.error();
  LoadFollower f;
  f.job_ = std::move(job);
  f.held_ = *opened;
  f.next_ = from_seq;
  return f;
}

Result<std::vector<v1::LoadSample>> LoadFollower::next(std::size_t max, bool with_members) {
  if (auto w = job_->files->loads_writer(); w && w != held_) held_ = w;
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
