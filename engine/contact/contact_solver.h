// The contacts stage: for each pair kind and law its own loop, narrow-phase kernel and law
// (contact_law.h), forces accumulated onto the bodies in list order. Two parts:
//  - boulder contacts (boulder-boulder, boulder-plane), split over the step's threads by
//    PairPartition, each thread writing only its own boulders: bitwise the same for any count;
//  - structure contacts (boulder-cylinder, boulder-joint sphere): few pairs, on one thread, in
//    the structure's inner loop when the frame steps on its own rate (integrate/sub_cycler.h).
//    Their forces on the elements are recorded per element: the p_kj of the paper's Eq. 20.
#pragma once

#include <cstdint>
#include <vector>

#include "sabodem/engine/contact/contact_cache.h"
#include "sabodem/engine/contact/contact_law_table.h"
#include "sabodem/engine/contact/pair_partition.h"
#include "sabodem/engine/narrow_phase/joint_table.h"
#include "sabodem/engine/state/body_store.h"
#include "sabodem/engine/state/periodicity.h"
#include "sabodem/engine/state/plane.h"

namespace sabodem {

struct ContactStats {
  double max_overlap_ratio = 0.0;  // overlap / smaller radius, worst pair
  std::uint32_t worst_body = 0;    // the boulder of that pair (the lowest index on a tie)
  std::size_t touching = 0;
  std::size_t structure_touching = 0;  // boulder-structure contacts
  double peak_normal_force = 0.0;      // the largest ContactResponse::peak_normal_force [N]
  void note_overlap(double ratio, std::uint32_t body) {
    if (ratio > max_overlap_ratio || (ratio == max_overlap_ratio && body < worst_body)) {
      max_overlap_ratio = ratio;
      worst_body = body;
    }
  }
  // The same for an overlap and the radius it is a fraction of, dividing only when it might be
  // the worst: a division in every pair costs more than the rest of this bookkeeping.
  void note_overlap(double overlap, double radius, std::uint32_t body) {
    if (overlap >= max_overlap_ratio * radius) note_overlap(overlap / radius, body);
  }
};
void merge(ContactStats& into, const ContactStats& from);

struct ContactInputs {
  const std::vector<Plane>& planes;
  const ContactLawTable& laws;
  const JointTable& joints;
  const Periodicity& periodic;
  double dt;
};

// Forces that boulders exert on what they touch, summed per target: each structure element (the
// bodies before the first boulder) and each plane. `plane_blocks` holds the plane loads per
// reduction block (block-major, planes.size() per block; the last slot the inner set's), summed
// into `plane` in slot order.
struct ContactLoads {
  std::vector<Vec3> element;
  std::vector<Vec3> plane;
  std::vector<Vec3> plane_blocks;
  void sum_plane_blocks(std::size_t planes);
};

// After a neighbour rebuild: every candidate pair's law coefficients (dashpots from its masses).
void prepare_coefficients(const BodyStore& bodies, const std::vector<Plane>& planes,
                          const ContactLawTable& laws, ContactCache& cache);

// Elastic energy stored in the pairs touching now: a scene may start with overlaps, and that
// energy belongs in the energy budget.
double contact_elastic_energy(const BodyStore& bodies, const ContactCache& cache,
                              const ContactInputs& in);

// One thread's share of the boulder contacts: the forces on boulders [share.begin, share.end)
// outside the inner set (`inner`, per body), from their pairs with boulders outside it. The plane
// loads of those boulders go to loads.plane_blocks (zeroed here, per block).
ContactStats solve_boulder_contacts(BodyStore& bodies, ContactCache& cache, const ContactInputs& in,
                                    ThreadShare& share, const PairPartition& partition,
                                    const std::vector<std::uint8_t>& inner, ContactLoads& loads);
// Every pair of the inner set's boulders (with other boulders and planes): the forces on them,
// and the partners' sides kept in partition.partner_forces() for apply_partner_forces.
ContactStats solve_inner_boulder_contacts(BodyStore& bodies, ContactCache& cache,
                                          const ContactInputs& in, PairPartition& partition,
                                          const std::vector<std::uint8_t>& inner,
                                          ContactLoads& loads);
// After the barrier: the kept forces on this share's boulders, in list order.
void apply_partner_forces(BodyStore& bodies, const PairPartition& partition,
                          const ThreadShare& share);
// After every thread has finished solve_boulder_contacts: store the histories kept aside.
void commit_crossing_histories(ContactCache& cache, ThreadShare& share);

// Boulder-structure contacts. Forces go to `force`/`torque` (indexed like the bodies), and, when
// `record` is set, the force on each element to loads.element (zeroed here).
ContactStats solve_structure_contacts(const BodyStore& bodies, ContactCache& cache,
                                      const ContactInputs& in, std::vector<Vec3>& force,
                                      std::vector<Vec3>& torque, ContactLoads& loads, bool record);

}  // namespace sabodem
