// The live dashboard (issue 15, --http-listen): a real server with a bearer token and real jobs,
// its JSON read over HTTP the way the page reads it, against what the gRPC API says of the same
// jobs. The page in a browser: tests/e2e/dashboard_browser_test.sh.
#include <gtest/gtest.h>
#include <httplib.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "support/service_fixture.h"

namespace sabodem::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kToken = "dash-s3cret-token";

class Dashboard : public Service {
 protected:
  void SetUp() override {
    token_dir_ = temp_dir("dashboard-token");
    const std::string token = token_dir_ + "/token";
    std::ofstream(token) << kToken << "\n";
    fs::permissions(token, fs::perms::owner_read | fs::perms::owner_write,
                    fs::perm_options::replace);
    // port 0: the server picks one and logs it, as an operator would read it
    bearer_token_ = kToken;  // every gRPC call of the fixture sends it
    start({"--token-file", token, "--http-listen", "127.0.0.1:0"});
    const std::regex logged(R"(dashboard on http://127\.0\.0\.1:0/ \(port (\d+)\))");
    for (int i = 0; i < 200 && http_port_ == 0; ++i) {
      std::ifstream log(dir_ + "/server.log");
      const std::string text((std::istreambuf_iterator<char>(log)), {});
      std::smatch m;
      if (std::regex_search(text, m, logged)) http_port_ = std::stoi(m[1]);
      if (http_port_ == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_GT(http_port_, 0) << "no 'dashboard on' line in " << dir_ << "/server.log";
  }
  void TearDown() override { fs::remove_all(token_dir_); }

  v1::Job submit_ok(const std::string& json_case) {
    v1::Job job;
    const grpc::Status st = submit(json_case, &job);
    EXPECT_TRUE(st.ok()) << st.error_message();
    return job;
  }
  // HTTP, with the token unless `token` says otherwise ("" : no header at all)
  httplib::Result http(const std::string& path, const char* token = kToken) {
    httplib::Client c("127.0.0.1", http_port_);
    c.set_read_timeout(20, 0);
    httplib::Headers h;
    if (token && *token) h.emplace("Authorization", std::string("Bearer ") + token);
    return c.Get(path.c_str(), h);
  }
  json api(const std::string& path) {
    auto r = http(path);
    if (!r) {
      ADD_FAILURE() << "no answer to " << path;
      return json();
    }
    EXPECT_EQ(r->status, 200) << path << ": " << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json; charset=utf-8") << path;
    return json::parse(r->body, nullptr, false);
  }

  std::string token_dir_;
  int http_port_ = 0;
};

TEST_F(Dashboard, ServesTheJobsAndALiveCurveEqualToStreamLoads) {
  // one job long enough to be watched running; a short one and an ensemble queued behind it
  const v1::Job live = submit_ok(small_case(30.0));
  const v1::Job quick = submit_ok(small_case(0.05));
  const v1::Job ens = submit_ok(small_case(0.03, 30, R"(, "ensemble": {"members": 2})"));
  wait_for(live.id(), [](const v1::Job& j) {
    // past the boulders' arrival at the dam (about 0.2 s), so that the samples compared below
    // carry loads, not only zeros
    return j.state() == v1::RUNNING && j.progress().sim_time_s() > 0.25;
  });

  // the list: every job, oldest first, with state, progress, sim time, created
  const json list = api("/api/jobs");
  ASSERT_TRUE(list.contains("jobs"));
  ASSERT_EQ(list["jobs"].size(), 3u) << list.dump();
  const json& first = list["jobs"][0];
  EXPECT_EQ(first["id"], live.id());
  EXPECT_EQ(first["name"], "small");
  EXPECT_EQ(first["state"], "RUNNING");
  EXPECT_EQ(first["kind"], "job");
  EXPECT_GT(first["sim_time_s"].get<double>(), 0.0);
  EXPECT_GT(first["progress"].get<double>(), 0.0);
  EXPECT_TRUE(first.contains("created"));
  EXPECT_EQ(list["jobs"][1]["state"], "QUEUED");
  EXPECT_EQ(list["jobs"][2]["kind"], "ensemble");

  // one job: the design load (Eq. 24) and the method that stands for the measurement, as the
  // job record has them
  const json one = api("/api/jobs/" + live.id());
  const v1::Job rec = get(live.id());
  ASSERT_GT(rec.estimate().design_load_n(), 0.0);
  EXPECT_EQ(one["design_load_n"].get<double>(), rec.estimate().design_load_n());
  EXPECT_EQ(one["measured_by"], rec.estimate().measured_by());
  EXPECT_EQ(one["state"], "RUNNING");

  // the curve grows while the job runs, fetched incrementally as the page does
  json a = api("/api/jobs/" + live.id() + "/loads?from=0");
  const std::size_t n1 = a["samples"].size();
  ASSERT_GT(n1, 0u);
  EXPECT_EQ(a["next"].get<std::size_t>(), n1);
  EXPECT_FALSE(a["done"].get<bool>());
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  json b = api("/api/jobs/" + live.id() + "/loads?from=" + std::to_string(n1));
  ASSERT_GT(b["samples"].size(), 0u) << "no new samples in 1.5 s of a running job";
  EXPECT_EQ(b["samples"][0]["seq"].get<std::int64_t>(), static_cast<std::int64_t>(n1));
  EXPECT_EQ(b["from"].get<std::size_t>(), n1);

  // the same numbers as StreamLoads, sample by sample, every method
  std::vector<json> http_samples;
  for (const auto& s : a["samples"]) http_samples.push_back(s);
  for (const auto& s : b["samples"]) http_samples.push_back(s);
  const auto grpc_samples = stream(live.id(), 0, static_cast<int>(http_samples.size()));
  ASSERT_GE(grpc_samples.size(), http_samples.size());
  const std::string by = rec.estimate().measured_by();
  for (std::size_t i = 0; i < http_samples.size(); ++i) {
    const json& h = http_samples[i];
    const v1::LoadSample& g = grpc_samples[i];
    ASSERT_EQ(h["seq"].get<std::int64_t>(), g.seq()) << i;
    ASSERT_EQ(h["t_s"].get<double>(), g.t_s()) << i;
    ASSERT_EQ(h["eq20_n"].get<double>(), g.load_contact_n()) << i;
    ASSERT_EQ(h["eq21_n"].get<double>(), g.load_shear_n()) << i;
    ASSERT_EQ(h["eq23_n"].get<double>(), g.load_total_n()) << i;
    ASSERT_EQ(h["load_cell_n"].get<double>(), g.load_cell_n()) << i;
    const double m = by == "load_cell" ? g.load_cell_n()
                     : by == "eq23"    ? g.load_total_n()
                                       : g.load_contact_n();
    ASSERT_EQ(h["measured_n"].get<double>(), m) << i;
    ASSERT_EQ(h["ensemble_member"].get<int>(), g.ensemble_member()) << i;
  }
  double most = 0;
  for (const auto& g : grpc_samples) most = std::max(most, std::abs(g.load_contact_n()));
  EXPECT_GT(most, 0.0) << "boulders thrown at the dam load it";

  v1::CancelJobRequest cr;
  cr.set_id(live.id());
  v1::Job ignored;
  ASSERT_TRUE(stub_->CancelJob(ctx().get(), cr, &ignored).ok());
  const v1::Job done = wait_for(quick.id(), final);
  ASSERT_EQ(done.state(), v1::SUCCEEDED) << done.error();

  // a finished job: the whole curve in batches (max), ending with done
  std::size_t from = 0, got = 0;
  for (int i = 0; i < 1000; ++i) {
    const json c =
        api("/api/jobs/" + quick.id() + "/loads?from=" + std::to_string(from) + "&max=7");
    got += c["samples"].size();
    from = c["next"].get<std::size_t>();
    if (c["done"].get<bool>()) break;
    ASSERT_TRUE(c["more"].get<bool>()) << c.dump();
  }
  EXPECT_EQ(got, static_cast<std::size_t>(done.progress().load_samples()));

  // the results: listed as the job lists them, each downloadable, the bytes DownloadResult's
  const json files = api("/api/jobs/" + quick.id() + "/files");
  ASSERT_EQ(files["files"].size(), static_cast<std::size_t>(done.result_files_size()));
  for (const std::string f : {"loads.csv", "summary.json"}) {
    auto r = http("/api/jobs/" + quick.id() + "/files/" + f);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << f;
    EXPECT_EQ(r->body, download(quick.id()).at(f)) << f;
    EXPECT_NE(r->get_header_value("Content-Disposition").find(f), std::string::npos);
  }
  std::string vtk;
  for (const std::string& f : done.result_files())
    if (f.rfind("vtk/", 0) == 0) vtk = f;
  ASSERT_FALSE(vtk.empty()) << "a VTK file in the listing";
  auto rv = http("/api/jobs/" + quick.id() + "/files/" + vtk);
  ASSERT_TRUE(rv);
  EXPECT_EQ(rv->status, 200);
  EXPECT_EQ(rv->body, download(quick.id()).at(vtk));

  // path traversal: nothing but a listed name is served, however it is spelled
  for (const std::string bad :
       {"../job.pb", "..%2Fjob.pb", "%2e%2e%2fcase.json", "vtk/../loads.csv", "/etc/passwd",
        "..%2F..%2F..%2F..%2Fetc%2Fpasswd", "results/loads.csv", "loads.csv%00", "."}) {
    auto r = http("/api/jobs/" + quick.id() + "/files/" + bad);
    ASSERT_TRUE(r) << bad;
    // 404: not in the listing; 400: a name httplib will not take apart (a NUL)
    EXPECT_TRUE(r->status == 404 || r->status == 400) << bad << ": " << r->status << r->body;
    EXPECT_TRUE(json::parse(r->body, nullptr, false).contains("error")) << bad;
  }
  auto up = http("/api/jobs/..%2F..%2Fjobs/loads");
  ASSERT_TRUE(up);
  EXPECT_EQ(up->status, 404);
  auto nojob = http("/api/jobs/no-such-job");
  ASSERT_TRUE(nojob);
  EXPECT_EQ(nojob->status, 404);
  auto badfrom = http("/api/jobs/" + quick.id() + "/loads?from=-3");
  ASSERT_TRUE(badfrom);
  EXPECT_EQ(badfrom->status, 400);

  // the ensemble: its members, every sample tagged with its member
  const v1::Job e = wait_for(ens.id(), final);
  ASSERT_EQ(e.state(), v1::SUCCEEDED) << e.error();
  const json ej = api("/api/jobs/" + ens.id());
  EXPECT_EQ(ej["kind"], "ensemble");
  ASSERT_EQ(ej["members"].size(), 2u) << ej.dump();
  EXPECT_EQ(ej["members"][1]["state"], "done");
  const json el = api("/api/jobs/" + ens.id() + "/loads?from=0&max=10000");
  std::set<int> members;
  for (const auto& s : el["samples"]) members.insert(s["ensemble_member"].get<int>());
  EXPECT_EQ(members, (std::set<int>{0, 1}));
  EXPECT_TRUE(el["done"].get<bool>());
}

TEST_F(Dashboard, ApiNeedsTheTokenThePageDoesNot) {
  const v1::Job job = submit_ok(small_case(0.02));
  wait_for(job.id(), final);
  const std::vector<std::string> paths = {"/api/jobs",
                                          "/api/jobs/" + job.id(),
                                          "/api/jobs/" + job.id() + "/loads?from=0",
                                          "/api/jobs/" + job.id() + "/files",
                                          "/api/jobs/" + job.id() + "/files/loads.csv",
                                          "/api/nothing-here"};
  for (const std::string& p : paths) {
    for (const char* token : {"", "wrong", "dash-s3cret-toke", "dash-s3cret-token-and-more"}) {
      auto r = http(p, token);
      ASSERT_TRUE(r) << p;
      EXPECT_EQ(r->status, 401) << p << " with '" << token << "'";
      const json body = json::parse(r->body, nullptr, false);
      ASSERT_TRUE(body.is_object()) << r->body;
      EXPECT_TRUE(body.contains("error")) << r->body;
      EXPECT_EQ(r->body.find(job.id()), std::string::npos) << "a 401 says nothing of the job";
    }
    auto ok = http(p);
    ASSERT_TRUE(ok);
    EXPECT_EQ(ok->status, p == "/api/nothing-here" ? 404 : 200) << p;
  }
  // "Bearer" is the scheme; a token sent raw is refused too
  httplib::Client c("127.0.0.1", http_port_);
  auto raw = c.Get("/api/jobs", {{"Authorization", kToken}});
  ASSERT_TRUE(raw);
  EXPECT_EQ(raw->status, 401);

  // the page and its files load without a token (they carry no job data), and only run the
  // server's own script
  auto page = http("/", "");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(page->body.find("<canvas id=\"chart\""), std::string::npos);
  EXPECT_NE(page->get_header_value("Content-Security-Policy").find("script-src 'self'"),
            std::string::npos);
  EXPECT_EQ(page->body.find("http://"), std::string::npos) << "nothing from elsewhere";
  EXPECT_EQ(page->body.find("https://"), std::string::npos) << "nothing from elsewhere";
  for (const char* asset : {"/dashboard.js", "/dashboard.css"}) {
    auto r = http(asset, "");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << asset;
    EXPECT_GT(r->body.size(), 1000u) << asset;
  }
}

// Bad addresses and a non-loopback dashboard are refused at start, naming the flag (plain HTTP
// would carry the token in clear; a token alone does not make it safe); --insecure takes one.
TEST(DashboardFlags, BadAddressesAreRefusedNamingTheFlag) {
  for (const std::string bad : {"nonsense", "127.0.0.1:99999", "127.0.0.1:x",
                                "127.0.0.1:", "256.1.1.1:9000", "0.0.0.0:0", "0.0.0.0:0 token"}) {
    const std::string dir = temp_dir("dashboard-bad");
    std::string addr = bad, extra;
    if (bad == "0.0.0.0:0 token") {  // with a token file: still refused
      addr = "0.0.0.0:0";
      std::ofstream(dir + "/token") << "t0ken\n";
      fs::permissions(dir + "/token", fs::perms::owner_read | fs::perms::owner_write,
                      fs::perm_options::replace);
      extra = " --token-file " + dir + "/token";
    }
    const CommandResult r =
        run_command(server_binary() + " --listen 127.0.0.1:" + std::to_string(free_port()) +
                    " --data-dir " + dir + " --http-listen " + addr + extra + " 2>&1");
    const std::string& out = r.output;
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << out;
    EXPECT_NE(out.find("--http-listen"), std::string::npos) << bad << ": " << out;
    if (addr == "0.0.0.0:0") {
      EXPECT_NE(out.find("not loopback"), std::string::npos) << out;
    }
    fs::remove_all(dir);
  }
  // --insecure takes a non-loopback dashboard without a token (a mesh in front guards it)
  const std::string dir = temp_dir("dashboard-insecure");
  ServerProcess s(server_binary(), dir, {"--http-listen", "0.0.0.0:0", "--insecure"});
  ASSERT_TRUE(s.start());
  bool logged = false;
  for (int i = 0; i < 100 && !logged; ++i) {
    std::ifstream log(dir + "/server.log");
    const std::string text((std::istreambuf_iterator<char>(log)), {});
    logged = text.find("dashboard on http://0.0.0.0:0/") != std::string::npos;
    if (!logged) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(logged);
  s.kill(SIGTERM);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sabodem::testing
