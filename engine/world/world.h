// The world owns a scene (bodies, planes, connect springs, force fields, structure metadata) and
// advances it. One step, always in this order (docs/architecture.md):
//   0. supply      boulder sources (an inlet feed) add the boulders due by now
//   1. neighbours  rebuild the candidate pair lists if some body moved half the skin
//                  (carrying the spring history over; boulders that left the domain are dropped;
//                  boulders sorted by cell and shared among the threads)
//   2. forces      body forces (gravity, applied loads, water) and the boulders' own contacts,
//                  every thread for its share of the boulders
//   3. structure   the frame's inner loop: connect springs, boulder-element contacts and the
//                  boulders near the structure, on the inner step (world/sub_cycler.h)
//   4. integrate   leapfrog for the other boulders, beside the structure's loop
//   5. observe     instability checks (NaN, energy budget, overlap)
// Samples, snapshots and checkpoints (save_state) are emitted by run() between steps.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "sabodem/engine/bonds/connect_springs.h"
#include "sabodem/engine/bonds/grain_bonds.h"
#include "sabodem/engine/broad_phase/neighbour_grid.h"
#include "sabodem/engine/contact/contact_cache.h"
#include "sabodem/engine/contact/contact_law_table.h"
#include "sabodem/engine/contact/contact_solver.h"
#include "sabodem/engine/contact/pair_partition.h"
#include "sabodem/engine/integrate/integrator.h"
#include "sabodem/engine/narrow_phase/joint_table.h"
#include "sabodem/engine/observe/load_cell_filter.h"
#include "sabodem/engine/observe/load_evaluator.h"
#include "sabodem/engine/observe/observer.h"
#include "sabodem/engine/observe/stage_profile.h"
#include "sabodem/engine/state/body_force_field.h"
#include "sabodem/engine/state/body_store.h"
#include "sabodem/engine/state/boulder_source.h"
#include "sabodem/engine/state/periodicity.h"
#include "sabodem/engine/state/plane.h"
#include "sabodem/engine/state/structure.h"
#include "sabodem/engine/timestep/time_step.h"
#include "sabodem/engine/world/sub_cycler.h"
#include "sabodem/engine/world/worker_team.h"

namespace sabodem {

struct StabilitySettings {
  double max_overlap_fraction = 0.25;  // of the smaller radius of a touching pair
  // Kinetic energy may not exceed this factor times the energy put in (initial kinetic energy plus
  // the positive work of gravity, water and applied loads). Contacts and springs only store or
  // dissipate energy, so a larger kinetic energy can only come from the integrator.
  double energy_budget_factor = 2.0;
  double energy_floor_j = 1e-6;
};

struct Aabb {
  Vec3 lo = Vec3::Constant(-1e300);
  Vec3 hi = Vec3::Constant(1e300);
  bool contains(const Vec3& x) const {
    return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
  }
};

struct WorldSettings {
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);
  RotationMethod rotation = RotationMethod::kQuaternion;
  BroadPhaseSettings broad_phase;
  TimeStepSettings time_step;
  StabilitySettings stability;
  Periodicity periodic;
  // Integrate boulders' orientation (spheres: it enters no force; only output wants it).
  bool boulder_orientation = false;
  // Threads for a step. 0: as many as the cores this process may run on, fewer for a small scene
  // (a quarter-thousand boulders per thread). The state after any step is bitwise the same for
  // every thread count (Determinism.* in tests/verification).
  int threads = 0;
  // Boulders whose centre leaves this box are removed at the next neighbour rebuild (outflow);
  // leaving through hi.x counts as "downstream".
  bool remove_outside = false;
  Aabb domain;
  // The load cell as a logger records it (load_cell_filter.h): a low-pass at this cutoff run
  // every step on the load-cell force of a hung dam; 0, or no load cell: none.
  double load_cell_filter_hz = 0.0;
  // the bonds that hold multi-sphere grains together (a source's GrainShape)
  GrainBondSettings grain_bonds;
  // a grain stretched by more than this share of a bond's length stops the run: the bonds are
  // stiff enough that only an unstable step tears a grain
  double max_bond_stretch = 0.1;
};

