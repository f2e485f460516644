#include "sabodem/engine/world/world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

namespace sabodem {

World::World(WorldSettings settings, ContactLawTable laws)
    : settings_(std::move(settings)),
      laws_(std::move(laws)),
      grains_(settings_.grain_bonds),
      grid_(settings_.broad_phase) {}

void World::add_force_field(std::unique_ptr<BodyForceField> field) {
  fields_.push_back(std::move(field));
}

void World::add_boulder_source(std::unique_ptr<BoulderSource> source) {
  sources_.push_back(std::move(source));
}

Status World::supply_boulders() {
  for (auto& src : sources_) {
    if (src->remaining() == 0) continue;
    supplied_.clear();
    src->emit(bodies_, time_, supplied_);
    for (const BodyDesc& d : supplied_) {
      auto id = bodies_.add(d);
      if (!id) return id.error();
      // the energy budget counts what a boulder brings in as energy put in
      const std::size_t i = bodies_.size() - 1;
      // a grain's member is bonded to each member before it (they follow each other in the store)
      for (std::int32_t k = 1; k <= d.grain_member; ++k)
        grains_.add(bodies_, bodies_.id[i - static_cast<std::size_t>(k)], bodies_.id[i]);
      momentum_supplied_ += bodies_.mass[i] * bodies_.velocity[i];
      const double e = bodies_.kinetic_energy(i);

      kinetic_ += e;
      energy_in_ += e;
    }
    // a new body has no candidate pairs yet: the size check in step() rebuilds the lists
  }
  return {};
}

Status World::bond(std::uint32_t id_a, std::uint32_t id_b) {
  const std::uint32_t ia = bodies_.index_of(id_a), ib = bodies_.index_of(id_b);
  if (ia == UINT32_MAX || ib == UINT32_MAX || ia == ib)
    return Error::invalid("bond", "needs two bodies of the scene");
  if (bodies_.grain[ia] < 0 || bodies_.grain[ia] != bodies_.grain[ib])
    return Error::invalid("bond", "bonds only the members of one grain");
  grains_.add(bodies_, id_a, id_b);
  return {};
}

Status World::prepare() {
  if (!(settings_.broad_phase.skin > 0.0))
    return Error::invalid("numerics.skin_m",
                          "must be > 0, got " + std::to_string(settings_.broad_phase.skin));
  if (!settings_.gravity.allFinite()) return Error::invalid("gravity", "must be finite");
  if (settings_.threads < 0)
    return Error::invalid("numerics.threads",
                          "must be >= 0, got " + std::to_string(settings_.threads));
  grid_ = NeighbourGrid(settings_.broad_phase);
  joints_.build(bodies_);
  evaluator_.prepare(structure_, springs_, bodies_, settings_.gravity);
  contact_loads_.element.assign(bodies_.boulder_begin(), Vec3::Zero());
  contact_loads_.plane.assign(planes_.size(), Vec3::Zero());
  // Boulders a source will add later must be covered by the step chosen now: choose it over a
  // copy of the store with each source's lightest boulder in it.
  TimeStepSettings ts = settings_.time_step;
  ts.grain_bond_critical_s = grains_.critical_step(bodies_);
  for (const auto& src : sources_) {
    const GrainShape g = src->grain();
    if (g.members < 2) continue;
    BodyStore one;
    const BodyDesc d = src->lightest();
    if (auto id = one.add(d); !id) return id.error();
    const double r = d.radius, l = 2.0 * r * (g.aspect_ratio - 1.0);
    ts.grain_bond_critical_s =
        std::min(ts.grain_bond_critical_s,
                 grains_.critical_step(one.mass[0], one.inertia_body[0].x(), r, l, g.members - 1));
  }
  Result<TimeStepReport> rep = Error{ErrorCode::kInternal, "time step not chosen", ""};
  std::size_t expected_boulders = bodies_.size() - bodies_.boulder_begin();
  if (sources_.empty()) {
    rep = choose_time_step(bodies_, planes_, springs_, laws_, ts);
  } else {
    BodyStore with_sources = bodies_;
    // twice: two of the lightest boulders can meet each other
    for (const auto& src : sources_) {
      expected_boulders += src->remaining();
      for (int copy = 0; copy < 2; ++copy) {
        auto id = with_sources.add(src->lightest());
        if (!id) return id.error();
      }
    }
    rep = choose_time_step(with_sources, planes_, springs_, laws_, ts);
  }
  if (!rep) return rep.error();
  report_ = *rep;
  if (settings_.load_cell_filter_hz > 0.0 && evaluator_.has_load_cell()) {
    if (Status s = load_cell_filter_.configure(settings_.load_cell_filter_hz, report_.dt_s); !s)
      return s;
  }
  bodies_.sync_angular_momentum();
  kinetic_ = 0.0;
  for (std::size_t i = 0; i < bodies_.size(); ++i) kinetic_ += bodies_.kinetic_energy(i);
  energy_in_ = kinetic_;
  prepared_ = true;
  // threads: what the settings give, or every core for a scene large enough to share
  int threads = settings_.threads;
  if (threads == 0) {
    const auto wanted = static_cast<int>(
        std::max<std::size_t>(1, (expected_boulders + bodies_.boulder_begin()) / 256));
    threads = std::min(WorkerTeam::cores_available(), wanted);
  }
  team_.reset();
  if (threads > 1) team_ = std::make_unique<WorkerTeam>(threads, WorkerTeam::cores_available());
  thread_results_.assign(static_cast<std::size_t>(threads), ThreadResult{});
  if (Status s = rebuild_neighbours(); !s) return s;
  // a scene may start with overlaps: their elastic energy is energy put in
  const ContactInputs in{planes_, laws_, joints_, settings_.periodic, report_.dt_s};
  energy_in_ += contact_elastic_energy(bodies_, cache_, in);
  return {};
}

Status World::rebuild_neighbours() {
  cache_.save_history(bodies_);
  if (settings_.remove_outside) {
    for (std::size_t i = bodies_.size(); i-- > bodies_.boulder_begin();) {
      if (settings_.domain.contains(bodies_.position[i])) continue;
      // a grain counts once, with its first member
      const bool counts = bodies_.grain[i] < 0 || bodies_.grain[i] == std::int32_t(bodies_.id[i]);
      if (counts)
        ++(bodies_.position[i].x() > settings_.domain.hi.x() ? removed_downstream_
                                                             : removed_other_);
      momentum_removed_ += bodies_.mass[i] * bodies_.velocity[i];
      bodies_.remove_boulder(i);
    }
  }
  if (Status s = grid_.build(bodies_, planes_, settings_.periodic, laws_, cache_); !s) return s;
  cache_.restore_history(bodies_);
  prepare_coefficients(bodies_, planes_, laws_, cache_);
  sub_cycler_.classify(bodies_, cache_, step_class_);
  inner_.assign(bodies_.size(), 0);
  for (std::uint32_t i : sub_cycler_.inner_boulders()) inner_[i] = 1;
  split_work();
  rebuild_due_ = false;
  return {};
}

void World::split_work() {
  // The thread that also runs the structure's loop takes fewer boulders: the loop's time over the
  // time of a unit of boulder work (a body or a pair), both as measured over the last steps. The
  // split decides only who computes what, never a result, so it may follow the clock. Before any
  // measurement: a spring or element pair about three units an inner step, a body one.
  const std::size_t b0 = bodies_.boulder_begin(), n = bodies_.size();
  double structure_work =
      report_.inner_steps *
      (3.0 * static_cast<double>(springs_.size() + cache_.size(PairKind::kBoulderCylinder) +
                                 cache_.size(PairKind::kBoulderNode)) +
       static_cast<double>(b0 + sub_cycler_.inner_boulders().size()));
  if (unit_s_ > 0.0) structure_work = structure_s_ / unit_s_;
  std::vector<double> extra(static_cast<std::size_t>(threads()), 0.0);
  extra[0] = structure_work;
  partition_.build(cache_, b0, n, inner_, threads(), extra);
  contact_loads_.plane_blocks.assign((partition_.blocks() + 1) * planes_.size(), Vec3::Zero());
  block_energy_.assign(partition_.blocks(), 0.0);
  block_work_.assign(partition_.blocks(), 0.0);
}

template <class Self, class A>
void World::visit(Self& self, A& a) {
  a.section("world");
  // what the case fixes: a checkpoint of another scene or step is refused on reading
  a.same(self.report_.dt_s, "the time step");
  a.same(self.report_.inner_steps, "the inner step count");
  a.template same<std::uint64_t>(self.planes_.size(), "the number of planes");
  a.template same<std::uint64_t>(self.fields_.size(), "the number of force fields");
  a.template same<std::uint64_t>(self.sources_.size(), "the number of boulder sources");
  a.state(self.bodies_);
  a.state(self.cache_);
  a.state(self.grid_);
  a.state(self.sub_cycler_);
  a.state(self.springs_);
  a.state(self.grains_);
  for (auto& f : self.fields_) a.state(*f);
  for (auto& s : self.sources_) a.state(*s);
  a.section("run");
  a.io(self.step_class_, "the step classes");
  a.io(self.inner_, "the inner set");
  a.io(self.contact_loads_.element, "the element loads");
  a.io(self.contact_loads_.plane, "the plane loads");
  a.io(self.body_force_, "the body forces");
  a.io(self.body_torque_, "the body torques");
  a.io(self.structure_stats_, "the structure's tallies");
  a.io(self.structure_contacts_, "the structure's contacts");
  a.io(self.rebuild_due_, "the rebuild flag");
  a.io(self.time_, "the time");
  a.io(self.steps_, "the step count");
  a.io(self.energy_in_, "the energy put in");
  a.io(self.kinetic_, "the kinetic energy");
  a.io(self.last_max_overlap_, "the overlap");
  a.io(self.last_worst_body_, "the overlap's body");
  a.template io_as<std::uint64_t>(self.last_touching_, "the contact count");
  a.template io_as<std::uint64_t>(self.last_structure_touching_, "the structure's contact count");
  a.template io_as<std::uint64_t>(self.removed_downstream_, "the boulders removed downstream");
  a.template io_as<std::uint64_t>(self.removed_other_, "the boulders removed elsewhere");
  a.io(self.momentum_supplied_, "the momentum supplied");
  a.io(self.momentum_removed_, "the momentum removed");
  a.state(self.load_cell_filter_);
  a.section("end");
}

void World::save_state(ArchiveWriter& w) const {
  visit(*this, w);
}

Status World::load_state(ArchiveReader& r) {
  if (!prepared_)
    return Error{ErrorCode::kInternal, "World::load_state before prepare()", "checkpoint"};
  visit(*this, r);
  Status st = r.status();
  if (st && !r.done())
    st = Error{ErrorCode::kInvalidArgument, "checkpoint: bytes after the end", "checkpoint"};
  const std::size_t n = bodies_.size();
  if (st &&
      (step_class_.size() != n || inner_.size() != n || grid_.reference_positions().size() != n ||
       contact_loads_.element.size() != bodies_.boulder_begin() ||
       contact_loads_.plane.size() != planes_.size()))
    st = Error{ErrorCode::kInvalidArgument,
               "checkpoint: per-body state of different lengths (" + std::to_string(n) + " bodies)",
               "checkpoint"};
  if (!st) {
    // half a world is worse than none: the caller must not step it
    prepared_ = false;
    return st;
  }
  split_work();
  restored_ = true;
  return {};
}

double World::crossing_fraction() const {
  const std::size_t pairs = cache_.size(PairKind::kBoulderBoulder);
  return pairs > 0 ? static_cast<double>(partition_.crossing_pairs()) / pairs : 0.0;
}

void World::body_forces(std::size_t begin, std::size_t end, std::size_t slot, double dt) {
  const Vec3 g = settings_.gravity;
  for (std::size_t i = begin; i < end; ++i) {
    bodies_.force[i] = bodies_.mass[i] * g + bodies_.external_force[i];
    bodies_.torque[i] = bodies_.external_torque[i];
  }
  for (auto& f : fields_) f->apply(bodies_, time_, dt, begin, end, slot);
  // kept apart: the energy budget counts the work of these forces
  std::copy(bodies_.force.begin() + static_cast<std::ptrdiff_t>(begin),
            bodies_.force.begin() + static_cast<std::ptrdiff_t>(end),
            body_force_.begin() + static_cast<std::ptrdiff_t>(begin));
  std::copy(bodies_.torque.begin() + static_cast<std::ptrdiff_t>(begin),
            bodies_.torque.begin() + static_cast<std::ptrdiff_t>(end),
            body_torque_.begin() + static_cast<std::ptrdiff_t>(begin));
  // the grains' bonds are internal: added after the copy, so the budget counts no work of theirs
  if (!grains_.empty())
    for (std::size_t i = std::max(begin, bodies_.boulder_begin()); i < end; ++i) {
      bodies_.force[i] += bond_force_[i];
      bodies_.torque[i] += bond_torque_[i];
    }
}

// One thread's part of a step. Forces: thread 0 first takes the inner set (the boulders near the
// structure: their body forces and contacts) and steps it with the structure through the inner
// loop; then every thread takes the body forces and contacts of its own boulders. After the
// barrier every thread adds the inner set's forces on its boulders and integrates them.
void World::thread_step(int t, double dt) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  ThreadResult& r = thread_results_[static_cast<std::size_t>(t)];
  ThreadShare& share = partition_.share(t);
  const std::size_t b0 = bodies_.boulder_begin();
  const ContactInputs in{planes_, laws_, joints_, settings_.periodic, dt};
  IntegrationInputs ii;
  ii.dt = dt;
  ii.method = settings_.rotation;
  ii.periodic = settings_.periodic;
  ii.boulder_orientation = settings_.boulder_orientation;
  ii.body_force = &body_force_;
  ii.body_torque = &body_torque_;
  ii.reference_position = &grid_.reference_positions();
  ii.reference_axis = &grid_.reference_axes();
  ii.rebuild_distance = 0.5 * settings_.broad_phase.skin;

