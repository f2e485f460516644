// sabodem: the command line of the simulation service.
//   sabodem run CASE [--out DIR]        submit, watch live, fetch the results folder
//   sabodem submit CASE                 print the job id
//   sabodem watch JOB                   live progress and load chart until the job ends
//   sabodem sweep CASE --vary FIELD=FIRST:LAST:STEP ... [--out DIR]   a design sweep
//   sabodem status JOB | list | cancel JOB | delete JOB | fetch JOB [--out DIR] | validate CASE
// --server HOST:PORT (or SABODEM_SERVER) picks a server; without one, `run`, `validate` and the
// rest use an in-process server on the local data directory (SABODEM_DATA_DIR).
#include <unistd.h>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <thread>

#include "sabodem/client/cli_support.h"
#include "sabodem/client/connection.h"
#include "sabodem/client/exit_codes.h"
#include "sabodem/client/force_unit.h"
#include "sabodem/client/help_topics.h"
#include "sabodem/client/live_view.h"
#include "sabodem/client/load_plot.h"
#include "sabodem/client/sweep_command.h"
#include "sabodem/client/view_script.h"
#include "sabodem/engine/core/version.h"
#include "sabodem/server/case/case_schema.h"
#include "sabodem/server/case/proto_json.h"

namespace fs = std::filesystem;
using namespace sabodem;
using namespace sabodem::cli;

