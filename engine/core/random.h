// Seeded random numbers with a portable, documented algorithm: std::normal_distribution is
// implementation-defined, so two standard libraries would give two different runs for one seed.
// SplitMix64 seeds xoshiro256**; normals come from the Marsaglia polar method.
#pragma once

#include <cstdint>

namespace sabodem {

class Random {
 public:
  explicit Random(std::uint64_t seed);
  std::uint64_t next_u64();
  double uniform();                       // [0, 1)
  double uniform(double lo, double hi);   // [lo, hi)
  double normal(double mean, double sd);  // unbounded
  // Normal restricted to [lo, hi] by resampling (the paper's clipped distributions).
  double truncated_normal(double mean, double sd, double lo, double hi);

 private:
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace sabodem
