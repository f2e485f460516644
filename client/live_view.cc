#include "sabodem/client/live_view.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "sabodem/client/force_unit.h"
#include "sabodem/server/case/proto_json.h"

namespace sabodem::cli {
namespace {
double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string json(const google::protobuf::Message& m) {
  return server::proto_to_json(m, {.pretty = false});
}
}  // namespace

std::string duration_text(double s) {
  if (!(s >= 0.0) || !std::isfinite(s)) return "--";
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof(buf), "%.0fs", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof(buf), "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%dh%02dm", static_cast<int>(s) / 3600,
                  (static_cast<int>(s) % 3600) / 60);
  }
  return buf;
}

LiveView::LiveView(ViewMode mode, double design_load, std::string measured_by)
    : mode_(mode), design_(design_load), measured_(std::move(measured_by)) {}

void LiveView::on_job(const v1::Job& job) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    job_ = job;
  }
  if (mode_ == ViewMode::kJson) {
    std::printf("{\"event\":\"job\",\"job\":%s}\n", json(job).c_str());
    std::fflush(stdout);
    return;
  }
  render(false);
}

void LiveView::on_samples(const v1::LoadBatch& batch) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const v1::LoadSample& s : batch.samples()) {
      const double load = measured_ == "eq20"   ? s.load_contact_n()
                          : measured_ == "eq23" ? s.load_total_n()
                                                : s.load_cell_n();
      // the progress line follows the member that runs; the chart keeps the first member's
      // history (an ensemble's band comes with the results)
      latest_load_ = load;
      if (s.ensemble_member() != 0) continue;
      t_.push_back(s.t_s());
      load_.push_back(load);
    }
  }
  if (mode_ == ViewMode::kJson) {
    for (const v1::LoadSample& s : batch.samples())
      std::printf("{\"event\":\"sample\",\"sample\":%s}\n", json(s).c_str());
    std::fflush(stdout);
    return;
  }
  render(false);
}

std::string LiveView::progress_line() const {
  const v1::Progress& p = job_.progress();
  const int width = 30;
  const int fill = static_cast<int>(std::clamp(p.fraction(), 0.0, 1.0) * width + 0.5);
  std::string bar(static_cast<std::size_t>(fill), '#');
  bar += std::string(static_cast<std::size_t>(width - fill), '.');
  char buf[256];
  const double load = latest_load_;

  // the state first: a narrow terminal cuts the end of the line, never the state
  std::snprintf(buf, sizeof(buf), "%-9s [%s] %5.1f%%  t %6.3f/%.2f s  %6.0f steps/s  ETA %-6s %10s",
                v1::JobState_Name(job_.state()).c_str(), bar.c_str(), 100.0 * p.fraction(),
                p.sim_time_s(), p.end_time_s(), p.steps_per_s(), duration_text(p.eta_s()).c_str(),
                format_force(load, force_unit_for(std::max(design_, load))).c_str());

  return buf;
}

std::vector<std::string> LiveView::frame(int width, int height) const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::string> out;
  out.push_back(job_.id() + "  " + job_.name());
  out.push_back(progress_line());
  const int plot_w = std::max(20, width - 10), plot_h = std::max(5, height);
  const double tmax = std::max(job_.progress().end_time_s(), t_.empty() ? 1.0 : t_.back());
  double ymax = std::max(design_ * 1.2, 1.0);
  for (double v : load_) ymax = std::max(ymax, v);
  const ForceUnit unit = force_unit_for(ymax);
  ymax = std::ceil(ymax * unit.per_newton / 10.0) * 10.0 / unit.per_newton;
  std::vector<std::string> grid(static_cast<std::size_t>(plot_h), std::string(plot_w, ' '));
  auto row_of = [&](double y) {
    const int r =
        plot_h - 1 - static_cast<int>(std::lround(std::clamp(y / ymax, 0.0, 1.0) * (plot_h - 1)));
    return std::clamp(r, 0, plot_h - 1);
  };
  if (design_ > 0.0) {
    const int r = row_of(design_);
    for (int c = 0; c < plot_w; c += 2) grid[r][c] = '-';
  }
  // the largest load in each column, so that short peaks stay visible
  std::vector<double> col_max(static_cast<std::size_t>(plot_w), -1.0);
  for (std::size_t i = 0; i < t_.size(); ++i) {
    const int c = std::clamp(static_cast<int>(t_[i] / tmax * (plot_w - 1)), 0, plot_w - 1);
    col_max[c] = std::max(col_max[c], load_[i]);
  }
  for (int c = 0; c < plot_w; ++c)
    if (col_max[c] >= 0.0) grid[row_of(col_max[c])][c] = '*';
  char label[16];
  for (int r = 0; r < plot_h; ++r) {
    const double y = ymax * (plot_h - 1 - r) / (plot_h - 1);
    std::snprintf(label, sizeof(label), "%6.0f %-2s|", y * unit.per_newton, unit.name);
    out.push_back((r % 3 == 0 ? std::string(label) : std::string("         |")) + grid[r]);
  }
  out.push_back("         +" + std::string(static_cast<std::size_t>(plot_w), '-'));
  char axis[64];
  std::snprintf(axis, sizeof(axis), "%.1f s", tmax);
  out.push_back("         0 s" +
                std::string(static_cast<std::size_t>(std::max(1, plot_w - 8)), ' ') + axis);
  char legend[128];
  std::snprintf(legend, sizeof(legend), "         * %s    - - design load (Eq. 24) %s",
                measured_ == "eq20"   ? "Eq. 20"
                : measured_ == "eq23" ? "Eq. 23"
                                      : "load cell",
                format_force(design_, unit, 1).c_str());
  out.push_back(legend);
  return out;
}

void LiveView::render(bool force) {
  const double now = wall_now();
  if (mode_ == ViewMode::kPlain) {
    if (!force && now - last_plain_ < 10.0) return;
    last_plain_ = now;
    std::lock_guard<std::mutex> lock(mu_);
    std::fprintf(stderr, "%s\n", progress_line().c_str());
    return;
  }
  if (mode_ != ViewMode::kTerminal) return;
  if (!force && now - last_render_ < 0.2) return;
  last_render_ = now;
  winsize ws{};
  int cols = 100;
  if (ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) cols = ws.ws_col;
  const std::vector<std::string> lines = frame(std::min(cols, 140) - 2, 12);
  std::string out;
  if (drawn_lines_ > 0) out += "\033[" + std::to_string(drawn_lines_) + "F";  // back to the top
  for (const std::string& l : lines)
    out += "\033[2K" + l.substr(0, static_cast<std::size_t>(cols - 1)) + "\n";
  drawn_lines_ = static_cast<int>(lines.size());
  std::fputs(out.c_str(), stderr);
  std::fflush(stderr);
}

void LiveView::finish() {
  if (mode_ == ViewMode::kJson) return;
  render(true);
}

}  // namespace sabodem::cli
