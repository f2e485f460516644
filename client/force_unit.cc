#include "sabodem/client/force_unit.h"

#include <cmath>
#include <cstdio>

namespace sabodem::cli {

ForceUnit force_unit_for(double largest_n) {
  const double m = std::abs(largest_n);
  if (!(m < 1e7)) return std::isfinite(m) ? ForceUnit{1e-6, "MN"} : ForceUnit{};
  if (m >= 1e4) return {1e-3, "kN"};
  return {};
}

std::string format_force(double force_n, const ForceUnit& unit, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f %s", digits, force_n * unit.per_newton, unit.name);
  return buf;
}

}  // namespace sabodem::cli
