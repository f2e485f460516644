// speed_accuracy: how much accuracy each time step buys, and where each method breaks.
//   speed_accuracy OUT_DIR [--quick] [--case FILE]
//   speed_accuracy OUT_DIR --replot CSV   (the chart again from a run's speed_accuracy.csv)
// writes OUT_DIR/speed_accuracy.csv and OUT_DIR/speed-accuracy.svg/.png (docs/speed-accuracy.md).
//
//  1. verification: normal impact sphere-plane at h = 0.8 (restitution against the closed form),
//     and torque-free precession of a tilted spinning rod (rate against |L|/I_t) with both
//     rotation methods, from a small step to beyond the stability limit;
//  2. the shipped case (cases/flume-1-40.json, or --case FILE) shrunk to a 1.8 m flume and 300
//     boulders fed at its rate, so the study follows whatever calibration the case carries: the
//     flexible dam multi-rate (both rotation methods, and with the exact contact onset) and
//     single-rate, and a rigid dam, each as a
//     3-seed ensemble at the automatic step and at multiples until the run fails; errors of the
//     ensemble means of the peak and plateau loads against the one-rate ensemble at the paper's
//     dt = 1e-6 s, with the combined standard error beside them (a granular jam is chaotic:
//     single runs differ as much as seeds do).
#include <cairo-svg.h>
#include <cairo.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "sabodem/engine/observe/load_history.h"
#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/server/case/case_mapping.h"
#include "sabodem/server/store/record_log.h"

using namespace sabodem;
using Clock = std::chrono::steady_clock;