  auto t1 = t0;
  if (t == 0) {
    for (std::uint32_t i : sub_cycler_.inner_boulders())
      body_forces(i, i + 1, partition_.inner_slot(), dt);
    structure_contacts_ =
        solve_inner_boulder_contacts(bodies_, cache_, in, partition_, inner_, contact_loads_);
    body_forces(0, b0, partition_.inner_slot() + 1, dt);
    SubCycleInputs si;
    si.outer_dt = dt;
    si.steps = report_.inner_steps;
    si.integration = ii;
    si.planes = &planes_;
    si.laws = &laws_;
    si.joints = &joints_;
    si.periodic = settings_.periodic;
    structure_stats_ =
        sub_cycler_.advance(bodies_, springs_, cache_, si, contact_loads_, structure_contacts_);
    t1 = Clock::now();
  }
  // this thread's boulders, the inner set's left out
  for (std::size_t k0 = share.begin; k0 < share.end;) {
    const std::size_t block = partition_.block_of(k0);
    const std::size_t k1 = std::min<std::size_t>(share.end, b0 + (block + 1) * kBlock);
    std::size_t from = k0;
    for (std::size_t i = k0; i < k1; ++i) {
      if (!inner_[i]) continue;
      if (i > from) body_forces(from, i, block, dt);
      from = i + 1;
    }
    if (k1 > from) body_forces(from, k1, block, dt);
    k0 = k1;
  }
  r.contacts =
      solve_boulder_contacts(bodies_, cache_, in, share, partition_, inner_, contact_loads_);
  const auto t_range = Clock::now();
  r.range_s = std::chrono::duration<double>(t_range - t1).count();
  if (team_) team_->barrier();
  const auto t2 = Clock::now();
  commit_crossing_histories(cache_, share);
  apply_partner_forces(bodies_, partition_, share);
  const auto t_int = Clock::now();
  r.integration = integrate_boulders(bodies_, ii, share.begin, share.end, step_class_,
                                     report_.inner_dt_s, kBlock, block_energy_, block_work_);
  r.range_s += std::chrono::duration<double>(Clock::now() - t_int).count();
  if (t == 0) {
    const auto t3 = Clock::now();
    r.structure_s = std::chrono::duration<double>(t1 - t0).count();
    r.forces_s = std::chrono::duration<double>(t2 - t1).count();
    r.integrate_s = std::chrono::duration<double>(t3 - t2).count();
  }
}

