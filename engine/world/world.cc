#include "engine/world/world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace sabodem {

World::World(WorldSettings settings, ContactLawTable laws)
    : settings_(std::move(settings)), laws_(std::move(laws)), grid_(settings_.broad_phase) {}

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
      momentum_supplied_ += bodies_.mass[i] * bodies_.velocity[i];
      const double e = bodies_.kinetic_energy(i);

      kinetic_ += e;
      energy_in_ += e;
    }
    // a new body has no candidate pairs yet: the size check in step() rebuilds the lists
  }
  return {};
}

Status World::prepare() {
  if (!(settings_.broad_phase.skin > 0.0))
    return Error::invalid("numerics.skin_m",
                          "must be > 0, got " + std::to_string(settings_.broad_phase.skin));
  if (!settings_.gravity.allFinite()) return Error::invalid("gravity", "must be finite");
  grid_ = NeighbourGrid(settings_.broad_phase);
  joints_.build(bodies_);
  evaluator_.prepare(structure_, springs_, bodies_, settings_.gravity);
  contact_loads_.element.assign(bodies_.boulder_begin(), Vec3::Zero());
  contact_loads_.plane.assign(planes_.size(), Vec3::Zero());
  // Boulders a source will add later must be covered by the step chosen now: choose it over a
  // copy of the store with each source's lightest boulder in it.
  Result<TimeStepReport> rep = Error{ErrorCode::kInternal, "time step not chosen", ""};
  if (sources_.empty()) {
    rep = choose_time_step(bodies_, planes_, springs_, laws_, settings_.time_step);
  } else {
    BodyStore with_sources = bodies_;
    // twice: two of the lightest boulders can meet each other
    for (const auto& src : sources_)
      for (int copy = 0; copy < 2; ++copy) {
        auto id = with_sources.add(src->lightest());
        if (!id) return id.error();
      }

    rep = choose_time_step(with_sources, planes_, springs_, laws_, settings_.time_step);
  }
  if (!rep) return rep.error();
  report_ = *rep;
  bodies_.sync_angular_momentum();
  kinetic_ = 0.0;
  for (std::size_t i = 0; i < bodies_.size(); ++i) kinetic_ += bodies_.kinetic_energy(i);
  energy_in_ = kinetic_;
  prepared_ = true;
  // two threads pay off when both halves of a step have work: a structure and boulders
  const bool both = bodies_.boulder_begin() > 0 &&
                    (bodies_.size() > bodies_.boulder_begin() || !sources_.empty());
  const int threads = settings_.threads > 0
                          ? settings_.threads
                          : (std::thread::hardware_concurrency() >= 2 && both ? 2 : 1);
  team_.reset();
  if (threads >= 2 && both) team_ = std::make_unique<StepTeam>();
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
      if (bodies_.position[i].x() > settings_.domain.hi.x()) {
        ++removed_downstream_;
      } else {
        ++removed_other_;
      }
      momentum_removed_ += bodies_.mass[i] * bodies_.velocity[i];
      bodies_.remove_boulder(i);
    }
  }
  if (Status s = grid_.build(bodies_, planes_, settings_.periodic, cache_); !s) return s;
  cache_.restore_history(bodies_);
  prepare_dashpots(bodies_, planes_, laws_, cache_);
  rebuild_due_ = false;
  return {};
}

void World::boulder_forces(double dt, ContactStats& stats) {
  const std::size_t b0 = bodies_.boulder_begin(), n = bodies_.size();
  const Vec3 g = settings_.gravity;
  for (std::size_t i = b0; i < n; ++i) {
    bodies_.force[i] = bodies_.mass[i] * g + bodies_.external_force[i];
    bodies_.torque[i] = bodies_.external_torque[i];
  }
  for (auto& f : fields_) f->apply(bodies_, time_, dt, b0, n);
  // kept apart: the energy budget counts the work of these forces
  std::copy(bodies_.force.begin() + b0, bodies_.force.end(), body_force_.begin() + b0);
  std::copy(bodies_.torque.begin() + b0, bodies_.torque.end(), body_torque_.begin() + b0);
  const ContactInputs in{planes_, laws_, joints_, settings_.periodic, dt};
  stats = solve_boulder_contacts(bodies_, cache_, in, contact_loads_);
}

