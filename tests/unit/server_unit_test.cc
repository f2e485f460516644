// Server pieces: the record log survives a torn tail and refuses corrupt records; the case
// mapping gives defaults for absent fields, keeps present zeros, and round-trips; the shipped
// case files are valid, and the ensemble case is the paper's case with members.
#include <gtest/gtest.h>

#include <cmath>

#include <unistd.h>
#include <chrono>
#include <cstdio>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>

#include <nlohmann/json.hpp>

#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/server/api/metrics_endpoint.h"
#include "sabodem/server/app/json_log_formatter.h"
#include "sabodem/server/case/case_fields.h"
#include "sabodem/server/case/case_mapping.h"
#include "sabodem/server/case/field_ranges.h"
#include "sabodem/server/case/proto_json.h"
#include "sabodem/server/jobs/ensemble_summary.h"
#include "sabodem/server/jobs/wall_time_model.h"
#include "sabodem/server/store/record_log.h"
#include "support/server_process.h"

namespace sabodem::testing {
namespace {

using server::RecordLog;

TEST(RecordLog, TornTailIsDroppedAndEverythingBeforeSurvives) {
  const std::string dir = temp_dir("log");
  const std::string path = dir + "/a.log";
  {
    RecordLog log;
    ASSERT_TRUE(log.open(path, true).ok());
    for (int i = 0; i < 100; ++i) ASSERT_TRUE(log.append("record " + std::to_string(i)).ok());
  }
  // a crash mid-write: half a header and some bytes at the end
  {
    std::ofstream f(path, std::ios::app | std::ios::binary);
    f.write("\x20\x00\x00\x00\x12\x34", 6);
  }
  RecordLog log;
  ASSERT_TRUE(log.open(path, true).ok());
  ASSERT_EQ(log.size(), 100u);
  auto recs = log.read(98, 10);
  ASSERT_TRUE(recs.ok());
  ASSERT_EQ(recs->size(), 2u);
  EXPECT_EQ((*recs)[1], "record 99");
  // appending continues after the last whole record
  ASSERT_TRUE(log.append("record 100").ok());
  RecordLog again;
  ASSERT_TRUE(again.open(path, false).ok());
  EXPECT_EQ(again.size(), 101u);
}

TEST(RecordLog, ADamagedRecordIsSkippedReportedAndNeverTruncated) {
  const std::string dir = temp_dir("log");
  const std::string path = dir + "/b.log";
  {
    RecordLog log;
    ASSERT_TRUE(log.open(path, true).ok());
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(log.append(std::string(50, 'a' + i)).ok());
  }
  const auto size_before = std::filesystem::file_size(path);
  {  // flip a payload byte of record 5 (each record: 8 header + 50 payload bytes)
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(5 * 58 + 8 + 10);
    f.put('#');
  }
  for (bool writable : {false, true}) {
    RecordLog log;
    ASSERT_TRUE(log.open(path, writable).ok());
    // never a record that fails its checksum, and every other one still there, in order
    ASSERT_EQ(log.size(), 9u);
    auto recs = log.read(0, 100);
    ASSERT_TRUE(recs.ok());
    for (int i = 0, k = 0; i < 10; ++i)
      if (i != 5) {
        EXPECT_EQ((*recs)[k++], std::string(50, 'a' + i));
      }
    ASSERT_EQ(log.damage().size(), 1u);
    EXPECT_EQ(log.damage()[0].offset, 5u * 58u);
    EXPECT_EQ(log.damage()[0].bytes, 58u);
    EXPECT_EQ(log.damage()[0].first_record, 5u);
    EXPECT_EQ(std::filesystem::file_size(path), size_before);  // not truncated, not by a writer
  }
}

TEST(RecordLog, GarbageAndZeroFilledBlocksInventNoRecords) {
  const std::string dir = temp_dir("log");
  const std::string path = dir + "/g.log";
  {
    std::ofstream f(path, std::ios::binary);
    f << std::string(4096, '\0');
    for (int i = 0; i < 4096; ++i) f.put(static_cast<char>((i * 7919) & 0xFF));
  }
  RecordLog log;
  ASSERT_TRUE(log.open(path, false).ok());
  // zero-length records are legal, so a zero block reads as such; but nothing past it does
  EXPECT_LE(log.size(), 4096u / 8u);
  EXPECT_FALSE(log.damage().empty());
  EXPECT_EQ(std::filesystem::file_size(path), 8192u);
}

// Megabytes of damage (a clobbered extent) cost one read per window, not per byte, and the whole
// records after it are found wherever the damage ends - also right across a window's edge.
TEST(RecordLog, RecordsAfterMegabytesOfDamageAreFoundAcrossWindowEdges) {
  for (std::size_t damage : {std::size_t{4} << 20, (std::size_t{1} << 20) - 3}) {
    const std::string dir = temp_dir("log"), path = dir + "/big.log";
    auto records = [&](const std::string& name, const std::string& prefix) {
      RecordLog log;
      EXPECT_TRUE(log.open(dir + "/" + name, true).ok());
      for (int i = 0; i < 5; ++i) EXPECT_TRUE(log.append(prefix + std::to_string(i)).ok());
      log.close();
      std::ifstream in(dir + "/" + name, std::ios::binary);
      return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    };
    {  // 5 records, the damage, 5 records
      std::ofstream f(path, std::ios::binary);
      f << records("a.log", "before ");
      std::uint64_t x = 88172645463325252ull;  // xorshift: garbage that is not zeros
      for (std::size_t i = 0; i < damage; ++i) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        f.put(static_cast<char>(x));
      }
      f << records("b.log", "after ");
    }
    const auto t0 = std::chrono::steady_clock::now();
    RecordLog log;
    ASSERT_TRUE(log.open(path, false).ok());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%zu bytes of damage scanned in %.3f s\n", damage, s);
    ASSERT_EQ(log.size(), 10u);
    auto recs = log.read(5, 5);
    ASSERT_TRUE(recs.ok());
    EXPECT_EQ((*recs)[0], "after 0");
    EXPECT_EQ((*recs)[4], "after 4");
    ASSERT_EQ(log.damage().size(), 1u);
    EXPECT_EQ(log.damage()[0].bytes, damage);
  }
}

TEST(RecordLog, TheWriterTruncatesToARecordCountDamageIncluded) {
  const std::string path = temp_dir("log") + "/t.log";
  {
    RecordLog log;
    ASSERT_TRUE(log.open(path, true).ok());
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(log.append(std::string(50, 'a' + i)).ok());
  }
  {  // damage in record 7
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(7 * 58 + 20);
    f.put('#');
  }
  RecordLog log;
  ASSERT_TRUE(log.open(path, true).ok());
  ASSERT_EQ(log.damage().size(), 1u);
  ASSERT_TRUE(log.truncate(6).ok());
  EXPECT_EQ(log.size(), 6u);
  EXPECT_TRUE(log.damage().empty());
  EXPECT_EQ(std::filesystem::file_size(path), 6u * 58u);
  ASSERT_TRUE(log.append("again").ok());
  ASSERT_TRUE(log.truncate(0).ok());
  EXPECT_EQ(std::filesystem::file_size(path), 0u);
  RecordLog view;
  ASSERT_TRUE(view.open(path, false).ok());
  EXPECT_EQ(view.size(), 0u);
}

TEST(RecordLog, AFollowerReadsOnlyWholeRecordsAsTheyArrive) {
  const std::string path = temp_dir("log") + "/f.log";
  RecordLog follower;
  ASSERT_TRUE(follower.follow(path).ok());  // not there yet: an empty log
  EXPECT_EQ(follower.size(), 0u);
  RecordLog writer;
  ASSERT_TRUE(writer.open(path, true).ok());
  for (const char* r : {"r0", "r1", "r2"}) ASSERT_TRUE(writer.append(r).ok());
  ASSERT_TRUE(follower.refresh().ok());
  EXPECT_EQ(follower.size(), 3u);
  // a record half written (its header only): not counted until its payload is there
  const std::string payload(40, 'x');
  const std::uint32_t head[2] = {40u, server::crc32(payload.data(), payload.size())};
  {
    std::ofstream f(path, std::ios::app | std::ios::binary);
    f.write(reinterpret_cast<const char*>(head), 8);
  }
  ASSERT_TRUE(follower.refresh().ok());
  EXPECT_EQ(follower.size(), 3u);
  EXPECT_TRUE(follower.damage().empty());
  {
    std::ofstream f(path, std::ios::app | std::ios::binary);
    f.write(payload.data(), 40);
  }
  ASSERT_TRUE(follower.refresh().ok());
  ASSERT_EQ(follower.size(), 4u);
  auto recs = follower.read(2, 5);
  ASSERT_TRUE(recs.ok());
  ASSERT_EQ(recs->size(), 2u);
  EXPECT_EQ((*recs)[0], "r2");
  EXPECT_EQ((*recs)[1], payload);
  // a reader that open()ed while a record was half written takes it for damage at the end;
  // refresh() reads it once whole
  RecordLog opened;
  {
    std::ofstream f(path, std::ios::app | std::ios::binary);
    f.write(reinterpret_cast<const char*>(head), 8);
  }
  ASSERT_TRUE(opened.open(path, false).ok());
  EXPECT_EQ(opened.size(), 4u);
  EXPECT_EQ(opened.damage().size(), 1u);
  {
    std::ofstream f(path, std::ios::app | std::ios::binary);
    f.write(payload.data(), 40);
  }
  ASSERT_TRUE(opened.refresh().ok());
  EXPECT_EQ(opened.size(), 5u);
  EXPECT_TRUE(opened.damage().empty());
  // the writer starts the log again (a task run a second time): the reader indexes it anew
  // rather than keep records that are not there any more
  writer.close();
  std::filesystem::remove(path);
  RecordLog again;
  ASSERT_TRUE(again.open(path, true).ok());
  ASSERT_TRUE(again.append("new").ok());
  ASSERT_TRUE(follower.refresh().ok());
  ASSERT_EQ(follower.size(), 1u);
  EXPECT_EQ((*follower.read(0, 1))[0], "new");
  ASSERT_TRUE(again.truncate(0).ok());  // the same file cut shorter
  ASSERT_TRUE(follower.refresh().ok());
  EXPECT_EQ(follower.size(), 0u);
}

TEST(CaseMapping, AbsentFieldsTakeDefaultsPresentZerosStay) {
  auto c = server::parse_case_json(
      R"({"contact": {"all": {"friction": 0}}, "flume": {"slope_deg": 0}, "dam": {}})");
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  std::vector<server::Violation> v;
  const CaseSettings s = server::to_settings(*c, &v);
  EXPECT_TRUE(v.empty());
  EXPECT_EQ(s.contact.boulder_boulder.of<LinearSpringDashpot>().friction, 0.0);  // a present 0
  EXPECT_EQ(s.flume.slope_deg, 0.0);
  EXPECT_EQ(s.flume.length_m, 4.35);  // absent: the paper's value
  EXPECT_TRUE(s.has_dam);
  EXPECT_EQ(s.dam.height_m, 0.26);
  auto nodam = server::parse_case_json("{}");
  ASSERT_TRUE(nodam.ok());
  EXPECT_FALSE(server::to_settings(*nodam, nullptr).has_dam);
}

TEST(CaseMapping, NormalizedCaseRoundTrips) {
  CaseSettings s = paper_flume_case();
  s.flow.deposit_drag_factor = 0.3;
  s.flow.voidage_drag = true;
  s.flow.water_viscosity_pa_s = 2e-3;
  s.flow.buoyancy_against_gravity = true;
  s.flow.trapping_profile_at_dam_depth = true;
  s.flow.turbulence_along_flow = true;
  s.flow.water_over_deposit = true;
  s.dam.beam_levels = {0.3, 0.6, 1.0};
  s.numerics.rotation = RotationMethod::kPostureMatrix;
  const v1::Case p = server::to_proto(s);
  auto parsed = server::parse_case_json(server::case_to_json(p));
  ASSERT_TRUE(parsed.ok());
  const CaseSettings back = server::to_settings(*parsed, nullptr);
  EXPECT_EQ(back.flow.deposit_drag_factor, 0.3);
  EXPECT_TRUE(back.flow.voidage_drag);
  EXPECT_EQ(back.flow.water_viscosity_pa_s, 2e-3);
  EXPECT_TRUE(back.flow.buoyancy_against_gravity);
  EXPECT_TRUE(back.flow.trapping_profile_at_dam_depth);
  EXPECT_TRUE(back.flow.turbulence_along_flow);
  EXPECT_TRUE(back.flow.water_over_deposit);
  EXPECT_EQ(back.dam.beam_levels, s.dam.beam_levels);
  EXPECT_EQ(back.numerics.rotation, RotationMethod::kPostureMatrix);
  EXPECT_EQ(server::case_to_json(server::to_proto(back)), server::case_to_json(p));
}

Result<v1::Case> read_shipped_case(const std::string& name) {
  std::ifstream in(std::string(SABODEM_SOURCE_DIR) + "/cases/" + name);
  std::stringstream ss;
  ss << in.rdbuf();
  return server::parse_case_json(ss.str());
}

TEST(CaseMapping, ShippedCasesAreValid) {
  for (const char* name : {"flume-1-40.json", "flume-1-40-ensemble.json", "demo-dam.json"}) {
    auto c = read_shipped_case(name);
    ASSERT_TRUE(c.ok()) << name << ": " << c.error().to_string();
    const auto v = server::validate(*c, nullptr);
    EXPECT_TRUE(v.empty()) << name << ": "
                           << (v.empty() ? "" : v[0].field + ": " + v[0].description);
  }
}

// The ensemble case is the paper's case with members (and one thread per member): any other
// difference is drift between two files that docs/validation.md treats as one case.
TEST(CaseMapping, EnsembleCaseIsThePaperCaseWithMembers) {
  auto single = read_shipped_case("flume-1-40.json");
  auto ensemble = read_shipped_case("flume-1-40-ensemble.json");
  ASSERT_TRUE(single.ok() && ensemble.ok());
  EXPECT_GT(ensemble->ensemble().members(), 1);
  for (v1::Case* c : {&single.value(), &ensemble.value()}) {
    c->clear_name();
    c->clear_ensemble();
    c->mutable_numerics()->clear_threads();
    if (c->numerics().ByteSizeLong() == 0) c->clear_numerics();
  }
  std::string diff;
  google::protobuf::util::MessageDifferencer d;
  d.ReportDifferencesToString(&diff);
  EXPECT_TRUE(d.Compare(*single, *ensemble)) << diff;
}

TEST(CaseMapping, ErrorsConvertToGrpcStatusOnce) {
  EXPECT_EQ(server::to_grpc_status(Error::invalid("flow.depth_m", "must be > 0")).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(server::to_grpc_status(Error{ErrorCode::kLimitExceeded, "x", ""}).error_code(),
            grpc::StatusCode::RESOURCE_EXHAUSTED);
  const grpc::Status st = server::invalid_argument({{"a.b", "must be > 0"}, {"c", "bad"}});
  EXPECT_NE(st.error_message().find("a.b: must be > 0"), std::string::npos);
  EXPECT_NE(st.error_message().find("2 problems"), std::string::npos);
}

}  // namespace
}  // namespace sabodem::testing

