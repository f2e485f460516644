#include "tests/bench/chute_scene.h"

#include <fstream>
#include <map>
#include <sstream>

namespace sabodem::bench {

Result<World> make_chute_world(const std::string& path, int threads) {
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

  ContactParams law;
  law.normal_stiffness = 1.0e6;
  law.tangential_stiffness = 3.5e5;
  law.normal_damping_ratio = 0.0;
  law.normal_damping_rate = 9365.844;
  law.tangential_damping_ratio = 0.0;
  law.friction = 0.466;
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
  w.bodies().reserve(atoms.size());
  for (const auto& [id, a] : atoms) {
    BodyDesc d;
    d.position = a.x;
    d.velocity = a.v;
    d.radius = 0.5 * a.d;
    d.density = a.rho;
    auto r = w.bodies().add(d);
    if (!r) return r.error();
  }
  return w;
}

}  // namespace sabodem::bench
