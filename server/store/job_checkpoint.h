// A running job's checkpoint: where its ensemble stands (which member runs, what the finished
// members gave), how many records its logs held when it was taken, and the running member's
// load history and engine state (World::save_state). One file, checkpoint.bin in the job's
// directory, replaced atomically each time (write, fsync, rename), so a crash leaves the last
// whole one. A job resumed from it writes the logs on from those counts and its results are
// bitwise those of a run that was never interrupted (docs/api.md, "What survives which fault").
//
// The file is this build's own (the engine's state is copied as it sits in memory): its header
// names the build and the case it belongs to, and a checksum covers every byte, so a checkpoint
// from another build, another case or a damaged disk is refused (the job then runs from its
// start, with the same result).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/engine/observe/load_history.h"
#include "sabodem/engine/scene/design_load.h"

namespace sabodem::server {

// What a finished ensemble member leaves for the job's results.
struct MemberResult {
  LoadSummary summary;
  std::int64_t trapped = 0, passed = 0, steps = 0;
};

struct JobCheckpoint {
  int member = 0;                  // the member running when it was taken
  std::vector<MemberResult> done;  // members [0, member)
  std::uint64_t load_records = 0, snapshot_records = 0;
  double sim_time_s = 0.0;  // of the running member
  std::int64_t step = 0;
  std::string history;  // LoadHistory::save_state of the running member
  std::string world;    // World::save_state
};

// The case (its deterministic bytes) and this build, as the checkpoint's header carries them.
std::string checkpoint_fingerprint(const std::string& submitted_case);
std::string encode_checkpoint(const JobCheckpoint& c, const std::string& fingerprint);
// Refused (field "checkpoint"): kFailedPrecondition when it names another build or case (its
// records were written by that build: they cannot be compared), kInvalidArgument for another
// format, a checksum mismatch, a truncated file.
Result<JobCheckpoint> decode_checkpoint(const std::string& bytes, const std::string& fingerprint);

// What a member run in a process of its own leaves (`sabodem-server --run-member`: members/<k>/
// member.bin): its result and the run's facts, for the server to aggregate as if it had run
// the member itself. Same header and checksum as a checkpoint, so the server refuses one that
// another build wrote (its figures would not be this build's).
struct MemberOutcome {
  MemberResult result;
  DesignLoads design;
  MeasuredLoad measured = MeasuredLoad::kLoadCell;
  double dt_s = 0.0, inner_dt_s = 0.0;
  int inner_steps = 1;
};
std::string encode_member_outcome(const MemberOutcome& m, const std::string& fingerprint);
Result<MemberOutcome> decode_member_outcome(const std::string& bytes,
                                            const std::string& fingerprint);

}  // namespace sabodem::server