namespace sabodem {
namespace {

// Every numeric field of sabodem.v1.Case, at any depth, has a range: a field added to the proto
// without one fails here, not in a user's run.
void every_number_has_a_range(const google::protobuf::Descriptor* d, std::set<std::string>* seen) {
  if (!seen->insert(d->full_name()).second) return;
  for (int i = 0; i < d->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* f = d->field(i);
    using FD = google::protobuf::FieldDescriptor;
    switch (f->cpp_type()) {
      case FD::CPPTYPE_MESSAGE:
        every_number_has_a_range(f->message_type(), seen);
        break;
      case FD::CPPTYPE_DOUBLE:
      case FD::CPPTYPE_FLOAT:
      case FD::CPPTYPE_INT32:
      case FD::CPPTYPE_INT64:
      case FD::CPPTYPE_UINT32:
      case FD::CPPTYPE_UINT64:
        EXPECT_NE(server::find_range(f->full_name()), nullptr) << f->full_name() << " has no range";
        break;
      default:
        break;
    }
  }
}

TEST(FieldRanges, EveryNumericFieldOfACaseHasOne) {
  std::set<std::string> seen;
  every_number_has_a_range(v1::Case::descriptor(), &seen);
  EXPECT_GE(seen.size(), 10u);
  // and no row of the field table names a field that does not exist
  for (const server::CaseField& r : server::case_fields())
    EXPECT_FALSE(r.chain.empty()) << r.path << " names no field of sabodem.v1.Case";
}

TEST(FieldRanges, EveryShippedCaseIsInsideThem) {
  int cases = 0;
  for (const auto& f :
       std::filesystem::directory_iterator(std::string(SABODEM_SOURCE_DIR) + "/cases")) {
    if (f.path().extension() != ".json") continue;
    const std::string name = f.path().filename().string();
    auto text = server::read_file(f.path().string());
    ASSERT_TRUE(text.ok()) << name;
    const auto j = nlohmann::json::parse(*text, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << name << ": not JSON";
    if (j.contains("vary")) continue;  // a sweep file (a base case and its variations)
    ++cases;
    auto c = server::parse_case_json(*text);
    ASSERT_TRUE(c.ok()) << name << ": " << c.error().to_string();
    std::vector<server::Violation> v;
    server::check_fields(*c, &v);
    EXPECT_TRUE(v.empty()) << name << ": "
                           << (v.empty() ? "" : v[0].field + " " + v[0].description);
  }
  EXPECT_GE(cases, 7);
}

TEST(FieldRanges, Utf8IsCheckedToTheByte) {
  EXPECT_EQ(server::first_invalid_utf8("plain ascii"), std::string::npos);
  EXPECT_EQ(server::first_invalid_utf8("d\xc3\xa9j\xc3\xa0 \xe2\x82\xac \xf0\x9f\x98\x80"),
            std::string::npos);
  EXPECT_EQ(server::first_invalid_utf8("ab\xff"), 2u);
  EXPECT_EQ(server::first_invalid_utf8("ab\xc0\xaf"), 2u);         // overlong '/'
  EXPECT_EQ(server::first_invalid_utf8("a\xed\xa0\x80"), 1u);      // a surrogate
  EXPECT_EQ(server::first_invalid_utf8("a\xe2\x82"), 1u);          // cut short
  EXPECT_EQ(server::first_invalid_utf8("a\xf4\x90\x80\x80"), 1u);  // past U+10FFFF
}

}  // namespace
}  // namespace sabodem

namespace sabodem {
namespace {

// Found by reading what the fuzzer reaches (UBSan: float-to-int overflow in the pile layout): a
// 1e-300 m boulder is inside its field's range, and the lattice counts it implies must clamp,
// not wrap. The case is then refused by a limit, never built.
TEST(FieldRanges, AbsurdRatiosOfInRangeFieldsClampInsteadOfOverflowing) {
  auto c = server::parse_case_json(
      R"({"boulders": {"count": 1, "diameter_min_m": 1e-300, "diameter_max_m": 1e-300}})");
  ASSERT_TRUE(c.ok());
  CaseSettings s;
  const auto v = server::validate(*c, &s);
  EXPECT_TRUE(v.empty());  // every field alone is fine; the step limit refuses it later
  s.numerics.threads = 1;
  auto scene = build_case(s);
  if (scene) {
    EXPECT_LT(scene->world->dt(), 1e-100);  // a step no server would accept
  }
}

// --log-format json: every line one JSON object, whatever the message holds, with the job and
// member a message names as fields of their own.
TEST(JsonLogLine, EscapesAndNamesTheJob) {
  using server::json_log_line;
  EXPECT_EQ(json_log_line("2026-12-18T10:04:24.355Z", "info", "plain"),
            R"({"time":"2026-12-18T10:04:24.355Z","level":"info","msg":"plain"})");
  EXPECT_EQ(json_log_line("t", "warn", "a \"quoted\" \\ path\nnext\tline\x01"),
            R"({"time":"t","level":"warn","msg":"a \"quoted\" \\ path\nnext\tline\u0001"})");
  EXPECT_EQ(
      json_log_line("t", "info", "job job-17-0 member 2: 3 checkpoints"),
      R"({"time":"t","level":"info","msg":"job job-17-0 member 2: 3 checkpoints","job":"job-17-0","member":2})");
  EXPECT_EQ(
      json_log_line("t", "info", "retention: job job-17-1 removed"),
      R"({"time":"t","level":"info","msg":"retention: job job-17-1 removed","job":"job-17-1"})");
  // "job store: ..." names no job; an id inside a word is not one
  EXPECT_EQ(json_log_line("t", "info", "job store: 3 jobs"),
            R"({"time":"t","level":"info","msg":"job store: 3 jobs"})");
  EXPECT_EQ(json_log_line("t", "info", "myjob-1 x"),
            R"({"time":"t","level":"info","msg":"myjob-1 x"})");
}

// The exposition text: every family has HELP and TYPE, every job state a line (0 when none),
// label values escaped.
TEST(PrometheusText, EveryFamilyAndState) {
  server::MetricsSample m;
  m.jobs_by_state[v1::RUNNING] = 2;
  m.queue_depth = 3;
  m.workers = 2;
  m.steps_per_s = 1.5e4;
  m.streams_open = 4;
  m.stored_bytes = 123456789012ull;
  const std::string t = server::prometheus_text(m);
  for (const char* line :
       {"sabodem_jobs{state=\"RUNNING\"} 2\n", "sabodem_jobs{state=\"QUEUED\"} 0\n",
        "sabodem_jobs{state=\"DAMAGED\"} 0\n", "sabodem_queue_depth 3\n", "sabodem_workers 2\n",
        "sabodem_steps_per_second 15000\n", "sabodem_streams_open 4\n",
        "sabodem_stored_bytes 123456789012\n", "# TYPE sabodem_jobs gauge\n"})
    EXPECT_NE(t.find(line), std::string::npos) << line << " not in\n" << t;
  EXPECT_EQ(t.find("UNSPECIFIED"), std::string::npos);
  std::istringstream in(t);
  int help = 0, type = 0;
  for (std::string l; std::getline(in, l);) {
    help += l.rfind("# HELP ", 0) == 0;
    type += l.rfind("# TYPE ", 0) == 0;
  }
  EXPECT_EQ(help, 8);
  EXPECT_EQ(type, 8);
}

// --output json and summary.json: 64-bit counts as JSON numbers (proto3 JSON writes strings),
// nested and repeated ones too; Timestamps stay RFC 3339 strings; other fields untouched.
TEST(ProtoJson, SixtyFourBitCountsAreNumbers) {
  v1::Job job;
  job.set_id("job-1-0");
  job.mutable_progress()->set_steps(9007199254740993LL);  // 2^53 + 1: exact, not a double
  job.mutable_progress()->set_load_samples(7);
  job.mutable_progress()->set_fraction(0.25);
  job.mutable_created()->set_seconds(1797600000);
  job.mutable_summary()->set_trapped_boulders(12);
  const auto j = nlohmann::json::parse(server::proto_to_json(job));
  EXPECT_TRUE(j["progress"]["steps"].is_number_integer());
  EXPECT_EQ(j["progress"]["steps"].get<std::int64_t>(), 9007199254740993LL);
  EXPECT_EQ(j["progress"]["load_samples"], 7);
  EXPECT_EQ(j["progress"]["fraction"], 0.25);
  EXPECT_EQ(j["summary"]["trapped_boulders"], 12);
  EXPECT_TRUE(j["created"].is_string());
  EXPECT_EQ(j["id"], "job-1-0");
  v1::Case c;
  c.set_seed(18446744073709551615ull);  // uint64's largest
  const auto k = nlohmann::json::parse(server::proto_to_json(c, {.pretty = false}));
  EXPECT_EQ(k["seed"].get<std::uint64_t>(), 18446744073709551615ull);
  // and the text parses back to the same message
  v1::Job back;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(server::proto_to_json(job), &back).ok());
  EXPECT_EQ(back.progress().steps(), 9007199254740993LL);
}

// Case files: errors a person can act on. A syntax error has its line and column and shows the
// line with a caret; an unknown field names its path and the nearest field; a key given twice
// is named (not protobuf's "oneof field '_count' is already set").
TEST(CaseJsonErrors, LineColumnSuggestionAndDuplicate) {
  auto syntax =
      server::parse_case_json("{\"name\": \"x\",\n \"flume\": {\"length_m\": 4 \"width_m\": 0.3}}");
  ASSERT_FALSE(syntax.ok());
  EXPECT_EQ(syntax.error().field, "case_json");
  EXPECT_NE(syntax.error().message.find("line 2, column 34"), std::string::npos)
      << syntax.error().message;
  EXPECT_NE(syntax.error().message.find("\n   \"flume\": {\"length_m\": 4 \"width_m\": 0.3}}\n"),
            std::string::npos)
      << syntax.error().message;
  EXPECT_EQ(syntax.error().message.find("json.exception"), std::string::npos);
  auto typo = server::parse_case_json(R"({"flume": {"lenght_m": 4}})");
  ASSERT_FALSE(typo.ok());
  EXPECT_EQ(typo.error().field, "flume.lenght_m");
  EXPECT_NE(typo.error().message.find("did you mean `length_m`?"), std::string::npos)
      << typo.error().message;
  auto top = server::parse_case_json(R"({"boulder": {}})");
  ASSERT_FALSE(top.ok());
  EXPECT_NE(top.error().message.find("did you mean `boulders`?"), std::string::npos);
  auto far = server::parse_case_json(R"({"flume": {"xyzzy": 1}})");
  ASSERT_FALSE(far.ok());
  EXPECT_NE(far.error().message.find("its fields: length_m, width_m"), std::string::npos)
      << far.error().message;
  auto twice = server::parse_case_json(R"({"boulders": {"count": 4, "count": 5}})");
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().field, "boulders.count");
  EXPECT_NE(twice.error().message.find("given twice"), std::string::npos);
  auto deep = server::parse_case_json(
      R"({"dam": {"material": {"density_kg_m3": 1}}, "seed": 1, "seed": 2})");
  ASSERT_FALSE(deep.ok());
  EXPECT_EQ(deep.error().field, "seed");
  auto empty = server::parse_case_json("  \n");
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.error().message.find("at least {}"), std::string::npos);
  auto array = server::parse_case_json("[1, 2]");
  ASSERT_FALSE(array.ok());
  EXPECT_NE(array.error().message.find("JSON object"), std::string::npos);
  // a number no double holds is refused, not thrown (found by fuzz_case_json)
  auto huge = server::parse_case_json(R"({"flume": {"length_m": 1e400}})");
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.error().field, "case_json");
  EXPECT_NE(huge.error().message.find("1e400"), std::string::npos) << huge.error().message;
  // camelCase names (proto3 JSON's) are still fields, not typos
  EXPECT_TRUE(server::parse_case_json(R"({"flume": {"lengthM": 4}})").ok());
}

