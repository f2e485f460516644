#include "engine/observe/load_history.h"

#include <algorithm>
#include <cmath>

namespace sabodem {

void LoadHistory::add(const Sample& s) {
  if (!s.has_loads) return;
  LoadPoint p;
  p.t_s = s.time_s;
  p.total_n = s.loads.total_n;
  p.contact_n = s.loads.contact_n;
  p.shear_n = s.loads.shear_n;
  p.load_cell_n = s.loads.load_cell_n;
  p.structure_contacts = s.structure_contacts;
  points_.push_back(p);
}

LoadSummary LoadHistory::summary(double from, double to) const {
  LoadSummary out;
  for (const LoadPoint& p : points_) {
    const double m = measured(p);
    if (m > out.peak_load_n) {
      out.peak_load_n = m;
      out.peak_time_s = p.t_s;
    }
    if (!out.front_arrived && p.structure_contacts > 0) {
      out.front_arrived = true;
      out.front_arrival_s = p.t_s;
    }
  }
  if (!out.front_arrived) return out;
  const double t1 = out.front_arrival_s + 1.0;
  // the sample nearest to front + 1 s
  double best = 1e300;
  for (const LoadPoint& p : points_)
    if (std::abs(p.t_s - t1) < best) {
      best = std::abs(p.t_s - t1);
      out.load_at_front_plus_1s_n = measured(p);
    }
  const double a = out.front_arrival_s + from, b = out.front_arrival_s + to;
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
  out.plateau_complete = !points_.empty() && points_.back().t_s >= b - 1e-9;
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

void LoadHistory::save_state(ArchiveWriter& w) const {
  w.tag("load history");
  w.put(measured_);
  w.put(points_);
}

Status LoadHistory::load_state(ArchiveReader& r) {
  if (Status s = r.expect("load history"); !s) return s;
  if (Status s = r.check(measured_, "the measured load"); !s) return s;
  return r.get(points_, "the load history");
}

}  // namespace sabodem
