#include "sabodem/server/api/http_dashboard.h"

// before httplib.h: it brings <resolv.h>, whose macro _res breaks Eigen's parameters of that name
#include "sabodem/server/api/bearer_token.h"
#include "sabodem/server/case/proto_json.h"
#include "sabodem/server/jobs/job_manager.h"

#include <google/protobuf/util/time_util.h>
#include <httplib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace sabodem::server {
namespace {

using nlohmann::json;

// Samples one /loads answer carries at most: the page asks again at once while `more` is set, so
// a finished job's 10^4 samples arrive in a few requests and no answer holds much memory.
constexpr std::size_t kDefaultBatch = 2000;
constexpr std::size_t kMaxBatch = 10000;

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  // replace: a character that is not UTF-8 (a job's name is the client's text) must not make
  // dump() throw on the server's thread
  res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace),
                  "application/json; charset=utf-8");
}

void send_error(httplib::Response& res, int status, const std::string& message) {
  send_json(res, status, json{{"error", message}, {"status", status}});
}

std::string time_text(const google::protobuf::Timestamp& t) {
  return google::protobuf::util::TimeUtil::ToString(t);
}

// Which ensemble member is where: those before the running one are done, the running one runs,
// the rest wait (a job that ended early leaves them not run).
json ensemble_json(const v1::Job& j) {
  const int members = std::max(1, j.estimate().ensemble_members());
  const int at = j.progress().ensemble_member();
  json out = json::array();
  for (int i = 0; i < members; ++i) {
    std::string s;
    if (j.state() == v1::SUCCEEDED || i < at)
      s = "done";
    else if (i == at && j.state() == v1::RUNNING)
      s = "running";
    else if (i == at && JobEntry::is_final(j.state()))
      s = v1::JobState_Name(j.state());
    else
      s = JobEntry::is_final(j.state()) ? "not run" : "waiting";
    out.push_back(json{{"index", i}, {"state", s}});
  }
  return out;
}

// A job as the list shows it. `kind` says how the page draws an entry: "job", "ensemble" (its
// members are runs of one case, one after another). A parameter sweep (its own issue, not built
// yet) is meant to be a third kind, "sweep", whose entry carries its points (each a job id and
// the swept values) so that the list shows the sweep as one row with its points under it.
json job_json(const v1::Job& j) {
  const int members = std::max(1, j.estimate().ensemble_members());
  const v1::Progress& p = j.progress();
  json out{{"id", j.id()},
           {"kind", members > 1 ? "ensemble" : "job"},
           {"name", j.name()},
           {"state", v1::JobState_Name(j.state())},
           {"progress", p.fraction()},
           {"sim_time_s", p.sim_time_s()},
           {"end_time_s", p.end_time_s()},
           {"steps", p.steps()},
           {"steps_per_s", p.steps_per_s()},
           {"eta_s", p.eta_s()},
           {"load_samples", p.load_samples()},
           {"ensemble_members", members},
           {"ensemble_member", p.ensemble_member()}};
  if (j.has_created()) out["created"] = time_text(j.created());
  if (j.has_started()) out["started"] = time_text(j.started());
  if (j.has_finished()) out["finished"] = time_text(j.finished());
  if (!j.error().empty()) out["error"] = j.error();
  return out;
}

// One job in full: what the page draws beside the curve.
json job_detail_json(const v1::Job& j) {
  json out = job_json(j);
  const v1::RunEstimate& est = j.estimate();
  // Eq. 24 exists only for a case with a dam (the estimate leaves it 0 otherwise)
  if (est.design_load_n() > 0) out["design_load_n"] = est.design_load_n();
  if (est.fluid_force_n() > 0) out["fluid_force_n"] = est.fluid_force_n();
  out["measured_by"] = est.measured_by().empty() ? "eq20" : est.measured_by();
  out["time_step_s"] = est.time_step_s();
  out["boulders"] = est.boulders();
  out["structure_elements"] = est.structure_elements();
  if (est.ensemble_members() > 1) out["members"] = ensemble_json(j);
  if (j.state() == v1::SUCCEEDED && j.has_summary()) {
    const json s = json::parse(proto_to_json(j.summary(), {false, false}), nullptr, false);
    if (!s.is_discarded()) out["summary"] = s;
  }
  json files = json::array();
  for (const std::string& f : j.result_files()) files.push_back(f);
  out["result_files"] = files;
  return out;
}

// The value of the method that stands for the experiment's measurement (RunEstimate.measured_by).
double measured(const v1::LoadSample& s, const std::string& by) {
  if (by == "load_cell") return s.load_cell_n();
  if (by == "eq23") return s.load_total_n();
  return s.load_contact_n();
}