namespace {

void on_sigint(int) {
  g_interrupted = true;
}

struct Globals {
  ConnectionOptions conn;
  std::string output = "text";  // text | json
  bool plain = false;           // force plain progress lines
};

void print_violations(const v1::ValidateCaseResponse& r) {
  for (const v1::FieldViolation& v : r.violations())
    std::cerr << "  " << (v.field().empty() ? "(case)" : v.field()) << ": " << v.description()
              << "\n";
}

// ---- validate ----
grpc::Status get_job(Connection& c, const std::string& id, v1::Job* job) {
  v1::GetJobRequest req;
  req.set_id(id);
  auto ctx = c.context(30);
  return c.stub().GetJob(ctx.get(), req, job);
}

int cmd_validate(Connection& c, const Globals& g, const std::string& path) {
  v1::ValidateCaseRequest req;
  std::string text, err;
  if (!read_text(path, &text, &err)) return fail(kUsage, err);
  req.mutable_spec()->set_case_json(text);
  v1::ValidateCaseResponse resp;
  auto ctx = c.context(120);
  const grpc::Status st = c.stub().ValidateCase(ctx.get(), req, &resp);
  if (!st.ok()) return fail(exit_code_for(st), explain(st, c.where()));
  if (g.output == "json") {
    std::cout << json_of(resp) << "\n";
  } else if (resp.valid()) {
    const v1::RunEstimate& e = resp.estimate();
    std::printf("%s: valid\n", path.c_str());
    std::printf("  elements     %lld boulders, %lld dam elements, %lld connect springs\n",
                static_cast<long long>(e.boulders()),
                static_cast<long long>(e.structure_elements()),
                static_cast<long long>(e.connect_springs()));
    std::printf("  time step    %.4g s = %.2f x the stability limit %.4g s (%s)\n", e.time_step_s(),
                e.margin(), e.critical_step_s(), e.limited_by().c_str());
    if (e.multi_rate()) {
      std::printf(
          "  inner step   %.4g s x %d per step = %.2f x the limit %.4g s (%s): the dam's frame,\n"
          "               its contacts and the boulders near it (multi-rate)\n",
          e.inner_time_step_s(), e.inner_steps(), e.inner_margin(), e.inner_critical_step_s(),
          e.inner_limited_by().c_str());
    } else {
      std::printf("  inner step   none: single-rate, every body on the one step\n");
    }
    std::printf(
        "  run          %lld steps (%lld inner), %lld load samples, ~%.0f MiB, %d threads\n",
        static_cast<long long>(e.steps()),
        static_cast<long long>(e.steps()) * std::max(1, e.inner_steps()),
        static_cast<long long>(e.samples()), static_cast<double>(e.memory_bytes()) / (1 << 20),
        e.threads());
    std::printf("  design load  %.2f N (Eq. 24: %s); debris fluid force %.1f N\n",
                e.design_load_n(), e.design_convention().c_str(), e.fluid_force_n());
    if (e.wall_estimate_s() > 0.0)
      std::printf("  wall time    ~%s (%s)\n", duration_text(e.wall_estimate_s()).c_str(),
                  e.wall_estimate_basis().c_str());
    for (const std::string& n : e.notes()) std::printf("  note         %s\n", n.c_str());
  }
  if (!resp.valid()) {
    std::cerr << "sabodem: " << path << " is not a valid case (" << resp.violations_size()
              << (resp.violations_size() == 1 ? " problem" : " problems") << "):\n";
    print_violations(resp);
    return kInvalidCase;
  }
  return kOk;
}

// ---- submit ----
int submit(Connection& c, const std::string& path, const std::string& request_id, v1::Job* job) {
  v1::SubmitCaseRequest req;
  std::string text, err;
  if (!read_text(path, &text, &err)) return fail(kUsage, err);
  req.set_request_id(request_id.empty() ? random_request_id() : request_id);
  req.mutable_spec()->set_case_json(text);
  auto ctx = c.context(300);
  const grpc::Status st = c.stub().SubmitCase(ctx.get(), req, job);
  if (!st.ok()) return fail(exit_code_for(st), explain(st, c.where()));
  return kOk;
}

// ---- watch ----
enum class OnInterrupt { kAsk, kCancel, kDetach };

int watch(Connection& c, const Globals& g, const std::string& id, OnInterrupt on_int) {
  ViewMode mode = g.output == "json"                    ? ViewMode::kJson
                  : (g.plain || !isatty(STDERR_FILENO)) ? ViewMode::kPlain
                                                        : ViewMode::kTerminal;
  v1::Job job;
  if (const grpc::Status st = get_job(c, id, &job); !st.ok())
    return fail(exit_code_for(st), explain(st, c.where()));
  LiveView view(mode, job.estimate().design_load_n(), job.estimate().measured_by());
  view.on_job(job);
  std::int64_t next_seq = 0;
  std::atomic<bool> loads_done{false};
  std::mutex ctx_mu;
  grpc::ClientContext* loads_ctx = nullptr;
  grpc::ClientContext* watch_ctx = nullptr;

  // loads in their own thread: resumes from the next sequence number after any break
  std::thread loads([&] {
    int failures = 0;
    while (!loads_done && !g_interrupted) {
      auto ctx = c.context();
      {
        std::lock_guard<std::mutex> lock(ctx_mu);
        loads_ctx = ctx.get();
      }
      v1::StreamLoadsRequest req;
      req.set_id(id);
      req.set_from_seq(next_seq);
      auto reader = c.stub().StreamLoads(ctx.get(), req);
      v1::LoadBatch b;
      while (reader->Read(&b)) {
        failures = 0;
        if (b.samples_size() > 0) next_seq = b.samples(b.samples_size() - 1).seq() + 1;
        view.on_samples(b);
        if (b.end_of_stream()) loads_done = true;
      }
      const grpc::Status st = reader->Finish();
      {
        std::lock_guard<std::mutex> lock(ctx_mu);
        loads_ctx = nullptr;
      }
      if (loads_done || g_interrupted) break;
      if (!st.ok() && st.error_code() != grpc::StatusCode::UNAVAILABLE &&
          st.error_code() != grpc::StatusCode::CANCELLED)
        break;
      if (++failures > 120) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));  // server restarting: retry
    }
  });

  // Ctrl-C: cancel whatever call is open, so that a blocked Read() returns at once (a queued job
  // sends nothing to wake it)
  std::atomic<bool> watching{true};
  std::thread interrupter([&] {
    while (watching && !g_interrupted) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (!g_interrupted) return;
    std::lock_guard<std::mutex> lock(ctx_mu);
    if (loads_ctx) loads_ctx->TryCancel();
    if (watch_ctx) watch_ctx->TryCancel();
  });
  struct StopInterrupter {
    std::atomic<bool>& flag;
    std::thread& t;
    ~StopInterrupter() {
      flag = false;
      t.join();
    }
  } stop_interrupter{watching, interrupter};

  v1::JobState final_state = job.state();
  int unreachable = 0;
  while (!g_interrupted) {
    auto ctx = c.context();
    {
      std::lock_guard<std::mutex> lock(ctx_mu);
      watch_ctx = ctx.get();
    }
    v1::WatchJobRequest req;
    req.set_id(id);
    auto reader = c.stub().WatchJob(ctx.get(), req);
    v1::JobEvent ev;
    bool ended = false;
    while (reader->Read(&ev)) {
      unreachable = 0;
      view.on_job(ev.job());
      final_state = ev.job().state();
      job = ev.job();
      if (is_final(final_state)) {
        ended = true;
        break;
      }
    }
    if (ended) ctx->TryCancel();
    const grpc::Status st = reader->Finish();
    {
      std::lock_guard<std::mutex> lock(ctx_mu);
      watch_ctx = nullptr;
    }
    if (ended) break;
    if (g_interrupted) break;
    if (st.error_code() == grpc::StatusCode::NOT_FOUND) {
      loads_done = true;
      loads.join();
      return fail(kNotFound, st.error_message());
    }
    // the server went away (restart): keep trying for a minute, then give up
    if (++unreachable > 120) {
      loads_done = true;
      {
        std::lock_guard<std::mutex> lock(ctx_mu);
        if (loads_ctx) loads_ctx->TryCancel();
      }
      loads.join();
      return fail(kUnreachable, "lost the server at " + c.where() + ": " + st.error_message());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }

  if (g_interrupted) {
    {
      std::lock_guard<std::mutex> lock(ctx_mu);
      if (loads_ctx) loads_ctx->TryCancel();
      if (watch_ctx) watch_ctx->TryCancel();
    }
    loads_done = true;
    loads.join();
    view.finish();
    bool cancel = on_int == OnInterrupt::kCancel;
    if (on_int == OnInterrupt::kAsk && isatty(STDIN_FILENO)) {
      std::cerr << "\ncancel job " << id << "? [y/N] " << std::flush;
      std::string answer;
      std::getline(std::cin, answer);
      cancel = !answer.empty() && (answer[0] == 'y' || answer[0] == 'Y');
    }
    if (cancel) {
      v1::CancelJobRequest req;
      req.set_id(id);
      v1::Job j;
      auto ctx = c.context(30);
      const grpc::Status st = c.stub().CancelJob(ctx.get(), req, &j);
      if (!st.ok()) return fail(exit_code_for(st), explain(st, c.where()));
      std::cerr << "sabodem: job " << id << " cancelled\n";
      return kJobCancelled;
    }
    std::cerr << "\nsabodem: detached; job " << id << " keeps running (sabodem watch " << id
              << ")\n";
    return kDetached;
  }
  // wait for the loads stream to deliver the end of its stream
  for (int i = 0; i < 200 && !loads_done; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  {
    std::lock_guard<std::mutex> lock(ctx_mu);
    if (loads_ctx) loads_ctx->TryCancel();
  }
  loads_done = true;
  loads.join();
  view.finish();
  if (final_state == v1::FAILED)
    std::cerr << "sabodem: job " << id << " failed: " << job.error() << "\n";
  if (final_state == v1::INTERRUPTED)
    std::cerr << "sabodem: job " << id << " was interrupted: " << job.error() << "\n";
  return state_exit(final_state);
}

// ---- fetch ----
// The summary's figures for a person: in the unit of their scale, and a figure the run did
// not reach as absent with the reason, never 0.
void print_figures(const v1::Summary& s) {
  const ForceUnit u = force_unit_for(std::max(s.peak_load_n(), s.design_load_n()));
  auto figure = [&](const char* key, bool has, double v) {
    if (has) return format_force(v, u);
    for (const v1::AbsentFigure& a : s.absent())
      if (a.figure() == key) return "absent (" + a.reason() + ")";
    return std::string("absent (not computed)");
  };
  if (s.has_front_arrival_s())
    std::printf(
        "  front reached the dam at %.3f s; load at front + %.3g s %s\n", s.front_arrival_s(),
        s.load_after_front_s(),
        figure("load_after_front_n", s.has_load_after_front_n(), s.load_after_front_n()).c_str());
  else
    std::printf("  front: %s\n", figure("front_arrival_s", false, 0).c_str());
  std::printf("  peak %s at %.2f s; plateau (front + %.3g to %.3g s) %s\n",
              format_force(s.peak_load_n(), u).c_str(), s.peak_time_s(), s.plateau_from_s(),
              s.plateau_to_s(),
              figure("plateau_load_n", s.has_plateau_load_n(), s.plateau_load_n()).c_str());
  if (s.has_plateau_by_method_n()) {
    const v1::PlateauByMethod& m = s.plateau_by_method_n();
    std::printf("  plateau by method: Eq.20 %s, Eq.21 %s, Eq.23 %s, load cell %s\n",
                format_force(m.eq20(), u).c_str(), format_force(m.eq21(), u).c_str(),
                format_force(m.eq23(), u).c_str(), format_force(m.load_cell(), u).c_str());
  }
  if (s.has_design_ratio())
    std::printf("  design load (Eq. 24) %s: plateau / design = %.2f\n",
                format_force(s.design_load_n(), u).c_str(), s.design_ratio());
  else
    std::printf("  design load (Eq. 24) %s: plateau / design %s\n",
                format_force(s.design_load_n(), u).c_str(),
                figure("design_ratio", false, 0).c_str());
}

int fetch(Connection& c, const Globals& g, const std::string& id, const std::string& out_dir) {
  v1::Job job;
  if (const grpc::Status st = get_job(c, id, &job); !st.ok())
    return fail(exit_code_for(st), explain(st, c.where()));
  if (job.state() != v1::SUCCEEDED)
    return fail(state_exit(job.state()) == kOk ? kError : state_exit(job.state()),
                "job " + id + " is " + v1::JobState_Name(job.state()) +
                    (job.error().empty() ? "" : ": " + job.error()) + "; there are no results");
  const std::string dir = out_dir.empty() ? "results/" + id : out_dir;
  std::size_t files = 0;
  if (int rc = download_results(c, id, dir, &files); rc != kOk) return rc;
  // the plot, drawn here from the CSVs just fetched
  PlotSpec spec;
  const std::string perr = plot_from_results(dir, job.name() + " (" + id + "): load history",
                                             job.summary().design_load_n(), &spec);
  if (perr.empty()) {
    if (std::string e = write_plot(spec, dir + "/loads.png"); !e.empty()) return fail(kError, e);
    if (std::string e = write_plot(spec, dir + "/loads.svg"); !e.empty()) return fail(kError, e);
  }
  PlotSpec members;
  if (member_plot_from_results(dir, job.name() + " (" + id + "): upstream columns", &members)
          .empty()) {
    if (std::string e = write_plot(members, dir + "/members.png"); !e.empty())
      return fail(kError, e);
  }

  const v1::Summary& s = job.summary();
  if (g.output == "json") {
    std::cout << json_of(s) << "\n";
  } else {
    std::printf("results of %s in %s (%zu files, plot loads.png)\n", id.c_str(), dir.c_str(),
                files);
    print_figures(s);
    std::printf(
        "  boulders trapped %lld, passed %lld; dt %.3g s (inner %.3g s x %d), %lld steps, "
        "%.0f s wall\n",
        static_cast<long long>(s.trapped_boulders()), static_cast<long long>(s.passed_boulders()),
        s.dt_s(), s.inner_dt_s(), std::max(1, s.inner_steps()), static_cast<long long>(s.steps()),
        s.wall_s());
  }
  return kOk;
}

int cmd_status(Connection& c, const Globals& g, const std::string& id) {
  v1::Job job;
  if (const grpc::Status st = get_job(c, id, &job); !st.ok())
    return fail(exit_code_for(st), explain(st, c.where()));
  if (g.output == "json") {
    std::cout << json_of(job) << "\n";
    return kOk;
  }
  std::printf("%s  %s  %s\n", job.id().c_str(), v1::JobState_Name(job.state()).c_str(),
              job.name().c_str());
  const v1::Progress& p = job.progress();
  std::printf("  %.1f %%  t %.3f / %.2f s  %lld steps  %.0f steps/s  %lld load samples\n",
              100.0 * p.fraction(), p.sim_time_s(), p.end_time_s(),
              static_cast<long long>(p.steps()), p.steps_per_s(),
              static_cast<long long>(p.load_samples()));
  if (job.has_checkpoint()) {
    const v1::CheckpointInfo& k = job.checkpoint();
    std::printf("  checkpoint: member %d at t %.3f s (step %lld, %.1f MiB)\n", k.ensemble_member(),
                k.sim_time_s(), static_cast<long long>(k.step()),
                static_cast<double>(k.bytes()) / (1 << 20));
  }
  if (job.resumes() > 0)
    std::printf("  resumed %d time%s (%d after a crash)\n", job.resumes(),
                job.resumes() == 1 ? "" : "s", job.crashes());
  if (!job.error().empty()) std::printf("  error: %s\n", job.error().c_str());
  return kOk;
}

int cmd_list(Connection& c, const Globals& g) {
  std::string token;
  int n = 0;
  do {
    v1::ListJobsRequest req;
    req.set_page_size(200);
    req.set_page_token(token);
    v1::ListJobsResponse resp;
    auto ctx = c.context(30);
    const grpc::Status st = c.stub().ListJobs(ctx.get(), req, &resp);
    if (!st.ok()) return fail(exit_code_for(st), explain(st, c.where()));
    for (const v1::Job& j : resp.jobs()) {
      if (g.output == "json") {
        std::cout << json_of(j, false) << "\n";
      } else {
        std::printf("%-28s %-12s %6.1f%%  %s\n", j.id().c_str(),
                    v1::JobState_Name(j.state()).c_str(), 100.0 * j.progress().fraction(),
                    j.name().c_str());
      }
      ++n;
    }
    token = resp.next_page_token();
  } while (!token.empty());
  if (n == 0 && g.output != "json") std::printf("no jobs\n");
  return kOk;
}

int cmd_cancel(Connection& c, const std::string& id) {
  if (id.rfind("sweep-", 0) == 0) {  // a sweep: every point not yet done
    v1::Sweep s;
    if (int rc = cancel_sweep(c, id, &s); rc != kOk) return rc;
    std::printf("%s: cancel requested (%s)\n", id.c_str(), v1::JobState_Name(s.state()).c_str());
    return kOk;
  }
  v1::CancelJobRequest req;
  req.set_id(id);
  v1::Job job;
  auto ctx = c.context(30);
  const grpc::Status st = c.stub().CancelJob(ctx.get(), req, &job);
  if (!st.ok()) return fail(exit_code_for(st), explain(st, c.where()));
  std::printf("%s: cancel requested (%s)\n", id.c_str(), v1::JobState_Name(job.state()).c_str());
  return kOk;
}

int cmd_resume(Connection& c, const Globals& g, const std::string& id, const std::string& out) {
  v1::ResumeJobRequest req;
  req.set_id(id);
  v1::Job job;
  auto ctx = c.context(30);
  const grpc::Status st = c.stub().ResumeJob(ctx.get(), req, &job);
  if (!st.ok()) return fail(exit_code_for(st), explain(st, c.where()));
  if (job.has_checkpoint())
    std::printf("%s: %s, goes on from its checkpoint (member %d, t = %.3f s)\n", id.c_str(),
                v1::JobState_Name(job.state()).c_str(), job.checkpoint().ensemble_member(),
                job.checkpoint().sim_time_s());
  else
    std::printf("%s: %s, runs from its start (no checkpoint)\n", id.c_str(),
                v1::JobState_Name(job.state()).c_str());
  if (!c.in_process()) return kOk;
  // the in-process server runs the job only while this command does: as `run` does
  const int rc = watch(c, g, id, OnInterrupt::kCancel);
  if (rc != kOk) return rc;
  return fetch(c, g, id, out);
}

int cmd_delete(Connection& c, const std::string& id) {
  v1::DeleteJobRequest req;
  req.set_id(id);
  v1::DeleteJobResponse resp;
  auto ctx = c.context(60);
  const grpc::Status st = c.stub().DeleteJob(ctx.get(), req, &resp);
  if (!st.ok()) return fail(exit_code_for(st), explain(st, c.where()));
  std::printf("%s: deleted (%.1f MiB freed)\n", id.c_str(),
              static_cast<double>(resp.freed_bytes()) / (1 << 20));
  return kOk;
}

int cmd_help(const CLI::App& app, const std::string& topic, bool man_sections) {
  if (man_sections) {  // help2man --include: "[SECTION]" then its text
    for (const HelpTopic& t : help_topics())
      if (*t.man_section) std::printf("[%s]\n.nf\n%s.fi\n", t.man_section, t.text);  // as laid out
    return kOk;
  }
  if (topic.empty()) {
    std::printf("sabodem help TOPIC, one of:\n");
    for (const HelpTopic& t : help_topics()) std::printf("  %-12s %s\n", t.name, t.summary);
    std::printf("or sabodem help COMMAND (sabodem --help lists the commands)\n");
    return kOk;
  }
  if (const HelpTopic* t = find_help_topic(topic)) {
    std::fputs(t->text, stdout);
    return kOk;
  }
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    if (sub->get_name() == topic) {
      std::cout << sub->help();
      return kOk;
    }
  std::string names;
  for (const HelpTopic& t : help_topics()) names += std::string(names.empty() ? "" : ", ") + t.name;
  return fail(kUsage, "no help topic or command '" + topic + "' (topics: " + names + ")");
}

}  // namespace

