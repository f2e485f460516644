#include "sabodem/server/jobs/wall_time_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sabodem::server {
namespace {

// Measured on the project's 2-core machine kind (see the header and docs/benchmarks.md).
constexpr double kBoulderStepS = 1.02e-7;   // one boulder, one step, 1 thread
constexpr double kElementInnerS = 3.40e-8;  // one dam element, one inner step, 1 thread
constexpr double kTwoThreadSpeedup = 50.9 / 43.5;

}  // namespace

double WallTimeModel::prior_seconds(const v1::RunEstimate& e) {
  const double members = std::max(1, e.ensemble_members());
  const double inner = std::max(1, e.inner_steps());
  const double per_step = kBoulderStepS * static_cast<double>(e.boulders()) +
                          kElementInnerS * static_cast<double>(e.structure_elements()) * inner;
  // beyond two threads: not measured here, so no more speedup is promised than two give
  const double speedup = e.threads() >= 2 ? kTwoThreadSpeedup : 1.0;
  return members * static_cast<double>(e.steps()) * per_step / speedup;
}

WallTimeModel::Estimate WallTimeModel::estimate(const v1::RunEstimate& e) const {
  Estimate out;
  const double prior = prior_seconds(e);
  std::lock_guard<std::mutex> lock(mu_);
  auto it = seen_.find(e.threads());
  char buf[256];
  if (it == seen_.end() || it->second.empty()) {
    out.seconds = prior;
    std::snprintf(buf, sizeof(buf),
                  "from constants measured on a 2-core machine (the paper's case: 50.9 s on 1 "
                  "thread, 43.5 s on 2); no job with %d thread%s has finished on this server yet",
                  e.threads(), e.threads() == 1 ? "" : "s");
    out.basis = buf;
    return out;
  }
  double sp = 0.0, sm = 0.0;
  for (const auto& [p, m] : it->second) {
    sp += p;
    sm += m;
  }
  const double ratio = sm / sp;
  out.seconds = prior * ratio;
  std::snprintf(buf, sizeof(buf),
                "the measured constants corrected by the last %zu job%s this server ran with %d "
                "thread%s (they took %.2f x their estimate)",
                it->second.size(), it->second.size() == 1 ? "" : "s", e.threads(),
                e.threads() == 1 ? "" : "s", ratio);
  out.basis = buf;
  return out;
}

void WallTimeModel::observe(const v1::RunEstimate& e, double wall_s) {
  const double prior = prior_seconds(e);
  // a job of no work, or a clock that says nothing, teaches nothing
  if (!(prior > 1e-3) || !(wall_s > 0.0) || !std::isfinite(wall_s)) return;
  std::lock_guard<std::mutex> lock(mu_);
  auto& q = seen_[e.threads()];
  q.emplace_back(prior, wall_s);
  while (q.size() > kWindow) q.pop_front();
}

}  // namespace sabodem::server
