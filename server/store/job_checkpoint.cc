#include "sabodem/server/store/job_checkpoint.h"

#include <cstring>

#include "sabodem/engine/contact/contact_laws.h"
#include "sabodem/engine/core/state_archive.h"
#include "sabodem/engine/core/version.h"
#include "sabodem/server/store/record_log.h"

#ifndef SABODEM_VERSION
#define SABODEM_VERSION "unknown"
#endif
#ifndef SABODEM_BUILD_ID
#define SABODEM_BUILD_ID "unknown"
#endif

namespace sabodem::server {
namespace {

constexpr char kMagic[] = "sabodem checkpoint 1\n";
constexpr char kMemberMagic[] = "sabodem member 1\n";

Error refused(const std::string& why) {
  return Error{ErrorCode::kInvalidArgument, "checkpoint: " + why, "checkpoint"};
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void put_member(ArchiveWriter& w, const MemberResult& m) {
  w.put(m.summary);
  w.put(m.trapped);
  w.put(m.passed);
  w.put(m.steps);
}

Status get_member(ArchiveReader& r, MemberResult& m) {
  Status st = r.get(m.summary, "a member's summary");
  if (st) st = r.get(m.trapped, "a member's trapped count");
  if (st) st = r.get(m.passed, "a member's passed count");
  if (st) st = r.get(m.steps, "a member's steps");
  return st;
}

// magic, the archive, a crc32 of both
std::string framed(const char* magic, const ArchiveWriter& w) {
  std::string out(magic);
  out += w.data();
  const std::uint32_t crc = crc32(out.data(), out.size());
  out.append(reinterpret_cast<const char*>(&crc), sizeof(crc));
  return out;
}

// The archive inside a framed file, or why it is refused.
Result<ArchiveReader> unframed(const std::string& bytes, const char* magic, const char* what) {
  const std::size_t n = std::strlen(magic);
  if (bytes.size() < n + 4 || bytes.compare(0, n, magic) != 0)
    return refused(std::string("not a sabodem ") + what + " of this format");
  std::uint32_t crc = 0;
  std::memcpy(&crc, bytes.data() + bytes.size() - 4, 4);
  if (crc32(bytes.data(), bytes.size() - 4) != crc)
    return refused("checksum mismatch (damaged or cut short)");
  return ArchiveReader(bytes.data() + n, bytes.size() - n - 4);
}

Status same_fingerprint(ArchiveReader& r, const std::string& fingerprint) {
  std::string f;
  if (Status s = r.get(f, "the fingerprint"); !s) return s;
  if (f != fingerprint)
    return Error{
        ErrorCode::kFailedPrecondition,
        "checkpoint: written by another build or for another case (" + f.substr(0, 300) + ")",
        "checkpoint"};
  return {};
}

}  // namespace

std::string checkpoint_fingerprint(const std::string& submitted_case) {
  // the build: the version, the compiler and the layout of the values the engine copies byte
  // for byte (the contact cache keeps each law's coefficients and history as they are in
  // memory: a build from a "-dirty" tree with a law's struct changed must not read them)
  std::string laws;
  for_each_law_index([&](auto i) {
    using Law = LawAt<decltype(i)::value>;
    for (std::size_t n : {sizeof(typename Law::Coefficients), sizeof(typename Law::History),
                          sizeof(typename Law::Params)}) {
      laws += laws.empty() ? "/" : ".";
      laws += std::to_string(n);
    }
  });
  std::string f = std::string("sabodem ") + SABODEM_VERSION + " " + git_revision() + "; " +
                  SABODEM_BUILD_ID + "; " + __VERSION__ + "; sizes " +
                  std::to_string(sizeof(void*)) + "/" + std::to_string(sizeof(long double)) + "/" +
                  std::to_string(sizeof(LoadSummary)) + laws + "; case ";
  f += std::to_string(submitted_case.size()) + ":" + std::to_string(fnv1a(submitted_case));
  return f;
}

std::string encode_checkpoint(const JobCheckpoint& c, const std::string& fingerprint) {
  ArchiveWriter w;
  w.put(fingerprint);
  w.put(c.member);
  w.put<std::uint64_t>(c.done.size());
  for (const MemberResult& m : c.done) put_member(w, m);
  w.put(c.load_records);
  w.put(c.snapshot_records);
  w.put(c.sim_time_s);
  w.put(c.step);
  w.put(c.history);
  w.put(c.world);
  return framed(kMagic, w);
}

Result<JobCheckpoint> decode_checkpoint(const std::string& bytes, const std::string& fingerprint) {
  auto framed_archive = unframed(bytes, kMagic, "checkpoint");
  if (!framed_archive) return framed_archive.error();
  ArchiveReader& r = *framed_archive;
  JobCheckpoint c;
  if (Status s = same_fingerprint(r, fingerprint); !s) return s.error();
  std::uint64_t done = 0;
  Status st = r.get(c.member, "the member");
  if (st) st = r.get(done, "the finished members");
  if (st && (c.member < 0 || done != static_cast<std::uint64_t>(c.member)))
    return refused("member " + std::to_string(c.member) + " with " + std::to_string(done) +
                   " finished before it");
  for (std::uint64_t k = 0; st && k < done; ++k) {
    MemberResult m;
    st = get_member(r, m);
    c.done.push_back(m);
  }
  if (st) st = r.get(c.load_records, "the load record count");
  if (st) st = r.get(c.snapshot_records, "the snapshot record count");
  if (st) st = r.get(c.sim_time_s, "the simulated time");
  if (st) st = r.get(c.step, "the step");
  if (st) st = r.get(c.history, "the load history");
  if (st) st = r.get(c.world, "the engine state");
  if (!st) return st.error();
  if (!r.done()) return refused("bytes after the end");
  return c;
}

std::string encode_member_outcome(const MemberOutcome& m, const std::string& fingerprint) {
  ArchiveWriter w;
  w.put(fingerprint);
  put_member(w, m.result);
  const DesignLoads& d = m.design;
  for (double x : {d.earth_pressure_coefficient, d.deposit_height_m, d.width_m, d.sediment_load_n,
                   d.rankine_coefficient, d.sediment_load_rankine_n, d.fluid_force_n})
    w.put(x);
  w.put(d.convention);
  w.put(static_cast<std::uint8_t>(m.measured));
  w.put(m.dt_s);
  w.put(m.inner_dt_s);
  w.put(m.inner_steps);
  return framed(kMemberMagic, w);
}

Result<MemberOutcome> decode_member_outcome(const std::string& bytes,
                                            const std::string& fingerprint) {
  auto framed_archive = unframed(bytes, kMemberMagic, "member result");
  if (!framed_archive) return framed_archive.error();
  ArchiveReader& r = *framed_archive;
  MemberOutcome m;
  Status st = same_fingerprint(r, fingerprint);
  if (st) st = get_member(r, m.result);
  DesignLoads& d = m.design;
  for (double* x :
       {&d.earth_pressure_coefficient, &d.deposit_height_m, &d.width_m, &d.sediment_load_n,
        &d.rankine_coefficient, &d.sediment_load_rankine_n, &d.fluid_force_n})
    if (st) st = r.get(*x, "the design loads");
  if (st) st = r.get(d.convention, "the design load's convention");
  std::uint8_t measured = 0;
  if (st) st = r.get(measured, "the measured load");
  if (st && measured > static_cast<std::uint8_t>(MeasuredLoad::kContact))
    st = refused("measured load " + std::to_string(measured));
  m.measured = static_cast<MeasuredLoad>(measured);
  if (st) st = r.get(m.dt_s, "the time step");
  if (st) st = r.get(m.inner_dt_s, "the inner time step");
  if (st) st = r.get(m.inner_steps, "the inner steps");
  if (!st) return st.error();
  if (!r.done()) return refused("bytes after the end");
  return m;
}

}  // namespace sabodem::server