// A gap without a column count: as many columns as fit the dam's width; said in a note, as a
// case without a dam is.
TEST(CaseNotes, GapAloneFitsColumnsAndNoDamIsSaid) {
  auto c = server::parse_case_json(R"({"dam": {"clear_gap_m": 0.05}})");
  ASSERT_TRUE(c.ok());
  std::vector<server::Violation> v;
  const CaseSettings s = server::to_settings(*c, &v);
  EXPECT_TRUE(v.empty());
  // (0.27 - 0.015) / (0.05 + 0.015) = 3.9: 3 gaps, 4 columns
  EXPECT_EQ(s.dam.columns_per_face, 4);
  EXPECT_DOUBLE_EQ(s.dam.clear_gap_m, 0.05);
  auto notes = server::case_notes(*c, s);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("dam.columns_per_face = 4"), std::string::npos) << notes[0];
  auto narrow = server::parse_case_json(R"({"dam": {"clear_gap_m": 0.01}})");
  EXPECT_EQ(server::to_settings(*narrow, &v).dam.columns_per_face, 11);  // 0.255 / 0.025 = 10.2
  // a count given is kept, gap or not
  auto both = server::parse_case_json(R"({"dam": {"clear_gap_m": 0.05, "columns_per_face": 3}})");
  EXPECT_EQ(server::to_settings(*both, &v).dam.columns_per_face, 3);
  auto none = server::parse_case_json("{}");
  const auto nn = server::case_notes(*none, server::to_settings(*none, &v));
  ASSERT_EQ(nn.size(), 1u);
  EXPECT_NE(nn[0].find("no dam load is computed"), std::string::npos);
}

