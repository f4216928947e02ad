// Calibration of the effect sizes `diagnose` reports (ctest label `long`): is the 95 %
// interval of a candidate's size what it says, on data from the independent truth
// (tests/truth/truth.hpp)? Ten seeds cannot tell: a calibrated interval leaves the truth
// outside in 2 or more of 10 with probability 8.6 %, whatever the effect's size, so the
// count of the hidden-effect tests (test_hidden_effects.cpp, >= 8 of 10 inside) is a coarse
// check. Here each candidate is fitted alone (no discrepancy map, so a seed costs about a
// second) on 40 seeds, 7101..7140, disjoint from the hidden-effect tests' 7001..7010 and
// the power runs' 1001..1010; the design, soil and noise are those tests' (3 % of the depth,
// sigma given).
//
// With z = (estimate - truth) / standard error per seed, standard normal for a calibrated,
// unbiased estimate, the thresholds are each a 0.5 % test of that hypothesis over 40 seeds:
// - |mean z| <= 0.45 (2.85 standard errors of a mean of 40: p = 0.0044): no bias;
// - mean z^2 within [0.52, 1.67] (chi^2 with 40 degrees of freedom over 40, 0.5 % and
//   99.5 % quantiles): the standard error is the estimate's spread, neither too small (an
//   interval too narrow) nor too large;
// - the truth inside the 95 % interval in >= 34 of 40 (binomial, p = 0.0034 at 0.95).
// A wrong candidate constant (e.g. overburden weakened 4x) moves the estimate by many
// standard errors, so mean z fails first.
// Mean z^2 runs above 1 on all three (1.10-1.37): the Wald standard errors may be 5-17 %
// small on this design, which the 95 % interval's count does not resolve at 40 seeds.
#include <gtest/gtest.h>

#include <cmath>

#include "hidden_support.hpp"

namespace soilpen {
namespace {

using namespace hidden;

constexpr int kCalibrationSeeds = 7101;
constexpr int kCalibrationCount = 40;

void expect_calibrated(const Calibration& c) {
  EXPECT_EQ(c.fitted, c.seeds);
  EXPECT_LE(std::abs(c.mean_z), 0.45);
  EXPECT_GE(c.mean_z2, 0.52);
  EXPECT_LE(c.mean_z2, 1.67);
  EXPECT_GE(c.inside, 34);
}

TEST(HiddenCalibration, OverburdenOnTheWideDesign) {
  // k = 300 as in HiddenEffect.OverburdenOnTheWideDesign. Measured: mean z +0.107 (margin
  // 0.34), mean z^2 1.33 (margin 0.34), inside 36 of 40 (margin 2); estimates 301.6 with
  // sd 18.5 against a mean standard error of 16.1.
  expect_calibrated(calibrate("overburden", 300, overburden(300), wide_design(), kCalibrationSeeds,
                              kCalibrationCount));
}

TEST(HiddenCalibration, DatumOffsetOnTheWideDesign) {
  // Depths read 20 mm too deep, as in HiddenEffect.DatumOffsetOnTheWideDesign. Measured:
  // mean z +0.088 (margin 0.36), mean z^2 1.37 (margin 0.30), inside 36 of 40 (margin 2);
  // estimates 20.06 mm with sd 1.13 mm against a mean standard error of 0.96 mm.
  expect_calibrated(calibrate("datum_offset", 0.02, datum(0.02), wide_design(), kCalibrationSeeds,
                              kCalibrationCount));
}

TEST(HiddenCalibration, RateFromDepthsOnTheWideDesign) {
  // C = 1e5 Pa s/m, as in HiddenEffect.RateFromDepthsOnTheWideDesign. Measured: mean z
  // +0.194 (margin 0.26), mean z^2 1.10 (margin 0.57), inside 37 of 40 (margin 3);
  // estimates 1.015e5 with sd 9.0e3 against a mean standard error of 8.6e3.
  expect_calibrated(
      calibrate("rate", 1e5, rate(1e5), wide_design(), kCalibrationSeeds, kCalibrationCount));
}

}  // namespace
}  // namespace soilpen
