#include "sabodem/client/sweep_view.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "sabodem/client/force_unit.h"
#include "sabodem/server/case/proto_json.h"

namespace sabodem::cli {
namespace {

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool final_state(v1::JobState s) {
  return s == v1::SUCCEEDED || s == v1::FAILED || s == v1::CANCELLED || s == v1::INTERRUPTED ||
         s == v1::DAMAGED;
}

std::string labels_of(const v1::SweepPoint& p) {
  std::string out;
  for (const v1::Label& l : p.labels())
    out += (out.empty() ? "" : " ") + l.field() + "=" + l.value();
  return out;
}

// Eight levels of a block character, lowest to highest.
const char* const kBlocks[] = {"\u2581", "\u2582", "\u2583", "\u2584",
                               "\u2585", "\u2586", "\u2587", "\u2588"};

std::string sparkline(const std::vector<double>& y, int width, double ymax) {
  if (y.empty() || width <= 0 || !(ymax > 0.0)) return "";
  std::string out;
  const int n = std::min<int>(width, static_cast<int>(y.size()));
  for (int c = 0; c < n; ++c) {
    // the largest value in each column's share of the history, so that peaks stay visible
    const std::size_t a = y.size() * static_cast<std::size_t>(c) / static_cast<std::size_t>(n);
    const std::size_t b =
        std::max(a + 1, y.size() * static_cast<std::size_t>(c + 1) / static_cast<std::size_t>(n));
    double m = 0.0;
    for (std::size_t i = a; i < b; ++i) m = std::max(m, y[i]);
    const int level = std::clamp(static_cast<int>(m / ymax * 7.999), 0, 7);
    out += kBlocks[level];
  }
  return out;
}

}  // namespace

double SweepView::measured_load(const v1::LoadSample& s, const std::string& measured_by) {
  return measured_by == "eq20"   ? s.load_contact_n()
         : measured_by == "eq23" ? s.load_total_n()
                                 : s.load_cell_n();
}

void SweepView::on_event(const v1::SweepEvent& ev) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (ev.has_sweep()) sweep_ = ev.sweep();
    for (const v1::PointLoads& pl : ev.loads()) {
      std::string measured = "load_cell";
      if (pl.point() >= 0 && pl.point() < sweep_.points_size())
        measured = sweep_.points(pl.point()).estimate().measured_by();
      Trace& tr = traces_[pl.point()];
      for (const v1::LoadSample& s : pl.samples()) {
        tr.latest = measured_load(s, measured);
        if (s.ensemble_member() != 0) continue;
        tr.t.push_back(s.t_s());
        tr.load.push_back(tr.latest);
      }
    }
  }
  if (mode_ == ViewMode::kJson) {
    std::printf("{\"event\":\"sweep\",\"data\":%s}\n",
                server::proto_to_json(ev, {.pretty = false}).c_str());
    std::fflush(stdout);
    return;
  }
  render(false);
}

bool SweepView::running_mean(const v1::SweepPoint& p, double* out) const {
  if (p.summary().has_plateau_load_n()) {
    *out = p.summary().plateau_load_n();
    return true;
  }
  auto it = traces_.find(p.index());
  if (it == traces_.end() || it->second.t.empty()) return false;
  const Trace& tr = it->second;
  const double from = tr.t.back() - 1.0;
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = tr.t.size(); i-- > 0 && tr.t[i] >= from;) {
    sum += tr.load[i];
    ++n;
  }
  *out = sum / std::max(1, n);
  return true;
}