namespace {

struct Point {
  std::string series;   // e.g. "flume flexible quaternion"
  std::string metric;   // "peak", "plateau", "restitution", "precession"
  double dt, multiple;  // step and step / automatic step
  double wall_s;
  double error;  // relative, >= 0
  bool failed;   // the run stopped with an instability error (or gave no answer)
  std::string note;
};

std::vector<Point> g_points;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---- 1a: impact restitution ----
double clipped_restitution(double h) {
  const double s = std::sqrt(1.0 - h * h);
  const double phase = M_PI - std::atan2(2.0 * h * s, 1.0 - 2.0 * h * h);
  return -std::exp(-h * phase / s) * (std::cos(phase) - h / s * std::sin(phase));
}

void impact_study() {
  const double r = 0.0175, h = 0.8, v0 = 1.0;
  ContactParams law = paper_contact_law();
  law.friction = 0.0;
  law.tangential_stiffness = 0.0;
  WorldSettings probe;
  probe.gravity.setZero();
  World p(probe, ContactLawTable(1, law));
  p.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  BodyDesc d;
  d.radius = r;
  d.position = Vec3(0, 0, r + 1e-7);
  d.velocity = Vec3(0, 0, -v0);
  (void)p.bodies().add(d);
  (void)p.prepare();
  const double auto_dt = p.dt();
  const double want = clipped_restitution(h);
  for (ContactOnset onset : {ContactOnset::kStep, ContactOnset::kExact}) {
    ContactParams lw = law;
    lw.onset = onset;
    const std::string series =
        onset == ContactOnset::kExact ? "impact h=0.8 exact onset" : "impact h=0.8";
    for (double m : {0.01, 0.03, 0.1, 0.3, 1.0, 2.0, 3.0, 4.0, 4.5, 5.0, 6.0, 8.0}) {
      const double dt = m * auto_dt;
      WorldSettings s = probe;
      s.time_step.fixed_s = dt;
      s.time_step.allow_above_critical = true;
      World w(s, ContactLawTable(1, lw));
      w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
      (void)w.bodies().add(d);
      (void)w.prepare();
      const auto t0 = Clock::now();
      bool touched = false, failed = false;
      for (int i = 0; i < 1000000; ++i) {
        if (!w.step()) {
          failed = true;
          break;
        }
        const bool pushing = w.bodies().force[0].squaredNorm() > 0.0;
        if (pushing) touched = true;
        // out of contact (the exact onset's last step may still act after the law released)
        if (touched && !pushing && w.bodies().position[0].z() > r) break;
      }
      const double e = w.bodies().velocity[0].z() / v0;
      g_points.push_back({series, "restitution", dt, m, seconds_since(t0), std::abs(e / want - 1.0),
                          failed || !(e > 0.0), ""});
    }
  }
}

// ---- 1b: free precession ----
void precession_study() {
  for (RotationMethod method : {RotationMethod::kQuaternion, RotationMethod::kPostureMatrix}) {
    for (double dt : {1e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2}) {
      WorldSettings s;
      s.gravity.setZero();
      s.time_step.fixed_s = dt;
      s.time_step.allow_above_critical = true;
      s.rotation = method;
      World w(s, ContactLawTable());
      BodyDesc c;
      c.shape = Shape::kCylinder;
      c.kind = BodyKind::kStructure;
      c.radius = 0.0075;
      c.half_length = 0.05;
      c.density = 7850;
      c.angular_velocity = Vec3(60, 0, 12);
      (void)w.bodies().add(c);
      if (!w.prepare()) continue;
      BodyStore& b = w.bodies();
      const Vec3 l0 = b.angular_momentum[0];
      const Vec3 lhat = l0.normalized();
      const Vec3 e1 = any_orthogonal(lhat), e2 = lhat.cross(e1);
      auto angle = [&]() { return std::atan2(b.axis[0].dot(e2), b.axis[0].dot(e1)); };
      double phase = angle(), total = 0.0;
      const auto t0 = Clock::now();
      bool failed = false;
      const long steps = std::lround(1.0 / dt);
      for (long i = 0; i < steps; ++i) {
        if (!w.step()) {
          failed = true;
          break;
        }
        double dphi = angle() - phase;
        dphi -= 2.0 * M_PI * std::nearbyint(dphi / (2.0 * M_PI));
        total += dphi;
        phase = angle();
      }
      const double want = l0.norm() / b.inertia_body[0].y();
      const double got = total / w.time();
      const char* name = method == RotationMethod::kQuaternion ? "precession quaternion"
                                                               : "precession posture matrix";
      g_points.push_back({name, "precession", dt, dt / 1e-4, seconds_since(t0),
                          std::abs(got / want - 1.0), failed || !std::isfinite(got), ""});
    }
  }
}

// ---- 2: the flume ----
CaseSettings g_case;  // the case file the study shrinks (main loads it)

// A scheme of the flume study: which dam, which rotation method, one rate or several.
struct Scheme {
  std::string name;
  bool rigid = false;
  RotationMethod method = RotationMethod::kQuaternion;
  bool multi_rate = true;
  std::vector<double> multiples;  // of the scheme's automatic (outer) step
  // the contacts' normal force (kExact: touch and release inside the step, so restitution does
  // not degrade with the step; does the flume then stay right at larger outer steps?)
  ContactOnset onset = ContactOnset::kStep;
};

CaseSettings study_case(const Scheme& sc, double dt, std::uint64_t seed, bool quick) {
  CaseSettings c = g_case;
  c.seed = seed;
  c.flume.length_m = 1.8;
  c.dam.upstream_face_x_m = 1.5;
  c.dam.rigid = sc.rigid;
  const int full_count = c.boulders.count;
  c.boulders.count = quick ? 120 : 300;
  c.boulders.release_distance_m = 0.9;
  // a fed case keeps its rate (the shipped one: 1000 boulders in 6 s); a pile stays a pile
  if (full_count > 0)
    c.boulders.supply_duration_s *= static_cast<double>(c.boulders.count) / full_count;
  c.numerics.rotation = sc.method;
  c.numerics.multi_rate = sc.multi_rate;
  c.numerics.contact_onset = sc.onset;
  c.numerics.time_step_s = dt;
  c.numerics.allow_above_critical = true;
  c.numerics.threads = 1;
  c.output.end_time_s = quick ? 1.2 : 2.5;
  return c;
}

struct FlumeRun {
  bool failed = false;
  std::string error;
  double wall = 0, peak = 0, plateau = 0, dt = 0;
  int inner = 1;
};

FlumeRun run_flume(const Scheme& sc, double dt, std::uint64_t seed, bool quick) {
  FlumeRun out;
  CaseSettings c = study_case(sc, dt, seed, quick);
  auto scene = build_case(c);
  if (!scene) {
    out.failed = true;
    out.error = scene.error().to_string();
    return out;
  }
  World& w = *scene->world;
  out.dt = w.dt();
  out.inner = w.time_step().inner_steps;
  struct Keep : Observer {
    LoadHistory h;
    void on_sample(const Sample& s) override { h.add(s); }
  } keep;
  keep.h = LoadHistory(sc.rigid ? MeasuredLoad::kContact : MeasuredLoad::kLoadCell);
  RunOptions ro;
  ro.end_time_s = c.output.end_time_s;
  ro.sample_interval_s = 0.005;
  const auto t0 = Clock::now();
  const Status st = w.run(ro, &keep);
  out.wall = seconds_since(t0);
  if (!st) {
    out.failed = true;
    out.error = st.error().message;
    return out;
  }
  // peak, and the plateau as the mean over the last 40 % of the run
  for (const LoadPoint& p : keep.h.points()) out.peak = std::max(out.peak, keep.h.measured(p));
  double n = 0, sum = 0;
  for (const LoadPoint& p : keep.h.points())
    if (p.t_s >= 0.6 * c.output.end_time_s) {
      sum += keep.h.measured(p);
      ++n;
    }
  out.plateau = n > 0 ? sum / n : 0.0;
  return out;
}

// An ensemble of runs at one step: means, standard deviations, the mean wall time.
struct Ensemble {
  std::vector<FlumeRun> runs;
  bool failed = false;
  std::string error;
  double peak = 0, peak_sd = 0, plateau = 0, plateau_sd = 0, wall = 0, dt = 0;
  int inner = 1;
};

Ensemble run_ensemble(const Scheme& sc, double dt, const std::vector<std::uint64_t>& seeds,
                      bool quick) {
  Ensemble e;
  for (std::uint64_t seed : seeds) {
    FlumeRun r = run_flume(sc, dt, seed, quick);
    if (r.failed) {
      e.failed = true;
      e.error = "seed " + std::to_string(seed) + ": " + r.error;
      return e;
    }
    e.runs.push_back(r);
  }
  const double n = static_cast<double>(e.runs.size());
  for (const FlumeRun& r : e.runs) {
    e.peak += r.peak / n;
    e.plateau += r.plateau / n;
    e.wall += r.wall / n;
  }
  for (const FlumeRun& r : e.runs) {
    e.peak_sd += (r.peak - e.peak) * (r.peak - e.peak);
    e.plateau_sd += (r.plateau - e.plateau) * (r.plateau - e.plateau);
  }
  e.peak_sd = n > 1 ? std::sqrt(e.peak_sd / (n - 1)) : 0.0;
  e.plateau_sd = n > 1 ? std::sqrt(e.plateau_sd / (n - 1)) : 0.0;
  e.dt = e.runs.front().dt;
  e.inner = e.runs.front().inner;
  return e;
}

// The error of an ensemble's mean against the reference's, and the combined standard error of
// the two means (what a difference must exceed before it says anything), both relative.
void judge(const std::string& series, const std::string& metric, double dt, double multiple,
           const Ensemble& e, const Ensemble& ref, bool plateau) {
  const double m = plateau ? e.plateau : e.peak, mr = plateau ? ref.plateau : ref.peak;
  const double sd = plateau ? e.plateau_sd : e.peak_sd,
               sdr = plateau ? ref.plateau_sd : ref.peak_sd;
  const double n = static_cast<double>(e.runs.size()), nr = static_cast<double>(ref.runs.size());
  const double se = std::sqrt(sd * sd / std::max(n, 1.0) + sdr * sdr / std::max(nr, 1.0)) / mr;
  char note[96];
  std::snprintf(note, sizeof(note), "mean %.2f sd %.2f, combined SE %.1f %%", m, sd, 100 * se);
  g_points.push_back({series, metric, dt, multiple, e.wall, e.failed ? 0.0 : std::abs(m / mr - 1.0),
                      e.failed, e.failed ? e.error : std::string(note)});
}

void flume_study(bool quick) {
  const std::vector<std::uint64_t> seeds =
      quick ? std::vector<std::uint64_t>{1} : std::vector<std::uint64_t>{1, 2, 3};
  const std::vector<Scheme> schemes = {
      {"flume flexible multi-rate", false, RotationMethod::kQuaternion, true, {0.5, 1, 1.5, 2, 3}},
      {"flume flexible single-rate", false, RotationMethod::kQuaternion, false, {1, 1.35, 1.5}},
      {"flume flexible multi-rate posture", false, RotationMethod::kPostureMatrix, true, {1, 2}},
      {"flume flexible multi-rate exact onset",
       false,
       RotationMethod::kQuaternion,
       true,
       {1, 2, 3},
       ContactOnset::kExact},
      {"flume rigid", true, RotationMethod::kQuaternion, true, {1, 2, 3, 4}},
  };
  // the reference: the flexible dam, one rate, the paper's 1e-6 s, same seeds; the rigid dam
  // against its own one-rate 1e-6 s (a different structure)
  Scheme flexible_ref = schemes[1];
  Scheme rigid_ref = schemes.back();  // the rigid dam
  const Ensemble ref = run_ensemble(flexible_ref, 1e-6, seeds, quick);
  const Ensemble ref_rigid = run_ensemble(rigid_ref, 1e-6, seeds, quick);
  for (const auto* r : {&ref, &ref_rigid})
    std::printf("reference (%s, 1e-6 s): wall %.1f s, peak %.2f +- %.2f, plateau %.2f +- %.2f%s\n",
                r == &ref ? "flexible" : "rigid", r->wall, r->peak, r->peak_sd, r->plateau,
                r->plateau_sd, r->failed ? (" FAILED " + r->error).c_str() : "");
  for (const Scheme& sc : schemes) {
    const Ensemble& against = sc.rigid ? ref_rigid : ref;
    if (sc.name == "flume flexible single-rate")
      for (const char* metric : {"peak", "plateau"})
        g_points.push_back(
            {sc.name, metric, 1e-6, 0.0, against.wall, 0.0, against.failed, "reference"});
    CaseSettings probe = study_case(sc, 0.0, 1, quick);
    auto ps = build_case(probe);
    if (!ps) {
      std::fprintf(stderr, "%s\n", ps.error().to_string().c_str());
      return;
    }
    const double auto_dt = ps->world->dt();
    ps.value().world.reset();
    for (double m : sc.multiples) {
      const Ensemble e = run_ensemble(sc, m * auto_dt, seeds, quick);
      judge(sc.name, "peak", m * auto_dt, m, e, against, false);
      judge(sc.name, "plateau", m * auto_dt, m, e, against, true);
      std::printf(
          "%s: dt %.3g (%.2f x auto, %d inner) wall %.1f s peak %.2f +- %.2f (%.1f %%) plateau "
          "%.2f +- %.2f (%.1f %%)%s%s\n",
          sc.name.c_str(), m * auto_dt, m, e.inner, e.wall, e.peak, e.peak_sd,
          e.failed ? 0.0 : 100 * std::abs(e.peak / against.peak - 1), e.plateau, e.plateau_sd,
          e.failed ? 0.0 : 100 * std::abs(e.plateau / against.plateau - 1),
          e.failed ? " FAILED: " : "", e.error.substr(0, 110).c_str());
      std::fflush(stdout);
      if (e.failed) break;
    }
  }
}

// ---- the chart: error against wall time, log-log, one panel per metric ----
void chart(const std::string& path) {
  const bool png = path.size() > 4 && path.substr(path.size() - 4) == ".png";
  const double W = 1400, H = 900;
  cairo_surface_t* s = png ? cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1400, 900)
                           : cairo_svg_surface_create(path.c_str(), W, H);
  cairo_t* cr = cairo_create(s);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  const char* metrics[] = {"peak", "plateau", "restitution", "precession"};
  const double colours[][3] = {
      {0.1, 0.3, 0.8}, {0.85, 0.2, 0.2}, {0.2, 0.6, 0.25}, {0.6, 0.3, 0.7}, {0.2, 0.2, 0.2}};
  for (int k = 0; k < 4; ++k) {
    const double ox = 90 + (k % 2) * 690, oy = 60 + (k / 2) * 420, pw = 560, ph = 320;
    std::vector<std::string> series;
    for (const Point& p : g_points)
      if (p.metric == metrics[k] &&
          std::find(series.begin(), series.end(), p.series) == series.end())
        series.push_back(p.series);
    double xmin = 1e300, xmax = -1e300;
    for (const Point& p : g_points)
      if (p.metric == metrics[k]) {
        xmin = std::min(xmin, std::max(p.wall_s, 1e-4));
        xmax = std::max(xmax, std::max(p.wall_s, 1e-4));
      }
    if (!(xmax > xmin)) continue;
    const double lx0 = std::floor(std::log10(xmin)), lx1 = std::ceil(std::log10(xmax));
    const double ly0 = -6, ly1 = 1;  // relative error 1e-6 .. 10; below the floor: drawn at it
    auto X = [&](double v) {
      return ox + (std::log10(std::max(v, 1e-4)) - lx0) / (lx1 - lx0) * pw;
    };
    auto Y = [&](double e) {
      const double l = std::clamp(std::log10(std::max(e, 1e-6)), ly0, ly1);
      return oy + ph - (l - ly0) / (ly1 - ly0) * ph;
    };
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, ox, oy, pw, ph);
    cairo_stroke(cr);
    cairo_set_font_size(cr, 12);
    char buf[64];
    for (double l = ly0; l <= ly1; l += 1) {
      std::snprintf(buf, sizeof(buf), "1e%+.0f", l);
      cairo_move_to(cr, ox - 45, Y(std::pow(10, l)) + 4);
      cairo_show_text(cr, buf);
    }
    for (double l = lx0; l <= lx1; l += 1) {
      std::snprintf(buf, sizeof(buf), "%g s", std::pow(10, l));
      cairo_move_to(cr, X(std::pow(10, l)) - 15, oy + ph + 16);
      cairo_show_text(cr, buf);
    }
    cairo_set_font_size(cr, 15);
    std::snprintf(buf, sizeof(buf), "%s: relative error against wall time", metrics[k]);
    cairo_move_to(cr, ox, oy - 10);
    cairo_show_text(cr, buf);
    for (std::size_t si = 0; si < series.size(); ++si) {
      const double* col = colours[si % 5];
      cairo_set_source_rgb(cr, col[0], col[1], col[2]);
      bool first = true;
      for (const Point& p : g_points) {
        if (p.metric != metrics[k] || p.series != series[si]) continue;
        const double x = X(p.wall_s), y = p.failed ? oy + 8 : Y(p.error);
        if (p.failed) {  // where the method breaks: an x at the top of the panel
          cairo_move_to(cr, x - 6, y - 6);
          cairo_line_to(cr, x + 6, y + 6);
          cairo_move_to(cr, x + 6, y - 6);
          cairo_line_to(cr, x - 6, y + 6);
          cairo_set_line_width(cr, 2.5);
          cairo_stroke(cr);
          continue;
        }
        cairo_arc(cr, x, y, 4, 0, 2 * M_PI);
        cairo_fill(cr);
        cairo_set_font_size(cr, 10);
        std::snprintf(buf, sizeof(buf), "%.3g", p.dt);
        cairo_move_to(cr, x + 5, y - 5);
        cairo_show_text(cr, buf);
        (void)first;
        first = false;
      }
      cairo_set_font_size(cr, 11);  // five series fit above the next row's title
      cairo_move_to(cr, ox + 10, oy + ph + 30 + 12 * static_cast<double>(si));
      cairo_show_text(cr, ("o " + series[si]).c_str());
    }
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 13);
  cairo_move_to(cr, 90, H - 12);
  cairo_show_text(cr,
                  "labels: time step [s]; x at the top: the run failed (instability stop); "
                  "errors below 1e-6 drawn at 1e-6; flume errors against the same model at 1e-6 s");
  cairo_destroy(cr);
  if (png) cairo_surface_write_to_png(s, path.c_str());
  cairo_surface_finish(s);
  cairo_surface_destroy(s);
}

}  // namespace

