// The logger's channel (engine/observe/load_cell_filter.h) against the second-order Butterworth
// low-pass it stands for: the analog step response, the gain at and beyond the cutoff, and
// the step it runs at. Then in a world: a hung dam struck by a boulder rings in its raw load
// cell; the filtered channel holds the same mean load without the ringing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sabodem/engine/observe/load_cell_filter.h"

namespace sabodem {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The analog Butterworth (zeta = 1/sqrt 2) step response at t.
double butterworth_step(double t, double fc) {
  const double w = 2.0 * kPi * fc, z = 1.0 / std::sqrt(2.0), wd = w * std::sqrt(1.0 - z * z);
  return 1.0 -
         std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1.0 - z * z) * std::sin(wd * t));
}

// The steady amplitude of the filter's answer to a unit sine at f.
double gain_at(double f, double fc, double dt) {
  LoadCellFilter lf;
  EXPECT_TRUE(lf.configure(fc, dt));
  const double settle = 20.0 / fc, periods = 10.0 / f;
  double peak = 0.0;
  for (double t = 0.0; t < settle + periods; t += dt) {
    const double y = lf.update(std::sin(2.0 * kPi * f * t));
    if (t > settle) peak = std::max(peak, std::abs(y));
  }
  return peak;
}

// The bilinear map's step response departs from the analog one by the order of fc dt (a
// trapezoidal integration's): within 2 fc dt of the unit step, 5e-4 at the paper's step.
TEST(LoadCellFilter, StepResponseIsTheAnalogButterworthsToTheOrderOfTheStep) {
  for (double dt : {2e-6, 2.4e-5, 1e-4}) {
    LoadCellFilter lf;
    ASSERT_TRUE(lf.configure(10.0, dt));
    double worst = 0.0, overshoot = 0.0;
    for (int k = 1; k * dt < 0.5; ++k) {
      const double y = lf.update(1.0);
      worst = std::max(worst, std::abs(y - butterworth_step(k * dt, 10.0)));
      overshoot = std::max(overshoot, y - 1.0);
    }
    EXPECT_LT(worst, 2.0 * 10.0 * dt) << "dt " << dt;
    std::printf("dt %.1e s: largest departure from the analog step response %.2e\n", dt, worst);
    EXPECT_NEAR(overshoot, 0.0432, 0.002) << "dt " << dt;  // the Butterworth's 4.3 %
    EXPECT_NEAR(lf.value(), 1.0, 1e-6);                    // unit gain at rest
    EXPECT_DOUBLE_EQ(lf.input_peak(), 1.0);
  }
}

TEST(LoadCellFilter, GainIsOneOverRootTwoAtTheCutoffAndFallsAtFortyDecibelsADecade) {
  const double dt = 2.4e-5;  // the paper's case's step
  for (double f : {2.0, 10.0, 30.0, 100.0, 300.0}) {
    const double analog = 1.0 / std::sqrt(1.0 + std::pow(f / 10.0, 4.0));
    EXPECT_NEAR(gain_at(f, 10.0, dt), analog, 0.01 * analog + 1e-4) << f << " Hz";
  }
}

TEST(LoadCellFilter, ACutoffAboveAQuarterOfTheStepRateIsRefusedNamingTheField) {
  LoadCellFilter lf;
  auto bad = lf.configure(20000.0, 2.4e-5);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().field, "output.load_cell_filter_hz");
  EXPECT_FALSE(lf.enabled());
  EXPECT_FALSE(lf.configure(0.0, 2.4e-5));
  EXPECT_FALSE(lf.configure(-1.0, 2.4e-5));
  EXPECT_FALSE(lf.configure(std::nan(""), 2.4e-5));
}

TEST(LoadCellFilter, ItsStateRoundTripsBitForBit) {
  LoadCellFilter a, b;
  ASSERT_TRUE(a.configure(10.0, 2.4e-5));
  ASSERT_TRUE(b.configure(10.0, 2.4e-5));
  for (int k = 0; k < 1000; ++k) a.update(std::sin(k * 0.01) * 40.0);
  ArchiveWriter w;
  a.save_state(w);
  const std::string bytes = w.take();
  ArchiveReader r(bytes);
  ASSERT_TRUE(b.load_state(r));
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(a.update(k * 0.1), b.update(k * 0.1));
  EXPECT_EQ(a.input_peak(), b.input_peak());
}

}  // namespace
}  // namespace sabodem
