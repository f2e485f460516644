// bench_engine: particle-steps per second, wall time and memory of the engine.
//
//   bench_engine --data DIR [--n 1000,8000,64000] [--settle 20000] [--timed 20000]
//                [--threads 1,2] [--contact-onset step|exact] [--json]
//     the peer kit's `chute` scene (../shared/peers), so the figures compare directly with
//     LAMMPS, LIGGGHTS and YADE run by ../shared/peers/run_all.sh on the same machine; DIR holds
//     init_N<N>.data written by ../shared/peers/gen_init.py.
//   bench_engine --case FILE [--end SECONDS] [--threads 2] [--single-rate] [--json]
//     a case file (the paper's: cases/flume-1-40.json), read through the service's parser, run
//     to its end time (or --end): wall time, steps, the time steps, where the time goes.
//
// Every run prints a table row and, with --json, one JSON object per line (N, threads,
// particle-steps/s, MiB, per-stage shares, a hash of the final state) for scripts.
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/chute_scene.h"

#if defined(SABODEM_BENCH_CASES)
#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/server/case/case_mapping.h"
#include "sabodem/server/store/record_log.h"
#endif

using namespace sabodem;
using Clock = std::chrono::steady_clock;

namespace {

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

double rss_mib() {  // resident now
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1 << 20);
}

double centre_of_mass_height(const BodyStore& b) {
  double m = 0.0, mz = 0.0;
  for (std::size_t i = b.boulder_begin(); i < b.size(); ++i) {
    m += b.mass[i];
    mz += b.mass[i] * b.position[i].z();
  }
  return m > 0.0 ? mz / m : 0.0;
}

// FNV-1a over the positions and velocities in id order: equal hashes, bitwise equal states.
std::string state_hash(const BodyStore& b) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  };
  std::vector<std::uint32_t> order;
  for (std::uint32_t id = 0, found = 0; found < b.size(); ++id) {
    const std::uint32_t i = b.index_of(id);
    if (i == UINT32_MAX) {
      if (id > 1u << 30) break;
      continue;
    }
    ++found;
    mix(&b.id[i], sizeof(std::uint32_t));
    mix(b.position[i].data(), 3 * sizeof(double));
    mix(b.velocity[i].data(), 3 * sizeof(double));
    mix(b.angular_velocity[i].data(), 3 * sizeof(double));
  }
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string stage_json(const StageProfile& p) {
  std::ostringstream os;
  os << '{';
  for (int s = 0; s < static_cast<int>(Stage::kCount); ++s) {
    if (s) os << ',';
    os << '"' << to_string(static_cast<Stage>(s))
       << "\":" << (p.total() > 0 ? p.seconds(static_cast<Stage>(s)) / p.total() : 0.0);
  }
  os << '}';
  return os.str();
}

std::string stage_text(const StageProfile& p) {
  std::ostringstream os;
  for (int s = 0; s < static_cast<int>(Stage::kCount); ++s)
    os << to_string(static_cast<Stage>(s)) << ' '
       << static_cast<int>(100.0 * p.seconds(static_cast<Stage>(s)) / p.total() + 0.5) << "% ";
  return os.str();
}

std::vector<int> int_list(const std::string& v) {
  std::vector<int> out;
  std::stringstream ss(v);
  for (std::string t; std::getline(ss, t, ',');) out.push_back(std::stoi(t));
  return out;
}

int chute(const std::string& dir, const std::vector<int>& ns, const std::vector<int>& threads,
          long settle, long timed, bool json, ContactOnset onset) {
  std::printf("%-7s %7s %10s %10s %16s %9s %9s %8s %8s  %s\n", "N", "threads", "settle_s",
              "timed_s", "particle-steps/s", "peak_MiB", "KiB/body", "rebuilds", "zcm_m",
              "stage share (timed)");
  for (int n : ns)
    for (int t : threads) {
      const std::string file = dir + "/init_N" + std::to_string(n) + ".data";
      const double rss0 = rss_mib();
      auto made = bench::make_chute_world(file, t, onset);
      if (!made) {
        std::fprintf(stderr, "%s\n", made.error().to_string().c_str());
        return 1;
      }
      World& w = *made;
      if (Status s = w.prepare(); !s) {
        std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
        return 1;
      }
      const auto t0 = Clock::now();
      for (long i = 0; i < settle; ++i)
        if (Status s = w.step(); !s) {
          std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
          return 1;
        }
      const auto t1 = Clock::now();
      w.profile().reset();
      const std::size_t builds0 = w.neighbour_builds();
      for (long i = 0; i < timed; ++i)
        if (Status s = w.step(); !s) {
          std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
          return 1;
        }
      const auto t2 = Clock::now();
      const double ts = std::chrono::duration<double>(t1 - t0).count();
      const double tt = std::chrono::duration<double>(t2 - t1).count();
      const double rate = static_cast<double>(n) * static_cast<double>(timed) / tt;
      // what this world holds: resident memory grown since before it was made
      const double kib_per_body = (rss_mib() - rss0) * 1024.0 / n;
      std::printf("%-7d %7d %10.2f %10.2f %16.3g %9.1f %9.2f %8zu %8.4f  %s\n", n, w.threads(), ts,
                  tt, rate, peak_rss_mib(), kib_per_body, w.neighbour_builds() - builds0,
                  centre_of_mass_height(w.bodies()), stage_text(w.profile()).c_str());
      if (json)
        std::printf(
            "{\"scene\":\"chute\",\"n\":%d,\"threads\":%d,\"settle_steps\":%ld,\"timed_steps\":%ld,"
            "\"timed_s\":%.4f,\"particle_steps_per_s\":%.6g,\"peak_mib\":%.1f,"
            "\"kib_per_body\":%.3f,\"rebuilds\":%zu,\"zcm_m\":%.6f,\"stages\":%s,"
            "\"state_hash\":\"%s\"}\n",
            n, w.threads(), settle, timed, tt, rate, peak_rss_mib(), kib_per_body,
            w.neighbour_builds() - builds0, centre_of_mass_height(w.bodies()),
            stage_json(w.profile()).c_str(), state_hash(w.bodies()).c_str());
      std::fflush(stdout);
    }
  return 0;
}

