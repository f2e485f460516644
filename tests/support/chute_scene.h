// The peer benchmark's `chute` scene (../shared/peers/README.md), built identically to the LAMMPS,
// LIGGGHTS and YADE inputs there: periodic in x, frictional side walls at y = 0 and 0.3 m and floor
// at z = 0, gravity 9.81 tilted 11.4 deg towards +x; Hooke with history, kn 1e6, kt 3.5e5,
// damping m_eff * 9365.84 * v_n (walls: m_eff = particle mass), mu 0.466, dt 2e-5, skin 8 mm.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sabodem/engine/core/result.h"
#include "sabodem/engine/world/world.h"

namespace sabodem::bench {

struct ChuteSphere {
  double diameter, density;
  Vec3 position, velocity;
};

// The scene with the given spheres in a periodic box of length lx.
// `threads`: the step's threads (0: every core); `onset`: the contacts' normal-force scheme
// (ContactParams::onset; the peers' is kStep).
Result<World> make_chute_world(const std::vector<ChuteSphere>& spheres, double lx, int threads = 1,
                               ContactOnset onset = ContactOnset::kStep);
// Reads a LAMMPS `atom_style sphere` data file written by the kit's gen_init.py.
Result<World> make_chute_world(const std::string& data_file, int threads = 1,
                               ContactOnset onset = ContactOnset::kStep);
// The kit's initial state built here, by gen_init.py's recipe (a jittered lattice 1.1 d_max
// apart, 0.6 m of box per 1000 spheres, d uniform in [30, 40] mm, |v| <= 0.05 m/s per
// component) with the engine's own random numbers: the same scene, not the same bits.
Result<World> make_chute_world(int n, std::uint64_t seed, int threads = 1,
                               ContactOnset onset = ContactOnset::kStep);

}  // namespace sabodem::bench
