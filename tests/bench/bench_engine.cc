// bench_engine: particle-steps per second, wall time and peak memory on the peer kit's `chute`
// scene, so the figures compare directly with LAMMPS, LIGGGHTS and YADE run by
// ../shared/peers/run_all.sh on the same machine.
//
//   bench_engine --data DIR [--n 1000,8000,64000] [--settle 20000] [--timed 20000]
// DIR holds init_N<N>.data written by ../shared/peers/gen_init.py.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "tests/bench/chute_scene.h"

using namespace sabodem;

namespace {
double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kilobytes
}
double centre_of_mass_height(const BodyStore& b) {
  double m = 0.0, mz = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    m += b.mass[i];
    mz += b.mass[i] * b.position[i].z();
  }
  return mz / m;
}
}  // namespace

int main(int argc, char** argv) {
  std::string dir = ".";
  std::vector<int> ns = {1000, 8000, 64000};
  long settle = 20000, timed = 20000;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--data") {
      dir = v;
    } else if (k == "--n") {
      ns.clear();
      std::stringstream ss(v);
      for (std::string t; std::getline(ss, t, ',');) ns.push_back(std::stoi(t));
    } else if (k == "--settle") {
      settle = std::stol(v);
    } else if (k == "--timed") {
      timed = std::stol(v);
    } else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  std::printf("%-7s %10s %10s %14s %10s %8s %10s  %s\n", "N", "settle_s", "timed_s",
              "particle-steps/s", "peak_MiB", "rebuilds", "zcm_m", "stage share (timed)");
  for (int n : ns) {
    const std::string file = dir + "/init_N" + std::to_string(n) + ".data";
    auto made = bench::make_chute_world(file);
    if (!made) {
      std::fprintf(stderr, "%s\n", made.error().to_string().c_str());
      return 1;
    }
    World& w = *made;
    if (Status s = w.prepare(); !s) {
      std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
      return 1;
    }
    const auto t0 = std::chrono::steady_clock::now();
    for (long i = 0; i < settle; ++i)
      if (Status s = w.step(); !s) {
        std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
        return 1;
      }
    const auto t1 = std::chrono::steady_clock::now();
    w.profile().reset();
    const std::size_t builds0 = w.neighbour_builds();
    for (long i = 0; i < timed; ++i)
      if (Status s = w.step(); !s) {
        std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
        return 1;
      }
    const auto t2 = std::chrono::steady_clock::now();
    const double ts = std::chrono::duration<double>(t1 - t0).count();
    const double tt = std::chrono::duration<double>(t2 - t1).count();
    std::ostringstream share;
    const StageProfile& p = w.profile();
    for (int s = 0; s < static_cast<int>(Stage::kCount); ++s) {
      share << to_string(static_cast<Stage>(s)) << " "
            << static_cast<int>(100.0 * p.seconds(static_cast<Stage>(s)) / p.total() + 0.5) << "% ";
    }
    std::printf("%-7d %10.2f %10.2f %14.3g %10.1f %8zu %10.4f  %s\n", n, ts, tt,
                static_cast<double>(n) * timed / tt, peak_rss_mib(), w.neighbour_builds() - builds0,
                centre_of_mass_height(w.bodies()), share.str().c_str());
    std::fflush(stdout);
  }
  return 0;
}
