// onset_accuracy: docs/speed-accuracy.md, "Contact onset within the step". A 36 mm sphere
// striking a plane at 1.7 m/s (h = 0.8 unless --h), the worst error over 16 touch phases (start
// gaps offset by sixteenths of v0 dt) of restitution, contact time and peak force against the
// closed form of the clipped law, for steps 0.01 .. 5 x the automatic step, both schemes
// (ContactParams::onset). Each run is a few hundred steps; the whole table takes seconds.
//
//   onset_accuracy [--h 0.8] [--phases 16] [--dt S]
// --dt S: one row at that step instead (2e-5 s: the peer kit's step, docs/speed-accuracy.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/closed_forms.h"
#include "support/scenes.h"

namespace sabodem::testing {
namespace {

constexpr double kR = 0.018, kKn = 1.0e6, kV0 = 1.7;

struct Errors {
  double e = 0.0, tc = 0.0, peak = 0.0;  // worst |measured / closed form - 1| over the phases
  bool stopped = false;                  // the run stopped (instability error)
};

Errors scan(double h, ContactOnset onset, double dt, int phases) {
  const double m = 2600.0 * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double w0 = std::sqrt(kKn / m), c = 2.0 * h * std::sqrt(m * kKn);
  const Impact want = h == 0.0 ? Impact{1.0, kPi} : clipped_dashpot_impact(h);
  const double peak_want = m * kV0 * w0 * clipped_dashpot_peak_force(h);
  Errors out;
  for (int i = 0; i < phases; ++i) {
    ContactParams p = frictionless(kKn, h);
    p.onset = onset;
    WorldSettings s = settings(Vec3::Zero(), dt);
    s.time_step.allow_above_critical = true;  // 5 x the automatic step is the limit itself
    World w(s, ContactLawTable(1, p));
    w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
    const double gap = (3.0 + static_cast<double>(i) / phases) * kV0 * dt;
    const std::uint32_t b = add_sphere(w, Vec3(0, 0, kR + gap), kR, Vec3(0, 0, -kV0));
    if (!w.prepare().ok()) {
      out.stopped = true;
      return out;
    }
    bool touched = false;
    double peak = 0.0;
    for (int step = 0; step < 2000000; ++step) {
      if (!w.step().ok()) {
        out.stopped = true;
        return out;
      }
      const bool touching = w.contacts().touching_count() > 0;
      peak = std::max(peak, w.peak_normal_force());
      touched |= touching;
      if (touched && !touching) break;
    }
    const double overlap = kR - w.bodies().position[b].z(), rate = -w.bodies().velocity[b].z();
    const double release = w.time() + (-c * rate / kKn - overlap) / rate;
    out.e = std::max(out.e, std::abs(-rate / kV0 / want.restitution - 1.0));
    out.tc = std::max(out.tc, std::abs((release - gap / kV0) * w0 / want.w0_tc - 1.0));
    out.peak = std::max(out.peak, std::abs(peak / peak_want - 1.0));
  }
  return out;
}

int run(int argc, char** argv) {
  double h = 0.8;
  int phases = 16;
  double fixed_dt = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--h") {
      h = std::stod(argv[i + 1]);
    } else if (k == "--phases") {
      phases = std::stoi(argv[i + 1]);
    } else if (k == "--dt") {
      fixed_dt = std::stod(argv[i + 1]);
    } else {
      std::fprintf(stderr, "usage: onset_accuracy [--h 0.8] [--phases 16] [--dt S]\n");
      return 2;
    }
  }
  // the automatic step: 0.2 of the stability limit of the scene's contacts
  double automatic = 0.0;
  {
    World w(settings(Vec3::Zero(), 0.0), ContactLawTable(1, frictionless(kKn, h)));
    w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
    add_sphere(w, Vec3(0, 0, kR + 0.01), kR, Vec3(0, 0, -kV0));
    if (!w.prepare().ok()) return 1;
    automatic = w.dt();
  }
  std::printf(
      "sphere on a plane, h = %.2f, v0 = %.1f m/s, automatic step %.4e s, worst of %d "
      "touch phases\n",
      h, kV0, automatic, phases);
  std::printf("%-11s %-8s %10s %10s %10s   %-8s %10s %10s %10s\n", "step/auto", "", "e", "tc",
              "peak", "", "e", "tc", "peak");
  std::vector<double> multiples = {0.01, 0.03, 0.1, 0.3, 1.0, 2.0, 3.0, 4.0, 4.5, 5.0};
  if (fixed_dt > 0.0) multiples = {fixed_dt / automatic};
  for (double k : multiples) {
    const Errors a = scan(h, ContactOnset::kStep, k * automatic, phases);
    const Errors b = scan(h, ContactOnset::kExact, k * automatic, phases);
    const auto row = [](const Errors& x, char* buf, std::size_t n) {
      if (x.stopped)
        std::snprintf(buf, n, "%10s %10s %10s", "stopped", "", "");
      else
        std::snprintf(buf, n, "%10.1e %10.1e %10.1e", x.e, x.tc, x.peak);
    };
    char sa[64], sb[64];
    row(a, sa, sizeof sa);
    row(b, sb, sizeof sb);
    std::printf("%-11.2f %-8s %s   %-8s %s\n", k, "step", sa, "exact", sb);
  }
  return 0;
}

}  // namespace
}  // namespace sabodem::testing

int main(int argc, char** argv) {
  return sabodem::testing::run(argc, argv);
}
