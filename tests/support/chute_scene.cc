#include "support/chute_scene.h"

#include <fstream>
#include <map>
#include <sstream>

#include "sabodem/engine/core/random.h"

namespace sabodem::bench {

Result<World> make_chute_world(const std::vector<ChuteSphere>& spheres, double lx, int threads,
                               ContactOnset onset) {
  ContactParams law;
  law.normal_stiffness = 1.0e6;
  law.tangential_stiffness = 3.5e5;
  law.normal_damping_ratio = 0.0;
  law.normal_damping_rate = 9365.844;
  law.tangential_damping_ratio = 0.0;
  law.friction = 0.466;
  law.onset = onset;
  WorldSettings s;
  const double th = deg_to_rad(11.4);
  s.gravity = 9.81 * Vec3(std::sin(th), 0.0, -std::cos(th));
  s.time_step.fixed_s = 2.0e-5;
  s.broad_phase.skin = 0.008;
  s.periodic.length_x = lx;
  s.threads = threads;
  World w(s, ContactLawTable(1, law));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitY()));
  w.planes().push_back(Plane::half_space(Vec3(0, 0.3, 0), -Vec3::UnitY()));
  w.bodies().reserve(spheres.size());
  for (const ChuteSphere& a : spheres) {
    BodyDesc d;
    d.position = a.position;
    d.velocity = a.velocity;
    d.radius = 0.5 * a.diameter;
    d.density = a.density;
    auto r = w.bodies().add(d);
    if (!r) return r.error();
  }
  return w;
}

Result<World> make_chute_world(int n, std::uint64_t seed, int threads, ContactOnset onset) {
  constexpr double kDmin = 0.030, kDmax = 0.040, kWidth = 0.30, kSpacing = 1.1 * kDmax;
  Random rng(seed);
  const double lx = 0.60 * n / 1000.0;
  const int nx = static_cast<int>(lx / kSpacing), ny = static_cast<int>(kWidth / kSpacing);
  const double sx = lx / nx, sy = kWidth / ny;
  std::vector<ChuteSphere> spheres;
  for (int k = 0; static_cast<int>(spheres.size()) < n; ++k)
    for (int i = 0; i < nx && static_cast<int>(spheres.size()) < n; ++i)
      for (int j = 0; j < ny && static_cast<int>(spheres.size()) < n; ++j) {
        ChuteSphere s;
        s.position =
            Vec3((i + 0.5) * sx, (j + 0.5) * sy, 0.5 * sy + k * kSpacing) +
            Vec3(rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3));
        s.diameter = rng.uniform(kDmin, kDmax);
        s.density = 2600.0;
        s.velocity =
            Vec3(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05));
        spheres.push_back(s);
      }
  return make_chute_world(spheres, lx, threads, onset);
}

Result<World> make_chute_world(const std::string& path, int threads, ContactOnset onset) {
  std::ifstream in(path);
  if (!in) return Error{ErrorCode::kIo, "cannot open " + path, ""};
  struct Atom {
    double d, rho;
    Vec3 x, v;
  };
  std::map<int, Atom> atoms;
  double lx = 0.0;
  std::string line, section;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<std::string> t;
    for (std::string w; ls >> w;) t.push_back(w);
    if (t.size() == 4 && t[2] == "xlo") lx = std::stod(t[1]) - std::stod(t[0]);
    if (t.size() == 1 && (t[0] == "Atoms" || t[0] == "Velocities")) {
      section = t[0];
      continue;
    }
    if (t.empty() || section.empty() || !std::isdigit(static_cast<unsigned char>(t[0][0])))
      continue;
    const int id = std::stoi(t[0]);
    if (section == "Atoms" && t.size() >= 7) {
      Atom& a = atoms[id];
      a.d = std::stod(t[2]);
      a.rho = std::stod(t[3]);
      a.x = Vec3(std::stod(t[4]), std::stod(t[5]), std::stod(t[6]));
    } else if (section == "Velocities" && t.size() >= 4) {
      atoms[id].v = Vec3(std::stod(t[1]), std::stod(t[2]), std::stod(t[3]));
    }
  }
  if (atoms.empty() || lx <= 0.0) return Error{ErrorCode::kIo, path + ": no atoms or box", ""};
  std::vector<ChuteSphere> spheres;
  for (const auto& [id, a] : atoms) spheres.push_back({a.d, a.rho, a.x, a.v});
  return make_chute_world(spheres, lx, threads, onset);
}

}  // namespace sabodem::bench
