// The diagnosis's noise model and lack-of-fit tests (noise.hpp) against closed forms and
// generated replicates; the adequacy rule and single-angle data through diagnose.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "reference_setup.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/diagnosis/noise.hpp"
#include "soilpen/diagnosis/synthetic.hpp"

namespace soilpen {
namespace {

ObservationSet rows_at(const std::vector<double>& velocities, const std::vector<double>& angles) {
  ObservationSet set;
  for (std::size_t i = 0; i < velocities.size(); ++i) {
    Observation o;
    o.velocity_mps = velocities[i];
    o.angle_deg = angles[i];
    o.depth_m = 0.3;
    set.rows.push_back(o);
  }
  return set;
}

TEST(NoiseModel, ReplicateGroupsUseTheStatedTolerance) {
  // 35.0 and 35.1 m/s differ by 0.29 % (< 0.5 %), 36 m/s by 2.9 %; 60.2 deg is within
  // 0.25 deg of 60, 61 is not.
  const ObservationSet set =
      rows_at({35.0, 35.1, 36.0, 35.0, 35.0}, {60.0, 60.2, 60.0, 61.0, 60.0});
  const auto groups = replicate_groups(set, ReplicateTolerance{});
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_EQ(groups[0], (std::vector<std::size_t>{0, 1, 4}));
  EXPECT_EQ(groups[1], (std::vector<std::size_t>{2}));
  EXPECT_EQ(groups[2], (std::vector<std::size_t>{3}));
  ReplicateTolerance bad;
  bad.angle_deg = -1;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(NoiseModel, MaximumLikelihoodRecoversAbsoluteAndRelativeParts) {
  // 30 conditions, depths 0.1 ... 1.0 m, 8 replicates each, sigma^2 = a^2 + (b d)^2 with
  // a = 2 mm, b = 3 % (seeded). With 210 degrees of freedom the relative part's standard
  // error is ~ 5 % of b; the absolute part, seen only at the shallow end, ~ 25 % of a. The
  // tolerances are 4 and 3 of those.
  const double a = 0.002, b = 0.03;
  NormalStream normal(4242);
  std::vector<double> depth;
  std::vector<std::vector<std::size_t>> groups;
  for (int c = 0; c < 30; ++c) {
    const double d = 0.1 + 0.9 * c / 29.0;
    groups.emplace_back();
    for (int r = 0; r < 8; ++r) {
      groups.back().push_back(depth.size());
      depth.push_back(d + std::hypot(a, b * d) * normal.next());
    }
  }
  const NoiseModel m = fit_replicate_noise(depth, groups);
  EXPECT_EQ(m.source, "replicates");
  EXPECT_EQ(m.pure_error_dof, 210);
  EXPECT_EQ(m.groups, 30);
  EXPECT_NEAR(m.rel, b, 0.2 * b);
  EXPECT_NEAR(m.abs_m, a, 0.75 * a);
  // Relative part held at 0: the absolute one takes the pooled spread.
  const NoiseModel abs_only = fit_replicate_noise(depth, groups, true, false);
  EXPECT_EQ(abs_only.rel, 0);
  EXPECT_GT(abs_only.abs_m, m.abs_m);
  EXPECT_THROW(fit_replicate_noise({0.1, 0.2}, {{0}, {1}}), std::invalid_argument);
}

TEST(NoiseModel, MaximumLikelihoodOfOneGroupIsTheSampleVariance) {
  // One group, absolute part only: -2 ln L = (n - 1) ln s^2 + SS / s^2 is least at
  // s^2 = SS / (n - 1).
  const std::vector<double> y{0.30, 0.32, 0.29, 0.35, 0.31};
  double mean = 0;
  for (const double v : y) mean += v / 5;
  double ss = 0;
  for (const double v : y) ss += (v - mean) * (v - mean);
  const NoiseModel m = fit_replicate_noise(y, {{0, 1, 2, 3, 4}}, true, false);
  EXPECT_NEAR(m.abs_m, std::sqrt(ss / 4), 1e-6 * std::sqrt(ss / 4));
}

TEST(LackOfFit, FTestMatchesAHandComputation) {
  // Groups {1, 3}, {-2, 0}, {4, 4} (sigma 1), k = 1: group means 2, -1, 4; SS_pe = 2 + 2 + 0
  // = 4 on n - G = 3; RSS = 1 + 9 + 4 + 0 + 16 + 16 = 46, SS_lof = 42 on G - k = 2;
  // F = (42 / 2) / (4 / 3) = 15.75. For F(2, d2) the upper tail is (1 + 2 F / d2)^(-d2 / 2)
  // = 11.5^-1.5.
  const std::vector<double> e{1, 3, -2, 0, 4, 4};
  const std::vector<double> sigma(6, 1.0);
  const LackOfFit f = replicate_f_test(e, sigma, {{0, 1}, {2, 3}, {4, 5}}, 1);
  EXPECT_EQ(f.test, "F");
  EXPECT_EQ(f.dof, 2);
  EXPECT_EQ(f.dof2, 3);
  EXPECT_NEAR(f.statistic, 15.75, 1e-12);
  EXPECT_NEAR(f.p, std::pow(11.5, -1.5), 1e-10);
  // Weights: sigma 2 everywhere divides both sums by 4, F unchanged.
  const LackOfFit g = replicate_f_test(e, std::vector<double>(6, 2.0), {{0, 1}, {2, 3}, {4, 5}}, 1);
  EXPECT_NEAR(g.statistic, 15.75, 1e-12);
  // No replicates: nothing to test against.
  EXPECT_FALSE(replicate_f_test(e, sigma, {{0}, {1}, {2}, {3}, {4}, {5}}, 1).tested());
  // As many conditions as constants: no lack of fit.
  EXPECT_FALSE(replicate_f_test(e, sigma, {{0, 1}, {2, 3}, {4, 5}}, 3).tested());
}

TEST(LackOfFit, ChiSquareAgainstAGivenSigma) {
  // chi2 = (0.2/0.1)^2 + (0.1/0.1)^2 + (0.3/0.1)^2 + 0 = 14 on 4 - 2 = 2 dof: Q = exp(-7).
  const LackOfFit c = chi2_test({0.2, -0.1, 0.3, 0.0}, std::vector<double>(4, 0.1), 2);
  EXPECT_EQ(c.test, "chi2");
  EXPECT_EQ(c.dof, 2);
  EXPECT_NEAR(c.statistic, 14, 1e-9);
  EXPECT_NEAR(c.p, std::exp(-7.0), 1e-12);
}

DiagnoseOptions straight_options() {
  DiagnoseOptions o;
  o.candidates = {"overburden", "rate", "surface_layer", "datum_offset"};
  return o;
}

TEST(Diagnose, SingleAngleDataSkipTheAngleTrendWithANote) {
  // A vertical drop series: every shot at 90 deg. The angle is skipped (not a NaN slope),
  // the oblique candidate is not applicable, and the answer is an ordinary one.
  const ForwardSetup setup = test::rigid_reference_setup();
  DepthNoise noise{0.02, 0.0, 31};
  DiagnosisData data =
      generate_with_effect(setup, ShotDesign{{10, 25, 40, 55}, {90}, 4}, noise, HiddenEffect{});
  for (Observation& o : data.observations.rows) o.sigma_m = std::nan("");
  data.observations.has_sigma = false;
  DiagnoseOptions options = straight_options();
  options.candidates.push_back("oblique_rotation");
  const Diagnosis d = diagnose(setup, data, options);
  for (const ResidualTrend& t : d.residual_trends) {
    EXPECT_NE(t.covariate, "angle_deg");
    EXPECT_TRUE(std::isfinite(t.slope));
  }
  ASSERT_FALSE(d.notes.empty());
  EXPECT_NE(d.notes.front().find("angle_deg"), std::string::npos) << d.notes.front();
  EXPECT_EQ(d.noise_model.source, "replicates");
  EXPECT_EQ(d.noise_model.pure_error_dof, 12);
  EXPECT_TRUE(d.cause == "none") << d.cause << ": " << d.reason;
  EXPECT_FALSE(d.candidates.back().fitted);
}

TEST(Diagnose, ACandidateThatHelpsButLeavesStructureIsUnexplained) {
  // A 60 mm datum offset, offered only `rate`: the rate term takes much of the misfit
  // (Delta BIC well over 6) but cannot make a constant offset at every speed, so its
  // residuals fail against the known 2 % noise (the chi2 test or a velocity / depth trend):
  // `unexplained`, closest rate. With the true family offered, the answer names it and it
  // is adequate.
  const ForwardSetup setup = test::rigid_reference_setup();
  const DiagnosisData data =
      generate_with_effect(setup, ShotDesign{{10, 20, 35, 50, 65, 80}, {60, 90}, 4},
                           {0.02, 0.0, 77}, {"datum_offset", {0.06}});
  DiagnoseOptions only_rate;
  only_rate.candidates = {"rate"};
  const Diagnosis d = diagnose(setup, data, only_rate);
  EXPECT_EQ(d.noise_model.source, "sigma_m");
  EXPECT_FALSE(d.baseline.adequate);
  EXPECT_EQ(d.cause, "unexplained") << d.reason;
  EXPECT_EQ(d.closest, "rate");
  EXPECT_GT(d.closest_delta_bic, 6);
  ASSERT_EQ(d.candidates.size(), 1u);
  const CandidateResult& rate = d.candidates[0];
  EXPECT_EQ(rate.lack_of_fit.test, "chi2");
  EXPECT_FALSE(rate.adequate);
  EXPECT_TRUE(rate.lack_of_fit.p < 0.01 || !rate.structure.empty()) << d.reason;

  DiagnoseOptions with_datum;
  with_datum.candidates = {"rate", "datum_offset"};
  const Diagnosis named = diagnose(setup, data, with_datum);
  EXPECT_EQ(named.cause, "datum_offset") << named.reason;
  EXPECT_TRUE(named.candidates[1].adequate);
  EXPECT_GT(named.candidates[1].lack_of_fit.p, 0.01);
}

TEST(Diagnose, OptionsValidateNamesTheField) {
  DiagnoseOptions o;
  o.rival_margin_bic = -1;
  try {
    o.validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rival_margin_bic"), std::string::npos) << e.what();
  }
  DiagnoseOptions zero_noise;
  zero_noise.noise_abs_m = 0;
  EXPECT_THROW(zero_noise.validate(), std::invalid_argument);
  zero_noise.noise_rel = 0.03;
  EXPECT_NO_THROW(zero_noise.validate());
}

}  // namespace
}  // namespace soilpen
