#include "engine/contact/contact_solver.h"

#include <algorithm>

#include "engine/contact/linear_spring_dashpot.h"
#include "engine/narrow_phase/sphere_cylinder.h"
#include "engine/narrow_phase/sphere_plane.h"
#include "engine/narrow_phase/sphere_sphere.h"

namespace sabodem {
namespace {

inline double series(double inv_a, double inv_b) {
  return 1.0 / (inv_a + inv_b);
}

inline void forget(PairList& l, std::size_t p) {
  l.touching[p] = 0;
  l.shear[p].setZero();
  l.roll[p].setZero();
}

inline void note_overlap(ContactStats& s, double overlap, double radius, std::uint32_t sphere) {
  const double ratio = overlap / radius;
  if (ratio > s.max_overlap_ratio) {
    s.max_overlap_ratio = ratio;
    s.worst_body = sphere;
  }
}

inline double rolling_inertia(const BodyStore& b, std::uint32_t i, std::uint32_t j) {
  const double ii = b.inv_inertia_body[i].x();
  const double ij = j == UINT32_MAX ? 0.0 : b.inv_inertia_body[j].minCoeff();
  return ii + ij > 0.0 ? 1.0 / (ii + ij) : 0.0;
}

inline double mass_of_pair(const BodyStore& b, std::uint32_t i, std::uint32_t j) {
  return b.inv_mass[j] > 0.0 ? series(b.inv_mass[i], b.inv_mass[j]) : b.mass[i];
}

inline CylinderShape cylinder_of(const BodyStore& b, std::uint32_t j) {
  return CylinderShape{b.axis[j], b.half_length[j], b.radius[j], b.node_start[j] >= 0,
                       b.node_end[j] >= 0};
}

// The law and the force on one touching body pair (a: the boulder, b: the other body).
inline ContactResponse respond(BodyStore& b, PairList& l, std::size_t p, std::uint32_t i,
                               std::uint32_t j, const ContactGeometry& g, const ContactParams& law,
                               double dt) {
  ContactKinematics k;
  k.normal = g.normal;
  k.overlap = g.overlap;
  k.velocity = (b.velocity[i] + b.angular_velocity[i].cross(g.arm_a)) -
               (b.velocity[j] + b.angular_velocity[j].cross(g.arm_b));
  k.angular_velocity = b.angular_velocity[i] - b.angular_velocity[j];
  k.r_eff = b.radius[i] * b.radius[j] / (b.radius[i] + b.radius[j]);
  const ContactResponse r = linear_spring_dashpot(law, k, l.dashpots[p], dt, l.shear[p], l.roll[p]);
  l.touching[p] = 1;
  b.force[i] += r.force;
  b.force[j] -= r.force;
  b.torque[i] += g.arm_a.cross(r.force) + r.rolling_torque;
  b.torque[j] -= g.arm_b.cross(r.force) + r.rolling_torque;
  return r;
}

}  // namespace

void prepare_dashpots(const BodyStore& b, const std::vector<Plane>& planes,
                      const ContactLawTable& laws, ContactCache& cache) {
  for (PairList* l : {&cache.sphere_sphere, &cache.sphere_cylinder, &cache.sphere_node}) {
    for (std::size_t p = 0; p < l->size(); ++p) {
      const std::uint32_t i = l->a[p], j = l->b[p];
      const double r_eff = b.radius[i] * b.radius[j] / (b.radius[i] + b.radius[j]);
      l->dashpots[p] = contact_dashpots(laws.get(b.material[i], b.material[j]),
                                        mass_of_pair(b, i, j), rolling_inertia(b, i, j), r_eff);
    }
  }
  PairList& l = cache.sphere_plane;
  for (std::size_t p = 0; p < l.size(); ++p) {
    const std::uint32_t i = l.a[p];
    l.dashpots[p] = contact_dashpots(laws.get(b.material[i], planes[l.b[p]].material), b.mass[i],
                                     rolling_inertia(b, i, UINT32_MAX), b.radius[i]);
  }
}

double contact_elastic_energy(const BodyStore& b, const ContactCache& cache,
                              const ContactInputs& in) {
  double e = 0.0;
  ContactGeometry g;
  auto spring = [&](std::uint16_t ma, std::uint16_t mb) {
    e += 0.5 * in.laws.get(ma, mb).normal_stiffness * g.overlap * g.overlap;
  };
  for (const PairList* l : {&cache.sphere_sphere, &cache.sphere_node})
    for (std::size_t p = 0; p < l->size(); ++p) {
      const std::uint32_t i = l->a[p], j = l->b[p];
      if (sphere_sphere(in.periodic.min_image(b.position[i] - b.position[j]), b.radius[i],
                        b.radius[j], g))
        spring(b.material[i], b.material[j]);
    }
  const PairList& sp = cache.sphere_plane;
  for (std::size_t p = 0; p < sp.size(); ++p) {
    const std::uint32_t i = sp.a[p];
    const Plane& pl = in.planes[sp.b[p]];
    if (sphere_plane(b.position[i], b.radius[i], pl, g)) spring(b.material[i], pl.material);
  }
  const PairList& sc = cache.sphere_cylinder;
  for (std::size_t p = 0; p < sc.size(); ++p) {
    const std::uint32_t i = sc.a[p], j = sc.b[p];
    if (sphere_cylinder(in.periodic.min_image(b.position[i] - b.position[j]), b.radius[i],
                        cylinder_of(b, j), g))
      spring(b.material[i], b.material[j]);
  }
  return e;
}

ContactStats solve_boulder_contacts(BodyStore& b, ContactCache& cache, const ContactInputs& in,
                                    ContactLoads& loads) {
  ContactStats stats;
  const double dt = in.dt;
  ContactGeometry g;
  for (auto& f : loads.plane) f.setZero();

  // ---- boulder-boulder ----
  PairList& ss = cache.sphere_sphere;
  for (std::size_t p = 0; p < ss.size(); ++p) {
    const std::uint32_t i = ss.a[p], j = ss.b[p];
    if (!sphere_sphere(in.periodic.min_image(b.position[i] - b.position[j]), b.radius[i],
                       b.radius[j], g)) {
      if (ss.touching[p]) forget(ss, p);
      continue;
    }
    respond(b, ss, p, i, j, g, in.laws.get(b.material[i], b.material[j]), dt);
    ++stats.touching;
    note_overlap(stats, g.overlap, std::min(b.radius[i], b.radius[j]), i);
  }

  // ---- boulder-plane ----
  PairList& sp = cache.sphere_plane;
  for (std::size_t p = 0; p < sp.size(); ++p) {
    const std::uint32_t i = sp.a[p];
    const Plane& pl = in.planes[sp.b[p]];
    if (!sphere_plane(b.position[i], b.radius[i], pl, g)) {
      if (sp.touching[p]) forget(sp, p);
      continue;
    }
    const ContactParams& law = in.laws.get(b.material[i], pl.material);
    ContactKinematics k;
    k.normal = g.normal;
    k.overlap = g.overlap;
    k.velocity = b.velocity[i] + b.angular_velocity[i].cross(g.arm_a);
    k.angular_velocity = b.angular_velocity[i];
    k.r_eff = b.radius[i];
    const ContactResponse r =
        linear_spring_dashpot(law, k, sp.dashpots[p], dt, sp.shear[p], sp.roll[p]);
    sp.touching[p] = 1;
    ++stats.touching;
    note_overlap(stats, g.overlap, b.radius[i], i);
    b.force[i] += r.force;
    b.torque[i] += g.arm_a.cross(r.force) + r.rolling_torque;
    if (sp.b[p] < loads.plane.size()) loads.plane[sp.b[p]] -= r.force;
  }
  return stats;
}

ContactStats solve_structure_contacts(BodyStore& b, ContactCache& cache, const ContactInputs& in,
                                      ContactLoads& loads) {
  ContactStats stats;
  const double dt = in.dt;
  ContactGeometry g;
  for (auto& f : loads.element) f.setZero();
  auto record = [&](std::uint32_t j, const Vec3& force_on_boulder) {
    if (j < loads.element.size()) loads.element[j] -= force_on_boulder;  // p_kj of Eq. 20
    ++stats.structure_touching;
  };

  // ---- boulder-cylinder ----
  PairList& sc = cache.sphere_cylinder;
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
    const ContactResponse r =
        respond(b, sc, p, i, j, g, in.laws.get(b.material[i], b.material[j]), dt);
    ++stats.touching;
    note_overlap(stats, g.overlap, std::min(b.radius[i], b.radius[j]), i);
    if (b.kind[j] != BodyKind::kBoulder) record(j, r.force);
  }

  // ---- boulder-joint sphere: a joint sphere defers to the mantles meeting at its node ----
  PairList& sn = cache.sphere_node;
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
    const ContactResponse r =
        respond(b, sn, p, i, j, g, in.laws.get(b.material[i], b.material[j]), dt);
    ++stats.touching;
    note_overlap(stats, g.overlap, std::min(b.radius[i], b.radius[j]), i);
    record(j, r.force);
  }
  return stats;
}

void merge(ContactStats& into, const ContactStats& from) {
  if (from.max_overlap_ratio > into.max_overlap_ratio) {
    into.max_overlap_ratio = from.max_overlap_ratio;
    into.worst_body = from.worst_body;
  }
  into.touching += from.touching;
  into.structure_touching += from.structure_touching;
}

ContactStats solve_contacts(BodyStore& b, ContactCache& cache, const ContactInputs& in,
                            ContactLoads& loads) {
  ContactStats s = solve_boulder_contacts(b, cache, in, loads);
  merge(s, solve_structure_contacts(b, cache, in, loads));
  return s;
}

}  // namespace sabodem
