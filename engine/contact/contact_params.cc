#include "sabodem/engine/contact/contact_params.h"

#include <cmath>
#include <sstream>

namespace sabodem {
namespace {
Status check(bool ok, const std::string& field, const std::string& rule, double got) {
  if (ok) return {};
  std::ostringstream os;
  os << rule << ", got " << got;
  return Error::invalid(field, os.str());
}
}  // namespace

Status ContactParams::validate(const std::string& prefix) const {
  const auto f = [&](const char* name) { return prefix + name; };
  struct Rule {
    bool ok;
    const char* name;
    const char* rule;
    double got;
  };
  const Rule rules[] = {
      {normal_stiffness > 0.0 && std::isfinite(normal_stiffness), "normal_stiffness_n_per_m",
       "must be > 0", normal_stiffness},
      {tangential_stiffness >= 0.0 && std::isfinite(tangential_stiffness),
       "tangential_stiffness_n_per_m", "must be >= 0", tangential_stiffness},
      {normal_damping_ratio >= 0.0 && normal_damping_ratio <= 10.0, "damping_ratio",
       "must be in [0, 10]", normal_damping_ratio},
      {normal_damping_rate >= 0.0 && std::isfinite(normal_damping_rate), "damping_rate_per_s",
       "must be >= 0", normal_damping_rate},
      {tangential_damping_ratio >= 0.0 && tangential_damping_ratio <= 10.0,
       "tangential_damping_ratio", "must be in [0, 10]", tangential_damping_ratio},
      {friction >= 0.0 && std::isfinite(friction), "friction", "must be >= 0", friction},
      {cohesion >= 0.0 && std::isfinite(cohesion), "cohesion_n", "must be >= 0", cohesion},
      {rolling_friction >= 0.0 && std::isfinite(rolling_friction), "rolling_friction",
       "must be >= 0", rolling_friction},
      {rolling_stiffness_factor > 0.0 && std::isfinite(rolling_stiffness_factor),
       "rolling_stiffness_factor", "must be > 0", rolling_stiffness_factor},
      {rolling_damping_ratio >= 0.0 && rolling_damping_ratio <= 10.0, "rolling_damping_ratio",
       "must be in [0, 10]", rolling_damping_ratio},
  };
  for (const Rule& r : rules) {
    if (Status s = check(r.ok, f(r.name), r.rule, r.got); !s) return s;
  }
  return {};
}

ContactParams paper_contact_law() {
  ContactParams p;
  p.normal_stiffness = 1.0e6;
  p.tangential_stiffness = 3.5e5;
  p.normal_damping_ratio = 0.8;
  p.tangential_damping_ratio = 0.8;
  p.friction = 0.466;
  p.cohesion = 0.0;
  return p;
}

}  // namespace sabodem
