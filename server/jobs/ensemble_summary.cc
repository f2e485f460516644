#include "sabodem/server/jobs/ensemble_summary.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "sabodem/engine/core/version.h"

namespace sabodem::server {

v1::Summary member_summary(const MemberResult& r, const RunFacts& run) {
  const LoadSummary& ls = r.summary;
  const DesignLoads& design = run.design;
  v1::Summary out;
  out.set_front_arrived(ls.front_arrived);
  out.set_peak_load_n(ls.peak_load_n);
  out.set_peak_time_s(ls.peak_time_s);
  if (ls.has_load_cell_filtered) {
    out.set_peak_load_cell_n(ls.peak_load_cell_n);
    out.set_peak_load_cell_filtered_n(ls.peak_load_cell_filtered_n);
  }
  out.set_plateau_complete(ls.plateau_complete);
  out.set_load_after_front_s(ls.windows.load_after_front_s);
  out.set_plateau_from_s(ls.windows.plateau_from_s);
  out.set_plateau_to_s(ls.windows.plateau_to_s);
  // a figure the run did not reach stays unset (absent in summary.json), its reason beside it
  if (ls.front_arrived) out.set_front_arrival_s(ls.front_arrival_s);
  if (ls.has_load_after_front) out.set_load_after_front_n(ls.load_after_front_n);
  if (ls.plateau_complete) {
    out.set_plateau_load_n(ls.plateau_load_n);
    out.set_plateau_sd_n(ls.plateau_sd_n);
    v1::PlateauByMethod* pm = out.mutable_plateau_by_method_n();
    pm->set_eq20(ls.plateau_contact_n);
    pm->set_eq21(ls.plateau_shear_n);
    pm->set_eq23(ls.plateau_total_n);
    pm->set_load_cell(ls.plateau_load_cell_n);
    if (design.sediment_load_n > 0.0)
      out.set_design_ratio(ls.plateau_load_n / design.sediment_load_n);
  }
  for (const auto& [figure, why] : absent_figures(ls)) {
    v1::AbsentFigure* a = out.add_absent();
    a->set_figure(figure);
    a->set_reason(why);
  }
  out.set_design_load_n(design.sediment_load_n);
  if (design.sediment_load_n <= 0.0 && ls.plateau_complete) {
    v1::AbsentFigure* a = out.add_absent();
    a->set_figure("design_ratio");
    a->set_reason("the design load is 0 (no dam height to load)");
  }
  out.set_fluid_force_n(design.fluid_force_n);
  out.set_trapped_boulders(r.trapped);
  out.set_passed_boulders(r.passed);
  if (r.trapped + r.passed > 0) {
    out.set_trapped_fraction(static_cast<double>(r.trapped) /
                             static_cast<double>(r.trapped + r.passed));
  } else {
    v1::AbsentFigure* a = out.add_absent();
    a->set_figure("trapped_fraction");
    a->set_reason("no boulder reached the dam");
  }
  out.set_measured_by(run.measured == MeasuredLoad::kLoadCell ? "load_cell"
                      : run.measured == MeasuredLoad::kTotal  ? "eq23"
                                                              : "eq20");
  return out;
}

namespace {

// The mean of every figure over the members that have it (a member whose run ended before a
// window lacks that figure; none has it: absent) and the standard deviation beside it (two at
// least). Walked by descriptor, so a new figure joins the ensemble without code here.
v1::Summary mean_of(const std::vector<v1::Summary>& all, v1::Summary* sd) {
  const google::protobuf::Descriptor* d = v1::Summary::descriptor();
  const google::protobuf::Reflection* r = v1::Summary::GetReflection();
  v1::Summary mean = all[0];
  auto mean_sd = [&](auto has, auto get, auto set_mean, auto set_sd) {
    double s1 = 0, s2 = 0;
    int k = 0;
    for (const v1::Summary& x : all) {
      if (!has(x)) continue;
      ++k;
      s1 += get(x);
      s2 += get(x) * get(x);
    }
    if (k == 0) return;
    const double mu = s1 / k;
    set_mean(mu);
    if (k > 1) set_sd(std::sqrt(std::max(0.0, (s2 - k * mu * mu) / (k - 1))));
  };
  for (int f = 0; f < d->field_count(); ++f) {
    const google::protobuf::FieldDescriptor* fd = d->field(f);
    auto has = [&](const v1::Summary& x) { return !fd->has_presence() || r->HasField(x, fd); };
    if (fd->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_DOUBLE) {
      mean_sd(
          has, [&](const v1::Summary& x) { return r->GetDouble(x, fd); },
          [&](double v) { r->SetDouble(&mean, fd, v); },
          [&](double v) { r->SetDouble(sd, fd, v); });
    } else if (fd->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_INT64) {
      mean_sd(
          has, [&](const v1::Summary& x) { return static_cast<double>(r->GetInt64(x, fd)); },
          [&](double v) { r->SetInt64(&mean, fd, std::llround(v)); },
          [&](double v) { r->SetInt64(sd, fd, std::llround(v)); });
    }
  }
  const google::protobuf::Descriptor* pd = v1::PlateauByMethod::descriptor();
  const google::protobuf::Reflection* pr = v1::PlateauByMethod::GetReflection();
  for (int f = 0; f < pd->field_count(); ++f) {
    const google::protobuf::FieldDescriptor* fd = pd->field(f);
    mean_sd([&](const v1::Summary& x) { return x.has_plateau_by_method_n(); },
            [&](const v1::Summary& x) { return pr->GetDouble(x.plateau_by_method_n(), fd); },
            [&](double v) { pr->SetDouble(mean.mutable_plateau_by_method_n(), fd, v); },
            [&](double v) { pr->SetDouble(sd->mutable_plateau_by_method_n(), fd, v); });
  }
  // the ensemble's absences: a figure no member has keeps the first reason given for it
  mean.clear_absent();
  std::set<std::string> said;
  for (const v1::Summary& x : all)
    for (const v1::AbsentFigure& a : x.absent()) {
      const google::protobuf::FieldDescriptor* fd = d->FindFieldByName(a.figure());
      const bool in_mean = fd && !fd->is_repeated() && r->HasField(mean, fd);
      if (!in_mean && said.insert(a.figure()).second) *mean.add_absent() = a;
    }
  return mean;
}

}  // namespace

v1::Summary ensemble_summary(const std::vector<MemberResult>& members, const RunFacts& run) {
  std::vector<v1::Summary> all;
  std::int64_t steps = 0;
  for (const MemberResult& r : members) {
    all.push_back(member_summary(r, run));
    steps += r.steps;
  }
  v1::Summary summary = all.empty() ? v1::Summary() : all[0];
  if (all.size() > 1) {
    v1::Summary sd;
    summary = mean_of(all, &sd);
    *summary.mutable_ensemble_sd() = sd;
  }
  summary.set_dt_s(run.dt_s);
  summary.set_inner_dt_s(run.inner_dt_s);
  summary.set_inner_steps(run.inner_steps);
  summary.set_steps(steps);  // the job's work: every member's steps
  summary.set_wall_s(run.wall_s);
  summary.set_ensemble_members(static_cast<std::int32_t>(members.size()));
  summary.set_sabodem_version(version());
  summary.set_git_revision(git_revision());
  return summary;
}

}  // namespace sabodem::server
