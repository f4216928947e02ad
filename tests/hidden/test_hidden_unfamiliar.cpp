// Hidden-effect tests of `diagnose` on effects that are no candidate's form, on relative
// (depth-proportional) noise with and without a sigma_m column, on vertical drop tests at
// rest, and on clean data (ctest label `long`, like test_hidden_effects.cpp). The data come
// from the independent truth (tests/truth/truth.hpp), never from the model the diagnosis fits.
//
// Seeds: each test runs seeds 7001..7010; its effect size (or design) was chosen by a power
// run on the disjoint seeds 1001..1010 (the DISABLED_ tests at the end, run with
// --gtest_also_run_disabled_tests --gtest_filter='HiddenUnfamiliarPower.*'). The thresholds
// are over the 10 test seeds and stated at each test with the counts measured on both runs.
//
// What an unfamiliar effect must get: the diagnosis is not told the form, so the honest
// answers are "I do not know" (`unexplained`, or `ambiguous` with the true family tied) or the
// candidate of the closest physical family; a wrong cause named with confidence - or `none`,
// when the effect is clearly there - is a failure. Each such test also checks that the effect
// was detectable: the baseline lacks fit (its lack-of-fit or trend test fails) in >= 9 seeds.
//
// Time: each test's is stated at it, measured with two or three such runs sharing 2 busy
// cores (100-350 s a test; the planar candidate dominates on the multi-angle designs).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hidden_support.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"