std::string content_type(const std::string& name) {
  auto ends = [&](const char* ext) {
    const std::string e(ext);
    return name.size() >= e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0;
  };
  if (ends(".csv")) return "text/csv; charset=utf-8";
  if (ends(".json")) return "application/json; charset=utf-8";
  if (ends(".vtp") || ends(".pvd")) return "application/xml";
  return "application/octet-stream";
}

// A non-negative integer query parameter; false when present and not one.
bool query_index(const httplib::Request& req, const char* key, std::size_t* out) {
  if (!req.has_param(key)) return true;
  const std::string v = req.get_param_value(key);
  if (v.empty() || v.size() > 18 ||
      !std::all_of(v.begin(), v.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  *out = static_cast<std::size_t>(std::stoull(v));
  return true;
}

}  // namespace

HttpDashboard::HttpDashboard(JobManager& jobs, std::string bearer_token)
    : jobs_(jobs), token_(std::move(bearer_token)) {}

Status HttpDashboard::start(const std::string& listen) {
  return http_.start(listen, "--http-listen", [this](httplib::Server& s) {
    s.set_read_timeout(5, 0);
    s.set_write_timeout(30, 0);           // a results file to a slow reader
    s.set_payload_max_length(64 * 1024);  // nothing here takes a body
    routes(s);
  });
}

void HttpDashboard::routes(httplib::Server& s) {
  // Every answer: no caching (job data behind a token must not stay in a shared cache, and the
  // page is the one of the running build), and a policy that lets the page run only its own
  // script and talk only to this server: no JavaScript from anywhere else, ever.
  s.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Referrer-Policy", "no-referrer");
    res.set_header("Content-Security-Policy",
                   "default-src 'none'; script-src 'self'; style-src 'self'; connect-src 'self'; "
                   "img-src 'self' data:; frame-ancestors 'none'; base-uri 'none'; form-action "
                   "'none'");
  });
  // Unknown routes (and any error a handler left without a body) answer JSON too.
  s.set_error_handler(
      httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        send_error(res, res.status, res.status == 404 ? "no such page" : "error");
        return httplib::Server::HandlerResponse::Handled;
      }));
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    send_error(res, 500, "internal error");
  });

  // The page's own files are open: they hold nothing of any job, and a browser cannot send a
  // header with the first load of a page. Everything under /api needs the token.
  struct Page {
    const char* path;
    const char* asset;
    const char* type;
  };
  for (const Page& p : {Page{"/", "index.html", "text/html; charset=utf-8"},
                        Page{"/dashboard.js", "dashboard.js", "text/javascript; charset=utf-8"},
                        Page{"/dashboard.css", "dashboard.css", "text/css; charset=utf-8"}}) {
    s.Get(p.path, [p](const httplib::Request&, httplib::Response& res) {
      const DashboardAsset* a = dashboard_asset(p.asset);
      if (!a) return send_error(res, 404, std::string("not in this build: ") + p.asset);
      res.set_content(reinterpret_cast<const char*>(a->data), a->size, p.type);
    });
  }

  // Each /api handler runs after this: false has answered 401.
  auto authorized = [this](const httplib::Request& req, httplib::Response& res) {
    if (token_.empty()) return true;
    if (bearer_matches(req.get_header_value("Authorization"), token_)) return true;
    res.set_header("WWW-Authenticate", "Bearer realm=\"sabodem\"");
    send_error(res, 401,
               req.has_header("Authorization")
                   ? "wrong bearer token"
                   : "this server needs a bearer token: send 'Authorization: Bearer <token>'");
    return false;
  };
  // The job a route names, or a 404 answered.
  auto job_of = [this](const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.matches[1];
    std::shared_ptr<JobEntry> e = id.size() <= 128 ? jobs_.find(id) : nullptr;
    if (!e) send_error(res, 404, "no job " + id.substr(0, 128));
    return e;
  };

  s.Get("/api/jobs", [this, authorized](const httplib::Request& req, httplib::Response& res) {
    if (!authorized(req, res)) return;
    json jobs = json::array();
    for (const auto& e : jobs_.list()) jobs.push_back(job_json(e->snapshot()));
    send_json(res, 200, json{{"jobs", jobs}});
  });

  s.Get(R"(/api/jobs/([A-Za-z0-9_-]+))",
        [authorized, job_of](const httplib::Request& req, httplib::Response& res) {
          if (!authorized(req, res)) return;
          auto e = job_of(req, res);
          if (e) send_json(res, 200, job_detail_json(e->snapshot()));
        });

  s.Get(R"(/api/jobs/([A-Za-z0-9_-]+)/loads)",
        [authorized, job_of](const httplib::Request& req, httplib::Response& res) {
          if (!authorized(req, res)) return;
          std::size_t from = 0, max = kDefaultBatch;
          if (!query_index(req, "from", &from))
            return send_error(res, 400, "from: must be a sample index >= 0");
          if (!query_index(req, "max", &max) || max < 1 || max > kMaxBatch)
            return send_error(res, 400, "max: must be in [1, " + std::to_string(kMaxBatch) + "]");
          auto e = job_of(req, res);
          if (!e) return;
          // the state before the log, as StreamLoads reads them: nothing lands after a final state,
          // so a final state with every sample read is the whole curve
          const v1::Job job = e->snapshot();
          const bool final = JobEntry::is_final(job.state());
          const std::string by =
              job.estimate().measured_by().empty() ? "eq20" : job.estimate().measured_by();
          json samples = json::array();
          std::size_t total = 0;
          if (job.state() != v1::QUEUED) {
            // the writer's log while the job runs (it grows), else a view opened for this request
            auto log = e->files->loads();
            if (!log) return send_error(res, 500, "loads.log: " + log.error().message);
            total = (*log)->size();
            if (from < total) {
              auto recs = (*log)->read(from, max);
              if (!recs) return send_error(res, 500, "loads.log: " + recs.error().message);
              for (const std::string& r : *recs) {
                v1::LoadSample ls;
                if (!ls.ParseFromString(r)) return send_error(res, 500, "corrupt load record");
                samples.push_back(json{{"seq", ls.seq()},
                                       {"t_s", ls.t_s()},
                                       {"eq20_n", ls.load_contact_n()},
                                       {"eq21_n", ls.load_shear_n()},
                                       {"eq23_n", ls.load_total_n()},
                                       {"load_cell_n", ls.load_cell_n()},
                                       {"measured_n", measured(ls, by)},
                                       {"ensemble_member", ls.ensemble_member()}});
              }
            }
          }
          const std::size_t next = from + samples.size();
          send_json(res, 200,
                    json{{"from", from},
                         {"next", next},
                         {"total", total},
                         {"more", next < total},
                         {"done", final && next >= total},
                         {"state", v1::JobState_Name(job.state())},
                         {"measured_by", by},
                         {"samples", samples}});
        });

  s.Get(R"(/api/jobs/([A-Za-z0-9_-]+)/files)",
        [authorized, job_of](const httplib::Request& req, httplib::Response& res) {
          if (!authorized(req, res)) return;
          auto e = job_of(req, res);
          if (!e) return;
          const v1::Job job = e->snapshot();
          json files = json::array();
          for (const std::string& f : job.result_files()) {
            std::error_code ec;
            const auto bytes = std::filesystem::file_size(e->files->results_dir() + "/" + f, ec);
            files.push_back(json{{"name", f}, {"bytes", ec ? 0 : bytes}});
          }
          send_json(res, 200, json{{"state", v1::JobState_Name(job.state())}, {"files", files}});
        });

  // A file is named only by its place in the job's results listing: the name is compared with
  // the listing and never used as a path before it matched, so "../job.pb" (or any other name
  // the server wrote itself) is simply not found.
  s.Get(R"(/api/jobs/([A-Za-z0-9_-]+)/files/(.+))",
        [authorized, job_of](const httplib::Request& req, httplib::Response& res) {
          if (!authorized(req, res)) return;
          auto e = job_of(req, res);
          if (!e) return;
          const v1::Job job = e->snapshot();
          const std::string name = req.matches[2];
          const auto& listed = job.result_files();
          if (std::find(listed.begin(), listed.end(), name) == listed.end())
            return send_error(res, 404,
                              "file: '" + name.substr(0, 200) + "' is not a result of " + job.id());
          if (job.state() != v1::SUCCEEDED)
            return send_error(res, 409,
                              "job " + job.id() + " is " + v1::JobState_Name(job.state()) +
                                  ": results exist once it has succeeded");
          auto in = std::make_shared<std::ifstream>(e->files->results_dir() + "/" + name,
                                                    std::ios::binary);
          std::error_code ec;
          const auto size = std::filesystem::file_size(e->files->results_dir() + "/" + name, ec);
          if (!*in || ec) return send_error(res, 500, "result file missing: " + name);
          const std::string base = name.substr(name.rfind('/') + 1);
          res.set_header("Content-Disposition", "attachment; filename=\"" + base + "\"");
          // streamed: a VTK file may be large, and the answer holds one buffer of it at a time
          res.set_content_provider(
              static_cast<std::size_t>(size), content_type(name),
              [in](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                char buf[64 * 1024];
                in->seekg(static_cast<std::streamoff>(offset));
                in->read(buf, static_cast<std::streamsize>(std::min(length, sizeof(buf))));
                const std::streamsize got = in->gcount();
                if (got <= 0) return false;
                return sink.write(buf, static_cast<std::size_t>(got));
              });
        });

  // Everything else under /api is a JSON 404 (after the token: an unauthorised caller learns
  // nothing about which routes exist).
  s.Get(R"(/api/.*)", [authorized](const httplib::Request& req, httplib::Response& res) {
    if (!authorized(req, res)) return;
    send_error(res, 404, "no such route: " + req.path.substr(0, 200));
  });
}

}  // namespace sabodem::server
