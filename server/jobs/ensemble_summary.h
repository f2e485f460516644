// A job's summary from its members' results: one member's figures as the summary gives them
// (absent figures unset, with their reasons), and for an ensemble the mean of every figure
// over the members that have it with its standard deviation beside it. A function of the
// members' results alone: whichever executor ran them (the worker threads of this server today),
// the summary is the same.
#pragma once

#include <vector>

#include "sabodem/engine/observe/load_history.h"
#include "sabodem/engine/scene/design_load.h"
#include "sabodem/server/store/job_checkpoint.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

// What every member of a job shares: the design load it is read against, which load stands
// for the measurement, the steps it took.
struct RunFacts {
  DesignLoads design;
  MeasuredLoad measured = MeasuredLoad::kLoadCell;
  double dt_s = 0.0;
  double inner_dt_s = 0.0;
  int inner_steps = 1;
  double wall_s = 0.0;
};

// One member's figures.
v1::Summary member_summary(const MemberResult& r, const RunFacts& run);

// The job's summary; `members` in member order, at least one.
v1::Summary ensemble_summary(const std::vector<MemberResult>& members, const RunFacts& run);

}  // namespace sabodem::server