// A run's points from its speed_accuracy.csv (the format main writes: two quoted fields).
bool read_points(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return false;  // the header
  while (std::getline(in, line)) {
    // "series",metric,dt,multiple,wall,error,failed,"note"
    const std::size_t q = line.find('"', 1);
    if (line.empty() || line[0] != '"' || q == std::string::npos) return false;
    Point p;
    p.series = line.substr(1, q - 1);
    std::istringstream rest(line.substr(q + 2));
    std::string f;
    std::vector<std::string> v;
    for (int k = 0; k < 6 && std::getline(rest, f, ','); ++k) v.push_back(f);
    if (v.size() != 6) return false;
    p.metric = v[0];
    p.dt = std::stod(v[1]);
    p.multiple = std::stod(v[2]);
    p.wall_s = std::stod(v[3]);
    p.error = std::stod(v[4]);
    p.failed = v[5] == "1";
    g_points.push_back(p);
  }
  return !g_points.empty();
}

// The case as the service would take it: parsed, mapped and validated, every problem named.
bool load_case(const std::string& path) {
  auto text = server::read_file(path);
  auto proto = text ? server::parse_case_json(*text) : Result<v1::Case>(text.error());
  if (!proto) {
    std::fprintf(stderr, "speed_accuracy: %s: %s\n", path.c_str(),
                 proto.error().to_string().c_str());
    return false;
  }
  const auto violations = server::validate(*proto, &g_case);
  for (const auto& v : violations)
    std::fprintf(stderr, "speed_accuracy: %s: %s: %s\n", path.c_str(), v.field.c_str(),
                 v.description.c_str());
  return violations.empty();
}