int main(int argc, char** argv) {
  Globals g;
  CLI::App app{
      "sabodem: debris-flow loads on steel open Sabo dams (DEM), run locally or on a server"};
  app.require_subcommand(1);
  // the global options below are taken after the subcommand too (`sabodem validate x.json
  // --output json`): subcommands made after this inherit it
  app.fallthrough();
  app.set_version_flag("--version", std::string("sabodem ") + sabodem::version() + " (" +
                                        sabodem::git_revision() + ")");
  app.add_option("--server", g.conn.server, "HOST:PORT of a sabodem-server (or SABODEM_SERVER)");
  app.add_option("--data-dir", g.conn.data_dir, "in-process server's data (or SABODEM_DATA_DIR)");
  app.add_option("--token-file", g.conn.token_file, "bearer token file (or SABODEM_TOKEN)");
  app.add_option("--tls-ca", g.conn.tls_ca, "CA certificate: talk TLS to --server");
  app.add_option("--output", g.output, "text or json")->check(CLI::IsMember({"text", "json"}));
  app.add_flag("--plain", g.plain, "plain progress lines even on a terminal");

  std::string case_path, job_id, out_dir, request_id, on_int = "ask";
  auto* run = app.add_subcommand("run", "submit a case, watch it live, fetch the results");
  run->add_option("case", case_path, "case file (proto3 JSON)")->required();
  run->add_option("--out", out_dir, "results folder (default results/<job>)");
  run->add_option("--request-id", request_id, "idempotency key");
  run->add_option("--on-interrupt", on_int, "Ctrl-C: ask, cancel or detach")
      ->check(CLI::IsMember({"ask", "cancel", "detach"}));
  auto* submit_cmd = app.add_subcommand("submit", "submit a case and print the job id");
  submit_cmd->add_option("case", case_path, "case file")->required();
  submit_cmd->add_option("--request-id", request_id, "idempotency key");
  auto* watch_cmd = app.add_subcommand("watch", "live progress and load chart (Ctrl-C detaches)");
  watch_cmd->add_option("job", job_id, "job id")->required();
  auto* status_cmd = app.add_subcommand("status", "state and progress of a job");
  status_cmd->add_option("job", job_id, "job id")->required();
  auto* list_cmd = app.add_subcommand("list", "every job the server has");
  auto* cancel_cmd = app.add_subcommand("cancel", "cancel a job or a sweep");
  cancel_cmd->add_option("job", job_id, "job or sweep id")->required();
  auto* resume_cmd = app.add_subcommand(
      "resume", "queue an INTERRUPTED job again: it goes on from its checkpoint");
  resume_cmd->add_option("job", job_id, "job id")->required();
  resume_cmd->add_option("--out", out_dir,
                         "without --server: results folder (default results/<job>)");
  auto* delete_cmd = app.add_subcommand("delete", "delete a finished job and its stored files");
  delete_cmd->add_option("job", job_id, "job id")->required();
  auto* fetch_cmd = app.add_subcommand("fetch", "download a job's results folder");
  fetch_cmd->add_option("job", job_id, "job id")->required();
  fetch_cmd->add_option("--out", out_dir, "results folder (default results/<job>)");
  auto* health_cmd = app.add_subcommand(
      "health", "is the server serving? (gRPC health service; exit 0 when SERVING: probes)");
  auto* validate_cmd = app.add_subcommand("validate", "check a case and estimate the run");
  validate_cmd->add_option("case", case_path, "case file")->required();
  SweepArgs sw;
  auto* sweep_cmd = app.add_subcommand(
      "sweep", "a design sweep: the case with fields varied, every point run, watched, fetched");
  sweep_cmd->add_option("case", sw.case_path, "base case file (with --vary)");
  sweep_cmd
      ->add_option("--vary", sw.vary,
                   "FIELD=FIRST:LAST:STEP, FIELD=A..B, FIELD=A,B,C (repeat for a factorial)")
      ->take_all();
  sweep_cmd->add_flag("--zip", sw.zip,
                      "pair the variations' i-th values instead of all combinations");
  sweep_cmd->add_option("--file", sw.file, "a sweep file (cases/gap-sweep.json)");
  sweep_cmd->add_option("--attach", sw.attach, "watch and fetch an existing sweep");
  sweep_cmd->add_option("--out", sw.out_dir, "results folder (default results/<sweep>)");
  sweep_cmd->add_option("--request-id", sw.request_id, "idempotency key");
  sweep_cmd->add_flag("--dry-run", sw.dry_run, "validate every point and print the estimates");
  sweep_cmd->add_option("--on-interrupt", sw.on_interrupt, "Ctrl-C: ask, cancel or detach")
      ->check(CLI::IsMember({"ask", "cancel", "detach"}));
  std::string view_dir;
  auto* view_cmd = app.add_subcommand(
      "view", "write DIR/view.py: the results' VTK series set up in ParaView (glyphs, tubes)");
  view_cmd->add_option("dir", view_dir, "results folder (holds snapshots.pvd)")->required();
  std::string topic;
  bool man_sections = false;
  bool schema_markdown = false;
  auto* schema_cmd = app.add_subcommand(
      "schema", "print the JSON Schema of a case file (for editors and linters)");
  schema_cmd->add_flag("--markdown", schema_markdown,
                       "print the field reference instead: every field's type, unit, default, "
                       "range and meaning (docs/case-reference.md)");
  auto* help_cmd =
      app.add_subcommand("help", "sabodem help [TOPIC | COMMAND]: topics or a command's help");
  help_cmd->add_option("topic", topic, "a topic (sabodem help lists them) or a command");
  help_cmd->add_flag("--man", man_sections, "the man page's extra sections, for help2man");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kUsage;
  }
  if (*help_cmd) return cmd_help(app, topic, man_sections);
  if (*schema_cmd) {
    std::fputs(
        (schema_markdown ? server::case_field_reference_markdown() : server::case_json_schema())
            .c_str(),
        stdout);
    return kOk;
  }
  if (*view_cmd) {  // local files only: no server
    auto script = write_view_script(view_dir);
    if (!script)
      return fail(script.error().field == "DIR" ? kNotFound : kError, script.error().message);
    if (g.output == "json") {
      std::string quoted;
      for (char c : *script)
        quoted += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
      std::cout << "{\"script\": \"" << quoted << "\"}\n";
    } else {
      std::printf("wrote %s\n  paraview --script=%s\n  pvbatch %s --screenshot view.png\n",
                  script->c_str(), script->c_str(), script->c_str());
    }
    return kOk;
  }
  std::signal(SIGINT, on_sigint);
  // the in-process server's own log stays out of the way: stderr, warnings only
  spdlog::set_default_logger(spdlog::stderr_color_mt("sabodem"));
  spdlog::set_level(spdlog::level::warn);

  Connection conn(g.conn);

  std::string err;
  if (!conn.open(&err)) return fail(kUnreachable, err);

  if (*health_cmd) {
    std::string status;
    const grpc::Status st = conn.health(&status);
    if (!st.ok()) return fail(exit_code_for(st), explain(st, conn.where()));
    std::printf("%s\n", status.c_str());
    return status == "SERVING" ? kOk : kNotServing;
  }
  if (*validate_cmd) return cmd_validate(conn, g, case_path);
  if (*sweep_cmd) {
    sw.output = g.output;
    sw.plain = g.plain;
    return cmd_sweep(conn, sw);
  }
  if (*status_cmd) return cmd_status(conn, g, job_id);
  if (*list_cmd) return cmd_list(conn, g);
  if (*cancel_cmd) return cmd_cancel(conn, job_id);
  if (*delete_cmd) return cmd_delete(conn, job_id);
  if (*resume_cmd) return cmd_resume(conn, g, job_id, out_dir);
  if (*fetch_cmd) return fetch(conn, g, job_id, out_dir);
  if (*watch_cmd) return watch(conn, g, job_id, OnInterrupt::kDetach);
  if (*submit_cmd) {
    v1::Job job;
    if (int rc = submit(conn, case_path, request_id, &job); rc != kOk) return rc;
    if (g.output == "json") {
      std::cout << json_of(job) << "\n";
    } else {
      std::cout << job.id() << "\n";
    }
    return kOk;
  }
  if (*run) {
    v1::Job job;
    if (int rc = submit(conn, case_path, request_id, &job); rc != kOk) return rc;
    std::cerr << "sabodem: job " << job.id() << " on " << conn.where() << "\n";
    // Ctrl-C during an in-process run cannot detach (the server lives in this process)
    OnInterrupt oi = on_int == "cancel"   ? OnInterrupt::kCancel
                     : on_int == "detach" ? OnInterrupt::kDetach
                                          : OnInterrupt::kAsk;
    if (conn.in_process() && oi == OnInterrupt::kDetach) oi = OnInterrupt::kCancel;
    const int rc = watch(conn, g, job.id(), oi);
    if (rc != kOk) return rc;
    return fetch(conn, g, job.id(), out_dir);
  }
  return kUsage;
}
