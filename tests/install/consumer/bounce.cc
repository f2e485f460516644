// One sphere dropped head-on onto a plane through the installed engine's public headers: its
// rebound speed over its impact speed against the closed form of the clipped linear dashpot
// (Schwager & Poeschel 2007: e = 0.5717 at h = 0.2).
#include <sabodem/engine/world/world.h>

#include <cmath>
#include <cstdio>

int main() {
  using namespace sabodem;
  WorldSettings s;
  s.gravity = Vec3::Zero();
  s.time_step.fixed_s = 1e-6;
  ContactParams law;
  law.normal_damping_ratio = 0.2;
  World w(s, ContactLawTable(1, law));
  w.planes().push_back(Plane::half_space(Vec3::Zero(), Vec3::UnitZ()));
  BodyDesc d;
  d.position = Vec3(0, 0, 0.021);
  d.velocity = Vec3(0, 0, -1.0);
  d.radius = 0.02;
  if (auto id = w.bodies().add(d); !id) {
    std::fprintf(stderr, "add: %s\n", id.error().to_string().c_str());
    return 1;
  }
  if (Status st = w.prepare(); !st) {
    std::fprintf(stderr, "prepare: %s\n", st.error().to_string().c_str());
    return 1;
  }
  while (w.time() < 0.01) {
    if (Status st = w.step(); !st) {
      std::fprintf(stderr, "step: %s\n", st.error().to_string().c_str());
      return 1;
    }
  }
  const double e = w.bodies().velocity[0].z() / 1.0;
  std::printf("restitution %.4f (closed form 0.5717)\n", e);
  return std::abs(e - 0.5717) < 0.01 * 0.5717 ? 0 : 1;
}