int main(int argc, char** argv) {
  std::string out = ".";
  std::string case_path = std::string(SABODEM_SOURCE_DIR) + "/cases/flume-1-40.json";
  bool quick = false;
  std::string replot;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      quick = true;
    } else if (a == "--replot" && i + 1 < argc) {
      replot = argv[++i];
    } else if (a == "--case" && i + 1 < argc) {
      case_path = argv[++i];
    } else if (!a.empty() && a[0] != '-') {
      out = a;
    } else {
      std::fprintf(
          stderr, "usage: speed_accuracy OUT_DIR [--quick] [--case FILE] | OUT_DIR --replot CSV\n");
      return 2;
    }
  }
  if (!replot.empty()) {
    if (!read_points(replot)) {
      std::fprintf(stderr, "speed_accuracy: %s: not a speed_accuracy.csv\n", replot.c_str());
      return 2;
    }
    chart(out + "/speed-accuracy.svg");
    chart(out + "/speed-accuracy.png");
    std::printf("wrote %s/speed-accuracy.svg/.png from %s\n", out.c_str(), replot.c_str());
    return 0;
  }
  if (!load_case(case_path)) return 2;
  impact_study();
  precession_study();
  flume_study(quick);
  std::ofstream csv(out + "/speed_accuracy.csv");
  csv << "series,metric,dt_s,multiple_of_auto,wall_s,relative_error,failed,note\n";
  for (const Point& p : g_points)
    csv << '"' << p.series << "\"," << p.metric << ',' << p.dt << ',' << p.multiple << ','
        << p.wall_s << ',' << p.error << ',' << (p.failed ? 1 : 0) << ",\"" << p.note << "\"\n";
  chart(out + "/speed-accuracy.svg");
  chart(out + "/speed-accuracy.png");
  std::printf("wrote %s/speed_accuracy.csv and speed-accuracy.svg/.png\n", out.c_str());
  return 0;
}
