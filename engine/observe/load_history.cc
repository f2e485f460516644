#include "sabodem/engine/observe/load_history.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sabodem {

void LoadHistory::add(const Sample& s) {
  if (!s.has_loads) return;
  LoadPoint p;
  p.t_s = s.time_s;
  p.total_n = s.loads.total_n;
  p.contact_n = s.loads.contact_n;
  p.shear_n = s.loads.shear_n;
  p.load_cell_n = s.loads.load_cell_n;
  p.load_cell_filtered_n = s.loads.load_cell_filtered_n;
  p.load_cell_step_peak_n = s.loads.load_cell_step_peak_n;
  p.has_load_cell_filtered = s.loads.has_load_cell_filtered;
  p.structure_contacts = s.structure_contacts;
  points_.push_back(p);
}

LoadSummary LoadHistory::summary(const SummaryWindows& win) const {
  LoadSummary out;
  out.windows = win;
  for (const LoadPoint& p : points_) {
    const double m = measured(p);
    if (m > out.peak_load_n) {
      out.peak_load_n = m;
      out.peak_time_s = p.t_s;
    }
    if (p.has_load_cell_filtered) {
      out.has_load_cell_filtered = true;
      out.peak_load_cell_n = std::max(out.peak_load_cell_n, p.load_cell_step_peak_n);
      out.peak_load_cell_filtered_n =
          std::max(out.peak_load_cell_filtered_n, p.load_cell_filtered_n);
    }
    if (!out.front_arrived && p.structure_contacts > 0) {
      out.front_arrived = true;
      out.front_arrival_s = p.t_s;
    }
  }
  const double t_end = points_.empty() ? 0.0 : points_.back().t_s;
  out.run_end_s = t_end;
  if (!out.front_arrived) return out;
  // a window is reached when the run's last sample is within half a sample of its end
  const double half_sample =
      points_.size() > 1 ? 0.5 * (points_.back().t_s - points_[points_.size() - 2].t_s) : 0.0;
  const double t1 = out.front_arrival_s + win.load_after_front_s;
  if (t_end >= t1 - half_sample - 1e-12) {
    out.has_load_after_front = true;
    double best = 1e300;  // the sample nearest to front + N s
    for (const LoadPoint& p : points_)
      if (std::abs(p.t_s - t1) < best) {
        best = std::abs(p.t_s - t1);
        out.load_after_front_n = measured(p);
      }
  }
  const double a = out.front_arrival_s + win.plateau_from_s;
  const double b = out.front_arrival_s + win.plateau_to_s;
  out.plateau_complete = t_end >= b - half_sample - 1e-12;
  if (!out.plateau_complete) return out;  // a partial window is not the plateau
  double n = 0, sm = 0, sm2 = 0, st = 0, sc = 0, ss = 0, sl = 0;
  for (const LoadPoint& p : points_) {
    if (p.t_s < a || p.t_s > b) continue;
    const double m = measured(p);
    ++n;
    sm += m;
    sm2 += m * m;
    st += p.total_n;
    sc += p.contact_n;
    ss += p.shear_n;
    sl += p.load_cell_n;
  }
  if (n > 0) {
    out.plateau_load_n = sm / n;
    out.plateau_sd_n = std::sqrt(std::max(0.0, sm2 / n - out.plateau_load_n * out.plateau_load_n));
    out.plateau_total_n = st / n;
    out.plateau_contact_n = sc / n;
    out.plateau_shear_n = ss / n;
    out.plateau_load_cell_n = sl / n;
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> absent_figures(const LoadSummary& s) {
  std::vector<std::pair<std::string, std::string>> out;
  char why[200];
  const SummaryWindows& w = s.windows;
  if (!s.front_arrived) {
    std::snprintf(why, sizeof(why), "no boulder touched the dam in the run (0 to %.3g s)",
                  s.run_end_s);
    for (const char* f : {"front_arrival_s", "load_after_front_n", "plateau_load_n", "plateau_sd_n",
                          "plateau_by_method_n", "design_ratio"})
      out.emplace_back(f, why);
    return out;
  }
  const double after = s.run_end_s - s.front_arrival_s;
  if (!s.has_load_after_front) {
    std::snprintf(why, sizeof(why), "the run ended %.3g s after the front, before front + %.3g s",
                  after, w.load_after_front_s);
    out.emplace_back("load_after_front_n", why);
  }
  if (!s.plateau_complete) {
    std::snprintf(why, sizeof(why),
                  "the run ended %.3g s after the front, before the plateau window front + %.3g "
                  "to %.3g s had passed",
                  after, w.plateau_from_s, w.plateau_to_s);
    for (const char* f : {"plateau_load_n", "plateau_sd_n", "plateau_by_method_n", "design_ratio"})
      out.emplace_back(f, why);
  }
  return out;
}

template <class Self, class A>
void LoadHistory::visit(Self& self, A& a) {
  a.section("load history");
  a.same(self.measured_, "the measured load");
  a.io(self.points_, "the load history");
}

void LoadHistory::save_state(ArchiveWriter& w) const {
  visit(*this, w);
}

Status LoadHistory::load_state(ArchiveReader& r) {
  visit(*this, r);
  return r.status();
}

}  // namespace sabodem
