// The paper's case, cases/flume-1-40.json, against what the paper reports for its experiment
// (Fig. 16, Section 4.4): load above 20 N within 1 s of the front's arrival, a plateau of about
// 45 N (+-15 %), and about 1.3 times the design load of Eq. 24. Label `validation`: it runs the
// whole case (about 8 minutes on 2 cores), so the default test run leaves it out:
//   ctest --test-dir build -L validation --output-on-failure
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "engine/observe/load_history.h"
#include "engine/scene/case_builder.h"
#include "server/case_mapping.h"

namespace sabodem::testing {
namespace {

TEST(Validation, PaperFlumeCaseMatchesTheExperiment) {
  std::ifstream in(std::string(SABODEM_SOURCE_DIR) + "/cases/flume-1-40.json");
  ASSERT_TRUE(in);
  std::stringstream text;
  text << in.rdbuf();
  auto proto = server::parse_case_json(text.str());
  ASSERT_TRUE(proto.ok()) << proto.error().to_string();
  CaseSettings settings;
  const auto violations = server::validate(*proto, &settings);
  ASSERT_TRUE(violations.empty()) << violations[0].field << ": " << violations[0].description;
  auto scene = build_case(settings);
  ASSERT_TRUE(scene.ok()) << scene.error().to_string();
  World& w = *scene->world;
  struct Keep : Observer {
    LoadHistory h{MeasuredLoad::kLoadCell};
    void on_sample(const Sample& s) override { h.add(s); }
  } keep;
  RunOptions ro;
  ro.end_time_s = settings.output.end_time_s;
  ro.sample_interval_s = settings.output.sample_interval_s;
  const auto t0 = std::chrono::steady_clock::now();
  const Status st = w.run(ro, &keep);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(st.ok()) << st.error().to_string();
  const LoadSummary s = keep.h.summary();
  const double design = scene->info.design.sediment_load_n;
  std::printf(
      "front %.3f s; load at front + 1 s %.2f N; peak %.2f N; plateau %.2f N (sd %.2f); "
      "Eq.20 %.2f Eq.21 %.2f Eq.23 %.2f load cell %.2f; design %.2f N, ratio %.2f; "
      "%lld steps of %.3g s in %.0f s\n",
      s.front_arrival_s, s.load_at_front_plus_1s_n, s.peak_load_n, s.plateau_load_n, s.plateau_sd_n,
      s.plateau_contact_n, s.plateau_shear_n, s.plateau_total_n, s.plateau_load_cell_n, design,
      s.plateau_load_n / design, static_cast<long long>(w.steps()), w.dt(), wall);
  ASSERT_TRUE(s.front_arrived);
  ASSERT_TRUE(s.plateau_complete);
  EXPECT_GT(s.load_at_front_plus_1s_n, 20.0);
  EXPECT_NEAR(s.plateau_load_n, 45.0, 0.15 * 45.0);
  EXPECT_NEAR(s.plateau_load_n / design, 1.3, 0.2);
  EXPECT_NEAR(design, 34.0, 0.1 * 34.0);  // the paper's 34 N, our stated C_e convention
}

}  // namespace
}  // namespace sabodem::testing
