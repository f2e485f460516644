#include "sabodem/server/store/result_files.h"

#include <google/protobuf/util/json_util.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>

#include "sabodem/engine/scene/case_builder.h"
#include "sabodem/server/case/case_mapping.h"
#include "sabodem/server/case/proto_json.h"
#include "sabodem/server/store/record_log.h"
#include "sabodem/server/store/vtk_poly_data.h"

namespace sabodem::server {

const char* const kLoadsCsvHeader =
    "t_s,load_total_n,load_contact_n,load_shear_n,load_cell_n,structure_contacts,boulders,"
    "passed_boulders,kinetic_energy_j,load_cell_filtered_n";
const char* const kMembersCsvHeader =
    "t_s,member,name,kind,contact_n,shear_n,axial_n,max_moment_nm,max_stress_pa,utilisation";

namespace {
// shortest round-trip text of a double, so that CSVs written twice are byte-identical
std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}
}  // namespace

std::string loads_csv(const std::vector<v1::LoadSample>& samples, bool ensemble) {
  std::string out = kLoadsCsvHeader;
  if (ensemble) out += ",ensemble_member";
  out += '\n';
  for (const v1::LoadSample& s : samples) {
    out += g(s.t_s()) + ',' + g(s.load_total_n()) + ',' + g(s.load_contact_n()) + ',' +
           g(s.load_shear_n()) + ',' + g(s.load_cell_n()) + ',' +
           std::to_string(s.structure_contacts()) + ',' + std::to_string(s.boulders()) + ',' +
           std::to_string(s.passed_boulders()) + ',' + g(s.kinetic_energy_j()) + ',' +
           (s.has_load_cell_filtered_n() ? g(s.load_cell_filtered_n()) : std::string());
    if (ensemble) out += ',' + std::to_string(s.ensemble_member());
    out += '\n';
  }
  return out;
}

std::string members_csv(const std::vector<v1::LoadSample>& samples,
                        const std::vector<v1::MemberInfo>& members) {
  std::string out = std::string(kMembersCsvHeader) + '\n';
  for (const v1::LoadSample& s : samples) {
    if (s.ensemble_member() != 0) continue;  // the first member's histories
    for (const v1::MemberSample& m : s.members()) {
      const bool known = m.member() >= 0 && m.member() < static_cast<int>(members.size());
      const std::string name = known ? members[m.member()].name() : "";
      const std::string kind = known ? members[m.member()].kind() : "";
      out += g(s.t_s()) + ',' + std::to_string(m.member()) + ",\"" + name + "\"," + kind + ',' +
             g(m.contact_n()) + ',' + g(m.shear_n()) + ',' + g(m.axial_n()) + ',' +
             g(m.max_moment_nm()) + ',' + g(m.max_stress_pa()) + ',' + g(m.utilisation()) + '\n';
    }
  }
  return out;
}

std::string band_csv(const std::vector<v1::LoadSample>& samples, int members) {
  // group by sample time (rounded to the microsecond: all members share the sample grid)
  struct Acc {
    double n = 0, s[4] = {0, 0, 0, 0}, s2[4] = {0, 0, 0, 0};
  };
  std::map<long long, Acc> by_t;
  for (const v1::LoadSample& x : samples) {
    Acc& a = by_t[std::llround(x.t_s() * 1e6)];
    const double v[4] = {x.load_total_n(), x.load_contact_n(), x.load_shear_n(), x.load_cell_n()};
    a.n += 1;
    for (int k = 0; k < 4; ++k) {
      a.s[k] += v[k];
      a.s2[k] += v[k] * v[k];
    }
  }
  std::string out =
      "t_s,members,load_total_mean_n,load_total_sd_n,load_contact_mean_n,load_contact_sd_n,"
      "load_shear_mean_n,load_shear_sd_n,load_cell_mean_n,load_cell_sd_n\n";
  for (const auto& [t, a] : by_t) {
    out += g(t * 1e-6) + ',' + std::to_string(static_cast<int>(a.n));
    for (int k = 0; k < 4; ++k) {
      const double mean = a.s[k] / a.n;
      const double var = a.n > 1 ? std::max(0.0, (a.s2[k] - a.n * mean * mean) / (a.n - 1)) : 0.0;
      out += ',' + g(mean) + ',' + g(std::sqrt(var));
    }
    out += '\n';
  }
  (void)members;
  return out;
}