TEST(CaseNotes, TheDamSitsInAnotherFlumeAsThePapersDoes) {
  auto c = server::parse_case_json(R"({"flume": {"length_m": 6.0, "width_m": 0.5}, "dam": {}})");
  ASSERT_TRUE(c.ok());
  std::vector<server::Violation> v;
  const CaseSettings s = server::to_settings(*c, &v);
  EXPECT_NEAR(s.dam.upstream_face_x_m, 6.0 - (4.35 - 4.2), 1e-12);  // 0.15 m before the end
  EXPECT_NEAR(s.dam.width_m, 0.5 - (0.30 - 0.27), 1e-12);           // 15 mm from each wall
  const auto notes = server::case_notes(*c, s);
  auto said = [&](const std::string& what) {
    for (const std::string& n : notes)
      if (n.find(what) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(said("dam.upstream_face_x_m = 5.85 m"));
  EXPECT_TRUE(said("dam.width_m = 0.47 m"));
  // given dimensions are kept, and nothing is said about them
  auto given =
      server::parse_case_json(R"({"flume": {"length_m": 6.0}, "dam": {"upstream_face_x_m": 3.0}})");
  EXPECT_DOUBLE_EQ(server::to_settings(*given, &v).dam.upstream_face_x_m, 3.0);
  for (const std::string& n : server::case_notes(*given, server::to_settings(*given, &v)))
    EXPECT_EQ(n.find("upstream_face_x_m"), std::string::npos) << n;
}

TEST(CaseNotes, FigureWindowsScaleWithTheBouldersOrComeFromTheCase) {
  std::vector<server::Violation> v;
  auto paper = server::parse_case_json("{}");
  const SummaryWindows p = server::to_settings(*paper, &v).figures;
  EXPECT_DOUBLE_EQ(p.load_after_front_s, 1.0);
  EXPECT_DOUBLE_EQ(p.plateau_from_s, 3.0);
  EXPECT_DOUBLE_EQ(p.plateau_to_s, 5.0);
  // 40x the boulders: Froude times x sqrt(40)
  auto big = server::parse_case_json(
      R"({"boulders": {"diameter_min_m": 1.2, "diameter_max_m": 1.6}, "dam": {}})");
  const CaseSettings b = server::to_settings(*big, &v);
  EXPECT_NEAR(b.figures.plateau_to_s, 5.0 * std::sqrt(40.0), 1e-9);
  bool said = false;
  for (const std::string& n : server::case_notes(*big, b))
    said = said || n.find("plateau over front + 19 to 31.6 s") != std::string::npos;
  EXPECT_TRUE(said);
  auto own = server::parse_case_json(R"({"figures": {"plateau_from_s": 2, "plateau_to_s": 4}})");
  const SummaryWindows o = server::to_settings(*own, &v).figures;
  EXPECT_DOUBLE_EQ(o.plateau_from_s, 2.0);
  EXPECT_DOUBLE_EQ(o.load_after_front_s, 1.0);
  // an empty window is refused naming the field
  auto bad = server::parse_case_json(R"({"figures": {"plateau_from_s": 4, "plateau_to_s": 4}})");
  const auto errors = server::validate(*bad, nullptr);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors[0].field, "figures.plateau_to_s");
  EXPECT_NE(errors[0].description.find("(figures.plateau_from_s, 3600]"), std::string::npos);
}

TEST(WallTimeModel, ThePapersCaseAtItsMeasuredTimesThenCorrectedByJobs) {
  v1::RunEstimate e;  // the paper's case as validate gives it
  e.set_boulders(1000);
  e.set_structure_elements(128);
  e.set_steps(339734);
  e.set_inner_steps(11);
  e.set_ensemble_members(1);
  e.set_threads(1);
  EXPECT_NEAR(server::WallTimeModel::prior_seconds(e), 50.9, 0.02 * 50.9);
  e.set_threads(2);
  EXPECT_NEAR(server::WallTimeModel::prior_seconds(e), 43.5, 0.02 * 43.5);
  e.set_ensemble_members(5);  // members run one after another
  EXPECT_NEAR(server::WallTimeModel::prior_seconds(e), 5 * 43.5, 0.02 * 5 * 43.5);
  e.set_ensemble_members(1);

  server::WallTimeModel m;
  const double prior = server::WallTimeModel::prior_seconds(e);
  EXPECT_DOUBLE_EQ(m.estimate(e).seconds, prior);
  EXPECT_NE(m.estimate(e).basis.find("no job with 2 threads"), std::string::npos);
  // two jobs that took twice their estimate, one with another thread count (not counted)
  m.observe(e, 2.0 * prior);
  m.observe(e, 2.0 * prior);
  v1::RunEstimate one = e;
  one.set_threads(1);
  m.observe(one, 10.0 * server::WallTimeModel::prior_seconds(one));
  EXPECT_NEAR(m.estimate(e).seconds, 2.0 * prior, 1e-9 * prior);
  EXPECT_NE(m.estimate(e).basis.find("last 2 jobs this server ran with 2 threads (they took "
                                     "2.00 x"),
            std::string::npos)
      << m.estimate(e).basis;
  // the correction follows the latest jobs only
  for (std::size_t i = 0; i < server::WallTimeModel::kWindow; ++i) m.observe(e, prior);
  EXPECT_NEAR(m.estimate(e).seconds, prior, 1e-9 * prior);
  // no work or no clock teaches nothing
  v1::RunEstimate empty;
  m.observe(empty, 5.0);
  m.observe(e, std::nan(""));
  EXPECT_NEAR(m.estimate(e).seconds, prior, 1e-9 * prior);
}

TEST(EnsembleSummary, MeanOverTheMembersThatHaveAFigureAndTheReasonWhenNoneHas) {
  server::RunFacts run;
  run.design.sediment_load_n = 34.0;
  run.measured = MeasuredLoad::kLoadCell;
  run.dt_s = 2e-5;
  run.inner_steps = 3;
  run.wall_s = 12.0;
  auto member = [](double front, double plateau, bool complete, std::int64_t trapped) {
    server::MemberResult r;
    r.summary.front_arrived = true;
    r.summary.front_arrival_s = front;
    r.summary.has_load_after_front = true;
    r.summary.load_after_front_n = 20.0;
    r.summary.plateau_complete = complete;
    r.summary.plateau_load_n = plateau;
    r.summary.plateau_load_cell_n = plateau;
    r.summary.run_end_s = complete ? 8.0 : front + 2.0;
    r.trapped = trapped;
    r.steps = 1000;
    return r;
  };
  // two members reach the plateau, the third ends before it
  const v1::Summary s = server::ensemble_summary(
      {member(1.0, 40.0, true, 10), member(1.2, 50.0, true, 13), member(1.4, 0.0, false, 30)}, run);
  EXPECT_EQ(s.ensemble_members(), 3);
  EXPECT_EQ(s.steps(), 3000);                    // the job's work
  EXPECT_NEAR(s.front_arrival_s(), 1.2, 1e-12);  // every member has it
  EXPECT_NEAR(s.ensemble_sd().front_arrival_s(), 0.2, 1e-12);
  ASSERT_TRUE(s.has_plateau_load_n());
  EXPECT_NEAR(s.plateau_load_n(), 45.0, 1e-12);  // the two that have it
  EXPECT_NEAR(s.ensemble_sd().plateau_load_n(), std::sqrt(50.0), 1e-12);
  EXPECT_NEAR(s.plateau_by_method_n().load_cell(), 45.0, 1e-12);
  EXPECT_NEAR(s.design_ratio(), 45.0 / 34.0, 1e-12);
  EXPECT_EQ(s.trapped_boulders(), 18);  // (10 + 13 + 30) / 3, rounded
  EXPECT_EQ(s.absent_size(), 0) << "the plateau has a value: no reason is carried";
  EXPECT_DOUBLE_EQ(s.dt_s(), 2e-5);
  EXPECT_EQ(s.inner_steps(), 3);
  EXPECT_DOUBLE_EQ(s.wall_s(), 12.0);
  EXPECT_FALSE(s.sabodem_version().empty());

  // no member reaches the plateau: absent, with the reason said once
  const v1::Summary none =
      server::ensemble_summary({member(1.0, 0, false, 1), member(1.1, 0, false, 2)}, run);
  EXPECT_FALSE(none.has_plateau_load_n());
  EXPECT_FALSE(none.has_design_ratio());
  EXPECT_FALSE(none.ensemble_sd().has_plateau_load_n());
  int plateau_reasons = 0;
  for (const v1::AbsentFigure& a : none.absent())
    if (a.figure() == "plateau_load_n") {
      ++plateau_reasons;
      EXPECT_NE(a.reason().find("before the plateau window"), std::string::npos) << a.reason();
    }
  EXPECT_EQ(plateau_reasons, 1);

  // one member: its own figures, no band
  const v1::Summary one = server::ensemble_summary({member(1.0, 40.0, true, 10)}, run);
  EXPECT_FALSE(one.has_ensemble_sd());
  EXPECT_EQ(one.ensemble_members(), 1);
  EXPECT_NEAR(one.plateau_load_n(), 40.0, 1e-12);
  EXPECT_EQ(one.measured_by(), "load_cell");
}

}  // namespace
}  // namespace sabodem

