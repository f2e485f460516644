// The contacts stage: for each pair type its own loop, narrow-phase kernel and the contact law,
// forces accumulated onto the bodies in list order (deterministic). Sphere-cylinder contact forces
// are also recorded per structure element: they are the p_ki of the paper's Eq. 20.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/contact/contact_cache.h"
#include "engine/contact/contact_params.h"
#include "engine/narrow_phase/joint_table.h"
#include "engine/world/body_store.h"
#include "engine/world/periodicity.h"
#include "engine/world/plane.h"

namespace sabodem {

struct ContactStats {
  double max_overlap_ratio = 0.0;  // overlap / smaller radius, worst pair
  std::uint32_t worst_body = 0;    // the sphere of that pair
  std::size_t touching = 0;
  std::size_t structure_touching = 0;  // boulder-structure contacts
};

struct ContactInputs {
  const std::vector<Plane>& planes;
  const ContactLawTable& laws;
  const JointTable& joints;
  const Periodicity& periodic;
  double dt;
};

// Forces that boulders exert on what they touch, summed per target: each structure element (the
// bodies before the first boulder) and each plane. Sized by the caller; zeroed by solve_contacts.
struct ContactLoads {
  std::vector<Vec3> element;
  std::vector<Vec3> plane;
};

// After a neighbour rebuild: the dashpot coefficients of every candidate pair (they depend on the
// pair's masses and law only).
void prepare_dashpots(const BodyStore& bodies, const std::vector<Plane>& planes,
                      const ContactLawTable& laws, ContactCache& cache);

// Elastic energy stored in the normal springs of the pairs touching now (sum of K_n delta^2 / 2):
// a scene may start with overlaps, and that energy belongs in the energy budget.
double contact_elastic_energy(const BodyStore& bodies, const ContactCache& cache,
                              const ContactInputs& in);

// The contacts stage in two parts that write to disjoint bodies, so they may run at once:
//  - boulder contacts: boulder-boulder and boulder-plane pairs (boulders only; plane loads)
//  - structure contacts: boulder-cylinder and boulder-joint-sphere pairs (element loads)
ContactStats solve_boulder_contacts(BodyStore& bodies, ContactCache& cache, const ContactInputs& in,
                                    ContactLoads& loads);
ContactStats solve_structure_contacts(BodyStore& bodies, ContactCache& cache,
                                      const ContactInputs& in, ContactLoads& loads);
// Both, one after the other.
ContactStats solve_contacts(BodyStore& bodies, ContactCache& cache, const ContactInputs& in,
                            ContactLoads& loads);
void merge(ContactStats& into, const ContactStats& from);

}  // namespace sabodem