struct RunOptions {
  double end_time_s = 0.0;
  double sample_interval_s = 0.01;
  double snapshot_interval_s = 0.0;  // 0: no snapshots
  const std::atomic<bool>* cancel = nullptr;
  std::int64_t max_steps = 0;  // 0: no limit
  double max_wall_s = 0.0;     // 0: no limit
  // Every this many seconds of simulated time (at the step nearest each multiple) the observer's
  // on_checkpoint is called after the step's sample; 0: never.
  double checkpoint_interval_s = 0.0;
};

class World {
 public:
  explicit World(WorldSettings settings = {}, ContactLawTable laws = ContactLawTable());

  BodyStore& bodies() { return bodies_; }
  const BodyStore& bodies() const { return bodies_; }
  std::vector<Plane>& planes() { return planes_; }
  const std::vector<Plane>& planes() const { return planes_; }
  ConnectSprings& springs() { return springs_; }
  const ConnectSprings& springs() const { return springs_; }
  const GrainBonds& grain_bonds() const { return grains_; }
  // Before prepare(): bonds boulders with ids a and b into one grain at their present distance
  // (a source's grains are bonded as they come). Both must be members of one grain
  // (BodyDesc::grain_member), which keeps them from touching each other.
  Status bond(std::uint32_t id_a, std::uint32_t id_b);
  Structure& structure() { return structure_; }
  const Structure& structure() const { return structure_; }
  ContactLawTable& laws() { return laws_; }
  const WorldSettings& settings() const { return settings_; }
  void add_force_field(std::unique_ptr<BodyForceField> field);
  // before prepare(): the time step then also covers the source's lightest boulder
  void add_boulder_source(std::unique_ptr<BoulderSource> source);
  const std::vector<std::unique_ptr<BoulderSource>>& boulder_sources() const { return sources_; }

  // Call once the scene is built: builds the joint table, chooses and checks the time step.
  Status prepare();
  Status step();
  // Steps until end_time_s (or a limit, or cancellation), emitting samples and snapshots.
  Status run(const RunOptions& options, Observer* observer);

  Sample sample() const;
  Snapshot snapshot() const;

  // Checkpoints. The dynamic state between two steps: bodies, contact lists and histories, the
  // neighbour grid's reference, the structure loop, the force fields' and sources' state and
  // the run's tallies. load_state needs a world built from the same case and prepared (the
  // static parts, the time step, the joint table are the case's); after it, the run goes on
  // bitwise as it would have from that step, with any thread count (CheckpointTest.*). The bytes
  // are this build's own (core/state_archive.h).
  void save_state(ArchiveWriter& w) const;
  Status load_state(ArchiveReader& r);

  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  double dt() const { return report_.dt_s; }
  const TimeStepReport& time_step() const { return report_; }
  const StageProfile& profile() const { return profile_; }
  StageProfile& profile() { return profile_; }
  std::size_t neighbour_builds() const { return grid_.builds(); }
  int threads() const { return team_ ? team_->size() : 1; }
  // the share of the boulder pairs two threads both compute (0 with one thread)
  double crossing_fraction() const;
  std::size_t inner_boulders() const { return sub_cycler_.inner_boulders().size(); }
  // elastic energy stored in the contacts touching now
  double contact_energy() const {
    const ContactInputs in{planes_, laws_, joints_, settings_.periodic, report_.dt_s};
    return contact_elastic_energy(bodies_, cache_, in);
  }
  // elastic energy of the connect springs now (for energy checks)
  double spring_energy() const {
    return springs_.elastic_energy(bodies_, sub_cycler_.pending_turns());
  }
  // full (large-rotation) evaluations of the frame's springs so far (world/sub_cycler.h)
  std::size_t tangent_renewals() const { return sub_cycler_.resyncs(); }
  const ContactCache& contacts() const { return cache_; }
  const ContactLoads& contact_loads() const { return contact_loads_; }
  // the largest contact force of the last step (ContactResponse::peak_normal_force; 0 before the
  // first step and after a restore)
  double peak_normal_force() const { return last_peak_normal_force_; }
  double energy_input() const { return energy_in_; }
  double kinetic_energy() const { return kinetic_; }
  std::size_t removed_downstream() const { return removed_downstream_; }
  std::size_t removed_other() const { return removed_other_; }
  // Momentum boulders brought in (sources) and took out (removal), summed over the run: the
  // boulders' momentum balance is sum F = dP/dt - supplied rate + removed rate.
  const Vec3& momentum_supplied() const { return momentum_supplied_; }
  const Vec3& momentum_removed() const { return momentum_removed_; }

