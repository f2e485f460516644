#include "sabodem/engine/observe/load_cell_filter.h"

#include <cmath>
#include <string>

namespace sabodem {

Status LoadCellFilter::configure(double cutoff_hz, double dt_s) {
  if (!(cutoff_hz > 0.0) || !(dt_s > 0.0) || !(cutoff_hz < 0.25 / dt_s))
    return Error::invalid("output.load_cell_filter_hz",
                          "the load-cell filter's cutoff must be above 0 and below a quarter of "
                          "the step rate (" +
                              std::to_string(0.25 / dt_s) + " Hz at this step), not " +
                              std::to_string(cutoff_hz));
  const double k = std::tan(M_PI * cutoff_hz * dt_s);  // pre-warped
  const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
  b0_ = k * k * norm;
  a1_ = 2.0 * (k * k - 1.0) * norm;
  a2_ = (1.0 - std::sqrt(2.0) * k + k * k) * norm;
  cutoff_hz_ = cutoff_hz;
  enabled_ = true;
  s1_ = s2_ = y_ = input_peak_ =
      0.0;  // the load cell is tared: it reads 0 before anything touches the dam
  return {};
}

template <class Self, class A>
void LoadCellFilter::visit(Self& self, A& a) {
  a.io(self.s1_, "the load-cell filter");
  a.io(self.s2_, "the load-cell filter");
  a.io(self.y_, "the load-cell filter");
  a.io(self.input_peak_, "the load cell's peak");
}

void LoadCellFilter::save_state(ArchiveWriter& w) const {
  visit(*this, w);
}

Status LoadCellFilter::load_state(ArchiveReader& r) {
  visit(*this, r);
  return r.status();
}

}  // namespace sabodem
