// How long a case will take on this server: `validate` and SubmitCase print it (RunEstimate.
// wall_estimate_s) with the basis it stands on.
//
// The cost of a run is its steps times the work of one step: every boulder once (contacts,
// flow drag, integration) and every dam element once per inner step (connect springs, its
// contacts), for each ensemble member in turn:
//   wall = members x steps x (c_b x boulders + c_e x elements x inner_steps) / speedup(threads)
// c_b, c_e and the two-thread speedup are measured on the machine kind this project runs on
// (2 cores, no GPU): the paper's case takes 50.9 s on 1 thread and 43.5 s on 2; a dam alone
// (2 boulders, 70 665 steps of 13 inner steps, 128 elements) 4.0 s on 1 thread
// (docs/benchmarks.md, "Wall-time estimate", gives the commands). Each job this server finishes
// without a resume then corrects the prior: the estimate is scaled by the measured / predicted
// ratio over the last jobs with the same thread count, which folds in this machine's speed, the
// jobs beside it and the share of boulders a case really has in the flume at once.
#pragma once

#include <deque>
#include <map>
#include <mutex>
#include <string>

#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

class WallTimeModel {
 public:
  struct Estimate {
    double seconds = 0.0;
    std::string basis;  // what the figure stands on, for a person
  };
  // Jobs a correction averages over (the latest, per thread count).
  static constexpr std::size_t kWindow = 20;

  // The prior alone: the measured constants above.
  static double prior_seconds(const v1::RunEstimate& e);
  Estimate estimate(const v1::RunEstimate& e) const;
  // A job that ran start to end in one attempt (a resumed one's wall time covers part of it).
  void observe(const v1::RunEstimate& e, double wall_s);

 private:
  mutable std::mutex mu_;
  // per thread count: (prior, measured) seconds of the latest jobs
  std::map<int, std::deque<std::pair<double, double>>> seen_;
};

}  // namespace sabodem::server