Status World::step() {
  if (!prepared_) return Error{ErrorCode::kInternal, "World::step before prepare()", ""};
  const double dt = report_.dt_s;
  {
    StageProfile::Scope scope(profile_, Stage::kNeighbours);
    if (!sources_.empty()) {
      if (Status s = supply_boulders(); !s) return s;
    }
    // the integrate pass of the previous step tracked how far bodies moved since the last build
    if (rebuild_due_ || grid_.reference_positions().size() != bodies_.size()) {
      if (Status s = rebuild_neighbours(); !s) return s;
    }
  }
  const std::size_t n = bodies_.size();
  body_force_.resize(n);
  body_torque_.resize(n);
  const auto t0 = std::chrono::steady_clock::now();
  if (!grains_.empty()) {  // one pass, before the threads: every bond once, in a fixed order
    bond_force_.assign(n, Vec3::Zero());
    bond_torque_.assign(n, Vec3::Zero());
    last_bond_stretch_ = grains_.apply(bodies_, dt, bond_force_, bond_torque_);
  }
  for (auto& f : fields_) f->begin_step(bodies_, time_, dt, partition_.inner_slot() + 2);
  if (team_) {
    team_->run([&](int t) { thread_step(t, dt); });
  } else {
    thread_step(0, dt);
  }
  for (auto& f : fields_) f->end_step();
  const ThreadResult& lead = thread_results_[0];
  const double lead_s = lead.forces_s + lead.structure_s + lead.integrate_s;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // the lead thread's view, its start-up share booked to the forces
  profile_.add(Stage::kForces, lead.forces_s + (wall - lead_s));
  profile_.add(Stage::kStructure, lead.structure_s);
  profile_.add(Stage::kIntegrate, lead.integrate_s);
  if (team_) {  // what the load balance of the next rebuild goes by (exponential averages)
    double range_s = 0.0, units = 0.0;
    for (int t = 0; t < team_->size(); ++t) {
      range_s += thread_results_[static_cast<std::size_t>(t)].range_s;
      units += partition_.share(t).work;
    }
    constexpr double kWeight = 0.02;
    structure_s_ += kWeight * (lead.structure_s - structure_s_);
    if (units > 0.0)
      unit_s_ = unit_s_ > 0.0 ? unit_s_ + kWeight * (range_s / units - unit_s_) : range_s / units;
  }

  // combine in a fixed order: the same totals for any thread count
  ContactStats cs = structure_contacts_;
  IntegrationStats is = structure_stats_;
  for (const ThreadResult& r : thread_results_) {
    merge(cs, r.contacts);
    is.rebuild_due = is.rebuild_due || r.integration.rebuild_due;
    if (r.integration.non_finite) is.note_non_finite(r.integration.non_finite_body);
  }
  for (std::size_t k = 0; k < block_energy_.size(); ++k) {
    is.kinetic_energy += block_energy_[k];
    is.work += block_work_[k];
  }
  contact_loads_.sum_plane_blocks(planes_.size());
  sub_cycler_.settle(step_class_);
  last_max_overlap_ = cs.max_overlap_ratio;
  last_worst_body_ = cs.worst_body;
  last_touching_ = cs.touching;
  last_structure_touching_ = cs.structure_touching;
  last_peak_normal_force_ = cs.peak_normal_force;
  kinetic_ = is.kinetic_energy;
  energy_in_ += is.work;
  rebuild_due_ = is.rebuild_due;
  time_ = static_cast<double>(++steps_) * dt;
  {
    StageProfile::Scope scope(profile_, Stage::kObserve);
    if (Status s = check_stability(is); !s) return s;
    // the logger's channel sees every step (a sampled ringing would alias)
    if (load_cell_filter_.enabled())
      load_cell_filter_.update(evaluator_.load_cell_n(structure_, springs_));
  }
  return {};
}

