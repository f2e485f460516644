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

// Each record's fields, listed once for both directions (core/state_archive.h).
template <class A, class M>
void visit_member(A& a, M& m) {
  a.io(m.summary, "a member's summary");
  a.io(m.trapped, "a member's trapped count");
  a.io(m.passed, "a member's passed count");
  a.io(m.steps, "a member's steps");
}

template <class A, class C>
void visit_checkpoint(A& a, C& c) {
  a.io(c.member, "the member");
  std::uint64_t done = c.done.size();
  a.io(done, "the finished members");
  if constexpr (A::kReading) {
    if (a.ok() && (c.member < 0 || done != static_cast<std::uint64_t>(c.member)))
      a.fail(refused("member " + std::to_string(c.member) + " with " + std::to_string(done) +
                     " finished before it"));
    // one at a time: a damaged count cannot allocate more than the bytes hold
    for (std::uint64_t k = 0; a.ok() && k < done; ++k) {
      MemberResult m;
      visit_member(a, m);
      c.done.push_back(m);
    }
  } else {
    for (const MemberResult& m : c.done) visit_member(a, m);
  }
  a.io(c.load_records, "the load record count");
  a.io(c.snapshot_records, "the snapshot record count");
  a.io(c.sim_time_s, "the simulated time");
  a.io(c.step, "the step");
  a.io(c.history, "the load history");
  a.io(c.world, "the engine state");
}

template <class A, class M>
void visit_outcome(A& a, M& m) {
  visit_member(a, m.result);
  auto& d = m.design;
  for (auto* x :
       {&d.earth_pressure_coefficient, &d.deposit_height_m, &d.width_m, &d.sediment_load_n,
        &d.rankine_coefficient, &d.sediment_load_rankine_n, &d.fluid_force_n})
    a.io(*x, "the design loads");
  a.io(d.convention, "the design load's convention");
  a.template io_as<std::uint8_t>(m.measured, "the measured load");
  if constexpr (A::kReading)
    if (a.ok() &&
        static_cast<std::uint8_t>(m.measured) > static_cast<std::uint8_t>(MeasuredLoad::kContact))
      a.fail(refused("measured load " + std::to_string(static_cast<int>(m.measured))));
  a.io(m.dt_s, "the time step");
  a.io(m.inner_dt_s, "the inner time step");
  a.io(m.inner_steps, "the inner steps");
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

namespace {

// A framed record: magic, the fingerprint, what `visit` lists, a crc32 of all.
template <class T, class Visit>
std::string encode(const char* magic, const T& record, const std::string& fingerprint,
                   Visit visit) {
  ArchiveWriter w;
  w.put(fingerprint);
  visit(w, record);
  return framed(magic, w);
}

// The record back, or why it is refused (another format, damage, another build or case).
template <class T, class Visit>
Result<T> decode(const std::string& bytes, const char* magic, const char* what,
                 const std::string& fingerprint, Visit visit) {
  auto framed_archive = unframed(bytes, magic, what);
  if (!framed_archive) return framed_archive.error();
  ArchiveReader& r = *framed_archive;
  if (Status s = same_fingerprint(r, fingerprint); !s) return s.error();
  T record;
  visit(r, record);
  if (!r.ok()) return r.status().error();
  if (!r.done()) return refused("bytes after the end");
  return record;
}

}  // namespace

std::string encode_checkpoint(const JobCheckpoint& c, const std::string& fingerprint) {
  return encode(kMagic, c, fingerprint, [](auto& a, auto& x) { visit_checkpoint(a, x); });
}

Result<JobCheckpoint> decode_checkpoint(const std::string& bytes, const std::string& fingerprint) {
  return decode<JobCheckpoint>(bytes, kMagic, "checkpoint", fingerprint,
                               [](auto& a, auto& x) { visit_checkpoint(a, x); });
}

std::string encode_member_outcome(const MemberOutcome& m, const std::string& fingerprint) {
  return encode(kMemberMagic, m, fingerprint, [](auto& a, auto& x) { visit_outcome(a, x); });
}

Result<MemberOutcome> decode_member_outcome(const std::string& bytes,
                                            const std::string& fingerprint) {
  return decode<MemberOutcome>(bytes, kMemberMagic, "member result", fingerprint,
                               [](auto& a, auto& x) { visit_outcome(a, x); });
}

}  // namespace sabodem::server
