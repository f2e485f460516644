#include "sabodem/engine/state/pipe_section.h"

#include <cmath>

namespace sabodem {

double PipeSection::area() const {
  return kPi / 4.0 * (outer_diameter * outer_diameter - inner_diameter * inner_diameter);
}
double PipeSection::second_moment() const {
  const double d4 = std::pow(outer_diameter, 4) - std::pow(inner_diameter, 4);
  return kPi / 64.0 * d4;
}
double PipeSection::polar_moment() const {
  return 2.0 * second_moment();
}
double PipeSection::section_modulus() const {
  return second_moment() / (0.5 * outer_diameter);
}
double PipeSection::shear_coefficient() const {
  // Cowper (1966), hollow circular section with m = d_i / d_o; m = 0 gives the solid rod's
  // 6(1+nu)/(7+6nu). Poisson's ratio from E and G.
  const double nu = youngs_modulus / (2.0 * shear_modulus) - 1.0;
  const double m = outer_diameter > 0.0 ? inner_diameter / outer_diameter : 0.0;
  const double m2 = m * m;
  const double s = (1.0 + m2) * (1.0 + m2);
  return 6.0 * (1.0 + nu) * s / ((7.0 + 6.0 * nu) * s + (20.0 + 12.0 * nu) * m2);
}
SpringStiffness PipeSection::spring_over(double length) const {
  SpringStiffness k;
  k.axial = youngs_modulus * area() / length;
  k.shear_y = k.shear_z = shear_coefficient() * shear_modulus * area() / length;
  k.torsion = shear_modulus * polar_moment() / length;
  k.bending_y = k.bending_z = youngs_modulus * second_moment() / length;
  return k;
}

}  // namespace sabodem