std::vector<std::string> SweepView::frame(int width) const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::string> out;
  int done = 0, running = 0;
  double design = 0.0, ymax = 1.0;
  for (const v1::SweepPoint& p : sweep_.points()) {
    done += final_state(p.state()) ? 1 : 0;
    running += p.state() == v1::RUNNING ? 1 : 0;
    design = std::max(design, p.estimate().design_load_n());
  }
  for (const auto& [k, tr] : traces_)
    for (double v : tr.load) ymax = std::max(ymax, v);
  ymax = std::max(ymax, design);
  const ForceUnit unit = force_unit_for(ymax);
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s  %s: %d of %d points done, %d running  [%s]",
                sweep_.id().c_str(), sweep_.name().c_str(), done, sweep_.points_size(), running,
                v1::JobState_Name(sweep_.state()).c_str());
  out.emplace_back(buf);
  std::size_t label_w = 10;
  for (const v1::SweepPoint& p : sweep_.points()) label_w = std::max(label_w, labels_of(p).size());
  label_w = std::min<std::size_t>(label_w, 48);
  const int spark_w = std::clamp(width - static_cast<int>(label_w) - 60, 8, 40);
  std::snprintf(buf, sizeof buf, "  %3s  %-*s  %-9s %5s  %10s  %-*s  %s", "#",
                static_cast<int>(label_w), "variation", "state", "done", "load now", spark_w,
                "load history", "plateau");
  out.emplace_back(buf);
  for (const v1::SweepPoint& p : sweep_.points()) {
    auto it = traces_.find(p.index());
    const Trace* tr = it == traces_.end() ? nullptr : &it->second;
    const std::string plateau =
        p.summary().has_plateau_load_n() ? format_force(p.summary().plateau_load_n(), unit) : "";
    std::snprintf(buf, sizeof buf, "  %3d  %-*s  %-9s %4.0f%%  %10s  %-*s  %s", p.index(),
                  static_cast<int>(label_w), labels_of(p).substr(0, label_w).c_str(),
                  v1::JobState_Name(p.state()).c_str(), 100.0 * p.progress().fraction(),
                  tr ? format_force(tr->latest, unit).c_str() : "", spark_w, "", plateau.c_str());
    std::string line = buf;
    // the sparkline's characters are several bytes: put them into the padded gap
    if (tr) {
      const std::string s = sparkline(tr->load, spark_w, ymax);
      const std::size_t at = line.size() - plateau.size() - 2 - static_cast<std::size_t>(spark_w);
      const int cells = std::min<int>(spark_w, static_cast<int>(tr->load.size()));
      line.replace(at, static_cast<std::size_t>(cells), s);
    }
    out.push_back(line);
  }
  // the running means against the first varied field's values
  if (sweep_.vary_size() > 0) {
    std::vector<std::pair<std::string, std::pair<double, int>>> groups;
    for (const v1::SweepPoint& p : sweep_.points()) {
      double m = 0.0;
      if (p.labels_size() == 0 || !running_mean(p, &m)) continue;
      const std::string& key = p.labels(0).value();
      auto g = std::find_if(groups.begin(), groups.end(), [&](auto& x) { return x.first == key; });
      if (g == groups.end()) groups.push_back({key, {0.0, 0}}), g = groups.end() - 1;
      g->second.first += m;
      g->second.second += 1;
    }
    if (!groups.empty()) {
      out.push_back("  running mean by " + sweep_.vary(0).field() +
                    " (plateau when done, else the last second)" +
                    (design > 0 ? ", | design load " + format_force(design, unit) : ""));
      const int bar_w = std::clamp(width - 40, 10, 60);
      for (const auto& [key, acc] : groups) {
        const double mean = acc.first / acc.second;
        const int fill = std::clamp(static_cast<int>(mean / ymax * bar_w), 0, bar_w);
        std::string bar;
        for (int c = 0; c < bar_w; ++c) {
          const bool design_here =
              design > 0 && c == std::clamp(static_cast<int>(design / ymax * bar_w), 0, bar_w - 1);
          bar += design_here ? "|" : c < fill ? "\u2588" : " ";
        }
        std::snprintf(buf, sizeof buf, "  %12s %s %s (%d)", key.c_str(), bar.c_str(),
                      format_force(mean, unit).c_str(), acc.second);
        out.emplace_back(buf);
      }
    }
  }
  return out;
}

void SweepView::render(bool force) {
  if (mode_ == ViewMode::kPlain) {
    std::lock_guard<std::mutex> lock(mu_);
    for (const v1::SweepPoint& p : sweep_.points()) {
      auto it = said_.find(p.index());
      if (it != said_.end() && it->second == p.state()) continue;
      said_[p.index()] = p.state();
      std::string extra;
      if (p.summary().has_plateau_load_n())
        extra = "  plateau " + format_force(p.summary().plateau_load_n(),
                                            force_unit_for(p.summary().plateau_load_n()));
      if (!p.error().empty()) extra += "  " + p.error();
      std::fprintf(stderr, "point %d (%s) %s%s\n", p.index(), labels_of(p).c_str(),
                   v1::JobState_Name(p.state()).c_str(), extra.c_str());
    }
    return;
  }
  if (mode_ != ViewMode::kTerminal) return;
  const double now = wall_now();
  if (!force && now - last_render_ < 0.25) return;
  last_render_ = now;
  winsize ws{};
  int cols = 100;
  if (ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) cols = ws.ws_col;
  const std::vector<std::string> lines = frame(std::min(cols, 160) - 2);
  std::string out;
  if (drawn_lines_ > 0) out += "\033[" + std::to_string(drawn_lines_) + "F";
  for (const std::string& l : lines) out += "\033[2K" + l + "\n";
  drawn_lines_ = static_cast<int>(lines.size());
  std::fputs(out.c_str(), stderr);
  std::fflush(stderr);
}

void SweepView::finish() {
  if (mode_ == ViewMode::kJson) return;
  render(true);
}

}  // namespace sabodem::cli
