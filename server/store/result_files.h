// The results folder of a job, written from what the job store holds, in formats design-office
// tools read: CSV (spreadsheets), VTK XML PolyData with a .pvd series (ParaView), JSON summary.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/engine/scene/case_settings.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

class RecordLog;

extern const char* const kLoadsCsvHeader;
extern const char* const kMembersCsvHeader;

std::string loads_csv(const std::vector<v1::LoadSample>& samples, bool ensemble);
std::string members_csv(const std::vector<v1::LoadSample>& samples,
                        const std::vector<v1::MemberInfo>& members);
// Mean and standard deviation over ensemble members, sample by sample (same sample times).
std::string band_csv(const std::vector<v1::LoadSample>& samples, int members);
// One row per ensemble member (one for a single run): its figures, absent ones as empty cells;
// trapped_fraction = trapped / (trapped + passed), of the boulders that reached the dam.
extern const char* const kEnsembleCsvHeader;
std::string ensemble_csv(const std::vector<v1::Summary>& members);
// summary.json: the Summary as proto3 JSON (proto field names, every field), without wall_s.
std::string summary_json(const v1::Summary& s);

// How the VTK files are written: compressed (zlib, when the build has it) and in which frame.
struct VtkOptions {
  bool compress = true;
  bool world_frame = false;  // turned about y by the slope: gravity along -z
  double slope_deg = 0.0;
};

// One snapshot as two VTK XML PolyData files (appended binary): boulders as vertices with
// diameter, radius, velocity, speed and id; the dam's joint spheres as vertices and cylinders as
// lines, with the elements' member, loads, stresses and utilisation as cell data and radius and
// diameter as point data, for ParaView's glyph and tube filters. Returns the file names written
// (relative to dir).
Result<std::vector<std::string>> write_snapshot_vtp(const std::string& dir, int index,
                                                    const v1::SnapshotChunk& snapshot,
                                                    const VtkOptions& options = {});
// The channel's bed and side walls as three quads (cell data `surface`: 0 bed, 1 left wall,
// 2 right wall), once per job: flume.vtp. Returns its name.
Result<std::string> write_flume_vtp(const std::string& dir, const CaseSettings& c,
                                    const VtkOptions& options = {});
// A .pvd collection of the series, two parts per time step.
std::string pvd(const std::vector<std::pair<double, std::vector<std::string>>>& steps);

// What a finished job's results folder is written from: its stored logs, its summary, the case.
struct ResultsInput {
  std::string dir;                       // the results folder (exists)
  const RecordLog* loads = nullptr;      // loads.log, every member's samples
  const RecordLog* snapshots = nullptr;  // snapshots.log
  std::vector<v1::MemberInfo> members;   // the dam's members (members.csv)
  int ensemble_members = 1;
  const v1::Summary* summary = nullptr;
  std::vector<v1::Summary> member_summaries;  // ensemble.csv (none: not written)
  std::optional<std::string> case_text;       // the stored case: case.json with its provenance
  const CaseSettings* settings = nullptr;
};

// Writes the results folder: loads.csv, members.csv, loads_band.csv (an ensemble),
// summary.json, ensemble.csv, case.json, vtk/ (flume.vtp and the series) and snapshots.pvd. Returns
// the names written, relative to the folder; on the first error, that error (the files written
// before it stay, each whole: every file is written atomically).
Result<std::vector<std::string>> write_results(const ResultsInput& in);

}  // namespace sabodem::server