const char* const kEnsembleCsvHeader =
    "member,front_arrival_s,load_after_front_n,peak_load_n,peak_time_s,plateau_load_n,"
    "design_load_n,design_ratio,trapped_boulders,passed_boulders,trapped_fraction";

std::string ensemble_csv(const std::vector<v1::Summary>& members) {
  std::string out = std::string(kEnsembleCsvHeader) + '\n';
  // an absent figure is an empty cell (a spreadsheet's blank), never 0
  auto opt = [](bool has, double v) { return has ? g(v) : std::string(); };
  for (std::size_t i = 0; i < members.size(); ++i) {
    const v1::Summary& m = members[i];
    out += std::to_string(i) + ',' + opt(m.has_front_arrival_s(), m.front_arrival_s()) + ',' +
           opt(m.has_load_after_front_n(), m.load_after_front_n()) + ',' + g(m.peak_load_n()) +
           ',' + g(m.peak_time_s()) + ',' + opt(m.has_plateau_load_n(), m.plateau_load_n()) + ',' +
           g(m.design_load_n()) + ',' + opt(m.has_design_ratio(), m.design_ratio()) + ',' +
           std::to_string(m.trapped_boulders()) + ',' + std::to_string(m.passed_boulders()) + ',' +
           opt(m.has_trapped_fraction(), m.trapped_fraction()) + '\n';
  }
  return out;
}

std::string summary_json(const v1::Summary& s) {
  // every figure present, counts as numbers
  const std::string out = proto_to_json(s, {.pretty = true, .always_print_primitive = true});
  // The file is the case's answer, the same bytes for every run of it: the wall time (the one
  // figure that is not) stays in the job record.
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(out, nullptr, false);
  if (j.is_discarded()) return out;
  j.erase("wall_s");
  if (j.contains("ensemble_sd") && j["ensemble_sd"].is_object()) j["ensemble_sd"].erase("wall_s");
  return j.dump(2) + "\n";
}

namespace {

// The files' frame: the engine's bed coordinates, or turned about y by the slope so that gravity,
// g (sin theta, 0, -cos theta) in bed coordinates, points along -z.
struct Frame {
  double c = 1.0, s = 0.0;
  explicit Frame(const VtkOptions& o) {
    if (!o.world_frame) return;
    const double theta = o.slope_deg * 3.14159265358979323846 / 180.0;
    c = std::cos(theta);
    s = std::sin(theta);
  }
  void put(std::vector<float>& out, double x, double y, double z) const {
    out.push_back(static_cast<float>(c * x + s * z));
    out.push_back(static_cast<float>(y));
    out.push_back(static_cast<float>(-s * x + c * z));
  }
  void put(std::vector<float>& out, const google::protobuf::RepeatedField<float>& v, int i) const {
    if (3 * i + 2 >= v.size()) {
      out.insert(out.end(), 3, 0.0f);
      return;
    }
    put(out, v.Get(3 * i), v.Get(3 * i + 1), v.Get(3 * i + 2));
  }
};

float at(const google::protobuf::RepeatedField<float>& v, int i) {
  return i < v.size() ? v.Get(i) : 0.0f;
}

}  // namespace

