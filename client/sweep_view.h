// What `sabodem sweep` shows while a sweep runs. On a terminal, redrawn in place on stderr: one
// line per point (its variation, state, progress, the load now, a sparkline of its load history,
// its plateau when done) and a small bar chart of the running means against the first varied
// field (a finished point's plateau, a running one's mean over its last second). Piped: a line
// for each point whose state changes. With --output json: one JSON object per event on stdout.
#pragma once

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "sabodem/client/live_view.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::cli {

class SweepView {
 public:
  explicit SweepView(ViewMode mode) : mode_(mode) {}
  void on_event(const v1::SweepEvent& ev);
  void finish();
  const v1::Sweep& sweep() const { return sweep_; }
  // The terminal view's text (tests read it).
  std::vector<std::string> frame(int width) const;
  // The load a point's live chart and mean follow: what its estimate says measures it.
  static double measured_load(const v1::LoadSample& s, const std::string& measured_by);

 private:
  struct Trace {
    std::vector<double> t, load;  // ensemble member 0
    double latest = 0.0;
  };
  // A point's figure for the running means: the plateau when done, else the mean of its last
  // second of load (none yet: false).
  bool running_mean(const v1::SweepPoint& p, double* out) const;
  void render(bool force);

  ViewMode mode_;
  mutable std::mutex mu_;
  v1::Sweep sweep_;
  std::map<int, Trace> traces_;
  std::map<int, v1::JobState> said_;  // plain mode: the state last printed per point
  double last_render_ = 0.0;
  int drawn_lines_ = 0;
};

}  // namespace sabodem::cli
