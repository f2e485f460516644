// The CLI's side of a sweep: --vary's syntax, sweep.csv from the points' ensemble.csv files,
// the plot's pooled plateau per gap, and the live view's lines.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "sabodem/client/sweep_command.h"
#include "sabodem/client/sweep_results.h"
#include "sabodem/client/sweep_view.h"

namespace sabodem::cli {
namespace {

namespace fs = std::filesystem;

TEST(SweepArgs, VaryTakesRangesIntegerRangesAndLists) {
  v1::Variation v;
  ASSERT_EQ(parse_vary("dam.clear_gap_m=0.04:0.08:0.01", &v), "");
  EXPECT_EQ(v.field(), "dam.clear_gap_m");
  EXPECT_DOUBLE_EQ(v.range().first(), 0.04);
  EXPECT_DOUBLE_EQ(v.range().last(), 0.08);
  EXPECT_DOUBLE_EQ(v.range().step(), 0.01);
  ASSERT_EQ(parse_vary("seed=1..5", &v), "");
  EXPECT_DOUBLE_EQ(v.range().last(), 5.0);
  EXPECT_DOUBLE_EQ(v.range().step(), 1.0);
  ASSERT_EQ(parse_vary("dam.support=HUNG,FIXED_BASE", &v), "");
  EXPECT_FALSE(v.has_range());
  ASSERT_EQ(v.values_size(), 2);
  EXPECT_EQ(v.values(1), "FIXED_BASE");
  ASSERT_EQ(parse_vary("flume.slope_deg=15", &v), "");
  EXPECT_EQ(v.values_size(), 1);
  for (const char* bad :
       {"seed", "=1", "seed=", "seed=1:2", "seed=a:2:1", "seed=1..x", "seed=1.5..3", "seed=1,,2"}) {
    const std::string e = parse_vary(bad, &v);
    EXPECT_NE(e, "") << bad;
    EXPECT_NE(e.find("--vary"), std::string::npos) << e;
  }
}

TEST(SweepArgs, SweepFileReadsItsBaseCaseRelativeToItself) {
  const fs::path dir = fs::temp_directory_path() / ("sweep-file-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "base.json") << R"({"name": "b", "seed": 1})";
  std::ofstream(dir / "s.json") << R"({"name": "s", "base_case_path": "base.json",
             "vary": [{"field": "seed", "range": {"first": 1, "last": 3, "step": 1}}]})";
  v1::SweepSpec spec;
  ASSERT_EQ(read_sweep_file((dir / "s.json").string(), &spec), "");
  EXPECT_EQ(spec.base().case_json(), R"({"name": "b", "seed": 1})");
  EXPECT_TRUE(spec.base_case_path().empty());
  EXPECT_EQ(spec.vary(0).range().last(), 3.0);
  std::ofstream(dir / "bad.json") << R"({"name": "s", "varry": []})";
  EXPECT_NE(read_sweep_file((dir / "bad.json").string(), &spec).find("not a sweep file"),
            std::string::npos);
  std::ofstream(dir / "nobase.json") << R"({"name": "s"})";
  EXPECT_NE(read_sweep_file((dir / "nobase.json").string(), &spec).find("no base case"),
            std::string::npos);
  fs::remove_all(dir);
}

v1::Sweep two_gap_sweep() {
  v1::Sweep s;
  s.set_id("sweep-1");
  s.set_name("gaps");
  s.add_vary()->set_field("dam.clear_gap_m");
  s.add_vary()->set_field("seed");
  const char* gaps[] = {"0.04", "0.04", "0.08"};
  const char* seeds[] = {"1", "2", "1"};
  const double plateau[] = {40.0, 50.0, 20.0};
  for (int k = 0; k < 3; ++k) {
    v1::SweepPoint* p = s.add_points();
    p->set_index(k);
    auto* l = p->add_labels();
    l->set_field("dam.clear_gap_m");
    l->set_value(gaps[k]);
    l = p->add_labels();
    l->set_field("seed");
    l->set_value(seeds[k]);
    p->set_job_id("job-" + std::to_string(k));
    p->set_state(k == 2 ? v1::FAILED : v1::SUCCEEDED);
    if (k == 2) p->set_error("instability at step 9, t 0.1 s");
    if (k < 2) {
      p->mutable_summary()->set_plateau_load_n(plateau[k]);
      p->mutable_summary()->set_ensemble_members(1);
      p->mutable_summary()->set_design_load_n(34.0);
    }
  }
  return s;
}

TEST(SweepResults, CsvHasARowPerPointAndMemberAndOneForAFailedPoint) {
  const fs::path dir = fs::temp_directory_path() / ("sweep-csv-" + std::to_string(::getpid()));
  const v1::Sweep s = two_gap_sweep();
  for (int k = 0; k < 2; ++k) {
    fs::create_directories(dir / point_folder(k));
    std::ofstream(dir / point_folder(k) / "ensemble.csv")
        << "member,plateau_load_n,trapped_fraction\n0," << (k ? "50" : "40") << ",0.9\n";
  }
  ASSERT_EQ(write_sweep_csv(s, dir.string()), "");
  std::ifstream in(dir / "sweep.csv");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text,
            "point,dam.clear_gap_m,seed,member,plateau_load_n,trapped_fraction,state,job_id,error\n"
            "0,0.04,1,0,40,0.9,SUCCEEDED,job-0,\n"
            "1,0.04,2,0,50,0.9,SUCCEEDED,job-1,\n"
            "2,0.08,1,,,,FAILED,job-2,\"instability at step 9, t 0.1 s\"\n");
  fs::remove_all(dir);
}

