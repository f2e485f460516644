// What `sabodem watch` and `run` show while a job runs. On a terminal: a progress bar (simulated
// time, percent, steps/s, ETA) and a chart of the structure load against time with the design
// load drawn, redrawn in place on stderr. Piped: plain progress lines, a few per minute. With
// --output json: one JSON object per line on stdout (events and samples) for scripts.
#pragma once

#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "sabodem/v1/service.pb.h"

namespace sabodem::cli {

enum class ViewMode { kTerminal, kPlain, kJson };

// "42s", "7m30s", "2h05m"; "--" for no figure (an ETA not known yet).
std::string duration_text(double seconds);

class LiveView {
 public:
  // measured_by: "load_cell", "eq23" or "eq20" (RunEstimate.measured_by): the load charted
  LiveView(ViewMode mode, double design_load, std::string measured_by);
  void on_job(const v1::Job& job);
  void on_samples(const v1::LoadBatch& batch);
  void finish();
  // The text of the terminal view (tests render it in a pseudo-terminal and read it back).
  std::vector<std::string> frame(int width, int height) const;

 private:
  void render(bool force);
  std::string progress_line() const;

  ViewMode mode_;
  double design_;
  std::string measured_;
  mutable std::mutex mu_;
  v1::Job job_;
  std::vector<double> t_, load_;
  double latest_load_ = 0.0;  // the newest sample's, of whichever ensemble member runs

  int drawn_lines_ = 0;
  double last_render_ = -1e9;
  double last_plain_ = -1e9;
};

}  // namespace sabodem::cli
