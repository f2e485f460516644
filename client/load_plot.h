// The plot of a load history against the design load, as PNG (and SVG), drawn with cairo: a
// long-kept 2D library in Debian that writes both raster and vector files with the same calls,
// so the figure in a report and the one on screen are the same drawing. No plotting runtime
// (Python, gnuplot) is needed at the user's side.
#pragma once

#include <string>
#include <vector>

namespace sabodem::cli {

struct PlotSeries {
  std::string label;
  std::vector<double> t, y;
  std::vector<double> sd;  // non-empty: draw a band y +- sd
  double r = 0, g = 0, b = 0;
  bool dashed = false;
};

struct PlotSpec {
  std::string title;
  std::string x_label = "time [s]";
  std::string y_label = "load [N]";
  std::string force_unit = "N";  // of y and design_load (see in_force_unit)
  std::vector<PlotSeries> series;
  double design_load = 0.0;  // > 0: a horizontal line
  std::string design_label = "design load (Eq. 24)";
  int width = 1000, height = 560;
};

// Writes path (.png or .svg by extension). Returns an error message, empty on success.
std::string write_plot(const PlotSpec& spec, const std::string& path);

// Shows the forces in the unit of their size (N, kN, MN; client/force_unit.h): scales every
// series and the design load, and names the unit in y_label ("load [kN]").
void in_force_unit(PlotSpec* spec);

// Reads loads.csv (and loads_band.csv when present) from a results folder into a plot spec.
std::string plot_from_results(const std::string& dir, const std::string& title, double design_load,
                              PlotSpec* out);
// Reads members.csv: the boulder load (Eq. 20) on each upstream column over time.
std::string member_plot_from_results(const std::string& dir, const std::string& title,
                                     PlotSpec* out);

}  // namespace sabodem::cli