Status World::check_stability(const IntegrationStats& is) const {
  auto fail = [&](const std::string& cause, const std::string& detail) {
    std::ostringstream os;
    os.precision(4);
    os << cause << " at step " << steps_ << " (t = " << time_ << " s): " << detail << "; time step "
       << report_.dt_s << " s, stability limit " << report_.critical_s << " s ("
       << report_.limited_by << ")";
    if (report_.inner_steps > 1)
      os << "; the structure's inner step " << report_.inner_dt_s << " s (" << report_.inner_steps
         << " per step), its stability limit " << report_.inner_critical_s << " s ("
         << report_.inner_limited_by << ")";
    return Status(Error{ErrorCode::kInstability, os.str(), ""});
  };
  if (is.non_finite) {
    std::ostringstream os;
    os << "body " << bodies_.id[is.non_finite_body] << " has a non-finite position or velocity";
    return fail("NaN", os.str());
  }
  if (last_bond_stretch_ > settings_.max_bond_stretch) {
    std::ostringstream os;
    os.precision(3);
    os << "a grain's bond is stretched by " << last_bond_stretch_ << " of its length (limit "
       << settings_.max_bond_stretch << ")";
    return fail("grain torn", os.str());
  }
  if (last_max_overlap_ > settings_.stability.max_overlap_fraction) {
    std::ostringstream os;
    os.precision(3);
    os << "boulder " << bodies_.id[last_worst_body_] << " overlaps by " << last_max_overlap_
       << " of its radius (limit " << settings_.stability.max_overlap_fraction << ")";
    return fail("overlap", os.str());
  }
  const double budget =
      settings_.stability.energy_budget_factor * energy_in_ + settings_.stability.energy_floor_j;
  if (kinetic_ > budget) {
    std::ostringstream os;
    os.precision(4);
    os << "kinetic energy " << kinetic_ << " J exceeds " << settings_.stability.energy_budget_factor
       << " x the " << energy_in_ << " J put in by initial motion, gravity, water and loads";
    return fail("energy runaway", os.str());
  }
  return {};
}

