#include "sabodem/client/load_plot.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "sabodem/client/force_unit.h"

namespace sabodem::cli {
namespace {

double nice_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * mag) return m * mag;
  return 10.0 * mag;
}

void draw(cairo_t* cr, const PlotSpec& s) {
  const double W = s.width, H = s.height;
  const double left = 80, right = 30, top = 50, bottom = 60;
  const double pw = W - left - right, ph = H - top - bottom;
  double tmin = 1e300, tmax = -1e300, ymin = 0.0, ymax = s.design_load * 1.1;
  for (const PlotSeries& p : s.series)
    for (std::size_t i = 0; i < p.t.size(); ++i) {
      tmin = std::min(tmin, p.t[i]);
      tmax = std::max(tmax, p.t[i]);
      const double hi = p.y[i] + (p.sd.empty() ? 0.0 : p.sd[i]);
      const double lo = p.y[i] - (p.sd.empty() ? 0.0 : p.sd[i]);
      ymax = std::max(ymax, hi);
      ymin = std::min(ymin, lo);
    }
  if (!(tmax > tmin)) {
    tmin = 0;
    tmax = 1;
  }
  if (!(ymax > ymin)) ymax = ymin + 1;
  const double ystep = nice_step(ymax - ymin, 6), tstep = nice_step(tmax - tmin, 8);
  ymin = std::floor(ymin / ystep) * ystep;
  ymax = std::ceil(ymax / ystep) * ystep;
  auto X = [&](double t) { return left + (t - tmin) / (tmax - tmin) * pw; };
  auto Y = [&](double y) { return top + ph - (y - ymin) / (ymax - ymin) * ph; };

  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  // grid and ticks
  cairo_set_line_width(cr, 1.0);
  char buf[64];
  cairo_set_font_size(cr, 13);
  for (double y = ymin; y <= ymax + 1e-9 * ystep; y += ystep) {
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, left, Y(y));
    cairo_line_to(cr, left + pw, Y(y));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    std::snprintf(buf, sizeof(buf), "%g", y);
    cairo_text_extents_t e;
    cairo_text_extents(cr, buf, &e);
    cairo_move_to(cr, left - 8 - e.width, Y(y) + e.height / 2);
    cairo_show_text(cr, buf);
  }
  for (double t = std::ceil(tmin / tstep) * tstep; t <= tmax + 1e-9 * tstep; t += tstep) {
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, X(t), top);
    cairo_line_to(cr, X(t), top + ph);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    std::snprintf(buf, sizeof(buf), "%g", t);
    cairo_text_extents_t e;
    cairo_text_extents(cr, buf, &e);
    cairo_move_to(cr, X(t) - e.width / 2, top + ph + 20);
    cairo_show_text(cr, buf);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, left, top, pw, ph);
  cairo_stroke(cr);
  // bands, then lines
  for (const PlotSeries& p : s.series) {
    if (p.sd.empty() || p.t.empty()) continue;
    cairo_set_source_rgba(cr, p.r, p.g, p.b, 0.2);
    cairo_move_to(cr, X(p.t[0]), Y(p.y[0] + p.sd[0]));
    for (std::size_t i = 1; i < p.t.size(); ++i) cairo_line_to(cr, X(p.t[i]), Y(p.y[i] + p.sd[i]));
    for (std::size_t i = p.t.size(); i-- > 0;) cairo_line_to(cr, X(p.t[i]), Y(p.y[i] - p.sd[i]));
    cairo_close_path(cr);
    cairo_fill(cr);
  }
  cairo_save(cr);
  cairo_rectangle(cr, left, top, pw, ph);
  cairo_clip(cr);
  for (const PlotSeries& p : s.series) {
    if (p.t.empty()) continue;
    cairo_set_source_rgb(cr, p.r, p.g, p.b);
    cairo_set_line_width(cr, 1.6);
    const double dash[] = {6.0, 4.0};
    cairo_set_dash(cr, dash, p.dashed ? 2 : 0, 0);
    cairo_move_to(cr, X(p.t[0]), Y(p.y[0]));
    for (std::size_t i = 1; i < p.t.size(); ++i) cairo_line_to(cr, X(p.t[i]), Y(p.y[i]));
    cairo_stroke(cr);
  }
  if (s.design_load > 0.0) {
    cairo_set_source_rgb(cr, 0.6, 0.3, 0.05);  // the paper's brown line
    cairo_set_line_width(cr, 2.0);
    const double dash[] = {10.0, 5.0};
    cairo_set_dash(cr, dash, 2, 0);
    cairo_move_to(cr, left, Y(s.design_load));
    cairo_line_to(cr, left + pw, Y(s.design_load));
    cairo_stroke(cr);
  }
  cairo_restore(cr);
  cairo_set_dash(cr, nullptr, 0, 0);
  // labels, title, legend
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 16);
  cairo_move_to(cr, left, 30);
  cairo_show_text(cr, s.title.c_str());
  cairo_set_font_size(cr, 14);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.x_label.c_str(), &e);
  cairo_move_to(cr, left + pw / 2 - e.width / 2, H - 15);
  cairo_show_text(cr, s.x_label.c_str());
  cairo_save(cr);
  cairo_text_extents(cr, s.y_label.c_str(), &e);
  cairo_move_to(cr, 22, top + ph / 2 + e.width / 2);
  cairo_rotate(cr, -M_PI / 2);
  cairo_show_text(cr, s.y_label.c_str());
  cairo_restore(cr);
  cairo_set_font_size(cr, 13);
  double ly = top + 18;
  auto legend = [&](const std::string& text, double r, double g, double b, bool dashed) {
    cairo_set_source_rgb(cr, r, g, b);
    cairo_set_line_width(cr, 2.0);
    const double dash[] = {6.0, 4.0};
    cairo_set_dash(cr, dash, dashed ? 2 : 0, 0);
    cairo_move_to(cr, left + 12, ly - 4);
    cairo_line_to(cr, left + 40, ly - 4);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, left + 46, ly);
    cairo_show_text(cr, text.c_str());
    ly += 18;
  };
  for (const PlotSeries& p : s.series) legend(p.label, p.r, p.g, p.b, p.dashed);
  if (s.design_load > 0.0) {
    std::snprintf(buf, sizeof(buf), " %.1f %s", s.design_load, s.force_unit.c_str());
    legend(s.design_label + buf, 0.6, 0.3, 0.05, true);
  }
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace

std::string write_plot(const PlotSpec& spec, const std::string& path) {
  const bool svg = path.size() > 4 && path.substr(path.size() - 4) == ".svg";
  cairo_surface_t* surf =
      svg ? cairo_svg_surface_create(path.c_str(), spec.width, spec.height)
          : cairo_image_surface_create(CAIRO_FORMAT_RGB24, spec.width, spec.height);
  if (cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surf);
    return "cannot create " + path;
  }
  cairo_t* cr = cairo_create(surf);
  draw(cr, spec);
  cairo_destroy(cr);
  std::string err;
  if (!svg && cairo_surface_write_to_png(surf, path.c_str()) != CAIRO_STATUS_SUCCESS)
    err = "cannot write " + path;
  cairo_surface_finish(surf);
  if (cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS && err.empty())
    err = "cannot write " + path;
  cairo_surface_destroy(surf);
  return err;
}

void in_force_unit(PlotSpec* spec) {
  double largest = spec->design_load;
  for (const PlotSeries& s : spec->series)
    for (double y : s.y) largest = std::max(largest, std::abs(y));
  const ForceUnit u = force_unit_for(largest);
  if (u.per_newton == 1.0) return;
  for (PlotSeries& s : spec->series) {
    for (double& y : s.y) y *= u.per_newton;
    for (double& d : s.sd) d *= u.per_newton;
  }
  spec->design_load *= u.per_newton;
  spec->force_unit = u.name;
  const std::size_t at = spec->y_label.rfind("[N]");
  if (at != std::string::npos) spec->y_label.replace(at, 3, std::string("[") + u.name + "]");
}

