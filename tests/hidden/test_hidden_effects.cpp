// Hidden-effect tests of `diagnose` (ctest label `long`, so `ctest -LE long` skips
// them): data generated inside the test from the model with one effect of a known size and
// seeded noise (seeds 1001..1010), diagnosed with every candidate. Over the 10 seeds the
// right cause must be named in at least 9, the true size must lie inside the reported 95 %
// interval in at least 8, clean data must give `none` in at least 9, and where the design
// cannot identify the effect no wrong cause may be named in more than 1.
//
// The soil: R = 2e5 Pa, B = 0.9, C = 0 (a sand with some static strength, so that R and B
// both matter), the trainer's rigid nose, 3 % relative depth noise. The sizes are those
// `soilpen diagnose --power` finds detectable on these designs, or larger (README, "Power of
// the shipped designs": measured 2026-12-16).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "reference_setup.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/penetration/planar.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace soilpen {
namespace {

constexpr int kSeeds = 10;
constexpr double kNoise = 0.03;

// The trainer's field batch (docs/physics.md, diagnosis): 35-57 m/s x 45, 60, 80 deg x 8 shots = 96.
ShotDesign field_batch() {
  return {{35, 45, 52, 57}, {45, 60, 80}, 8};
}
// A wide design spanning 10-80 m/s and 30-90 deg: 4 x 3 conditions x 8 shots = 96.
ShotDesign wide_design() {
  return {{10, 30, 55, 80}, {30, 60, 90}, 8};
}

struct Tally {
  int named = 0, inside = 0, wrong = 0, none = 0;
  std::string answers;  // per seed: the answer, and the size with its interval
};

// `truth` is the effect's reported size; NaN to take it from the hidden values.
Tally run(const HiddenEffect& effect, const ShotDesign& design, const HistoryDesign& histories = {},
          double moisture_max = 0, double truth = std::numeric_limits<double>::quiet_NaN()) {
  const ForwardSetup setup = test::rigid_reference_setup();
  if (std::isnan(truth) && effect.cause != "none")
    truth = effect.values.at(make_candidate(effect.cause)->size_index());
  Tally t;
  for (int seed = 1001; seed < 1001 + kSeeds; ++seed) {
    const DepthNoise noise{kNoise, 0, static_cast<std::uint64_t>(seed)};
    const DiagnosisData data =
        generate_with_effect(setup, design, noise, effect, histories, moisture_max);
    const Diagnosis d = diagnose(setup, data);
    t.answers += "\n  seed " + std::to_string(seed) + ": " + d.cause;
    if (d.best >= 0) {
      const CandidateResult& best = d.candidates[static_cast<std::size_t>(d.best)];
      t.answers += " (best " + best.name + " " + best.size_name + " = " +
                   std::to_string(best.size) + " in [" + std::to_string(best.size_low) + ", " +
                   std::to_string(best.size_high) + "], dBIC vs baseline " +
                   std::to_string(d.baseline.bic - best.bic) + ")";
    }
    if (d.cause == effect.cause && effect.cause != "none") {
      ++t.named;
      const CandidateResult& best = d.candidates[static_cast<std::size_t>(d.best)];
      if (best.size_low <= truth && truth <= best.size_high) ++t.inside;
    } else if (d.cause == "none") {
      ++t.none;
    } else if (d.cause != "ambiguous") {
      ++t.wrong;
    }
  }
  return t;
}

void expect_found(const Tally& t) {
  EXPECT_GE(t.named, 9) << t.answers;
  EXPECT_GE(t.inside, 8) << t.answers;
}

TEST(HiddenEffect, OverburdenOnTheWideDesign) {
  // k = 300: static strength + 300 rho g z, i.e. +5 MPa per metre of depth.
  expect_found(run({"overburden", {300}}, wide_design()));
}

TEST(HiddenEffect, RateFromDepthsOnTheWideDesign) {
  // C = 5e4 Pa s/m, depths only.
  expect_found(run({"rate", {5e4}}, wide_design()));
}

TEST(HiddenEffect, RateFromHistoriesOnTheFieldBatch) {
  // C = 5e4 Pa s/m on the trainer's own design, with a force-depth history (40 points, 3 %
  // of its peak per point) of the first shot of each of the 12 conditions: the histories
  // separate the velocity effect from R and B, which the depths of this design cannot.
  HistoryDesign h;
  h.enabled = true;
  expect_found(run({"rate", {5e4}}, field_batch(), h));
}

TEST(HiddenEffect, SurfaceLayerOnTheWideDesign) {
  // A 50 mm top layer 5e5 Pa stronger; the size reported is its thickness h.
  expect_found(run({"surface_layer", {0.05, 5e5}}, wide_design()));
}

TEST(HiddenEffect, MoistureCohesionOnTheFieldBatch) {
  // R + 2e6 Pa per unit moisture, moisture uniform in [0, 0.2] (so up to +4e5 Pa).
  expect_found(run({"moisture_cohesion", {2e6}}, field_batch(), {}, 0.2));
}

TEST(HiddenEffect, DatumOffsetOnTheWideDesign) {
  // Depths read 20 mm too deep.
  expect_found(run({"datum_offset", {0.02}}, wide_design()));
}

TEST(HiddenEffect, ObliqueRotationOnTheWideDesign) {
  // The data come from the planar (pitching) model; the size is the vertical-depth ratio
  // planar / straight at the shallowest angle (30 deg) and the mean velocity (43.75 m/s) at
  // the true R and B, computed here from the two models.
  const ForwardSetup setup = test::rigid_reference_setup();
  const ImpactConditions shallow{43.75, 30};
  PlanarOptions planar;
  const double ratio =
      PlanarModel(setup.imitator, setup.law).solve(shallow, planar).depth_m /
      PenetrationModel(setup.imitator, setup.law).solve(shallow, setup.trajectory).depth_m;
  expect_found(run({"oblique_rotation", {}}, wide_design(), {}, 0, ratio));
}

TEST(HiddenEffect, CleanDataGivesNone) {
  // No effect, the field batch with a moisture column (so all six candidates are fitted).
  const Tally t = run({"none", {}}, field_batch(), {}, 0.2);
  EXPECT_GE(t.none, 9) << t.answers;
}

TEST(HiddenEffect, RateFromFieldBatchDepthsAloneIsNeverNamedWrongly) {
  // docs/physics.md, diagnosis: depths of the field batch cannot tell a 2e4 Pa s/m rate term from the
  // fitted R and B: the answer may be none, ambiguous or rate, but a wrong cause named with
  // confidence in at most 1 of 10 seeds.
  const Tally t = run({"rate", {2e4}}, field_batch());
  EXPECT_LE(t.wrong, 1) << t.answers;
}

}  // namespace
}  // namespace soilpen
