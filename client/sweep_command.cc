#include "sabodem/client/sweep_command.h"

#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "sabodem/client/cli_support.h"
#include "sabodem/client/exit_codes.h"
#include "sabodem/client/force_unit.h"
#include "sabodem/client/live_view.h"
#include "sabodem/client/load_plot.h"
#include "sabodem/client/sweep_results.h"
#include "sabodem/client/sweep_view.h"
#include "sabodem/server/sweeps/sweep_points.h"

namespace sabodem::cli {
namespace {

namespace fs = std::filesystem;

bool number_text(const std::string& t, double* v) {
  char* end = nullptr;
  *v = std::strtod(t.c_str(), &end);
  return !t.empty() && end == t.c_str() + t.size() && std::isfinite(*v);
}

// Prints the expanded points of a validate-only answer.
void print_plan(const v1::Sweep& s) {
  double wall = 0.0;
  std::printf("sweep %s: %d points\n", s.name().c_str(), s.points_size());
  for (const v1::SweepPoint& p : s.points()) {
    std::string labels;
    for (const v1::Label& l : p.labels())
      labels += (labels.empty() ? "" : ", ") + l.field() + "=" + l.value();
    const v1::RunEstimate& e = p.estimate();
    wall += e.wall_estimate_s();
    std::printf("  %3d  %-40s %lld steps x %d members, ~%s\n", p.index(), labels.c_str(),
                static_cast<long long>(e.steps()), std::max(1, e.ensemble_members()),
                duration_text(e.wall_estimate_s()).c_str());
  }
  std::printf("  in all ~%s of one worker's time\n", duration_text(wall).c_str());
}

// Watches until the sweep ends (or Ctrl-C); returns the final sweep in *out.
int watch_sweep(Connection& c, const SweepArgs& a, const std::string& id, v1::Sweep* out) {
  const ViewMode mode = a.output == "json"                    ? ViewMode::kJson
                        : (a.plain || !isatty(STDERR_FILENO)) ? ViewMode::kPlain
                                                              : ViewMode::kTerminal;
  SweepView view(mode);
  std::vector<std::int64_t> next;  // by point: the next sample wanted
  int unreachable = 0;
  std::atomic<bool> watching{true};
  std::mutex ctx_mu;
  grpc::ClientContext* open_ctx = nullptr;
  // Ctrl-C cancels the open call, so that a blocked Read() returns at once
  std::thread interrupter([&] {
    while (watching && !g_interrupted) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::lock_guard<std::mutex> lock(ctx_mu);
    if (g_interrupted && open_ctx) open_ctx->TryCancel();
  });
  v1::Sweep last;
  bool ended = false;
  while (!g_interrupted && !ended) {
    auto ctx = c.context();
    {
      std::lock_guard<std::mutex> lock(ctx_mu);
      open_ctx = ctx.get();
    }
    v1::WatchSweepRequest req;
    req.set_id(id);
    req.set_with_loads(true);
    for (std::int64_t n : next) req.add_from_seq(n);
    auto reader = c.stub().WatchSweep(ctx.get(), req);
    v1::SweepEvent ev;
    while (reader->Read(&ev)) {
      unreachable = 0;
      for (const v1::PointLoads& pl : ev.loads()) {
        if (pl.point() >= static_cast<int>(next.size())) next.resize(pl.point() + 1, 0);
        if (pl.samples_size() > 0) next[pl.point()] = pl.samples(pl.samples_size() - 1).seq() + 1;
      }
      if (ev.has_sweep()) last = ev.sweep();
      view.on_event(ev);
    }
    const grpc::Status st = reader->Finish();
    {
      std::lock_guard<std::mutex> lock(ctx_mu);
      open_ctx = nullptr;
    }
    if (st.ok() && is_final(last.state())) ended = true;
    if (ended || g_interrupted) break;
    if (st.error_code() == grpc::StatusCode::NOT_FOUND ||
        st.error_code() == grpc::StatusCode::INVALID_ARGUMENT) {
      watching = false;
      interrupter.join();
      return fail(exit_code_for(st), explain(st, c.where()));
    }
    if (++unreachable > 120) {
      watching = false;
      interrupter.join();
      return fail(kUnreachable, "lost the server at " + c.where() + ": " + st.error_message());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // a restart: retry
  }
  watching = false;
  interrupter.join();
  view.finish();
  *out = last;
  if (!g_interrupted) return kOk;

  bool cancel = a.on_interrupt == "cancel" || (a.on_interrupt == "detach" && c.in_process());
  if (a.on_interrupt == "ask" && isatty(STDIN_FILENO)) {
    std::cerr << "\ncancel sweep " << id << " (every point not yet done)? [y/N] " << std::flush;
    std::string answer;
    std::getline(std::cin, answer);
    cancel = !answer.empty() && (answer[0] == 'y' || answer[0] == 'Y');
  } else if (a.on_interrupt == "ask") {
    cancel = c.in_process();  // no one to ask; an in-process server dies with this process
  }
  if (cancel) {
    v1::Sweep s;
    if (int rc = cancel_sweep(c, id, &s); rc != kOk) return rc;
    std::cerr << "sabodem: sweep " << id << " cancelled\n";
    return kJobCancelled;
  }
  std::cerr << "\nsabodem: detached; sweep " << id << " keeps running (sabodem sweep --attach "
            << id << ")\n";
  return kDetached;
}

// Every succeeded point's results below dir, then sweep.csv and sweep.png.
int fetch_sweep(Connection& c, const SweepArgs& a, const v1::Sweep& s) {
  const std::string dir = a.out_dir.empty() ? "results/" + s.id() : a.out_dir;
  std::size_t total = 0;
  for (const v1::SweepPoint& p : s.points()) {
    if (p.state() != v1::SUCCEEDED) continue;
    std::size_t files = 0;
    if (int rc = download_results(c, p.job_id(), dir + "/" + point_folder(p.index()), &files);
        rc != kOk)
      return rc;
    total += files;
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (std::string e = write_sweep_csv(s, dir); !e.empty()) return fail(kError, e);
  PlotSpec spec = sweep_plot(s);
  if (!spec.series.empty() && !spec.series[0].t.empty()) {
    in_force_unit(&spec);
    if (std::string e = write_plot(spec, dir + "/sweep.png"); !e.empty()) return fail(kError, e);
    if (std::string e = write_plot(spec, dir + "/sweep.svg"); !e.empty()) return fail(kError, e);
  }
  if (a.output == "json") {
    std::cout << json_of(s) << "\n";
  } else {
    int ok = 0;
    for (const v1::SweepPoint& p : s.points()) ok += p.state() == v1::SUCCEEDED ? 1 : 0;
    std::printf(
        "sweep %s: %d of %d points succeeded; results in %s (sweep.csv, sweep.png, %zu "
        "files below points/)\n",
        s.id().c_str(), ok, s.points_size(), dir.c_str(), total);
    for (const v1::SweepPoint& p : s.points()) {
      std::string labels;
      for (const v1::Label& l : p.labels())
        labels += (labels.empty() ? "" : ", ") + l.field() + "=" + l.value();
      const v1::Summary& m = p.summary();
      const ForceUnit u = force_unit_for(std::max(m.peak_load_n(), m.design_load_n()));
      std::string fig = v1::JobState_Name(p.state());
      if (m.has_plateau_load_n()) {
        fig = "plateau " + format_force(m.plateau_load_n(), u);
        if (m.ensemble_members() > 1)
          fig += " +- " + format_force(m.ensemble_sd().plateau_load_n(), u);
      }
      if (m.has_trapped_fraction()) {
        char buf[48];
        std::snprintf(buf, sizeof buf, ", trapped %.0f %%", 100.0 * m.trapped_fraction());
        fig += buf;
      }
      if (!p.error().empty()) fig += " (" + p.error() + ")";
      std::printf("  %3d  %-40s %s\n", p.index(), labels.c_str(), fig.c_str());
    }
  }
  return state_exit(s.state());
}

}  // namespace

int cancel_sweep(Connection& c, const std::string& id, v1::Sweep* out) {
  v1::CancelSweepRequest req;
  req.set_id(id);
  auto ctx = c.context(30);
  const grpc::Status st = c.stub().CancelSweep(ctx.get(), req, out);
  if (!st.ok()) return fail(exit_code_for(st), explain(st, c.where()));
  return kOk;
}

std::string parse_vary(const std::string& arg, v1::Variation* out) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size())
    return "--vary " + arg + ": want FIELD=VALUES (FIRST:LAST:STEP, A..B, A,B,C or one value)";
  out->Clear();
  out->set_field(arg.substr(0, eq));
  const std::string spec = arg.substr(eq + 1);
  const std::vector<std::string> colon = server::split_text(spec, ':');
  if (colon.size() == 3) {
    double v[3];
    for (int i = 0; i < 3; ++i)
      if (!number_text(colon[i], &v[i]))
        return "--vary " + arg + ": FIRST:LAST:STEP wants three numbers, got '" + colon[i] + "'";
    out->mutable_range()->set_first(v[0]);
    out->mutable_range()->set_last(v[1]);
    out->mutable_range()->set_step(v[2]);
    return "";
  }
  if (colon.size() != 1) return "--vary " + arg + ": a range is FIRST:LAST:STEP";
  if (const std::size_t dots = spec.find(".."); dots != std::string::npos) {
    double lo, hi;
    if (!number_text(spec.substr(0, dots), &lo) || !number_text(spec.substr(dots + 2), &hi) ||
        lo != std::floor(lo) || hi != std::floor(hi))
      return "--vary " + arg + ": A..B wants two integers";
    out->mutable_range()->set_first(lo);
    out->mutable_range()->set_last(hi);
    out->mutable_range()->set_step(1.0);
    return "";
  }
  for (const std::string& v : server::split_text(spec, ',')) {
    if (v.empty()) return "--vary " + arg + ": an empty value in the list";
    out->add_values(v);
  }
  return "";
}

std::string read_sweep_file(const std::string& path, v1::SweepSpec* out) {
  std::string text, err;
  if (!read_text(path, &text, &err)) return err;
  google::protobuf::util::JsonParseOptions o;
  o.ignore_unknown_fields = false;
  const auto st = google::protobuf::util::JsonStringToMessage(text, out, o);
  if (!st.ok()) return path + ": not a sweep file: " + std::string(st.message());
  if (!out->base_case_path().empty()) {
    if (out->has_base()) return path + ": base_case_path and base both given; give one";
    const fs::path base = fs::path(path).parent_path() / out->base_case_path();
    std::string case_text;
    if (!read_text(base.string(), &case_text, &err)) return path + ": base_case_path: " + err;
    out->mutable_base()->set_case_json(case_text);
    out->clear_base_case_path();
  }
  if (!out->has_base()) return path + ": no base case (base_case_path or base)";
  return "";
}

int cmd_sweep(Connection& c, const SweepArgs& a) {
  std::string id = a.attach;
  if (id.empty()) {
    v1::SubmitSweepRequest req;
    v1::SweepSpec* spec = req.mutable_sweep();
    if (!a.file.empty()) {
      if (std::string e = read_sweep_file(a.file, spec); !e.empty()) return fail(kUsage, e);
    } else {
      if (a.case_path.empty()) return fail(kUsage, "sweep: give CASE with --vary, or --file");
      std::string text, err;
      if (!read_text(a.case_path, &text, &err)) return fail(kUsage, err);
      spec->mutable_base()->set_case_json(text);
      spec->set_name(fs::path(a.case_path).stem().string() + " sweep");
    }
    for (const std::string& v : a.vary)
      if (std::string e = parse_vary(v, spec->add_vary()); !e.empty()) return fail(kUsage, e);
    if (a.zip) spec->set_combine(v1::ZIP);
    if (spec->vary_size() == 0) return fail(kUsage, "sweep: nothing varies (--vary FIELD=VALUES)");
    req.set_validate_only(a.dry_run);
    req.set_request_id(a.request_id.empty() ? random_request_id() : a.request_id);
    v1::Sweep s;
    auto ctx = c.context(600);  // every point is validated and estimated: a large sweep takes time
    const grpc::Status st = c.stub().SubmitSweep(ctx.get(), req, &s);
    if (!st.ok()) return fail(exit_code_for(st), explain(st, c.where()));
    if (a.dry_run) {
      if (a.output == "json")
        std::cout << json_of(s) << "\n";
      else
        print_plan(s);
      return kOk;
    }
    id = s.id();
    std::cerr << "sabodem: sweep " << id << " (" << s.points_size() << " points) on " << c.where()
              << "\n";
  }
  v1::Sweep final_sweep;
  if (int rc = watch_sweep(c, a, id, &final_sweep); rc != kOk) return rc;
  return fetch_sweep(c, a, final_sweep);
}

}  // namespace sabodem::cli
