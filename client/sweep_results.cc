#include "sabodem/client/sweep_results.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>

namespace sabodem::cli {
namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

bool number_of(const std::string& text, double* out) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

}  // namespace

std::string point_folder(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "points/p%02d", index);
  return buf;
}

std::string write_sweep_csv(const v1::Sweep& s, const std::string& dir) {
  auto ensemble_csv = [&](const v1::SweepPoint& p) {
    return dir + "/" + point_folder(p.index()) + "/ensemble.csv";
  };
  // the members' columns, from the first point that has them
  std::string member_header;
  for (const v1::SweepPoint& p : s.points()) {
    std::ifstream in(ensemble_csv(p));
    if (p.state() == v1::SUCCEEDED && in && std::getline(in, member_header)) break;
    member_header.clear();
  }
  if (member_header.empty()) member_header = "member";
  const std::string empty_cells(
      static_cast<std::size_t>(std::count(member_header.begin(), member_header.end(), ',')), ',');
  std::string out = "point";
  for (const v1::Variation& v : s.vary()) out += "," + csv_field(v.field());
  out += "," + member_header + ",state,job_id,error\n";
  for (const v1::SweepPoint& p : s.points()) {
    std::string prefix = std::to_string(p.index());
    for (const v1::Label& l : p.labels()) {
      prefix += ',';  // (appended apart: GCC 12 warns falsely on "," + string here)
      prefix += csv_field(l.value());
    }
    const std::string tail =
        "," + v1::JobState_Name(p.state()) + "," + p.job_id() + "," + csv_field(p.error());
    std::ifstream in(ensemble_csv(p));
    std::string line;
    if (p.state() == v1::SUCCEEDED && in && std::getline(in, line)) {
      if (line != member_header)
        return "point " + std::to_string(p.index()) + ": ensemble.csv has other columns (" + line +
               ") than the first point's";
      while (std::getline(in, line))
        if (!line.empty()) out += prefix + "," + line + tail + "\n";
    } else {  // a point without figures: one row with its state and why
      out += prefix + "," + empty_cells + tail + "\n";
    }
  }
  std::ofstream f(dir + "/sweep.csv", std::ios::binary | std::ios::trunc);
  f << out;
  if (!f) return "cannot write " + dir + "/sweep.csv";
  return "";
}

int plotted_variation(const v1::Sweep& s) {
  for (int i = 0; i < s.vary_size(); ++i)
    if (s.vary(i).field() != "seed") return i;
  return s.vary_size() > 0 ? 0 : -1;
}

PlotSpec sweep_plot(const v1::Sweep& s) {
  PlotSpec spec;
  const int v = plotted_variation(s);
  spec.title = s.name() + " (" + s.id() + "): plateau load";
  spec.x_label = v >= 0 ? s.vary(v).field() : "point";
  spec.y_label = "plateau load [N]";
  struct Group {
    double n = 0, sum = 0, sum2 = 0, design = 0;
  };
  std::vector<std::string> keys;
  std::map<std::string, Group> groups;
  for (const v1::SweepPoint& p : s.points()) {
    if (v < 0 || v >= p.labels_size() || !p.summary().has_plateau_load_n()) continue;
    const std::string& key = p.labels(v).value();
    if (!groups.count(key)) keys.push_back(key);
    Group& g = groups[key];
    // pooled over the points' members: each point gives its mean, sd and count
    const double n = std::max(1, p.summary().ensemble_members());
    const double mean = p.summary().plateau_load_n();
    const double sd = p.summary().ensemble_sd().plateau_load_n();
    g.n += n;
    g.sum += n * mean;
    g.sum2 += (n - 1) * sd * sd + n * mean * mean;
    g.design = std::max(g.design, p.summary().design_load_n());
  }
  bool numeric = true;
  for (const std::string& k : keys) {
    double x;
    numeric = numeric && number_of(k, &x);
  }
  PlotSeries mean, design;
  mean.label = "plateau, mean and sd of the members";
  mean.r = 0.1, mean.g = 0.3, mean.b = 0.8;
  design.label = "design load (Eq. 24)";
  design.r = 0.8, design.g = 0.2, design.b = 0.1;
  design.dashed = true;
  std::vector<std::pair<double, std::string>> order;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    double x = static_cast<double>(i);
    if (numeric) number_of(keys[i], &x);
    order.emplace_back(x, keys[i]);
  }
  std::sort(order.begin(), order.end());
  for (const auto& [x, key] : order) {
    const Group& g = groups[key];
    const double m = g.sum / g.n;
    const double var = g.n > 1 ? std::max(0.0, (g.sum2 - g.n * m * m) / (g.n - 1)) : 0.0;
    mean.t.push_back(x);
    mean.y.push_back(m);
    mean.sd.push_back(std::sqrt(var));
    design.t.push_back(x);
    design.y.push_back(g.design);
  }
  if (!numeric) spec.x_label += " (values in order: point groups)";
  spec.series = {mean, design};
  spec.design_load = 0.0;  // drawn as its own series: it changes with the dam
  return spec;
}

}  // namespace sabodem::cli
