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
// seeds yet.
//
// The soil: R = 2e5 Pa, B = 0.9, C = 0 (a sand with some static strength, so that R and B
// both matter), the trainer's rigid nose (ogive CRH 1.5, 82 mm, 3.2 kg, mu = 0.4). t_max is
// 1 s, so that every run (model and truth) ends at the stop velocity, not at the time bound.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "reference_setup.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/penetration/planar.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "truth.hpp"

namespace soilpen {
namespace {

constexpr int kSeeds = 10;
constexpr int kTestSeeds = 7001;
constexpr int kPowerSeeds = 1001;
constexpr double kNoise = 0.03;

ForwardSetup hidden_setup() {
  ForwardSetup setup = test::rigid_reference_setup();
  setup.trajectory.t_max_s = 1.0;
  return setup;
}

// The truth's body and soil from the setup's numbers (only the numbers: the truth has its
// own physics).
truth::Body truth_body(const ForwardSetup& setup) {
  truth::Body b;
  b.mass_kg = setup.imitator.mass_kg;
  b.diameter_m = setup.imitator.diameter_m;
  b.nose = truth::Nose::ogive;
  b.crh = setup.imitator.nose.crh;
  b.friction = setup.imitator.friction_soil;
  return b;
}
truth::Soil truth_soil(const ForwardSetup& setup) {
  truth::Soil s;
  s.static_Pa = setup.law.static_Pa;
  s.inertial_B = setup.law.inertial_B;
  s.linear_Pa_s_per_m = setup.law.linear_Pa_s_per_m;
  s.density_kg_m3 = setup.law.density_kg_m3;
  return s;
}

// The trainer's field batch (docs/physics.md, diagnosis): 35-57 m/s x 45, 60, 80 deg x 8 = 96.
truth::Design field_batch() {
  return {{35, 45, 52, 57}, {45, 60, 80}, 8};
}
// A wide design spanning 10-80 m/s and 30-90 deg: 4 x 3 conditions x 8 shots = 96.
truth::Design wide_design() {
  return {{10, 30, 55, 80}, {30, 60, 90}, 8};
}
ShotDesign shot_design(const truth::Design& d) {
  return {d.velocities_mps, d.angles_deg, d.replicates};
}

DiagnosisData truth_data(const ForwardSetup& setup, const truth::Effects& effects,
                         const truth::Design& design, std::uint64_t seed, double moisture_max) {
  const std::vector<truth::Row> rows = truth::generate(
      truth_body(setup), truth_soil(setup), effects, design, {kNoise, 0, seed}, moisture_max);
  DiagnosisData data;
  ObservationSet& set = data.observations;
  set.file = "(truth)";
  set.has_sigma = true;
  if (moisture_max > 0) set.covariate_names.push_back("moisture");
  for (const truth::Row& r : rows) {
    Observation o;
    o.shot = r.shot;
    o.velocity_mps = r.velocity_mps;
    o.angle_deg = r.angle_deg;
    o.depth_m = r.depth_m;
    o.sigma_m = r.sigma_m;
    if (moisture_max > 0) o.covariates["moisture"] = r.moisture;
    set.rows.push_back(o);
  }
  return data;
}

struct Tally {
  int named = 0, inside = 0, wrong = 0, none = 0;
  std::string answers;  // per seed: the answer, and the best candidate's size and interval
};

// Diagnoses the data of `make(seed)` for seeds first..first+9; `cause` is the right answer
// and `truth_size` the effect's size in the candidate's constant.
template <class Make>
Tally tally(const std::string& cause, double truth_size, int first, const Make& make,
            const ForwardSetup& setup = hidden_setup()) {
  Tally t;
  for (int seed = first; seed < first + kSeeds; ++seed) {
    const DiagnosisData data = make(setup, static_cast<std::uint64_t>(seed));
    const Diagnosis d = diagnose(setup, data);
    t.answers += "\n  seed " + std::to_string(seed) + ": " + d.cause;
    if (d.best >= 0) {
      const CandidateResult& best = d.candidates[static_cast<std::size_t>(d.best)];
      t.answers += " (best " + best.name + " " + best.size_name + " = " +
                   std::to_string(best.size) + " in [" + std::to_string(best.size_low) + ", " +
                   std::to_string(best.size_high) + "], dBIC vs baseline " +
                   std::to_string(d.baseline.bic - best.bic) + ")";
    }
    if (d.cause == cause && cause != "none") {
      ++t.named;
      const CandidateResult& best = d.candidates[static_cast<std::size_t>(d.best)];
      if (best.size_low <= truth_size && truth_size <= best.size_high) ++t.inside;
    } else if (d.cause == "none") {
      ++t.none;
    } else if (d.cause != "ambiguous") {
      ++t.wrong;
    }
  }
  std::printf("[ tally    ] %s size %g seeds %d..%d: named %d inside %d none %d wrong %d%s\n",
              cause.c_str(), truth_size, first, first + kSeeds - 1, t.named, t.inside, t.none,
              t.wrong, t.answers.c_str());
  return t;
}

Tally from_truth(const std::string& cause, double size, const truth::Effects& effects,
                 const truth::Design& design, int first, double moisture_max = 0) {
  return tally(cause, size, first, [&](const ForwardSetup& setup, std::uint64_t seed) {
    return truth_data(setup, effects, design, seed, moisture_max);
  });
}

void expect_found(const Tally& t) {
  EXPECT_GE(t.named, 9) << t.answers;
  EXPECT_GE(t.inside, 8) << t.answers;
}

truth::Effects overburden(double k) {
  truth::Effects e;
  e.overburden_k = k;
  return e;
}
truth::Effects rate(double c) {
  truth::Effects e;
  e.rate_Pa_s_per_m = c;
  return e;
}
truth::Effects layer(double h, double pa) {
  truth::Effects e;
  e.layer_thickness_m = h;
  e.layer_Pa = pa;
  return e;
}
truth::Effects moisture(double c) {
  truth::Effects e;
  e.moisture_Pa_per_unit = c;
  return e;
}
truth::Effects datum(double m) {
  truth::Effects e;
  e.datum_offset_m = m;
  return e;
}

// ---- The tests (seeds 7001..7010) ------------------------------------------------------

TEST(HiddenEffect, OverburdenOnTheWideDesign) {
  // k = 300: static strength + 300 rho g d at each element's depth d (+5 MPa per metre).
  // Measured: power seeds named 10/10, inside 10/10; test seeds named 10/10 (margin 1),
  // inside 8/10 (margin 0: on its threshold, though the power seeds covered 10/10).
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
  // named 10/10 (margin 1), inside 8/10 (margin 0: on its threshold).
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
  EXPECT_LE(t.wrong, 1) << t.answers;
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
