// The summary's figures read off a load history: present when the run reached their window,
// absent with a reason otherwise (never 0), at the windows the case gives.
#include <gtest/gtest.h>

#include <algorithm>

#include "sabodem/engine/observe/load_history.h"

namespace sabodem {
namespace {

// A history sampled every 5 ms to t_end: no contact before `front`, then a load rising
// linearly at 10 N/s (measured by the load cell; the methods at fixed multiples of it).
LoadHistory ramp(double front, double t_end) {
  LoadHistory h(MeasuredLoad::kLoadCell);
  for (int i = 0; i * 0.005 <= t_end + 1e-12; ++i) {
    LoadPoint p;
    p.t_s = i * 0.005;
    if (p.t_s >= front) {
      p.structure_contacts = 3;
      p.load_cell_n = 10.0 * (p.t_s - front);
      p.total_n = 2.0 * p.load_cell_n;
      p.contact_n = 3.0 * p.load_cell_n;
      p.shear_n = 4.0 * p.load_cell_n;
    }
    h.add(p);
  }
  return h;
}

bool absent(const LoadSummary& s, const std::string& figure, std::string* why = nullptr) {
  const auto all = absent_figures(s);
  auto it = std::find_if(all.begin(), all.end(), [&](const auto& a) { return a.first == figure; });
  if (it != all.end() && why) *why = it->second;
  return it != all.end();
}

TEST(LoadHistory, FullRunHasEveryFigureAtThePapersWindows) {
  const LoadSummary s = ramp(1.0, 7.0).summary();
  ASSERT_TRUE(s.front_arrived);
  EXPECT_NEAR(s.front_arrival_s, 1.0, 1e-12);
  ASSERT_TRUE(s.has_load_after_front);
  EXPECT_NEAR(s.load_after_front_n, 10.0, 1e-9);  // 10 N/s for 1 s
  ASSERT_TRUE(s.plateau_complete);
  // the mean of a linear ramp over front + 3..5 s is its value at front + 4 s
  EXPECT_NEAR(s.plateau_load_n, 40.0, 1e-9);
  EXPECT_NEAR(s.plateau_total_n, 80.0, 1e-9);
  EXPECT_NEAR(s.plateau_contact_n, 120.0, 1e-9);
  EXPECT_NEAR(s.plateau_shear_n, 160.0, 1e-9);
  EXPECT_NEAR(s.peak_load_n, 60.0, 1e-9);
  EXPECT_TRUE(absent_figures(s).empty());
}

TEST(LoadHistory, RunEndingBeforeAWindowLeavesItsFiguresAbsentWithTheReason) {
  // ends 0.1 s after the front: neither front + 1 s nor the plateau
  const LoadSummary s = ramp(1.0, 1.1).summary();
  ASSERT_TRUE(s.front_arrived);
  EXPECT_FALSE(s.has_load_after_front);
  EXPECT_FALSE(s.plateau_complete);
  std::string why;
  ASSERT_TRUE(absent(s, "load_after_front_n", &why));
  EXPECT_NE(why.find("0.1 s after the front, before front + 1 s"), std::string::npos) << why;
  for (const char* f : {"plateau_load_n", "plateau_sd_n", "plateau_by_method_n", "design_ratio"})
    EXPECT_TRUE(absent(s, f)) << f;
  EXPECT_EQ(s.plateau_load_n, 0.0);  // not computed from a partial window

  // ends inside the plateau window: front + 1 s is there, the plateau is not
  const LoadSummary m = ramp(1.0, 5.0).summary();
  EXPECT_TRUE(m.has_load_after_front);
  EXPECT_FALSE(m.plateau_complete);
  ASSERT_TRUE(absent(m, "plateau_load_n", &why));
  EXPECT_NE(why.find("front + 3 to 5 s"), std::string::npos) << why;
  EXPECT_FALSE(absent(m, "load_after_front_n"));
}

TEST(LoadHistory, NoContactLeavesEveryFrontFigureAbsent) {
  const LoadSummary s = ramp(100.0, 2.0).summary();
  EXPECT_FALSE(s.front_arrived);
  for (const char* f : {"front_arrival_s", "load_after_front_n", "plateau_load_n", "design_ratio"})
    EXPECT_TRUE(absent(s, f)) << f;
}

TEST(LoadHistory, WindowsComeFromTheCase) {
  // a full-scale window (the paper's times x sqrt(40)) on a run long enough for it
  SummaryWindows w{6.32, 18.97, 31.62};
  const LoadSummary s = ramp(2.0, 40.0).summary(w);
  ASSERT_TRUE(s.has_load_after_front && s.plateau_complete);
  EXPECT_NEAR(s.load_after_front_n, 63.2, 0.05 + 1e-9);  // nearest 5 ms sample
  EXPECT_NEAR(s.plateau_load_n, 10.0 * (18.97 + 31.62) / 2.0, 0.05);
  // and the same run read at the paper's windows still has its own figures
  EXPECT_NEAR(ramp(2.0, 40.0).summary().plateau_load_n, 40.0, 1e-9);
  // the window ends at front + 5 s = 6 s: a run to 6 s reaches it, one a sample short does not
  EXPECT_TRUE(ramp(1.0, 6.0).summary().plateau_complete);
  EXPECT_FALSE(ramp(1.0, 5.995).summary().plateau_complete);
}

}  // namespace
}  // namespace sabodem