namespace sabodem::server {
namespace {

// numerics.contact_onset reaches every material pair of the built scene, and comes back in the
// normalized case (STEP when absent: the default scheme is unchanged).
TEST(CaseMapping, ContactOnsetReachesTheSceneAndTheNormalizedCase) {
  auto c = parse_case_json(R"({"numerics": {"contact_onset": "EXACT"}})");
  ASSERT_TRUE(c.ok());
  std::vector<Violation> v;
  const CaseSettings s = to_settings(*c, &v);
  ASSERT_TRUE(v.empty());
  EXPECT_EQ(s.numerics.contact_onset, ContactOnset::kExact);
  EXPECT_EQ(to_proto(s).numerics().contact_onset(), v1::EXACT);
  auto plain = parse_case_json("{}");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(to_proto(to_settings(*plain, &v)).numerics().contact_onset(), v1::STEP);
  EXPECT_FALSE(parse_case_json(R"({"numerics": {"contact_onset": "SMOOTH"}})").ok());
}

// contact.*.law = HERTZ_MINDLIN reaches the scene's law table with the pair's moduli (the dam's
// pair with steel's), comes back in the normalized case, runs, and is refused with a field named
// where the law cannot hold (cohesion, EXACT onset, a restitution of 0).
TEST(CaseMapping, AHertzMindlinPairReachesTheSceneAndTheNormalizedCase) {
  auto c = parse_case_json(R"({
    "flume": {"length_m": 1.0},
    "boulders": {"count": 30, "release_distance_m": 0.5},
    "flow": {"enabled": false},
    "numerics": {"threads": 1},
    "contact": {
      "all": {"law": "HERTZ_MINDLIN", "youngs_modulus_pa": 5e10, "poisson_ratio": 0.25,
              "restitution": 0.5, "friction": 0.5},
      "boulder_dam": {"other_youngs_modulus_pa": 2.1e11, "other_poisson_ratio": 0.3},
      "boulder_wall": {"law": "LINEAR_SPRING_DASHPOT"}}})");
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  std::vector<Violation> v;
  const CaseSettings s = to_settings(*c, &v);
  ASSERT_TRUE(v.empty()) << v.front().field;
  auto scene = build_case(s);
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  const ContactLawTable& laws = scene->world->laws();
  EXPECT_EQ(laws.law_index(kBoulderMaterial, kBoulderMaterial), 1u);
  EXPECT_EQ(laws.law_index(kBoulderMaterial, kWallMaterial), 0u);
  EXPECT_EQ(laws.law_index(kBoulderMaterial, kDamMaterial), 1u);
  const auto& bb = laws.params<HertzMindlin>(laws.slot(kBoulderMaterial, kBoulderMaterial));
  const auto& bd = laws.params<HertzMindlin>(laws.slot(kBoulderMaterial, kDamMaterial));
  EXPECT_NEAR(bb.effective_modulus, 5e10 / (2.0 * (1.0 - 0.25 * 0.25)), 1.0);
  EXPECT_NEAR(bd.effective_modulus, 1.0 / ((1.0 - 0.0625) / 5e10 + (1.0 - 0.09) / 2.1e11), 1.0);
  EXPECT_EQ(bb.friction, 0.5);
  EXPECT_NEAR(hertz_law_restitution(bb.damping_beta), 0.5, 1e-6);
  EXPECT_NE(scene->world->time_step().limited_by.find("Mindlin"), std::string::npos)
      << scene->world->time_step().limited_by;
  RunOptions o;
  o.end_time_s = 0.05;
  EXPECT_TRUE(scene->world->run(o, nullptr).ok());