std::string plot_from_results(const std::string& dir, const std::string& title, double design_load,
                              PlotSpec* out) {
  std::ifstream in(dir + "/loads.csv");
  if (!in) return "cannot read " + dir + "/loads.csv";
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = split(line);
  auto col = [&](const std::string& name) {
    return static_cast<int>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  const int ct = col("t_s"), cl = col("load_cell_n"), c23 = col("load_total_n"),
            c20 = col("load_contact_n"), c21 = col("load_shear_n"), cm = col("ensemble_member"),
            cf = col("load_cell_filtered_n");
  PlotSeries cell{"load cell", {}, {}, {}, 0.1, 0.3, 0.8, false};
  PlotSeries eq23{"Eq. 23 (whole structure)", {}, {}, {}, 0.0, 0.0, 0.0, true};
  PlotSeries eq20{"Eq. 20 (contact forces)", {}, {}, {}, 0.85, 0.2, 0.2, false};
  PlotSeries eq21{"Eq. 21 (shear differences)", {}, {}, {}, 0.2, 0.65, 0.25, false};
  // the load cell as a logger records it (case output.load_cell_filter_hz), where the run has it
  PlotSeries logger{"load cell through the logger's low-pass", {}, {}, {}, 0.95, 0.55, 0.05, false};
  while (std::getline(in, line)) {
    const std::vector<std::string> v = split(line);
    if (static_cast<int>(v.size()) < static_cast<int>(head.size())) continue;
    if (cm < static_cast<int>(head.size()) && v[cm] != "0") continue;  // first member only
    const double t = std::stod(v[ct]);
    for (auto [s, c] : {std::pair{&cell, cl}, {&eq23, c23}, {&eq20, c20}, {&eq21, c21}}) {
      s->t.push_back(t);
      s->y.push_back(std::stod(v[c]));
    }
    if (cf < static_cast<int>(head.size()) && !v[cf].empty()) {
      logger.t.push_back(t);
      logger.y.push_back(std::stod(v[cf]));
    }
  }
  out->title = title;
  out->design_load = design_load;
  out->series = {eq20, eq21, eq23, cell};
  // ensemble: the load cell's mean and band replace its single history
  std::ifstream band(dir + "/loads_band.csv");
  if (band) {
    std::getline(band, line);
    const std::vector<std::string> bh = split(line);
    auto bcol = [&](const std::string& name) {
      return static_cast<int>(std::find(bh.begin(), bh.end(), name) - bh.begin());
    };
    const int bt = bcol("t_s"), bm = bcol("load_cell_mean_n"), bs = bcol("load_cell_sd_n");
    PlotSeries mean{"load cell, ensemble mean +- sd", {}, {}, {}, 0.1, 0.3, 0.8, false};
    while (std::getline(band, line)) {
      const std::vector<std::string> v = split(line);
      if (v.size() < bh.size()) continue;
      mean.t.push_back(std::stod(v[bt]));
      mean.y.push_back(std::stod(v[bm]));
      mean.sd.push_back(std::stod(v[bs]));
    }
    out->series.back() = mean;
    // the other curves are one realisation: say which
    for (std::size_t i = 0; i + 1 < out->series.size(); ++i)
      out->series[i].label += ", first member";
    logger.label += ", first member";
  }
  if (!logger.t.empty()) out->series.push_back(logger);
  in_force_unit(out);
  return "";
}

}  // namespace sabodem::cli

namespace sabodem::cli {

std::string member_plot_from_results(const std::string& dir, const std::string& title,
                                     PlotSpec* out) {
  std::ifstream in(dir + "/members.csv");
  if (!in) return "cannot read " + dir + "/members.csv";
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = split(line);
  auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  const std::size_t ct = col("t_s"), cn = col("name"), ck = col("kind"), cc = col("contact_n");
  std::map<std::string, PlotSeries> by_member;
  while (std::getline(in, line)) {
    const std::vector<std::string> v = split(line);
    if (v.size() < head.size() || v[ck] != "upstream_column") continue;
    PlotSeries& s = by_member[v[cn]];
    s.label = v[cn] + " (Eq. 20)";
    s.t.push_back(std::stod(v[ct]));
    s.y.push_back(std::stod(v[cc]));
  }
  if (by_member.empty()) return "no upstream columns in " + dir + "/members.csv";
  const double colours[][3] = {{0.1, 0.3, 0.8}, {0.85, 0.2, 0.2}, {0.2, 0.6, 0.25},
                               {0.6, 0.3, 0.7}, {0.9, 0.55, 0.1}, {0.2, 0.2, 0.2}};
  out->title = title;
  out->y_label = "load on the member [N]";
  out->design_load = 0.0;
  out->series.clear();
  std::size_t k = 0;
  for (auto& [name, s] : by_member) {
    s.r = colours[k % 6][0];
    s.g = colours[k % 6][1];
    s.b = colours[k % 6][2];
    out->series.push_back(s);
    ++k;
  }
  in_force_unit(out);
  return "";
}

}  // namespace sabodem::cli