Sample World::sample() const {
  Sample s;
  s.time_s = time_;
  s.step = steps_;
  s.kinetic_energy_j = kinetic_;
  s.boulders = bodies_.size() - bodies_.boulder_begin();
  s.removed_downstream = removed_downstream_;
  s.removed_other = removed_other_;
  s.contacts = last_touching_;
  s.structure_contacts = last_structure_touching_;
  if (!structure_.empty()) {
    s.has_loads = true;
    evaluator_.evaluate(structure_, bodies_, springs_, contact_loads_.element, s.loads);
    s.loads.has_load_cell_filtered = load_cell_filter_.enabled();
    s.loads.load_cell_filtered_n = load_cell_filter_.value();
    s.loads.load_cell_step_peak_n = load_cell_filter_.input_peak();
  }
  return s;
}

Snapshot World::snapshot() const {
  Snapshot s;
  s.time_s = time_;
  s.step = steps_;
  const std::size_t n = bodies_.size();
  std::vector<ElementLoad> element;
  if (!structure_.empty())
    element = element_loads(structure_, bodies_, springs_, contact_loads_.element);
  for (std::size_t i = 0; i < n; ++i) {
    if (bodies_.kind[i] == BodyKind::kAnchor) continue;
    if (bodies_.kind[i] == BodyKind::kStructure)
      s.element.push_back(i < element.size() ? element[i] : ElementLoad{});
    s.id.push_back(bodies_.id[i]);
    s.kind.push_back(static_cast<std::uint8_t>(bodies_.kind[i]));
    s.shape.push_back(static_cast<std::uint8_t>(bodies_.shape[i]));
    s.position.push_back(bodies_.position[i]);
    s.velocity.push_back(bodies_.velocity[i]);
    s.angular_velocity.push_back(bodies_.angular_velocity[i]);
    s.axis.push_back(bodies_.axis[i]);
    s.radius.push_back(bodies_.radius[i]);
    s.half_length.push_back(bodies_.half_length[i]);
    s.force.push_back(bodies_.force[i]);
  }
  return s;
}