Result<std::vector<std::string>> write_snapshot_vtp(const std::string& dir, int index,
                                                    const v1::SnapshotChunk& s,
                                                    const VtkOptions& options) {
  const Frame frame(options);
  std::vector<int> boulders, spheres, cylinders;
  // element[i]: entry i's place among the structure entries (the element_* fields' index)
  std::vector<int> element(s.ids_size(), -1);
  int structure = 0;
  for (int i = 0; i < s.ids_size(); ++i) {
    if (s.kinds(i) == 0) {
      boulders.push_back(i);
      continue;
    }
    element[i] = structure++;
    (s.shapes(i) == 0 ? spheres : cylinders).push_back(i);
  }
  std::vector<std::string> names;
  char name[64];
  // ---- boulders: a vertex each; a sphere glyph of radius 0.5 scaled by `diameter` is the boulder
  {
    VtkPolyData p;
    std::vector<float> diameter, radius, velocity, speed;
    std::vector<std::uint32_t> id;
    for (int i : boulders) {
      p.verts.push_back(static_cast<std::int64_t>(p.points.size() / 3));
      frame.put(p.points, s.positions(), i);
      frame.put(velocity, s.velocities(), i);
      const float* v = velocity.data() + velocity.size() - 3;
      speed.push_back(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
      radius.push_back(s.radii(i));
      diameter.push_back(2.0f * s.radii(i));
      id.push_back(s.ids(i));
    }
    p.point_floats("diameter", diameter);
    p.point_floats("radius", radius);
    p.point_floats("velocity", velocity, 3);
    p.point_floats("speed", speed);
    p.point_uints("id", id);
    std::snprintf(name, sizeof(name), "boulders_%05d.vtp", index);
    if (Status st = write_file_atomic(dir + "/" + name, p.serialise(options.compress)); !st)
      return st.error();
    names.push_back(name);
  }
  // ---- dam: a vertex per joint sphere, then a line per cylinder (its two tips); cell data in
  // that order, the element's loads from the engine (ElementLoad)
  {
    VtkPolyData p;
    std::vector<float> radius, diameter;  // per point, for the tube and glyph filters
    std::vector<std::int32_t> id, member, member_kind;
    std::vector<float> cell_radius, contact, contact_n, axial_n, moment, axial_pa, bending_pa,
        utilisation;
    const auto cell = [&](int i) {
      const int e = element[i];
      const bool has = e >= 0 && e < s.element_members_size();
      id.push_back(static_cast<std::int32_t>(s.ids(i)));
      cell_radius.push_back(s.radii(i));
      member.push_back(has ? s.element_members(e) : -1);
      member_kind.push_back(has && e < s.element_member_kinds_size()
                                ? static_cast<std::int32_t>(s.element_member_kinds(e))
                                : 5);
      if (has) {
        frame.put(contact, s.element_contact_forces(), e);
      } else {
        contact.insert(contact.end(), 3, 0.0f);
      }
      const float* f = contact.data() + contact.size() - 3;
      contact_n.push_back(std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
      axial_n.push_back(has ? at(s.element_axial_forces_n(), e) : 0.0f);
      moment.push_back(has ? at(s.element_bending_moments_nm(), e) : 0.0f);
      axial_pa.push_back(has ? at(s.element_axial_stresses_pa(), e) : 0.0f);
      bending_pa.push_back(has ? at(s.element_bending_stresses_pa(), e) : 0.0f);
      utilisation.push_back(has ? at(s.element_utilisations(), e) : 0.0f);
    };
    for (int i : spheres) {
      p.verts.push_back(static_cast<std::int64_t>(p.points.size() / 3));
      frame.put(p.points, s.positions(), i);
      radius.push_back(s.radii(i));
      cell(i);
    }
    for (int i : cylinders) {
      const std::int64_t first = static_cast<std::int64_t>(p.points.size() / 3);
      for (double sign : {-1.0, 1.0}) {
        double x[3];
        for (int c = 0; c < 3; ++c)
          x[c] = s.positions(3 * i + c) + sign * s.half_lengths(i) * s.axes(3 * i + c);
        frame.put(p.points, x[0], x[1], x[2]);
        radius.push_back(s.radii(i));
      }
      p.lines.emplace_back(first, first + 1);
      cell(i);
    }
    for (float r : radius) diameter.push_back(2.0f * r);
    p.point_floats("radius", radius);
    p.point_floats("diameter", diameter);
    p.cell_ints("id", id);
    p.cell_ints("member", member);
    p.cell_ints("member_kind", member_kind);
    p.cell_floats("radius", cell_radius);
    p.cell_floats("contact_force", contact, 3);
    p.cell_floats("contact_force_n", contact_n);
    p.cell_floats("axial_force_n", axial_n);
    p.cell_floats("bending_moment_nm", moment);
    p.cell_floats("axial_stress_pa", axial_pa);
    p.cell_floats("bending_stress_pa", bending_pa);
    p.cell_floats("utilisation", utilisation);
    std::snprintf(name, sizeof(name), "dam_%05d.vtp", index);
    if (Status st = write_file_atomic(dir + "/" + name, p.serialise(options.compress)); !st)
      return st.error();
    names.push_back(name);
  }
  return names;
}

Result<std::string> write_flume_vtp(const std::string& dir, const CaseSettings& c,
                                    const VtkOptions& options) {
  const Frame frame(options);
  VtkPolyData p;
  std::vector<std::int32_t> surface;
  const std::vector<Plane> planes = flume_planes(c);
  // bed, left wall, right wall: the channel a viewer looks into (the upstream end would hide it)
  for (std::size_t k = 0; k < planes.size() && k < 3; ++k) {
    const Plane& pl = planes[k];
    std::vector<std::int64_t> quad;
    for (const auto& [su, sv] : {std::pair{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}}) {
      const Vec3 x = pl.origin + su * pl.half_u * pl.axis_u + sv * pl.half_v * pl.axis_v;
      quad.push_back(static_cast<std::int64_t>(p.points.size() / 3));
      frame.put(p.points, x.x(), x.y(), x.z());
    }
    p.polys.push_back(quad);
    surface.push_back(static_cast<std::int32_t>(k));
  }
  p.cell_ints("surface", surface);  // 0 bed, 1 left wall (y < 0), 2 right wall
  const std::string name = "flume.vtp";
  if (Status st = write_file_atomic(dir + "/" + name, p.serialise(options.compress)); !st)
    return st.error();
  return name;
}

std::string pvd(const std::vector<std::pair<double, std::vector<std::string>>>& steps) {
  std::ostringstream os;
  os << std::setprecision(10);
  os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
        "byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (const auto& [t, files] : steps)
    for (std::size_t part = 0; part < files.size(); ++part)
      os << "    <DataSet timestep=\"" << t << "\" group=\"\" part=\"" << part << "\" file=\"vtk/"
         << files[part] << "\"/>\n";
  os << "  </Collection>\n</VTKFile>\n";
  return os.str();
}

Result<std::vector<std::string>> write_results(const ResultsInput& in) {
  std::vector<std::string> files;
  auto put = [&](const std::string& name, const std::string& content) -> Status {
    if (Status s = write_file_atomic(in.dir + "/" + name, content); !s) return s;
    files.push_back(name);
    return {};
  };
  auto records = in.loads->read(0, in.loads->size());
  if (!records) return records.error();
  std::vector<v1::LoadSample> samples(records->size());
  for (std::size_t i = 0; i < records->size(); ++i) samples[i].ParseFromString((*records)[i]);
  const bool ensemble = in.ensemble_members > 1;
  if (Status s = put("loads.csv", loads_csv(samples, ensemble)); !s) return s.error();
  if (Status s = put("members.csv", members_csv(samples, in.members)); !s) return s.error();
  if (ensemble)
    if (Status s = put("loads_band.csv", band_csv(samples, in.ensemble_members)); !s)
      return s.error();
  if (Status s = put("summary.json", summary_json(*in.summary)); !s) return s.error();
  if (!in.member_summaries.empty())
    if (Status s = put("ensemble.csv", ensemble_csv(in.member_summaries)); !s) return s.error();
  if (in.case_text)
    if (Status s = put("case.json", case_json_with_provenance(*in.case_text)); !s) return s.error();
  // VTK series from the stored snapshots
  std::error_code ec;
  std::filesystem::create_directories(in.dir + "/vtk", ec);
  const VtkOptions vtk{.compress = true,
                       .world_frame = in.settings->output.vtk_world_frame,
                       .slope_deg = in.settings->flume.slope_deg};
  auto flume = write_flume_vtp(in.dir + "/vtk", *in.settings, vtk);
  if (!flume) return flume.error();
  files.push_back("vtk/" + *flume);
  std::vector<std::pair<double, std::vector<std::string>>> steps_pvd;
  const std::size_t nsnap = in.snapshots->size();
  for (std::size_t i = 0; i < nsnap; ++i) {
    auto rec = in.snapshots->read(i, 1);
    if (!rec || rec->empty()) break;
    v1::SnapshotChunk chunk;
    chunk.ParseFromString(rec->front());
    auto names = write_snapshot_vtp(in.dir + "/vtk", static_cast<int>(i), chunk, vtk);
    if (!names) return names.error();
    for (const std::string& n : *names) files.push_back("vtk/" + n);
    steps_pvd.emplace_back(chunk.t_s(), *names);
  }
  if (nsnap > 0)
    if (Status s = put("snapshots.pvd", pvd(steps_pvd)); !s) return s.error();
  return files;
}

}  // namespace sabodem::server
