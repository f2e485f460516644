// A finished sweep's results for a design office: sweep.csv (one row per point and ensemble
// member: the variation, then the member's figures from the point's ensemble.csv) and
// sweep.png (the plateau's mean and band against the varied field, the design load beside it).
#pragma once

#include <string>
#include <vector>

#include "sabodem/client/load_plot.h"
#include "sabodem/v1/service.pb.h"

namespace sabodem::cli {

// Where a point's results folder goes below the sweep's: "points/p03".
std::string point_folder(int index);

// sweep.csv from each fetched point's ensemble.csv (dir/points/pNN/ensemble.csv); a point that
// did not succeed has one row with its state and error and empty figures. Error text, or empty.
std::string write_sweep_csv(const v1::Sweep& s, const std::string& dir);

// The field the plot's x axis shows: the first varied field other than `seed` (seed when it is
// the only one). -1: no variation.
int plotted_variation(const v1::Sweep& s);

// sweep.png: for each value of the plotted field, the plateau pooled over every point and
// member with that value (mean, and the standard deviation of the members as a band), and the
// design load (Eq. 24) of those points. Non-numeric values are placed at 0, 1, 2, ...
PlotSpec sweep_plot(const v1::Sweep& s);

}  // namespace sabodem::cli