Status World::run(const RunOptions& o, Observer* obs) {
  if (!prepared_) {
    if (Status s = prepare(); !s) {
      if (obs) obs->on_finish(s);
      return s;
    }
  }
  const double dt = report_.dt_s;
  const auto every = [dt](double interval) -> std::int64_t {
    if (!(interval > 0.0)) return 0;
    return std::max<std::int64_t>(1, std::llround(interval / dt));
  };
  const std::int64_t sample_every = every(o.sample_interval_s);
  const std::int64_t snapshot_every = every(o.snapshot_interval_s);
  const std::int64_t checkpoint_every = every(o.checkpoint_interval_s);
  const std::int64_t end_step = std::llround(o.end_time_s / dt);
  const auto t0 = std::chrono::steady_clock::now();

  auto emit = [&]() {
    if (!obs) return;
    StageProfile::Scope scope(profile_, Stage::kObserve);
    if (sample_every > 0 && steps_ % sample_every == 0) obs->on_sample(sample());
    if (snapshot_every > 0 && steps_ % snapshot_every == 0) obs->on_snapshot(snapshot());
  };
  if (steps_ == 0 && !restored_) emit();  // a restored world's observer has had that sample
  Status status;
  while (steps_ < end_step) {
    if (o.cancel && o.cancel->load(std::memory_order_relaxed)) {
      status = Error{ErrorCode::kCancelled, "cancelled at t = " + std::to_string(time_) + " s", ""};
      break;
    }
    if (o.max_steps > 0 && steps_ >= o.max_steps) {
      status = Error{ErrorCode::kLimitExceeded,
                     "step limit " + std::to_string(o.max_steps) + " reached", "numerics"};
      break;
    }
    if (Status s = step(); !s) {
      status = s;
      break;
    }
    emit();
    if (obs && checkpoint_every > 0 && steps_ % checkpoint_every == 0 && steps_ < end_step)
      obs->on_checkpoint(*this);
    if (o.max_wall_s > 0.0 && steps_ % 256 == 0) {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (wall > o.max_wall_s) {
        status = Error{ErrorCode::kLimitExceeded,
                       "wall-time limit " + std::to_string(o.max_wall_s) + " s reached", ""};
        break;
      }
    }
  }
  // a run always ends with a sample, whatever the interval
  if (status.ok() && obs && sample_every > 0 && steps_ % sample_every != 0) {
    StageProfile::Scope scope(profile_, Stage::kObserve);
    obs->on_sample(sample());
  }
  if (obs) obs->on_finish(status);
  return status;
}

}  // namespace sabodem