TEST(SweepResults, PlotPoolsTheSeedsOfAGapAndSkipsSeedAsTheAxis) {
  const v1::Sweep s = two_gap_sweep();
  EXPECT_EQ(plotted_variation(s), 0);
  const PlotSpec p = sweep_plot(s);
  ASSERT_EQ(p.series.size(), 2u);
  ASSERT_EQ(p.series[0].t.size(), 1u);  // the failed point's gap has no plateau
  EXPECT_DOUBLE_EQ(p.series[0].t[0], 0.04);
  EXPECT_DOUBLE_EQ(p.series[0].y[0], 45.0);
  EXPECT_NEAR(p.series[0].sd[0], 7.0710678, 1e-6);  // sd of 40 and 50
  EXPECT_DOUBLE_EQ(p.series[1].y[0], 34.0);
  EXPECT_EQ(p.x_label, "dam.clear_gap_m");
}

TEST(SweepView, ShowsEveryPointAndTheRunningMeans) {
  SweepView view(ViewMode::kJson);  // json: nothing drawn on the terminal
  v1::SweepEvent ev;
  *ev.mutable_sweep() = two_gap_sweep();
  ev.mutable_sweep()->set_state(v1::RUNNING);
  v1::PointLoads* pl = ev.add_loads();
  pl->set_point(0);
  for (int i = 0; i < 50; ++i) {
    v1::LoadSample* x = pl->add_samples();
    x->set_t_s(0.01 * i);
    x->set_load_cell_n(i);
  }
  testing::internal::CaptureStdout();
  view.on_event(ev);
  const std::string json = testing::internal::GetCapturedStdout();
  EXPECT_NE(json.find("\"event\":\"sweep\""), std::string::npos);
  const std::vector<std::string> lines = view.frame(120);
  ASSERT_GE(lines.size(), 5u);
  EXPECT_NE(lines[0].find("3 of 3 points done"), std::string::npos) << lines[0];
  EXPECT_NE(lines[2].find("dam.clear_gap_m=0.04 seed=1"), std::string::npos) << lines[2];
  EXPECT_NE(lines[2].find("\u2588"), std::string::npos) << lines[2];  // the sparkline's peak
  EXPECT_NE(lines[4].find("FAILED"), std::string::npos) << lines[4];
  bool chart = false;
  for (const std::string& l : lines) chart |= l.find("running mean by dam.clear_gap_m") == 2;
  EXPECT_TRUE(chart);
}

}  // namespace
}  // namespace sabodem::cli
