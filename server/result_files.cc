#include "server/result_files.h"

#include <google/protobuf/util/json_util.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <map>
#include <sstream>

#include "server/proto_json.h"
#include "server/record_log.h"

namespace sabodem::server {

const char* const kLoadsCsvHeader =
    "t_s,load_total_n,load_contact_n,load_shear_n,load_cell_n,structure_contacts,boulders,"
    "passed_boulders,kinetic_energy_j";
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
           std::to_string(s.passed_boulders()) + ',' + g(s.kinetic_energy_j());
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

Result<std::vector<std::string>> write_snapshot_vtp(const std::string& dir, int index,
                                                    const v1::SnapshotChunk& s) {
  std::vector<int> boulders, spheres, cylinders;
  for (int i = 0; i < s.ids_size(); ++i) {
    if (s.kinds(i) == 0) {
      boulders.push_back(i);
    } else if (s.shapes(i) == 0) {
      spheres.push_back(i);
    } else {
      cylinders.push_back(i);
    }
  }
  std::vector<std::string> names;
  char name[64];
  // ---- boulders: points ----
  {
    std::ostringstream os;
    os << std::setprecision(7);
    os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" "
          "byte_order=\"LittleEndian\">\n  <PolyData>\n    <Piece NumberOfPoints=\""
       << boulders.size() << "\" NumberOfVerts=\"" << boulders.size()
       << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
    os << "      <Points>\n        <DataArray type=\"Float32\" NumberOfComponents=\"3\" "
          "format=\"ascii\">\n          ";
    for (int i : boulders)
      os << s.positions(3 * i) << ' ' << s.positions(3 * i + 1) << ' ' << s.positions(3 * i + 2)
         << ' ';
    os << "\n        </DataArray>\n      </Points>\n      <PointData Scalars=\"radius\" "
          "Vectors=\"velocity\">\n";
    os << "        <DataArray type=\"Float32\" Name=\"radius\" format=\"ascii\">\n          ";
    for (int i : boulders) os << s.radii(i) << ' ';
    os << "\n        </DataArray>\n        <DataArray type=\"Float32\" Name=\"velocity\" "
          "NumberOfComponents=\"3\" format=\"ascii\">\n          ";
    for (int i : boulders)
      os << s.velocities(3 * i) << ' ' << s.velocities(3 * i + 1) << ' ' << s.velocities(3 * i + 2)
         << ' ';
    os << "\n        </DataArray>\n        <DataArray type=\"UInt32\" Name=\"id\" "
          "format=\"ascii\">\n          ";
    for (int i : boulders) os << s.ids(i) << ' ';
    os << "\n        </DataArray>\n      </PointData>\n      <Verts>\n        <DataArray "
          "type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n          ";
    for (std::size_t k = 0; k < boulders.size(); ++k) os << k << ' ';
    os << "\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
          "format=\"ascii\">\n          ";
    for (std::size_t k = 0; k < boulders.size(); ++k) os << k + 1 << ' ';
    os << "\n        </DataArray>\n      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
    std::snprintf(name, sizeof(name), "boulders_%05d.vtp", index);
    if (Status st = write_file_atomic(dir + "/" + name, os.str()); !st) return st.error();
    names.push_back(name);
  }
  // ---- dam: a line per cylinder (its two tips), a vertex per joint sphere ----
  {
    const std::size_t npts = 2 * cylinders.size() + spheres.size();
    std::ostringstream os;
    os << std::setprecision(7);
    os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" "
          "byte_order=\"LittleEndian\">\n  <PolyData>\n    <Piece NumberOfPoints=\""
       << npts << "\" NumberOfVerts=\"" << spheres.size() << "\" NumberOfLines=\""
       << cylinders.size() << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
    os << "      <Points>\n        <DataArray type=\"Float32\" NumberOfComponents=\"3\" "
          "format=\"ascii\">\n          ";
    for (int i : cylinders)
      for (double sign : {-1.0, 1.0})
        for (int c = 0; c < 3; ++c)
          os << s.positions(3 * i + c) + sign * s.half_lengths(i) * s.axes(3 * i + c) << ' ';
    for (int i : spheres)
      for (int c = 0; c < 3; ++c) os << s.positions(3 * i + c) << ' ';
    os << "\n        </DataArray>\n      </Points>\n      <PointData Scalars=\"radius\">\n";
    os << "        <DataArray type=\"Float32\" Name=\"radius\" format=\"ascii\">\n          ";
    for (int i : cylinders) os << s.radii(i) << ' ' << s.radii(i) << ' ';
    for (int i : spheres) os << s.radii(i) << ' ';
    os << "\n        </DataArray>\n      </PointData>\n";
    os << "      <Verts>\n        <DataArray type=\"Int64\" Name=\"connectivity\" "
          "format=\"ascii\">\n          ";
    for (std::size_t k = 0; k < spheres.size(); ++k) os << 2 * cylinders.size() + k << ' ';
    os << "\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
          "format=\"ascii\">\n          ";
    for (std::size_t k = 0; k < spheres.size(); ++k) os << k + 1 << ' ';
    os << "\n        </DataArray>\n      </Verts>\n      <Lines>\n        <DataArray "
          "type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n          ";
    for (std::size_t k = 0; k < cylinders.size(); ++k) os << 2 * k << ' ' << 2 * k + 1 << ' ';
    os << "\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
          "format=\"ascii\">\n          ";
    for (std::size_t k = 0; k < cylinders.size(); ++k) os << 2 * (k + 1) << ' ';
    os << "\n        </DataArray>\n      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
    std::snprintf(name, sizeof(name), "dam_%05d.vtp", index);
    if (Status st = write_file_atomic(dir + "/" + name, os.str()); !st) return st.error();
    names.push_back(name);
  }
  return names;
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

}  // namespace sabodem::server
