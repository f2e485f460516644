// The operator's view of a running server (issue 14): the Prometheus endpoint (--metrics-listen)
// scraped while a job runs and a stream is open, its text checked by `promtool check metrics`
// (Debian's prometheus package), its figures against what the server and the disk say; and
// --log-format json, every line of the server's log one JSON object naming its job.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "support/service_fixture.h"

namespace sabodem::testing {
namespace {

// The value on the line that starts with `series` followed by a space; NaN when there is none.
double sample(const std::string& text, const std::string& series) {
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (l.rfind(series + " ", 0) == 0) return std::stod(l.substr(series.size() + 1));
  return std::nan("");
}

std::uint64_t disk_bytes(const std::string& dir) {
  std::uint64_t b = 0;
  for (const auto& f : std::filesystem::recursive_directory_iterator(dir))
    if (f.is_regular_file()) b += f.file_size();
  return b;
}

// promtool's verdict on the text (its lint of names, types and units too): "" when it accepts.
std::string promtool_check(const std::string& text, const std::string& dir) {
  const std::string file = dir + "/scrape.txt";
  std::ofstream(file) << text;
  const CommandResult r = run_command("promtool check metrics < " + file + " 2>&1");
  if (r.exit_code == 127)
    return "promtool not found: install Debian's prometheus package (deploy/install-deps.sh)";
  return r.exit_code == 0 ? "" : "promtool check metrics failed:\n" + r.output;
}

class Metrics : public Service {
 protected:
  void SetUp() override {
    metrics_port_ = free_port();
    start(
        {"--metrics-listen", "127.0.0.1:" + std::to_string(metrics_port_), "--log-format", "json"});
  }
  std::string scrape() {
    httplib::Client c("127.0.0.1", metrics_port_);
    c.set_read_timeout(10, 0);
    auto r = c.Get("/metrics");
    if (!r) {
      ADD_FAILURE() << "no answer from the metrics endpoint on port " << metrics_port_;
      return "";
    }
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("Content-Type"), "text/plain; version=0.0.4; charset=utf-8");
    return r->body;
  }
  int metrics_port_ = 0;
};

TEST_F(Metrics, ScrapedWhileAJobRunsAndAStreamIsOpen) {
  std::string idle = scrape();
  EXPECT_EQ(promtool_check(idle, dir_), "");
  EXPECT_EQ(sample(idle, "sabodem_jobs{state=\"RUNNING\"}"), 0.0);
  EXPECT_EQ(sample(idle, "sabodem_queue_depth"), 0.0);
  EXPECT_EQ(sample(idle, "sabodem_workers"), 1.0);
  EXPECT_EQ(sample(idle, "sabodem_streams_open"), 0.0);
  EXPECT_EQ(sample(idle, "sabodem_steps_per_second"), 0.0);
  v1::GetServerInfoRequest ir;
  v1::ServerInfo info;
  ASSERT_TRUE(stub_->GetServerInfo(ctx().get(), ir, &info).ok());
  EXPECT_NE(idle.find("sabodem_build_info{version=\"" + info.version() + "\",git_revision=\"" +
                      info.git_revision() + "\"} 1"),
            std::string::npos)
      << idle;

  // one job running (long enough to be caught running), a second one queued behind it
  v1::Job job, queued;
  ASSERT_TRUE(submit(small_case(30.0), &job).ok());
  ASSERT_TRUE(submit(small_case(0.1), &queued).ok());
  wait_for(job.id(), [](const v1::Job& j) {
    return j.state() == v1::RUNNING && j.progress().steps_per_s() > 0;
  });
  grpc::ClientContext watch_ctx;
  v1::WatchJobRequest wr;
  wr.set_id(job.id());
  auto watch = stub_->WatchJob(&watch_ctx, wr);
  v1::JobEvent ev;
  ASSERT_TRUE(watch->Read(&ev));  // the stream is open on the server now

  const std::string busy = scrape();
  EXPECT_EQ(promtool_check(busy, dir_), "");
  EXPECT_EQ(sample(busy, "sabodem_jobs{state=\"RUNNING\"}"), 1.0) << busy;
  EXPECT_EQ(sample(busy, "sabodem_jobs{state=\"QUEUED\"}"), 1.0);
  EXPECT_EQ(sample(busy, "sabodem_queue_depth"), 1.0);
  EXPECT_EQ(sample(busy, "sabodem_streams_open"), 1.0);
  const v1::Job now = get(job.id());
  // the gauge is the running job's own speed (both read within a progress update or two)
  EXPECT_GT(sample(busy, "sabodem_steps_per_second"), 0.3 * now.progress().steps_per_s());
  EXPECT_LT(sample(busy, "sabodem_steps_per_second"), 3.0 * now.progress().steps_per_s());
  EXPECT_GT(sample(busy, "sabodem_stored_bytes"), 0.0);

  watch_ctx.TryCancel();
  while (watch->Read(&ev)) {
  }
  watch->Finish();
  v1::CancelJobRequest cr;
  cr.set_id(job.id());
  v1::Job ignored;
  ASSERT_TRUE(stub_->CancelJob(ctx().get(), cr, &ignored).ok());
  wait_for(job.id(), final);
  wait_for(queued.id(), final);

  // at rest: the figures are the store's, byte for byte what is on disk (the server's log is
  // in the data directory too, and this test's scrape files: both are counted as they stand)
  std::string rest;
  for (int i = 0; i < 100; ++i) {  // the stream's slot is given back as its handler returns
    rest = scrape();
    if (sample(rest, "sabodem_streams_open") == 0.0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(promtool_check(rest, dir_), "");
  EXPECT_EQ(sample(rest, "sabodem_streams_open"), 0.0);
  EXPECT_EQ(sample(rest, "sabodem_jobs{state=\"CANCELLED\"}"), 1.0);
  EXPECT_EQ(sample(rest, "sabodem_jobs{state=\"SUCCEEDED\"}"), 1.0);
  EXPECT_EQ(sample(rest, "sabodem_jobs{state=\"RUNNING\"}"), 0.0);
  EXPECT_EQ(sample(rest, "sabodem_queue_depth"), 0.0);
  EXPECT_EQ(sample(rest, "sabodem_steps_per_second"), 0.0);
  std::filesystem::remove(dir_ + "/scrape.txt");
  const std::uint64_t before = disk_bytes(dir_);
  const double stored = sample(scrape(), "sabodem_stored_bytes");
  const std::uint64_t after = disk_bytes(dir_);  // the server's log may grow meanwhile
  EXPECT_GE(stored, static_cast<double>(before));
  EXPECT_LE(stored, static_cast<double>(after));

  // --log-format json: every line an object with time, level, msg; the job's own lines name it
  server_->kill(SIGTERM);
  std::ifstream log(dir_ + "/server.log");
  int lines = 0, of_job = 0;
  for (std::string l; std::getline(log, l);) {
    ++lines;
    const auto j = nlohmann::json::parse(l, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << "not JSON: " << l;
    ASSERT_TRUE(j.contains("time") && j.contains("level") && j.contains("msg")) << l;
    EXPECT_EQ(j["time"].get<std::string>().back(), 'Z') << l;
    if (j.value("job", "") == job.id()) ++of_job;
  }
  EXPECT_GT(lines, 3);
  EXPECT_GE(of_job, 2) << "queued and cancelled, at least";
}

// A bad address is refused at start, naming the flag; nothing is served on the gRPC port.
TEST(MetricsFlags, BadAddressesAreRefusedNamingTheFlag) {
  for (const std::string bad : {"nonsense", "127.0.0.1:99999", "127.0.0.1:x", "256.1.1.1:9000"}) {
    const std::string dir = temp_dir("metrics-bad");
    const CommandResult r =
        run_command(server_binary() + " --listen 127.0.0.1:" + std::to_string(free_port()) +
                    " --data-dir " + dir + " --metrics-listen " + bad + " 2>&1");
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find("--metrics-listen"), std::string::npos) << bad << ": " << r.output;
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
}  // namespace sabodem::testing
