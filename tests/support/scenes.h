// Small scenes the tests build by hand.
#pragma once

#include <memory>

#include "sabodem/engine/world/world.h"

namespace sabodem::testing {

inline ContactParams frictionless(double kn = 1e6, double h = 0.0) {
  ContactParams p;
  p.normal_stiffness = kn;
  p.tangential_stiffness = 0.0;
  p.normal_damping_ratio = h;
  p.tangential_damping_ratio = 0.0;
  p.friction = 0.0;
  return p;
}

inline WorldSettings settings(const Vec3& gravity, double dt, double skin = 0.002) {
  WorldSettings s;
  s.gravity = gravity;
  s.time_step.fixed_s = dt;
  s.broad_phase.skin = skin;
  return s;
}

inline std::uint32_t add_sphere(World& w, const Vec3& x, double r, const Vec3& v = Vec3::Zero(),
                                double density = 2600.0, const Vec3& spin = Vec3::Zero()) {
  BodyDesc d;
  d.shape = Shape::kSphere;
  d.kind = BodyKind::kBoulder;
  d.position = x;
  d.velocity = v;
  d.angular_velocity = spin;
  d.radius = r;
  d.density = density;
  return w.bodies().add(d).value();
}

// A cylinder whose axis is the unit vector `axis`.
inline std::uint32_t add_cylinder(World& w, const Vec3& centre, const Vec3& axis, double r,
                                  double half_length, bool fixed, double density = 7850.0) {
  BodyDesc d;
  d.shape = Shape::kCylinder;
  d.kind = BodyKind::kStructure;
  d.position = centre;
  d.orientation = Quat::FromTwoVectors(Vec3::UnitX(), axis.normalized());
  d.radius = r;
  d.half_length = half_length;
  d.fixed = fixed;
  d.density = density;
  return w.bodies().add(d).value();
}

// Records every sample; the tests read the histories afterwards.
class Recorder : public Observer {
 public:
  void on_sample(const Sample& s) override { samples.push_back(s); }
  void on_snapshot(const Snapshot& s) override { snapshots.push_back(s); }
  std::vector<Sample> samples;
  std::vector<Snapshot> snapshots;
};

}  // namespace sabodem::testing