void World::structure_forces(double dt) {
  const std::size_t b0 = bodies_.boulder_begin();
  const Vec3 g = settings_.gravity;
  for (std::size_t i = 0; i < b0; ++i) {
    bodies_.force[i] = bodies_.mass[i] * g + bodies_.external_force[i];
    bodies_.torque[i] = bodies_.external_torque[i];
  }
  for (auto& f : fields_) f->apply(bodies_, time_, dt, 0, b0);
  std::copy(bodies_.force.begin(), bodies_.force.begin() + b0, body_force_.begin());
  std::copy(bodies_.torque.begin(), bodies_.torque.begin() + b0, body_torque_.begin());
  springs_.compute(bodies_);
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
  const std::size_t n = bodies_.size(), b0 = bodies_.boulder_begin();
  body_force_.resize(n);
  body_torque_.resize(n);
  ContactStats cs;
  {
    // Forces. With two threads the boulders' half (their body forces and their contacts with each
    // other and the planes) and the structure's half (its body forces and connect springs) run
    // at once; the profile then books both under "forces".
    StageProfile::Scope scope(profile_, Stage::kForces);
    for (auto& f : fields_) f->begin_step(bodies_, time_, dt);
    if (team_) {
      team_->run([&] { boulder_forces(dt, cs); }, [&] { structure_forces(dt); });
    } else {
      structure_forces(dt);
      boulder_forces(dt, cs);
    }
  }
  {
    // boulders meeting the structure: few pairs, touching both halves, one thread
    StageProfile::Scope scope(profile_, Stage::kContacts);
    const ContactInputs in{planes_, laws_, joints_, settings_.periodic, dt};
    merge(cs, solve_structure_contacts(bodies_, cache_, in, contact_loads_));
    last_max_overlap_ = cs.max_overlap_ratio;
    last_worst_body_ = cs.worst_body;
    last_touching_ = cs.touching;
    last_structure_touching_ = cs.structure_touching;
  }
  IntegrationStats is;
  {
    StageProfile::Scope scope(profile_, Stage::kIntegrate);
    IntegrationInputs in;
    in.dt = dt;
    in.method = settings_.rotation;
    in.periodic = settings_.periodic;
    in.boulder_orientation = settings_.boulder_orientation;
    in.body_force = &body_force_;
    in.body_torque = &body_torque_;
    in.reference_position = &grid_.reference_positions();
    in.reference_axis = &grid_.reference_axes();
    in.rebuild_distance = 0.5 * settings_.broad_phase.skin;
    IntegrationStats a, b;
    if (team_) {
      team_->run([&] { a = integrate(bodies_, in, b0, n); },
                 [&] { b = integrate(bodies_, in, 0, b0); });
    } else {
      b = integrate(bodies_, in, 0, b0);
      a = integrate(bodies_, in, b0, n);
    }
    // merged in a fixed order: the same sums with one thread or two
    is.kinetic_energy = b.kinetic_energy + a.kinetic_energy;
    is.work = b.work + a.work;
    is.rebuild_due = a.rebuild_due || b.rebuild_due;
    is.non_finite = a.non_finite || b.non_finite;
    is.non_finite_body = b.non_finite ? b.non_finite_body : a.non_finite_body;
    kinetic_ = is.kinetic_energy;
    energy_in_ += is.work;
    rebuild_due_ = is.rebuild_due;
  }
  time_ = static_cast<double>(++steps_) * dt;
  {
    StageProfile::Scope scope(profile_, Stage::kObserve);
    if (Status s = check_stability(is); !s) return s;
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
    return Status(Error{ErrorCode::kInstability, os.str(), ""});
  };
  if (is.non_finite) {
    std::ostringstream os;
    os << "body " << bodies_.id[is.non_finite_body] << " has a non-finite position or velocity";
    return fail("NaN", os.str());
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
  }
  return s;
}

Snapshot World::snapshot() const {
  Snapshot s;
  s.time_s = time_;
  s.step = steps_;
  const std::size_t n = bodies_.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (bodies_.kind[i] == BodyKind::kAnchor) continue;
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
  const std::int64_t end_step = std::llround(o.end_time_s / dt);
  const auto t0 = std::chrono::steady_clock::now();

  auto emit = [&]() {
    if (!obs) return;
    StageProfile::Scope scope(profile_, Stage::kObserve);
    if (sample_every > 0 && steps_ % sample_every == 0) obs->on_sample(sample());
    if (snapshot_every > 0 && steps_ % snapshot_every == 0) obs->on_snapshot(snapshot());
  };
  if (steps_ == 0) emit();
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