namespace soilpen {
namespace {

using namespace hidden;

// The wide design with an absolute part of the noise, as a depth gauge reads: 3 % + 2 mm.
constexpr DataNoise kGaugeNoise{0.03, 0.002, true};

// Relative noise only, 5 % of the depth (a measurement whose error grows with the depth).
constexpr DataNoise kRelativeWithSigma{0.05, 0, true};
constexpr DataNoise kRelativeNoSigma{0.05, 0, false};

// The wide and the narrow (field batch) designs with 3 replicates: 36 shots, 24 degrees of
// freedom of pure error. A diagnosis on these takes 10-30 s on 2 busy cores (the planar
// candidate's solves dominate), so the suite's time, not the power, sets the replicates.
truth::Design wide_36() {
  return {{10, 30, 55, 80}, {30, 60, 90}, 3};
}
truth::Design field_36() {
  return {{35, 45, 52, 57}, {45, 60, 80}, 3};
}

bool unexplained_or_tied(const Answer& a, const std::vector<std::string>& family) {
  if (a.cause == "unexplained") return true;
  for (const std::string& f : family)
    if (a.cause == f || tied_with(a, f)) return true;
  return false;
}

// The sizes (chosen by the power runs below).
constexpr double kPower15 = 1e6;        // Pa / m^1.5
constexpr double kShortening = 0.2;     // 1 - s cos^2(theta)
constexpr double kVelocityDepth = 2e5;  // Pa s / m^2
constexpr double kRelativeOverburden = 300;
constexpr double kDropOverburden = 200;

// The drop tests' bodies and soil: 40 mm balls (a hemisphere nose, whose rear half never
// carries load in the model, as behind a sphere the soil separates), of steel (0.26 kg) and of
// aluminium (0.09 kg), dropped into a soft clay-like soil, R = 4e4 Pa (a few times an
// undrained strength of ~10 kPa), B = 1, rho = 1600 kg/m^3, the depth read at rest (stop
// velocity 0): from 0.2 to 4 m/s (2 mm to 0.8 m of drop height) a ball stops at 1 to 38 mm,
// its static resistance (~70 N fully embedded) far above its weight. Two masses, because
// with one the depth grows with the speed alone and a larger fitted B absorbs an overburden
// entirely (power run, steel ball only, k = 10-80: `none` in 40 of 40, the k interval
// +-400): at one speed the two balls reach different depths, which separates a strength
// growing with depth from one growing with speed.
constexpr double kSteelKg = 0.26, kAluminiumKg = 0.09;
ForwardSetup drop_setup() {
  ForwardSetup setup = hidden_setup();
  Imitator& im = setup.imitator;
  im.name = "steel ball 40 mm";
  im.mass_kg = kSteelKg;
  im.diameter_m = 0.04;
  im.length_m = 0.04;
  im.nose = NoseProfile{};
  im.nose.shape = NoseShape::hemisphere;
  im.nose.crh = 0.5;
  im.friction_soil = 0.3;
  im.cap.reset();
  im.centre_of_mass_from_tip_m.reset();
  im.pitch_inertia_kg_m2.reset();
  setup.law.static_Pa = 4e4;
  setup.law.inertial_B = 1.0;
  setup.law.linear_Pa_s_per_m = 0;
  setup.law.density_kg_m3 = 1600;
  setup.trajectory.stop_velocity_mps = 0;
  return setup;
}
// Six drop heights, 4 replicates of each ball at each (48 shots), one angle; noise 3 % +
// 0.3 mm.
truth::Design drop_design() {
  return {{0.2, 0.5, 1, 2, 3, 4}, {90}, 4};
}
constexpr DataNoise kDropNoise{0.03, 0.0003, true};

// The steel ball's shots (noise seed `seed`) and the aluminium ball's (seed + 100000), each
// row with its mass.
DiagnosisData drop_data(const ForwardSetup& setup, const truth::Effects& effects,
                        std::uint64_t seed) {
  DiagnosisData data = truth_data(setup, effects, drop_design(), seed, 0, kDropNoise);
  for (Observation& o : data.observations.rows) o.mass_kg = kSteelKg;
  ForwardSetup light = setup;
  light.imitator.mass_kg = kAluminiumKg;
  const DiagnosisData more =
      truth_data(light, effects, drop_design(), seed + 100000, 0, kDropNoise);
  for (Observation o : more.observations.rows) {
    o.mass_kg = kAluminiumKg;
    o.shot += "_al";
    data.observations.rows.push_back(o);
  }
  return data;
}

Tally drop_tally(const std::string& cause, double k, int first) {
  return tally(
      cause, k, first,
      [&](const ForwardSetup& setup, std::uint64_t seed) {
        return drop_data(setup, k > 0 ? overburden(k) : truth::Effects{}, seed);
      },
      drop_setup());
}

// ---- Forms no candidate has (the wide design, 3 % + 2 mm) -------------------------------

TEST(HiddenUnfamiliar, StrengthGrowingAsDepthToTheThreeHalves) {
  // R += a d^1.5. Its closest family is overburden (a static strength growing with depth;
  // d^1.5 is a convex version of its k rho g d), so `overburden` named is acceptable, as are
  // `unexplained` and `ambiguous` with overburden tied; any other cause, or `none`, is not.
  // a = 1e6 Pa/m^1.5 (+1.6e5 Pa at 0.3 m, +7e5 Pa at 0.8 m, on R = 2e5). Measured: power
  // seeds acceptable 10/10 (overburden 7, unexplained closest overburden 3), baseline lacks
  // fit 10/10; test seeds acceptable 10/10 (overburden 6, unexplained 4; margin 1), baseline
  // lacks fit 10/10 (margin 1). 290 s on 2 cores shared with two other runs.
  const Tally t =
      from_truth("power15", kPower15, power15(kPower15), wide_36(), kTestSeeds, 0, kGaugeNoise);
  EXPECT_GE(t.count([](const Answer& a) { return unexplained_or_tied(a, {"overburden"}); }), 9)
      << t.answers;
  EXPECT_GE(t.baseline_lacks_fit(), 9) << t.answers;
}

TEST(HiddenUnfamiliar, ObliqueShorteningOfTheReadDepth) {
  // The read depth x (1 - s cos^2 theta): a multiplicative shortening growing with obliquity
  // that no candidate's physics makes. oblique_rotation also shortens oblique shots, but
  // through the body's pitching, by what its planar model gives for the body, not by a free
  // factor of the reading (none at 90 deg, the same fraction at every speed); naming it (or
  // any cause) with confidence is wrong. Acceptable: `unexplained`, or `ambiguous` (whatever
  // is tied).
  // s = 0.2: 15 % shorter at 30 deg, 5 % at 60, none at 90. The surface layer is the
  // candidate that mimics it best (a layer of vertical thickness h is crossed over a longer
  // path at shallow angles). At s = 0.05 on the 96-shot wide design the layer fitted within
  // noise and was named in 3 of the 10 power seeds; at s = 0.1 on this design, in 1 of 10
  // power seeds and 1 of 10 test seeds (7006: the layer's chi2 over all 36 residuals has
  // p = 0.055, the chi2 of its 12 condition means alone p = 0.0081), both on the threshold.
  // Measured at s = 0.2: power seeds unexplained 10/10 (closest surface_layer), baseline
  // lacks fit 10/10; test seeds unexplained 10/10 (margin 1), baseline lacks fit 10/10. 317 s
  // on 2 shared cores.
  const Tally t = from_truth("oblique_shortening", kShortening, oblique_shortening(kShortening),
                             wide_36(), kTestSeeds, 0, kGaugeNoise);
  EXPECT_GE(
      t.count([](const Answer& a) { return a.cause == "unexplained" || a.cause == "ambiguous"; }),
      9)
      << t.answers;
  EXPECT_GE(t.baseline_lacks_fit(), 9) << t.answers;
}

TEST(HiddenUnfamiliar, StressGrowingWithVelocityTimesDepth) {
  // sigma += e vn d: a rate term whose coefficient grows with depth, or a depth strength that
  // grows with velocity; both rate and overburden are of its family, so either named is
  // acceptable, as are `unexplained` and `ambiguous` with one of them tied.
  // e = 2e5 Pa s/m^2 (at 55 m/s and 0.3 m, +3.3e6 Pa on the fastest elements). Measured:
  // power seeds acceptable 10/10 (unexplained closest overburden 8, overburden 2), baseline
  // lacks fit 10/10; test seeds acceptable 10/10 (unexplained 9, overburden 1; margin 1),
  // baseline lacks fit 10/10. 291 s on 2 shared cores.
  const Tally t = from_truth("velocity_depth", kVelocityDepth, velocity_depth(kVelocityDepth),
                             wide_36(), kTestSeeds, 0, kGaugeNoise);
  EXPECT_GE(t.count([](const Answer& a) {
    return unexplained_or_tied(a, {"rate", "overburden"});
  }),
            9)
      << t.answers;
  EXPECT_GE(t.baseline_lacks_fit(), 9) << t.answers;
}

// ---- Relative noise (5 % of the depth), with and without a sigma_m column ----------------
// Without sigma_m the noise comes from the replicates' pure error, sigma^2 = a^2 + (b d)^2 by
// maximum likelihood (noise.hpp), and the lack of fit is the replicate F test; with it, the
// file's sigma and the chi2 test. Each test checks that its route was taken.

bool source_is(const Tally& t, const std::string& source) {
  return t.count([&](const Answer& a) { return a.noise_source == source; }) == kSeeds;
}

// The overburden's k = 300 is the size of HiddenEffect.OverburdenOnTheWideDesign (chosen there
// at 3 % noise on 96 shots), here at 5 % on 36.
TEST(HiddenUnfamiliar, OverburdenUnderRelativeNoiseWithSigma) {
  // Measured: power seeds named 10/10, inside 10/10; test seeds named 10/10 (margin 1),
  // inside 9/10 (margin 1). 142 s on 2 shared cores.
  const Tally t = from_truth("overburden", kRelativeOverburden, overburden(kRelativeOverburden),
                             wide_36(), kTestSeeds, 0, kRelativeWithSigma);
  EXPECT_TRUE(source_is(t, "sigma_m")) << t.answers;
  expect_found(t);
}

TEST(HiddenUnfamiliar, OverburdenUnderRelativeNoiseFromReplicates) {
  // Measured: power seeds named 10/10, inside 10/10; test seeds named 10/10 (margin 1),
  // inside 9/10 (margin 1), the noise from the replicates in 10/10. 102 s on 2 shared cores.
  const Tally t = from_truth("overburden", kRelativeOverburden, overburden(kRelativeOverburden),
                             wide_36(), kTestSeeds, 0, kRelativeNoSigma);
  EXPECT_TRUE(source_is(t, "replicates")) << t.answers;
  expect_found(t);
}

TEST(HiddenUnfamiliar, CleanUnderRelativeNoiseWithSigmaGivesNone) {
  // Measured: power seeds none 10/10; test seeds none 10/10 (margin 1). 127 s on 2 shared
  // cores.
  const Tally t = from_truth("none", 0, {}, wide_36(), kTestSeeds, 0, kRelativeWithSigma);
  EXPECT_TRUE(source_is(t, "sigma_m")) << t.answers;
  EXPECT_GE(t.none, 9) << t.answers;
}

TEST(HiddenUnfamiliar, CleanUnderRelativeNoiseFromReplicatesGivesNone) {
  // Measured: power seeds none 10/10; test seeds none 10/10 (margin 1). 318 s on 2 shared
  // cores.
  const Tally t = from_truth("none", 0, {}, wide_36(), kTestSeeds, 0, kRelativeNoSigma);
  EXPECT_TRUE(source_is(t, "replicates")) << t.answers;
  EXPECT_GE(t.none, 9) << t.answers;
}

// ---- Vertical drop tests, depths at rest -------------------------------------------------

TEST(HiddenUnfamiliar, OverburdenInDropTestsAtRest) {
  // R + k rho g d with k = 200 (3.1 MPa per metre: at 25 mm, +78 kPa on R = 40 kPa; a
  // bearing-capacity-like factor, of the order of the k = 300 of the trainer's tests).
  // Measured: power seeds named 10/10, inside 10/10; test seeds named 10/10, inside 10/10
  // (margins 1 and 2). 236 s on 2 shared cores.
  expect_found(drop_tally("overburden", kDropOverburden, kTestSeeds));
}

TEST(HiddenUnfamiliar, CleanDropTestsGiveNone) {
  // Measured: power seeds none 10/10; test seeds none 10/10 (margin 1). 132 s.
  const Tally t = drop_tally("none", 0, kTestSeeds);
  EXPECT_GE(t.none, 9) << t.answers;
}

// ---- Clean data (3 % + 2 mm) -------------------------------------------------------------

TEST(HiddenUnfamiliar, CleanWideDesignGivesNone) {
  // The null of the three tests above. Measured: power seeds none 10/10; test seeds none
  // 10/10 (margin 1). 329 s on 2 shared cores.
  const Tally t = from_truth("none", 0, {}, wide_36(), kTestSeeds, 0, kGaugeNoise);
  EXPECT_GE(t.none, 9) << t.answers;
}

TEST(HiddenUnfamiliar, CleanFieldBatchGivesNone) {
  // Measured: power seeds none 10/10; test seeds none 10/10 (margin 1). 352 s on 2 shared
  // cores.
  const Tally t = from_truth("none", 0, {}, field_36(), kTestSeeds, 0, kGaugeNoise);
  EXPECT_GE(t.none, 9) << t.answers;
}

// ---- The power runs that chose the sizes (seeds 1001..1010; not part of the suite) -------
// Each prints a tally per size tried.

TEST(HiddenUnfamiliarPower, DISABLED_Power15) {
  for (const double a : {kPower15})
    from_truth("power15", a, power15(a), wide_36(), kPowerSeeds, 0, kGaugeNoise);
}
TEST(HiddenUnfamiliarPower, DISABLED_ObliqueShortening) {
  for (const double s : {kShortening})
    from_truth("oblique_shortening", s, oblique_shortening(s), wide_36(), kPowerSeeds, 0,
               kGaugeNoise);
}
TEST(HiddenUnfamiliarPower, DISABLED_VelocityDepth) {
  for (const double e : {kVelocityDepth})
    from_truth("velocity_depth", e, velocity_depth(e), wide_36(), kPowerSeeds, 0, kGaugeNoise);
}
TEST(HiddenUnfamiliarPower, DISABLED_RelativeNoise) {
  for (const DataNoise& noise : {kRelativeWithSigma, kRelativeNoSigma}) {
    from_truth("overburden", kRelativeOverburden, overburden(kRelativeOverburden), wide_36(),
               kPowerSeeds, 0, noise);
    from_truth("none", 0, {}, wide_36(), kPowerSeeds, 0, noise);
  }
}
TEST(HiddenUnfamiliarPower, DISABLED_Drop) {
  drop_tally("overburden", kDropOverburden, kPowerSeeds);
  drop_tally("none", 0, kPowerSeeds);
}
TEST(HiddenUnfamiliarPower, DISABLED_Clean) {
  from_truth("none", 0, {}, wide_36(), kPowerSeeds, 0, kGaugeNoise);
  from_truth("none", 0, {}, field_36(), kPowerSeeds, 0, kGaugeNoise);
}

}  // namespace
}  // namespace soilpen
