// The results folder of a job, written from what the job store holds, in formats design-office
// tools read: CSV (spreadsheets), VTK XML PolyData with a .pvd series (ParaView), JSON summary.
#pragma once

#include <string>
#include <vector>

#include "engine/core/result.h"
#include "engine/scene/case_settings.h"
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

}  // namespace sabodem::server
