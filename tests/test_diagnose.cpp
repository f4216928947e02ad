// `diagnose` on small generated data sets (the long hidden-effect suite is not here): a
// clean set gives `none`, a large datum offset is named with its size inside the interval,
// inapplicable candidates are reported with their reason, bad links are errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>

#include "soilpen/discrepancy.hpp"
#include "soilpen/io.hpp"
#include "soilpen/soil.hpp"
#include "soilpen/soil_law.hpp"
#include "test_support.hpp"

namespace soilpen {
namespace {

ForwardSetup rigid_setup() {
  ResistanceLaw law;
  law.static_Pa = 2e5;
  law.inertial_B = 0.9;
  law.linear_Pa_s_per_m = 0;
  ForwardSetup s{read_imitator(default_data_dir() / "imitators" / "trainer.toml"), law,
                 TrajectoryOptions{}, 2};
  s.trajectory.use_cap = false;
  return s;
}

// The straight-path candidates (the planar one is slow and tested on its own).
DiagnoseOptions fast_options() {
  DiagnoseOptions o;
  o.candidates = {"overburden", "rate", "surface_layer", "moisture_cohesion", "datum_offset"};
  return o;
}

TEST(Diagnose, CleanDataGivesNoneAndReportsInapplicableCandidates) {
  const ForwardSetup setup = rigid_setup();
  const DiagnosisData data = generate_with_effect(setup, ShotDesign{{35, 45, 57}, {45, 80}, 4},
                                                  {0.02, 0, 7}, HiddenEffect{});
  const Diagnosis d = diagnose(setup, data, fast_options());
  EXPECT_EQ(d.cause, "none") << d.reason;
  EXPECT_NEAR(d.baseline.report.constants[0].value, 2e5, 0.3 * 2e5);
  ASSERT_EQ(d.candidates.size(), 5u);
  const CandidateResult& moisture = d.candidates[3];
  EXPECT_FALSE(moisture.fitted);
  EXPECT_NE(moisture.failure.find("moisture"), std::string::npos) << moisture.failure;
  EXPECT_EQ(d.residual_trends.size(), 3u);  // velocity, angle, predicted depth
  EXPECT_NEAR(d.gain_rel, 0.0, 1e-12);
}

TEST(Diagnose, ADatumOffsetThatOverburdenMimicsIsAmbiguousWithASuggestion) {
  // DESIGN.md 3.7: a datum offset and an overburden term are confused on a design of two
  // angles; with a 40 mm offset on 10-80 m/s x 45, 80 deg x 3 shots (2 % noise, seed 11)
  // both beat the baseline (Delta BIC ~ 27) but not each other: the answer must be
  // `ambiguous` naming both, with shots that would separate them - not a guess.
  const ForwardSetup setup = rigid_setup();
  const DiagnosisData data =
      generate_with_effect(setup, ShotDesign{{10, 20, 35, 50, 65, 80}, {45, 80}, 3}, {0.02, 0, 11},
                           {"datum_offset", {0.04}});
  DiagnoseOptions options = fast_options();
  options.candidates = {"overburden", "rate", "surface_layer", "datum_offset"};
  const Diagnosis d = diagnose(setup, data, options);
  ASSERT_EQ(d.cause, "ambiguous") << d.reason;
  EXPECT_NE(std::find(d.tied.begin(), d.tied.end(), "datum_offset"), d.tied.end());
  EXPECT_NE(std::find(d.tied.begin(), d.tied.end(), "overburden"), d.tied.end());
  EXPECT_GT(d.baseline.bic - d.candidates[static_cast<std::size_t>(d.best)].bic, 6);
  ASSERT_FALSE(d.suggested.empty());
  EXPECT_GT(d.suggested.front().separation, 0);
}

TEST(Diagnose, ObliqueRotationNeedsTwoAnglesAndHistoriesMustMatchAShot) {
  const ForwardSetup setup = rigid_setup();
  const DiagnosisData one_angle =
      generate_with_effect(setup, ShotDesign{{35, 57}, {60}, 3}, {0.02, 0, 3}, HiddenEffect{});
  DiagnoseOptions options;
  options.candidates = {"oblique_rotation"};
  const Diagnosis d = diagnose(setup, one_angle, options);
  ASSERT_EQ(d.candidates.size(), 1u);
  EXPECT_FALSE(d.candidates[0].fitted);
  EXPECT_NE(d.candidates[0].failure.find("60 deg"), std::string::npos) << d.candidates[0].failure;

  ShotHistory orphan;
  orphan.file = "orphan.csv";
  orphan.shot = "no-such-shot";
  EXPECT_THROW(link_histories(one_angle.observations, {orphan}), InputError);
  EXPECT_THROW(make_candidate("gremlins"), std::invalid_argument);
}

TEST(DiagnoseCli, JsonKeysAndBadData) {
  const test::TempDir dir;
  const auto gen = test::run_cli({"generate", "--velocities", "35,57", "--angles", "45,80",
                                  "--replicates", "3", "--static-Pa", "2e5", "--no-cap", "--seed",
                                  "5", "--out", (dir / "o.csv").string()});
  ASSERT_EQ(gen.status, 0) << test::describe(gen);
  const auto run = test::run_cli({"diagnose", "--data", (dir / "o.csv").string(), "--candidates",
                                  "rate,datum_offset", "--format", "json"});
  ASSERT_EQ(run.status, 0) << test::describe(run);
  const nlohmann::json j = nlohmann::json::parse(run.out);
  for (const char* key : {"cause", "tied", "effect", "rmse_before_m", "rmse_after_m",
                          "cv_rmse_before_m", "cv_rmse_after_m", "gain_rel", "candidates",
                          "residual_trends", "decision_rule", "suggested_experiment"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["candidates"].size(), 2u);
  EXPECT_TRUE(j["candidates"][0].contains("bic"));
  const auto bad =
      test::run_cli({"diagnose", "--data", (dir / "o.csv").string(), "--candidates", "gremlins"});
  EXPECT_EQ(bad.status, 2) << test::describe(bad);
  test::spit(dir / "text.csv", "velocity_mps,angle_deg,depth_m,moisture\n45,80,0.2,wet\n");
  const auto text = test::run_cli({"diagnose", "--data", (dir / "text.csv").string()});
  EXPECT_EQ(text.status, 2) << test::describe(text);
  EXPECT_NE(text.err.find("moisture"), std::string::npos) << text.err;
}

}  // namespace
}  // namespace soilpen
