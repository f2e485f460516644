// The multi-rate scheme's energy over a million outer steps (the check, 2 minutes):
// label verification-long, not in the default run (README).
#include <gtest/gtest.h>

#include <cstdio>

#include "support/bouncing_cage.h"

namespace sabodem::testing {
namespace {

TEST(MultiRateLong, UndampedBeamAndBouncingBoulderKeepTheirEnergyOverAMillionOuterSteps) {
  const EnergyRun mr = bouncing_energy(true, 1000000, 0.0);
  // one rate at its own automatic step (about the inner step) over the same simulated time
  const EnergyRun sr = bouncing_energy(false, 0, mr.time);
  std::printf(
      "energy over %.2f s: multi-rate %ld outer steps (x %d inner) drift %.2e; one rate "
      "%ld steps drift %.2e\n",
      mr.time, mr.steps, mr.inner, mr.drift, sr.steps, sr.drift);
  ASSERT_GT(mr.inner, 1);
  EXPECT_GE(mr.steps, 1000000);
  // the same order: within a factor of three of the one-rate scheme's own error
  EXPECT_LT(mr.drift, 3.0 * sr.drift + 1e-9);
}

}  // namespace
}  // namespace sabodem::testing
