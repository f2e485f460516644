// The load cell as a logger records it: the raw load-cell spring force passed, every step,
// through a second-order Butterworth low-pass (bilinear transform, pre-warped at the cutoff).
//
// Why: the model's load cell is a stiff spring between the dam and the trestle, so it carries
// the frame's own ringing (a hung dam rings to 136 N for 0.3 s when the front hits) at
// frequencies far above anything a strain-gauge amplifier and data logger pass on. The paper
// names no logger; strain amplifiers for load cells low-pass their output (second-order
// Butterworth settings of 10 to 100 Hz are the usual), and the experiment's record (Fig. 16)
// rises over a second and holds, with no spike. The filter runs at every step, not on the
// samples: a sampled ringing aliases, a filtered one does not. Cutoff: the case's
// output.load_cell_filter_hz (10 Hz by default: well above the flow's time scale of a second,
// well below the frame's ringing). docs/validation.md, "The load-cell channel".
#pragma once

#include "sabodem/engine/core/result.h"
#include "sabodem/engine/core/state_archive.h"

namespace sabodem {

class LoadCellFilter {
 public:
  // Refused (field output.load_cell_filter_hz): a cutoff that is not positive or not below a
  // quarter of the step rate (the bilinear map bends the response near the Nyquist rate).
  Status configure(double cutoff_hz, double dt_s);
  bool enabled() const { return enabled_; }
  double cutoff_hz() const { return cutoff_hz_; }
  // One step's input; returns the filtered value.
  double update(double x) {
    if (x > input_peak_) input_peak_ = x;
    const double y = b0_ * x + s1_;
    s1_ = 2.0 * b0_ * x - a1_ * y + s2_;
    s2_ = b0_ * x - a2_ * y;
    y_ = y;
    return y;
  }
  double value() const { return y_; }
  // the raw input's largest value over every step so far (a sampled peak misses the ringing's)
  double input_peak() const { return input_peak_; }
  void save_state(ArchiveWriter& w) const;
  Status load_state(ArchiveReader& r);

 private:
  // the checkpointed state, listed once for both directions (core/state_archive.h)
  template <class Self, class A>
  static void visit(Self& self, A& a);
  bool enabled_ = false;
  double cutoff_hz_ = 0.0;
  double b0_ = 0.0, a1_ = 0.0, a2_ = 0.0;  // b1 = 2 b0, b2 = b0
  double s1_ = 0.0, s2_ = 0.0, y_ = 0.0;   // transposed direct form II state
  double input_peak_ = 0.0;
};

}  // namespace sabodem
