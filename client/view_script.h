// `sabodem view DIR`: a ParaView Python script beside a results folder's VTK files, so that the
// series opens set up (true-size boulder spheres, the dam as tubes coloured by utilisation, the
// flume translucent, a camera on the dam) instead of by a dozen filter settings by hand.
#pragma once

#include <string>

#include "sabodem/engine/core/result.h"

namespace sabodem::cli {

// The script's text; `dir` (absolute) is where it looks for the files when ParaView does not say
// where the script is (paraview --script= runs it without __file__).
std::string paraview_view_script(const std::string& dir);

// Writes DIR/view.py; fails when DIR holds no snapshots.pvd (not a results folder with a VTK
// series) or cannot be written. Returns the script's path.
Result<std::string> write_view_script(const std::string& dir);

}  // namespace sabodem::cli