 private:
  // the checkpointed state, listed once for both directions (core/state_archive.h)
  template <class Self, class A>
  static void visit(Self& self, A& a);
  Status rebuild_neighbours();
  // Shares the boulders among the threads and sizes the per-block buffers (after a rebuild or a
  // restore): decides only who computes what.
  void split_work();
  Status supply_boulders();
  Status check_stability(const IntegrationStats& is) const;
  void thread_step(int t, double dt);
  void body_forces(std::size_t begin, std::size_t end, std::size_t slot, double dt);

  WorldSettings settings_;
  ContactLawTable laws_;
  BodyStore bodies_;
  std::vector<Plane> planes_;
  ConnectSprings springs_;
  GrainBonds grains_;
  std::vector<Vec3> bond_force_, bond_torque_;  // scratch: this step's grain bond forces
  double last_bond_stretch_ = 0.0;
  Structure structure_;
  std::vector<std::unique_ptr<BodyForceField>> fields_;
  std::vector<std::unique_ptr<BoulderSource>> sources_;
  std::vector<BodyDesc> supplied_;  // scratch for the supply stage

  JointTable joints_;
  LoadEvaluator evaluator_;
  LoadCellFilter load_cell_filter_;
  NeighbourGrid grid_;
  ContactCache cache_;
  PairPartition partition_;
  SubCycler sub_cycler_;
  TimeStepReport report_;
  StageProfile profile_;
  ContactLoads contact_loads_;
  std::vector<Vec3> body_force_, body_torque_;  // scratch: this step's non-contact forces
  std::vector<StepClass> step_class_;           // per body: which rate it steps on
  std::vector<std::uint8_t> inner_;             // per body: 1 for the inner set's boulders
  std::vector<double> block_energy_, block_work_;
  // per thread: what its part of the step found
  struct ThreadResult {
    ContactStats contacts;
    IntegrationStats integration;
    double forces_s = 0.0, structure_s = 0.0, integrate_s = 0.0;
    double range_s = 0.0;  // its own boulders' forces and integration, without waiting
  };
  double structure_s_ = 0.0, unit_s_ = 0.0;  // measured: the structure's loop, a unit of work
  std::vector<ThreadResult> thread_results_;
  IntegrationStats structure_stats_;
  ContactStats structure_contacts_;
  std::unique_ptr<WorkerTeam> team_;
  bool prepared_ = false;
  bool restored_ = false;  // load_state: the run goes on from a checkpoint
  bool rebuild_due_ = true;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  double energy_in_ = 0.0;
  double kinetic_ = 0.0;
  double last_max_overlap_ = 0.0;
  std::uint32_t last_worst_body_ = 0;
  std::size_t last_touching_ = 0;
  std::size_t last_structure_touching_ = 0;
  double last_peak_normal_force_ = 0.0;
  std::size_t removed_downstream_ = 0;
  std::size_t removed_other_ = 0;
  Vec3 momentum_supplied_ = Vec3::Zero();
  Vec3 momentum_removed_ = Vec3::Zero();
};

}  // namespace sabodem