#if defined(SABODEM_BENCH_CASES)
int run_case(const std::string& path, double end, const std::vector<int>& threads, bool single_rate,
             bool json) {
  auto text = server::read_file(path);
  auto proto = text ? server::parse_case_json(*text) : Result<v1::Case>(text.error());
  if (!proto) {
    std::fprintf(stderr, "bench_engine: %s: %s\n", path.c_str(), proto.error().to_string().c_str());
    return 2;
  }
  CaseSettings base;
  const auto violations = server::validate(*proto, &base);
  for (const auto& v : violations)
    std::fprintf(stderr, "bench_engine: %s: %s: %s\n", path.c_str(), v.field.c_str(),
                 v.description.c_str());
  if (!violations.empty()) return 2;
  if (single_rate) base.numerics.multi_rate = false;
  if (end > 0.0) base.output.end_time_s = end;
  std::printf("%-16s %7s %9s %9s %11s %9s %9s %7s %9s  %s\n", "case", "threads", "outer_s",
              "inner_s", "steps", "wall_s", "sim/wall", "MiB", "builds", "stage share");
  for (int t : threads) {
    CaseSettings c = base;
    c.numerics.threads = t;
    const auto t0 = Clock::now();
    auto scene = build_case(c);
    if (!scene) {
      std::fprintf(stderr, "%s\n", scene.error().to_string().c_str());
      return 1;
    }
    World& w = *scene->world;
    const double build_s = std::chrono::duration<double>(Clock::now() - t0).count();
    RunOptions ro;
    ro.end_time_s = c.output.end_time_s;
    const auto t1 = Clock::now();
    if (Status s = w.run(ro, nullptr); !s) {
      std::fprintf(stderr, "%s\n", s.error().to_string().c_str());
      return 1;
    }
    const double wall = std::chrono::duration<double>(Clock::now() - t1).count();
    const TimeStepReport& ts = w.time_step();
    std::printf("%-16s %7d %9.4g %9.4g %11lld %9.2f %9.3f %7.1f %9zu  %s\n", c.name.c_str(),
                w.threads(), ts.dt_s, ts.inner_dt_s, static_cast<long long>(w.steps()), wall,
                w.time() / wall, peak_rss_mib(), w.neighbour_builds(),
                stage_text(w.profile()).c_str());
    if (json)
      std::printf(
          "{\"scene\":\"%s\",\"threads\":%d,\"multi_rate\":%s,\"dt_s\":%.6g,\"inner_dt_s\":%.6g,"
          "\"inner_steps\":%d,\"steps\":%lld,\"simulated_s\":%.4f,\"wall_s\":%.3f,"
          "\"build_s\":%.3f,\"boulders\":%zu,\"peak_mib\":%.1f,\"rebuilds\":%zu,\"stages\":%s,"
          "\"state_hash\":\"%s\"}\n",
          c.name.c_str(), w.threads(), ts.multi_rate ? "true" : "false", ts.dt_s, ts.inner_dt_s,
          ts.inner_steps, static_cast<long long>(w.steps()), w.time(), wall, build_s,
          w.bodies().size() - w.bodies().boulder_begin(), peak_rss_mib(), w.neighbour_builds(),
          stage_json(w.profile()).c_str(), state_hash(w.bodies()).c_str());
    std::fflush(stdout);
  }
  return 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  std::string dir = ".", case_path;
  std::vector<int> ns = {1000, 8000, 64000}, threads = {1};
  long settle = 20000, timed = 20000;
  double end = 0.0;
  bool json = false, single_rate = false, threads_given = false;
  ContactOnset onset = ContactOnset::kStep;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool has_value = i + 1 < argc;
    if (k == "--json") {
      json = true;
    } else if (k == "--single-rate") {
      single_rate = true;
    } else if (k == "--data" && has_value) {
      dir = argv[++i];
    } else if (k == "--case" && has_value) {
      case_path = argv[++i];
    } else if (k == "--end" && has_value) {
      end = std::stod(argv[++i]);
    } else if (k == "--n" && has_value) {
      ns = int_list(argv[++i]);
    } else if (k == "--threads" && has_value) {
      threads = int_list(argv[++i]);
      threads_given = true;
    } else if (k == "--settle" && has_value) {
      settle = std::stol(argv[++i]);
    } else if (k == "--timed" && has_value) {
      timed = std::stol(argv[++i]);
    } else if (k == "--contact-onset" && has_value) {
      const std::string v = argv[++i];
      onset = v == "exact" ? ContactOnset::kExact : ContactOnset::kStep;
      if (v != "exact" && v != "step") {
        std::fprintf(stderr, "bench_engine: --contact-onset step|exact\n");
        return 2;
      }
    } else {
      std::fprintf(stderr,
                   "usage: bench_engine --data DIR [--n ...] [--threads ...] | --case FILE\n");
      return 2;
    }
  }
  if (!case_path.empty()) {
#if defined(SABODEM_BENCH_CASES)
    if (!threads_given) threads = {0};
    return run_case(case_path, end, threads, single_rate, json);
#else
    std::fprintf(stderr, "bench_engine: --case needs the server library (SABODEM_BUILD_SERVER)\n");
    return 2;
#endif
  }
  return chute(dir, ns, threads, settle, timed, json, onset);
}
