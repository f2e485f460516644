// The results folder of a job, written from what the job store holds, in formats design-office
// tools read: CSV (spreadsheets), VTK XML PolyData with a .pvd series (ParaView), JSON summary.
#pragma once

#include <string>
#include <vector>

#include "engine/core/result.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::server {

extern const char* const kLoadsCsvHeader;
extern const char* const kMembersCsvHeader;

std::string loads_csv(const std::vector<v1::LoadSample>& samples, bool ensemble);
std::string members_csv(const std::vector<v1::LoadSample>& samples,
                        const std::vector<v1::MemberInfo>& members);
// Mean and standard deviation over ensemble members, sample by sample (same sample times).
std::string band_csv(const std::vector<v1::LoadSample>& samples, int members);
// summary.json: the Summary as proto3 JSON (proto field names, every field), without wall_s.
std::string summary_json(const v1::Summary& s);

// One snapshot as two VTK XML PolyData files (boulders as points with radius and velocity; the
// dam's cylinders as line cells and its joint spheres as vertices), for ParaView's glyph and tube
// filters. Returns the file names written (relative to dir).
Result<std::vector<std::string>> write_snapshot_vtp(const std::string& dir, int index,
                                                    const v1::SnapshotChunk& snapshot);
// A .pvd collection of the series, two parts per time step.
std::string pvd(const std::vector<std::pair<double, std::vector<std::string>>>& steps);

}  // namespace sabodem::server
