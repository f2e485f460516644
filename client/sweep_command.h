// `sabodem sweep`: a base case and variations from the command line or a sweep file, submitted
// as one sweep, watched live (SweepView), and at the end every point's results folder fetched
// below --out with sweep.csv and sweep.png beside them.
//
//   sabodem sweep CASE --vary dam.clear_gap_m=0.04:0.08:0.01 --vary seed=1..5 --out DIR
//   sabodem sweep --file cases/gap-sweep.json --out DIR
//   sabodem sweep --attach SWEEP_ID --out DIR
#pragma once

#include <string>
#include <vector>

#include "sabodem/client/connection.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::cli {

struct SweepArgs {
  std::string case_path;          // the base case (with --vary)
  std::vector<std::string> vary;  // FIELD=SPEC
  bool zip = false;
  std::string file;    // a sweep file (proto3 JSON of SweepSpec)
  std::string attach;  // an existing sweep's id
  std::string out_dir;
  std::string request_id;
  std::string on_interrupt = "ask";
  bool dry_run = false;  // validate only: the points and their estimates
  std::string output = "text";
  bool plain = false;
};

// FIELD=SPEC with SPEC one of FIRST:LAST:STEP (a range), A..B (integers A to B), A,B,C (a
// list) or one value. Returns an error naming the argument, or empty.
std::string parse_vary(const std::string& arg, v1::Variation* out);

// The spec a sweep file gives: its JSON parsed, `base_case_path` read (relative to the file)
// into base. Returns an error, or empty.
std::string read_sweep_file(const std::string& path, v1::SweepSpec* out);

int cmd_sweep(Connection& c, const SweepArgs& a);

// CancelSweep: kOk with the sweep as it is now, or the failure's exit code (message printed).
int cancel_sweep(Connection& c, const std::string& id, v1::Sweep* out);

}  // namespace sabodem::cli
