// The unit a force is shown in: N at the paper's 1/40 scale, kN or MN at full scale, where
// "2110720.17 N" hides its size in its digits. Display only: every file stays in SI (N).
#pragma once

#include <string>

namespace sabodem::cli {

struct ForceUnit {
  double per_newton = 1.0;  // shown value = force in N * per_newton
  const char* name = "N";
};

// The unit for figures whose largest magnitude is `largest_n`: N below 10 kN, kN below 10 MN,
// MN above (so a figure shows at most four digits before the point).
ForceUnit force_unit_for(double largest_n);

// "45.21 N", "2110.72 kN"; `digits` after the point.
std::string format_force(double force_n, const ForceUnit& unit, int digits = 2);

}  // namespace sabodem::cli
