#include "sabodem/engine/contact/contact_solver.h"

#include <algorithm>

#include "sabodem/engine/narrow_phase/sphere_cylinder.h"
#include "sabodem/engine/narrow_phase/sphere_plane.h"
#include "sabodem/engine/narrow_phase/sphere_sphere.h"

namespace sabodem {
namespace {

inline double series(double inv_a, double inv_b) {
  return inv_a + inv_b > 0.0 ? 1.0 / (inv_a + inv_b) : 0.0;
}

// What a pair's law coefficients depend on. j == UINT32_MAX: a plane.
PairInertia pair_inertia(const BodyStore& b, std::uint32_t i, std::uint32_t j) {
  PairInertia m;
  const double ii = b.inv_inertia_body[i].x();
  if (j == UINT32_MAX) {
    m.m_eff = b.mass[i];
    m.inv_mass_sum = b.inv_mass[i];
    m.i_eff = ii > 0.0 ? 1.0 / ii : 0.0;
    m.r_eff = b.radius[i];
    return m;
  }
  m.m_eff = b.inv_mass[j] > 0.0 ? series(b.inv_mass[i], b.inv_mass[j]) : b.mass[i];
  m.inv_mass_sum = b.inv_mass[i] + b.inv_mass[j];
  m.i_eff = series(ii, b.inv_inertia_body[j].minCoeff());
  m.r_eff = b.radius[i] * b.radius[j] / (b.radius[i] + b.radius[j]);
  return m;
}

inline CylinderShape cylinder_of(const BodyStore& b, std::uint32_t j) {
  return CylinderShape{b.axis[j], b.half_length[j], b.radius[j], b.node_start[j] >= 0,
                       b.node_end[j] >= 0};
}

template <class Law>
inline void forget(PairList<Law>& l, std::size_t p) {
  l.touching[p] = 0;
  l.history[p] = typename Law::History{};
}

// The law's response for a touching pair of bodies i (the boulder) and j.
template <class Law>
[[gnu::always_inline]] inline ContactResponse body_pair_response(
    const BodyStore& b, const PairList<Law>& l, std::size_t p, std::uint32_t i, std::uint32_t j,
    const ContactGeometry& g, const ContactInputs& in, typename Law::History& h) {
  ContactKinematics k;
  k.normal = g.normal;
  k.overlap = g.overlap;
  k.velocity = (b.velocity[i] + b.angular_velocity[i].cross(g.arm_a)) -
               (b.velocity[j] + b.angular_velocity[j].cross(g.arm_b));
  k.angular_velocity = b.angular_velocity[i] - b.angular_velocity[j];
  return Law::respond(in.laws.params<Law>(l.slot[p]), l.coeff[p], k, in.dt, h);
}

// ---- boulder-boulder, one thread's share ----
template <class Law>
void boulder_pairs(BodyStore& b, PairList<Law>& l, const ContactInputs& in, ThreadShare& share,
                   const std::vector<std::uint8_t>& inner, ContactStats& stats) {
  if (l.size() == 0 || share.begin >= share.end) return;
  const std::uint32_t begin = share.begin, end = share.end;
  const std::size_t b0 = b.boulder_begin();
  CrossPairs<Law>& cross = std::get<CrossPairs<Law>>(share.cross);
  ContactGeometry g;

  // pairs whose lower boulder belongs to an earlier thread: this side only, history read-only
  for (std::uint32_t p : cross.incoming) {
    const std::uint32_t i = l.a[p], j = l.b[p];
    if (!sphere_sphere(in.periodic.min_image(b.position[i] - b.position[j]), b.radius[i],
                       b.radius[j], g))
      continue;
    typename Law::History h = l.history[p];
    const ContactResponse r = body_pair_response(b, l, p, i, j, g, in, h);
    b.force[j] -= r.force;
    b.torque[j] -= g.arm_b.cross(r.force) + r.rolling_torque;
  }

  // this thread's own pairs, in list order
  std::size_t out = 0;
  const std::uint32_t p_end = l.first[end - b0];
  for (std::uint32_t p = l.first[begin - b0]; p < p_end; ++p) {
    const std::uint32_t i = l.a[p], j = l.b[p];
    if (inner[i] | inner[j]) continue;  // the inner set's (solve_inner_boulder_contacts)
    const bool crossing = j >= end;
    if (!sphere_sphere(in.periodic.min_image(b.position[i] - b.position[j]), b.radius[i],
                       b.radius[j], g)) {
      if (crossing) {
        cross.outgoing_touching[out] = 0;
        cross.outgoing_history[out++] = typename Law::History{};
      } else if (l.touching[p]) {
        forget(l, p);
      }
      continue;
    }
    typename Law::History h = l.history[p];
    const ContactResponse r = body_pair_response(b, l, p, i, j, g, in, h);
    b.force[i] += r.force;
    b.torque[i] += g.arm_a.cross(r.force) + r.rolling_torque;
    if (crossing) {
      cross.outgoing_touching[out] = 1;
      cross.outgoing_history[out++] = h;
    } else {
      l.history[p] = h;
      l.touching[p] = 1;
      b.force[j] -= r.force;
      b.torque[j] -= g.arm_b.cross(r.force) + r.rolling_torque;
    }
    ++stats.touching;
    stats.peak_normal_force = std::max(stats.peak_normal_force, r.peak_normal_force);
    stats.note_overlap(g.overlap, std::min(b.radius[i], b.radius[j]), i);
  }
}

// ---- boulder-plane, one thread's share ----
// One boulder-plane pair; the plane's load goes to `slot` of loads.plane_blocks.
template <class Law>
[[gnu::always_inline]] inline void plane_pair(BodyStore& b, PairList<Law>& l, std::uint32_t p,
                                              const ContactInputs& in, std::size_t slot,
                                              ContactLoads& loads, ContactStats& stats) {
  ContactGeometry g;
  const std::uint32_t i = l.a[p];
  const Plane& pl = in.planes[l.b[p]];
  if (!sphere_plane(b.position[i], b.radius[i], pl, g)) {
    if (l.touching[p]) forget(l, p);
    return;
  }
  ContactKinematics k;
  k.normal = g.normal;
  k.overlap = g.overlap;
  k.velocity = b.velocity[i] + b.angular_velocity[i].cross(g.arm_a);
  k.angular_velocity = b.angular_velocity[i];
  const ContactResponse r =
      Law::respond(in.laws.params<Law>(l.slot[p]), l.coeff[p], k, in.dt, l.history[p]);
  l.touching[p] = 1;
  ++stats.touching;
  stats.peak_normal_force = std::max(stats.peak_normal_force, r.peak_normal_force);
  stats.note_overlap(g.overlap, b.radius[i], i);
  b.force[i] += r.force;
  b.torque[i] += g.arm_a.cross(r.force) + r.rolling_torque;
  loads.plane_blocks[slot * in.planes.size() + l.b[p]] -= r.force;
}

template <class Law>
void plane_pairs(BodyStore& b, PairList<Law>& l, const ContactInputs& in, const ThreadShare& share,
                 const PairPartition& partition, const std::vector<std::uint8_t>& inner,
                 ContactLoads& loads, ContactStats& stats) {
  if (l.size() == 0 || share.begin >= share.end) return;
  const std::size_t b0 = b.boulder_begin();
  const std::uint32_t p_end = l.first[share.end - b0];
  for (std::uint32_t p = l.first[share.begin - b0]; p < p_end; ++p) {
    const std::uint32_t i = l.a[p];
    if (inner[i]) continue;
    plane_pair(b, l, p, in, partition.block_of(i), loads, stats);
  }
}

// The inner set's boulder pairs (thread 0, before the structure's loop moves them).
template <class Law>
void inner_pairs(BodyStore& b, ContactCache& cache, const ContactInputs& in,
                 PairPartition& partition, const std::vector<std::uint8_t>& inner,
                 ContactLoads& loads, ContactStats& stats) {
  InnerPairs<Law>& ip = std::get<InnerPairs<Law>>(partition.inner_pairs());
  PairList<Law>& ss = cache.set<Law>()[PairKind::kBoulderBoulder];
  std::vector<PartnerForce>& partner = partition.partner_forces();
  ContactGeometry g;
  for (std::uint32_t p : ip.boulder) {
    const std::uint32_t i = ss.a[p], j = ss.b[p];
    if (!sphere_sphere(in.periodic.min_image(b.position[i] - b.position[j]), b.radius[i],
                       b.radius[j], g)) {
      if (ss.touching[p]) forget(ss, p);
      continue;
    }
    const ContactResponse r = body_pair_response(b, ss, p, i, j, g, in, ss.history[p]);
    ss.touching[p] = 1;
    const Vec3 ta = g.arm_a.cross(r.force) + r.rolling_torque;
    const Vec3 tb = g.arm_b.cross(r.force) + r.rolling_torque;
    if (inner[i]) {
      b.force[i] += r.force;
      b.torque[i] += ta;
    } else {
      partner.push_back({i, r.force, ta});
    }
    if (inner[j]) {
      b.force[j] -= r.force;
      b.torque[j] -= tb;
    } else {
      partner.push_back({j, -r.force, -tb});
    }
    ++stats.touching;
    stats.peak_normal_force = std::max(stats.peak_normal_force, r.peak_normal_force);
    stats.note_overlap(g.overlap, std::min(b.radius[i], b.radius[j]), i);
  }
  PairList<Law>& sp = cache.set<Law>()[PairKind::kBoulderPlane];
  for (std::uint32_t p : ip.plane) plane_pair(b, sp, p, in, partition.inner_slot(), loads, stats);
}

// ---- boulder-structure (one thread) ----
template <class Law>
void structure_pairs(const BodyStore& b, ContactCache& cache, const ContactInputs& in,
                     std::vector<Vec3>& force, std::vector<Vec3>& torque, ContactLoads& loads,
                     bool record, ContactStats& stats) {
  ContactGeometry g;
  auto apply = [&](std::uint32_t i, std::uint32_t j, const ContactResponse& r) {
    force[i] += r.force;
    torque[i] += g.arm_a.cross(r.force) + r.rolling_torque;
    force[j] -= r.force;
    torque[j] -= g.arm_b.cross(r.force) + r.rolling_torque;
    ++stats.touching;
    ++stats.structure_touching;
    stats.peak_normal_force = std::max(stats.peak_normal_force, r.peak_normal_force);
    stats.note_overlap(g.overlap, std::min(b.radius[i], b.radius[j]), i);
    if (record && j < loads.element.size()) loads.element[j] -= r.force;  // p_kj of Eq. 20
  };

  PairList<Law>& sc = cache.set<Law>()[PairKind::kBoulderCylinder];
  for (std::size_t p = 0; p < sc.size(); ++p) {
    const std::uint32_t i = sc.a[p], j = sc.b[p];
    const Vec3 d = in.periodic.min_image(b.position[i] - b.position[j]);
    bool touching = sphere_cylinder(d, b.radius[i], cylinder_of(b, j), g);
    if (touching &&
        (g.feature == ContactFeature::kNodeStart || g.feature == ContactFeature::kNodeEnd)) {
      const int node = g.feature == ContactFeature::kNodeStart ? b.node_start[j] : b.node_end[j];
      touching = in.joints.accepts_node_contact(b, node, j, b.position[i]);
    }
    if (!touching) {
      if (sc.touching[p]) forget(sc, p);
      continue;
    }
    const ContactResponse r = body_pair_response(b, sc, p, i, j, g, in, sc.history[p]);
    sc.touching[p] = 1;
    apply(i, j, r);
  }

  // a joint sphere defers to the mantles meeting at its node
  PairList<Law>& sn = cache.set<Law>()[PairKind::kBoulderNode];
  for (std::size_t p = 0; p < sn.size(); ++p) {
    const std::uint32_t i = sn.a[p], j = sn.b[p];
    bool touching = sphere_sphere(in.periodic.min_image(b.position[i] - b.position[j]), b.radius[i],
                                  b.radius[j], g);
    if (touching && b.node_start[j] >= 0)
      touching = in.joints.accepts_sphere_contact(b, b.node_start[j], b.position[i]);
    if (!touching) {
      if (sn.touching[p]) forget(sn, p);
      continue;
    }
    const ContactResponse r = body_pair_response(b, sn, p, i, j, g, in, sn.history[p]);
    sn.touching[p] = 1;
    apply(i, j, r);
  }
}

}  // namespace

void merge(ContactStats& into, const ContactStats& from) {
  into.note_overlap(from.max_overlap_ratio, from.worst_body);
  into.touching += from.touching;
  into.structure_touching += from.structure_touching;
  into.peak_normal_force = std::max(into.peak_normal_force, from.peak_normal_force);
}

void ContactLoads::sum_plane_blocks(std::size_t planes) {
  plane.assign(planes, Vec3::Zero());
  if (planes == 0) return;
  const std::size_t blocks = plane_blocks.size() / planes;
  for (std::size_t k = 0; k < blocks; ++k)
    for (std::size_t q = 0; q < planes; ++q) plane[q] += plane_blocks[k * planes + q];
}

void prepare_coefficients(const BodyStore& b, const std::vector<Plane>& planes,
                          const ContactLawTable& laws, ContactCache& cache) {
  for_each_law_index([&](auto law) {
    using Law = LawAt<decltype(law)::value>;
    auto& set = cache.set<Law>();
    for (PairKind kind :
         {PairKind::kBoulderBoulder, PairKind::kBoulderCylinder, PairKind::kBoulderNode}) {
      PairList<Law>& l = set[kind];
      for (std::size_t p = 0; p < l.size(); ++p)
        l.coeff[p] =
            Law::coefficients(laws.params<Law>(l.slot[p]), pair_inertia(b, l.a[p], l.b[p]));
    }
    PairList<Law>& l = set[PairKind::kBoulderPlane];
    for (std::size_t p = 0; p < l.size(); ++p)
      l.coeff[p] =
          Law::coefficients(laws.params<Law>(l.slot[p]), pair_inertia(b, l.a[p], UINT32_MAX));
  });
  (void)planes;
}

double contact_elastic_energy(const BodyStore& b, const ContactCache& cache,
                              const ContactInputs& in) {
  double e = 0.0;
  for_each_law_index([&](auto law) {
    using Law = LawAt<decltype(law)::value>;
    const auto& set = cache.set<Law>();
    ContactGeometry g;
    auto add = [&](const PairList<Law>& l, std::size_t p) {
      e += Law::elastic_energy(in.laws.params<Law>(l.slot[p]), l.coeff[p], g.overlap, l.history[p]);
    };
    for (PairKind kind : {PairKind::kBoulderBoulder, PairKind::kBoulderNode}) {
      const PairList<Law>& l = set[kind];
      for (std::size_t p = 0; p < l.size(); ++p) {
        const std::uint32_t i = l.a[p], j = l.b[p];
        if (sphere_sphere(in.periodic.min_image(b.position[i] - b.position[j]), b.radius[i],
                          b.radius[j], g))
          add(l, p);
      }
    }
    const PairList<Law>& sp = set[PairKind::kBoulderPlane];
    for (std::size_t p = 0; p < sp.size(); ++p)
      if (sphere_plane(b.position[sp.a[p]], b.radius[sp.a[p]], in.planes[sp.b[p]], g)) add(sp, p);
    const PairList<Law>& sc = set[PairKind::kBoulderCylinder];
    for (std::size_t p = 0; p < sc.size(); ++p) {
      const std::uint32_t i = sc.a[p], j = sc.b[p];
      if (sphere_cylinder(in.periodic.min_image(b.position[i] - b.position[j]), b.radius[i],
                          cylinder_of(b, j), g))
        add(sc, p);
    }
  });
  return e;
}

ContactStats solve_boulder_contacts(BodyStore& b, ContactCache& cache, const ContactInputs& in,
                                    ThreadShare& share, const PairPartition& partition,
                                    const std::vector<std::uint8_t>& inner, ContactLoads& loads) {
  ContactStats stats;
  const std::size_t np = in.planes.size();
  if (share.begin < share.end && np > 0) {
    const std::size_t k0 = partition.block_of(share.begin);
    const std::size_t k1 = partition.block_of(share.end - 1) + 1;
    std::fill(loads.plane_blocks.begin() + static_cast<std::ptrdiff_t>(k0 * np),
              loads.plane_blocks.begin() + static_cast<std::ptrdiff_t>(k1 * np), Vec3::Zero());
  }
  for_each_law_index([&](auto law) {
    using Law = LawAt<decltype(law)::value>;
    boulder_pairs<Law>(b, cache.set<Law>()[PairKind::kBoulderBoulder], in, share, inner, stats);
  });
  for_each_law_index([&](auto law) {
    using Law = LawAt<decltype(law)::value>;
    plane_pairs<Law>(b, cache.set<Law>()[PairKind::kBoulderPlane], in, share, partition, inner,
                     loads, stats);
  });
  return stats;
}

ContactStats solve_inner_boulder_contacts(BodyStore& b, ContactCache& cache,
                                          const ContactInputs& in, PairPartition& partition,
                                          const std::vector<std::uint8_t>& inner,
                                          ContactLoads& loads) {
  ContactStats stats;
  partition.partner_forces().clear();
  const std::size_t np = in.planes.size();
  std::fill(
      loads.plane_blocks.begin() + static_cast<std::ptrdiff_t>(partition.inner_slot() * np),
      loads.plane_blocks.begin() + static_cast<std::ptrdiff_t>((partition.inner_slot() + 1) * np),
      Vec3::Zero());
  for_each_law_index([&](auto law) {
    inner_pairs<LawAt<decltype(law)::value>>(b, cache, in, partition, inner, loads, stats);
  });
  return stats;
}

void apply_partner_forces(BodyStore& b, const PairPartition& partition, const ThreadShare& share) {
  for (const PartnerForce& f : partition.partner_forces()) {
    if (f.body < share.begin || f.body >= share.end) continue;
    b.force[f.body] += f.force;
    b.torque[f.body] += f.torque;
  }
}

void commit_crossing_histories(ContactCache& cache, ThreadShare& share) {
  for_each_law_index([&](auto law) {
    using Law = LawAt<decltype(law)::value>;
    PairList<Law>& l = cache.set<Law>()[PairKind::kBoulderBoulder];
    CrossPairs<Law>& c = std::get<CrossPairs<Law>>(share.cross);
    for (std::size_t k = 0; k < c.outgoing.size(); ++k) {
      const std::uint32_t p = c.outgoing[k];
      l.history[p] = c.outgoing_history[k];
      l.touching[p] = c.outgoing_touching[k];
    }
  });
}

ContactStats solve_structure_contacts(const BodyStore& b, ContactCache& cache,
                                      const ContactInputs& in, std::vector<Vec3>& force,
                                      std::vector<Vec3>& torque, ContactLoads& loads, bool record) {
  ContactStats stats;
  if (record)
    for (auto& f : loads.element) f.setZero();
  for_each_law_index([&](auto law) {
    structure_pairs<LawAt<decltype(law)::value>>(b, cache, in, force, torque, loads, record, stats);
  });
  return stats;
}

}  // namespace sabodem
