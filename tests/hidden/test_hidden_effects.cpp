// Hidden-effect tests of `diagnose` (ctest label `long`, so `ctest -LE long` skips them).
// The data come from the independent truth (tests/truth/truth.hpp: a straight-path model
// written without soilpen's code, each effect coded from its physical definition), not from
// the model the diagnosis fits; seeded Gaussian noise, 3 % of the depth, sigma given.
// Exceptions, stated at the test: the oblique rotation (the truth has no pitching model) and
// the rate seen in force histories (the diagnosis reads CFC-filtered forces the truth does
// not sample) take their data from soilpen's generate_with_effect.
//
// Seeds: each test runs seeds 7001..7010. Its effect size was chosen by a power run on the
// disjoint seeds 1001..1010 (the DISABLED_Power* tests below, run with
// --gtest_also_run_disabled_tests), as one where the right cause is named in 10 of 10 there,
// so that a test does not sit on its threshold. Thresholds over the 10 test seeds: the
// right cause named in >= 9 and the true size inside the reported 95 % interval in >= 8;
// clean data give `none` in >= 9; where the design cannot identify the effect, no wrong
// cause named in more than 1. The counts measured (power seeds / test seeds) are stated at
// each test where they have been run; a test without them has not been measured on these
// seeds yet. Whether the 95 % intervals hold what they claim takes more than 10 seeds: that
// is test_hidden_calibration.cpp, on 40.
//
// The soil: R = 2e5 Pa, B = 0.9, C = 0 (a sand with some static strength, so that R and B
// both matter), the trainer's rigid nose (ogive CRH 1.5, 82 mm, 3.2 kg, mu = 0.4). t_max is
// 1 s, so that every run (model and truth) ends at the stop velocity, not at the time bound.
#include <gtest/gtest.h>

#include <string>

