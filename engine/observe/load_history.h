// The load history of a run and the figures a designer reads off it (the summary): when the
// debris front reached the dam, the load some time later, the peak, and the plateau, the mean
// over a window after the front of the load as the experiment measured it (the load cell when the
// dam is hung, Eq. 23 otherwise), for every evaluation method. A figure the run did not reach is
// absent with a reason, never 0: a 0 N plateau reads as a result.
#pragma once

#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "sabodem/engine/core/state_archive.h"
#include "sabodem/engine/observe/observer.h"

namespace sabodem {

struct LoadPoint {
  double t_s = 0.0;
  double total_n = 0.0;    // Eq. 23
  double contact_n = 0.0;  // Eq. 20 summed
  double shear_n = 0.0;    // Eq. 21 summed
  double load_cell_n = 0.0;
  double load_cell_filtered_n = 0.0;   // the logger's channel (load_cell_filter.h)
  double load_cell_step_peak_n = 0.0;  // the raw load cell's largest over every step so far
  bool has_load_cell_filtered = false;
  std::size_t structure_contacts = 0;
};

// When the figures are read, in seconds after the front (the paper's 1, 3, 5 s by default).
struct SummaryWindows {
  double load_after_front_s = 1.0;
  double plateau_from_s = 3.0;
  double plateau_to_s = 5.0;
};

struct LoadSummary {
  SummaryWindows windows;
  bool front_arrived = false;
  double front_arrival_s = 0.0;
  bool has_load_after_front = false;  // the run reached front + load_after_front_s
  double load_after_front_n = 0.0;
  double peak_load_n = 0.0;
  double peak_time_s = 0.0;
  bool plateau_complete = false;  // the run reached front + plateau_to_s: the plateau figures hold
  double plateau_load_n = 0.0;
  double plateau_total_n = 0.0;      // Eq. 23
  double plateau_contact_n = 0.0;    // Eq. 20
  double plateau_shear_n = 0.0;      // Eq. 21
  double plateau_load_cell_n = 0.0;  // load cell
  double plateau_sd_n = 0.0;         // standard deviation of the measured load over the window
  double run_end_s = 0.0;            // the last sample's time
  // A hung dam's load cell both ways: raw (its largest over every step, ringing and all) and
  // through the logger's low-pass (its largest over the samples), when the run filters it.
  bool has_load_cell_filtered = false;
  double peak_load_cell_n = 0.0;
  double peak_load_cell_filtered_n = 0.0;
};
// Plain values only: checkpoints store a finished member's summary as bytes.
static_assert(std::is_trivially_copyable_v<LoadSummary>);

// The figures a summary has no value for, by name as in the job's summary ("plateau_load_n"),
// each with the reason a person reads.
std::vector<std::pair<std::string, std::string>> absent_figures(const LoadSummary& s);

// Which load stands for "the load as the experiment measured it".
enum class MeasuredLoad : std::uint8_t {
  kLoadCell,  // a hung dam: the load cell
  kTotal,     // a dam on its base: Eq. 23
  kContact,   // a rigid dam (no springs): Eq. 20
};

class LoadHistory {
 public:
  explicit LoadHistory(MeasuredLoad measured = MeasuredLoad::kLoadCell) : measured_(measured) {}

  void add(const Sample& s);
  void add(const LoadPoint& p) { points_.push_back(p); }
  const std::vector<LoadPoint>& points() const { return points_; }
  // the load as the experiment measured it
  double measured(const LoadPoint& p) const {
    switch (measured_) {
      case MeasuredLoad::kLoadCell:
        return p.load_cell_n;
      case MeasuredLoad::kTotal:
        return p.total_n;
      case MeasuredLoad::kContact:
        return p.contact_n;
    }
    return p.total_n;
  }
  LoadSummary summary(const SummaryWindows& windows = {}) const;
  void save_state(ArchiveWriter& w) const;
  Status load_state(ArchiveReader& r);

 private:
  // the checkpointed state, listed once for both directions (core/state_archive.h)
  template <class Self, class A>
  static void visit(Self& self, A& a);
  MeasuredLoad measured_;
  std::vector<LoadPoint> points_;
};

}  // namespace sabodem
