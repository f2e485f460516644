// Multi-rate stepping: the structure's inner loop.
//
// The dam's connect springs are stiff and its elements light: their stability limit is ten times
// smaller than the boulders' contacts allow (2.2e-6 against 2.35e-5 s in the paper's case). So
// the frame takes n inner steps of dt/n per outer step dt, and with it everything that must
// follow it to stay stable and accurate: the contacts between boulders and elements, and the
// boulders that have such a contact candidate (those within the skin of the structure: a few
// dozen). All other boulders take one step of dt.
//
// The scheme is sub-cycling with held slow forces (the nodal partition of Belytschko, Yen and
// Mullen 1979, "Mixed methods for time integration"): the forces that do not belong to the inner
// subsystem (gravity, water, applied loads, and the contacts between an inner boulder and the
// boulders around it) are computed once at the start of the outer step and held constant over its
// inner steps, exactly as a one-rate step holds every force over its step; the inner forces
// (connect springs, boulder-element contacts) are recomputed at every inner step. Both groups are
// leapfrog; momentum is conserved exactly (every pair force is applied equal and opposite at one
// instant); a constant force (gravity) is integrated exactly as with one rate. Rejected:
// impulse splitting (r-RESPA), which kicks the fast modes once per outer step and resonates with
// frame modes near multiples of pi / dt (Biesiadecki & Skeel 1993) - the frame has hundreds of
// modes above that; an implicit frame, which would leave the boulder-element contacts explicit at
// the outer step (6 steps per contact on a 2 g element) and damp the frame's response.
//
// Kinematics: the springs are evaluated with the full, large-rotation model at a configuration,
// and from its tangent (connect_springs.h, compute_increment) while the bodies move on from it;
// orientations are turned by the rotation summed since. The tangent is renewed (the bodies
// turned, the springs evaluated in full) as soon as any body of the structure has turned by more
// than kMaxTangentTurn since it was taken: a rigid turn theta of a spring of length L stretches
// its tangent by theta^2 L / 2, 10 picometres at 3e-5 rad for the paper's 26 mm elements. In the
// paper's case a body turns by 1e-7 rad an outer step (1e-3 at the front's impact, when the
// tangent is renewed at every inner step). With one inner step the loop is the one-rate step
// exactly (same functions, the general integrator).
//
// A boulder that joins or leaves the inner set at a neighbour rebuild holds its velocity at the
// other rate's half step; it is moved to the new one with its slow acceleration, v += a (dt -
// dt_inner) / 2 on joining (and the demoted kick in integrate_boulders on leaving), which the
// leapfrog's v(t) = v(t - h/2) + a h/2 makes exact. A boulder joins while it is still a skin away
// from every element, so no inner force acts on it then.
#pragma once

#include <cstdint>
#include <vector>

#include "sabodem/engine/bonds/connect_springs.h"
#include "sabodem/engine/contact/contact_cache.h"
#include "sabodem/engine/contact/contact_solver.h"
#include "sabodem/engine/integrate/integrator.h"
#include "sabodem/engine/state/body_store.h"

namespace sabodem {

struct SubCycleInputs {
  double outer_dt = 0.0;
  int steps = 1;                  // inner steps per outer step
  IntegrationInputs integration;  // its dt is ignored; rotation method, references, work forces
  const std::vector<Plane>* planes = nullptr;
  const ContactLawTable* laws = nullptr;
  const JointTable* joints = nullptr;
  Periodicity periodic;
};

class SubCycler {
 public:
  // After each neighbour rebuild: the boulders with a structure candidate pair step with the
  // structure (with one inner step too: their structure contacts are solved here, on the thread
  // that runs this loop). Marks step_class per body.
  void classify(const BodyStore& bodies, const ContactCache& cache,
                std::vector<StepClass>& step_class);
  // After the step in which demoted boulders took their last kick: they are plain outer ones.
  void settle(std::vector<StepClass>& step_class);

  // One outer step of the structure, its contacts and its boulders. On entry the store's force and
  // torque hold every slow force on those bodies (gravity, loads, water, boulder contacts), and
  // in.integration.body_force the non-contact part (for the work). Fills `loads.element` and the
  // springs' per-spring results from the last inner step, adds to `contacts` and returns the
  // inner bodies' kinetic energy and work.
  //
  // One thread runs it: split over two, a step's 2 us of work per inner step costs more in
  // barriers and in cache lines moving between the cores than it saves (measured: 2 to 3 times
  // slower on the project's 2-core machine); the other threads work on the boulders meanwhile.
  IntegrationStats advance(BodyStore& bodies, ConnectSprings& springs, ContactCache& cache,
                           const SubCycleInputs& in, ContactLoads& loads, ContactStats& contacts);

  const std::vector<std::uint32_t>& inner_boulders() const { return inner_; }
  std::size_t resyncs() const { return resyncs_; }  // full spring evaluations so far
  // Per structure body: the rotation since the tangent, not yet in its orientation (empty when
  // every orientation is current).
  const std::vector<Vec3>& pending_turns() const {
    static const std::vector<Vec3> none;
    return tangent_valid_ ? dtheta_ : none;
  }

  static constexpr double kMaxTangentTurn = 3e-5;  // [rad]

  // Everything the loop carries from one outer step to the next: the inner set and who joined or
  // left it, the motion since the tangent, the held forces (checkpoints).
  void save_state(ArchiveWriter& w) const;
  Status load_state(ArchiveReader& r);

 private:
  // the checkpointed state, listed once for both directions (core/state_archive.h)
  template <class Self, class A>
  static void visit(Self& self, A& a);
  void resync(BodyStore& bodies);

  std::vector<std::uint8_t> inner_by_id_;  // per boulder id: in the inner set since the last build
  std::vector<std::uint32_t> inner_;       // boulders in the inner set, ascending index
  std::vector<std::uint32_t> joined_, demoted_;
  std::vector<std::uint8_t> contact_element_;  // per structure body: a boulder candidate's cylinder
  // per body: the held slow forces, and this inner step's forces from each part
  std::vector<Vec3> held_force_, held_torque_, acc_force_, acc_torque_;
  // structure bodies: motion since the outer step began, and its start
  std::vector<Vec3> dx_, dtheta_, x0_, axis0_;
  std::vector<Mat3> inv_inertia_world_;
  std::vector<std::uint32_t> mobile_;  // structure bodies that move
  std::vector<std::uint8_t> anisotropic_;
  std::vector<Vec3> boulder_dx_, boulder_dtheta_;  // inner boulders' motion over the outer step
  std::vector<Vec3> step_x0_, step_theta0_;        // the structure at the outer step's start
  bool tangent_valid_ = false;
  double max_turn2_ = 0.0;  // the largest squared turn since the tangent
  std::size_t resyncs_ = 0;
  RotationMethod method_ = RotationMethod::kQuaternion;
};

}  // namespace sabodem
