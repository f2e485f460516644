// Grain bonds: the stiff joints that hold the member spheres of a multi-sphere grain (a boulder
// of 2-4 overlapping spheres, scene/boulder_feed.h) together, so that the grain moves as one
// non-spherical body. Real gravels are angular: they jam in a dam's gaps and lock on a deposit's
// surface where a sphere rolls on (docs/validation.md, the deposit's shape).
//
// A bond is the parallel bond of Potyondy & Cundall (2004) that never breaks: between the centres
// of two members, a normal spring on the centre distance (total: the rest length is the distance
// at creation), a shear spring at the bond point and bending and twisting springs on the members'
// relative rotation (incremental, as the tangential contact spring is: the stored force and moment
// are carried into the current bond frame every step). Each has a dashpot of the bond's damping
// ratio on its own pair mass or inertia. The members' spins are thereby locked to the grain's
// turning: without the shear and bending springs a grain would slide down a slope on its members'
// free spins, like balls in a bearing.
//
// Why bonds and not a rigid clump (one body, members as its contact geometry): every stage of the
// step already handles spheres (the neighbour grid, the contact laws, the flow's drag and
// voidage, the structure's inner loop); a bond is one more force on two of them, computed once a
// step like a boulder-boulder contact, so each of those stages stays as it is. The price is a
// stiffness the step must cover; at the stiffness chosen (the contact's) the bond's limit lies
// above the contacts' (critical_step, tests/verification/grain_test.cc).
#pragma once

#include <cstdint>
#include <vector>

#include "sabodem/engine/core/math.h"
#include "sabodem/engine/core/result.h"
#include "sabodem/engine/core/state_archive.h"
#include "sabodem/engine/state/body_store.h"
#include "sabodem/engine/state/grain_shape.h"

namespace sabodem {

struct GrainBondSettings {
  double stiffness_n_per_m = 1.0e6;  // normal and shear; bending and twisting k r^2 / 2
  double damping_ratio = 0.5;        // of every spring, on its pair's mass or inertia
};

class GrainBonds {
 public:
  explicit GrainBonds(GrainBondSettings s = {}) : s_(s) {}
  const GrainBondSettings& settings() const { return s_; }
  bool empty() const { return bonds_.empty(); }
  std::size_t size() const { return bonds_.size(); }

  // Joins bodies with ids a and b (both boulders) at their present distance.
  void add(const BodyStore& bodies, std::uint32_t id_a, std::uint32_t id_b);

  // Adds every bond's force and torque on its two members into force / torque (indexed by body,
  // sized to the store; other entries untouched). Positions at the step, velocities at its half
  // step, as the contacts read them. A bond whose member has left the scene is dropped. Returns
  // the largest relative stretch |L - L0| / L0 seen, which check_stability bounds: a grain torn
  // apart means the step or the stiffness is wrong, never physics.
  double apply(const BodyStore& bodies, double dt, std::vector<Vec3>& force,
               std::vector<Vec3>& torque);

  // Elastic energy stored in the bonds now (the energy budget counts it as the contacts' is).
  double elastic_energy() const;

  // A bound on the explicit integrator's stability limit for a member of mass m, inertia
  // i (a sphere's), radius r, held by `bonds` bonds of rest length l: Gershgorin's bound on the
  // mass-normalised stiffness of the member's six degrees of freedom, every bond's couplings
  // summed at their absolute value, with the largest damping ratio. Never above the true limit.
  double critical_step(double m, double i, double r, double l, int bonds) const;

  // The same bound for the bonds that exist now: the least over their members, each with its own
  // count of bonds (+inf when there are none).
  double critical_step(const BodyStore& bodies) const;

  void save_state(ArchiveWriter& w) const;
  Status load_state(ArchiveReader& r);

 private:
  // the checkpointed state, listed once for both directions (core/state_archive.h)
  template <class Self, class A>
  static void visit(Self& self, A& a);
  struct Bond {
    std::uint32_t a = 0, b = 0;  // stable body ids
    double rest_length = 0.0;
    double radius = 0.0;          // the smaller member's radius: the bending lever
    Vec3 shear = Vec3::Zero();    // spring force on a, in the bond's tangent plane [N]
    Vec3 moment = Vec3::Zero();   // bending + twisting spring moment on a [N m]
    double stretch_energy = 0.0;  // for elastic_energy(): the normal spring's
  };
  GrainBondSettings s_;
  std::vector<Bond> bonds_;
};

}  // namespace sabodem