#include "hidden_support.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/penetration/planar.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace soilpen {
namespace {

using namespace hidden;

// ---- The tests (seeds 7001..7010) ------------------------------------------------------

TEST(HiddenEffect, OverburdenOnTheWideDesign) {
  // k = 300: static strength + 300 rho g d at each element's depth d (+5 MPa per metre).
  // Measured: power seeds named 10/10, inside 10/10; test seeds named 10/10 (margin 1),
  // inside 8/10 (margin 0 in the count). The count of a calibrated 95 % interval is binomial
  // whatever the effect's size (k = 500 also gives 8/10 here), so a larger size cannot give
  // it a margin; the interval's calibration is tested on 40 seeds instead
  // (HiddenCalibration.OverburdenOnTheWideDesign). No seed is near a numerical edge: the
  // closest interval end lies 2.1 from the truth (0.13 standard errors, seed 7005).
  expect_found(from_truth("overburden", 300, overburden(300), wide_design(), kTestSeeds));
}

TEST(HiddenEffect, RateFromDepthsOnTheWideDesign) {
  // C = 1e5 Pa s/m, depths only (5e4 had been named in 9 of 10 and covered in 8: on both
  // thresholds). Measured: power seeds named 10/10, inside 9/10; test seeds named 10/10
  // (margin 1), inside 9/10 (margin 1).
  expect_found(from_truth("rate", 1e5, rate(1e5), wide_design(), kTestSeeds));
}

TEST(HiddenEffect, RateFromHistoriesOnTheFieldBatch) {
  // C = 5e4 Pa s/m on the trainer's own design, with a force-depth history (40 points, 3 %
  // of its peak per point) of the first shot of each of the 12 conditions: the histories
  // separate the velocity effect from R and B, which the depths of this design cannot.
  // Data from generate_with_effect (the histories are the model's CFC-filtered forces).
  HistoryDesign h;
  h.enabled = true;
  expect_found(tally("rate", 5e4, kTestSeeds, [&](const ForwardSetup& setup, std::uint64_t seed) {
    return generate_with_effect(setup, shot_design(field_batch()), {kNoise, 0, seed},
                                {"rate", {5e4}}, h);
  }));
}

TEST(HiddenEffect, SurfaceLayerOnTheWideDesign) {
  // A 50 mm top layer 5e5 Pa stronger; the size reported is its thickness h.
  // Measured: power seeds named 10/10, inside 10/10; test seeds named 10/10 (margin 1),
  // inside 10/10 (margin 2).
  expect_found(from_truth("surface_layer", 0.05, layer(0.05, 5e5), wide_design(), kTestSeeds));
}

TEST(HiddenEffect, MoistureCohesionOnTheFieldBatch) {
  // R + 2e6 Pa per unit moisture, moisture uniform in [0, 0.2] (so up to +4e5 Pa).
  // Measured: power seeds named 10/10, inside 10/10.
  expect_found(from_truth("moisture_cohesion", 2e6, moisture(2e6), field_batch(), kTestSeeds, 0.2));
}

TEST(HiddenEffect, DatumOffsetOnTheWideDesign) {
  // Depths read 20 mm too deep. Measured: power seeds named 10/10, inside 9/10; test seeds
  // named 10/10 (margin 1), inside 8/10 (margin 0 in the count; d = 30 mm gives the same).
  // As for the overburden, the count cannot be given a margin by the size; the interval's
  // calibration is tested on 40 seeds (HiddenCalibration.DatumOffsetOnTheWideDesign). The
  // closest interval end lies 0.07 mm from the truth (0.07 standard errors, seed 7005), far
  // above the solver's 1e-7 relative.
  expect_found(from_truth("datum_offset", 0.02, datum(0.02), wide_design(), kTestSeeds));
}

// The oblique rotation's hidden size: the centre of mass 150 mm from the tip (0.45 of the
// length), ahead of the uniform solid's 184.3 mm the fit starts from - a real bomb's heavier
// nose places it further forward (data/imitators/README.md). The runs end at the 20 ms of
// the study's FE runs: given a second, the planar body at 10 m/s and 30 deg pitches nose-up,
// broaches and leaves the soil (a negative final depth, refused by the generator).
constexpr double kObliqueCentreOfMass = 0.15;

ForwardSetup oblique_setup() {
  ForwardSetup setup = hidden_setup();
  setup.trajectory.t_max_s = 0.02;
  return setup;
}

Tally oblique_tally(int first) {
  return tally(
      "oblique_rotation", kObliqueCentreOfMass, first,
      [&](const ForwardSetup& setup, std::uint64_t seed) {
        return generate_with_effect(setup, shot_design(wide_design()), {kNoise, 0, seed},
                                    {"oblique_rotation", {kObliqueCentreOfMass}});
      },
      oblique_setup());
}

TEST(HiddenEffect, ObliqueRotationOnTheWideDesign) {
  // Data from the planar (pitching) model through generate_with_effect: the truth has no
  // pitching model. The size is the centre of mass, fitted with R and B. Measured: power
  // seeds named 10/10, inside 10/10; test seeds named 10/10 (margin 1), inside 9/10
  // (margin 1); G within 2.3 mm of the truth on every seed, Delta BIC over the baseline
  // 8258 - 9251.
  expect_found(oblique_tally(kTestSeeds));
}

TEST(HiddenEffect, CleanDataGivesNone) {
  // No effect, the field batch with a moisture column (so all six candidates are fitted).
  // Measured: power seeds none 10/10.
  const Tally t = from_truth("none", 0, {}, field_batch(), kTestSeeds, 0.2);
  EXPECT_GE(t.none, 9) << t.answers;
}

TEST(HiddenEffect, RateFromFieldBatchDepthsAloneIsNeverNamedWrongly) {
  // docs/physics.md, diagnosis: depths of the field batch cannot tell a 2e4 Pa s/m rate term
  // from the fitted R and B: the answer may be none, ambiguous or rate, but a wrong cause
  // named with confidence in at most 1 of 10 seeds.
  const Tally t = from_truth("rate", 2e4, rate(2e4), field_batch(), kTestSeeds);
  EXPECT_LE(t.wrong + t.unexplained, 1) << t.answers;
}

// ---- The power runs that chose the sizes (seeds 1001..1010; not part of the suite) -------
// Each prints its tally per size; a size qualifies when the right cause is named in 10 of
// 10. Run: build/soilpen_hidden_tests --gtest_also_run_disabled_tests
//          --gtest_filter='HiddenEffectPower.*'

TEST(HiddenEffectPower, DISABLED_Overburden) {
  from_truth("overburden", 300, overburden(300), wide_design(), kPowerSeeds);
}
TEST(HiddenEffectPower, DISABLED_RateFromDepths) {
  from_truth("rate", 1e5, rate(1e5), wide_design(), kPowerSeeds);
}
TEST(HiddenEffectPower, DISABLED_RateFromHistories) {
  HistoryDesign h;
  h.enabled = true;
  tally("rate", 5e4, kPowerSeeds, [&](const ForwardSetup& setup, std::uint64_t seed) {
    return generate_with_effect(setup, shot_design(field_batch()), {kNoise, 0, seed},
                                {"rate", {5e4}}, h);
  });
}
TEST(HiddenEffectPower, DISABLED_SurfaceLayer) {
  from_truth("surface_layer", 0.05, layer(0.05, 5e5), wide_design(), kPowerSeeds);
}
TEST(HiddenEffectPower, DISABLED_MoistureCohesion) {
  from_truth("moisture_cohesion", 2e6, moisture(2e6), field_batch(), kPowerSeeds, 0.2);
}
TEST(HiddenEffectPower, DISABLED_DatumOffset) {
  from_truth("datum_offset", 0.02, datum(0.02), wide_design(), kPowerSeeds);
}
TEST(HiddenEffectPower, DISABLED_ObliqueRotation) {
  oblique_tally(kPowerSeeds);
}
TEST(HiddenEffectPower, DISABLED_Clean) {
  from_truth("none", 0, {}, field_batch(), kPowerSeeds, 0.2);
}

}  // namespace
}  // namespace soilpen