  const v1::Case back = to_proto(s);
  EXPECT_EQ(back.contact().boulder_boulder().law(), v1::HERTZ_MINDLIN);
  EXPECT_EQ(back.contact().boulder_dam().other_youngs_modulus_pa(), 2.1e11);
  EXPECT_FALSE(back.contact().boulder_wall().has_youngs_modulus_pa());  // a linear pair as it was
  const CaseSettings again = to_settings(back, &v);
  EXPECT_EQ(again.contact.boulder_dam.of<HertzMindlin>().other_youngs_modulus_pa, 2.1e11);
  EXPECT_EQ(again.contact.boulder_boulder.of<HertzMindlin>().restitution, 0.5);

  CaseSettings bad = s;
  bad.contact.boulder_boulder.set("cohesion_n", 1.0);  // every law's: Hertz-Mindlin has none
  auto errors = validate_case(bad);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field, "contact.boulder_boulder.cohesion_n");
  bad = s;
  bad.numerics.contact_onset = ContactOnset::kExact;
  errors = validate_case(bad);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field, "numerics.contact_onset");
  auto zero =
      parse_case_json(R"({"contact": {"all": {"law": "HERTZ_MINDLIN", "restitution": 0}}})");
  ASSERT_TRUE(zero.ok());
  v.clear();
  check_fields(*zero, &v);  // the field's range, as the service checks a case
  ASSERT_FALSE(v.empty());
  EXPECT_NE(v.front().field.find("restitution"), std::string::npos) << v.front().field;
  errors = validate_case(to_settings(*zero, nullptr));  // and the engine's own check
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field, "contact.boulder_boulder.restitution");
}

}  // namespace
}  // namespace sabodem::server
