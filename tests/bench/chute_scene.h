// The peer benchmark's `chute` scene (../shared/peers/README.md), built identically to the LAMMPS,
// LIGGGHTS and YADE inputs there: periodic in x, frictional side walls at y = 0 and 0.3 m and floor
// at z = 0, gravity 9.81 tilted 11.4 deg towards +x; Hooke with history, kn 1e6, kt 3.5e5,
// damping m_eff * 9365.84 * v_n (walls: m_eff = particle mass), mu 0.466, dt 2e-5, skin 8 mm.
#pragma once

#include <string>

#include "engine/core/result.h"
#include "engine/world/world.h"

namespace sabodem::bench {

// Reads a LAMMPS `atom_style sphere` data file written by the kit's gen_init.py into `world`.
// `threads`: the step's threads (0: every core).
Result<World> make_chute_world(const std::string& data_file, int threads = 1);

}  // namespace sabodem::bench
