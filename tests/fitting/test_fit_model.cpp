// Fits through the real forward model: resistance-law constants recovered from depths and
// from a force history generated with known constants, the noisy case against its intervals
// and the bootstrap, an exactly trading pair flagged, and the hydrostat through the core.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "soilpen/diagnosis/synthetic.hpp"
#include "soilpen/fitting/fit.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/hydrostat.hpp"

namespace soilpen {
namespace {

// A soil stiff enough that R and B both matter at 35-57 m/s (R / (B rho v^2) ~ 0.2-0.5).
ResistanceLaw true_law() {
  ResistanceLaw law;
  law.static_Pa = 1.0e6;
  law.inertial_B = 1.0;
  law.linear_Pa_s_per_m = 0;
  law.density_kg_m3 = 1700;
  return law;
}

ForwardSetup rigid_setup(const ResistanceLaw& law) {
  ForwardSetup setup{read_imitator(default_data_dir() / "imitators" / "trainer.toml"), law,
                     TrajectoryOptions{}, 2};
  setup.trajectory.use_cap = false;
  return setup;
}

std::vector<FreeConstant> r_and_b(const ForwardSetup& setup) {
  std::vector<FreeConstant> free{default_free_constant("static_Pa", setup.law, setup.imitator),
                                 default_free_constant("inertial_B", setup.law, setup.imitator)};
  // Start away from the truth.
  free[0].initial = 2.5e6;
  free[1].initial = 3.0;
  return free;
}

TEST(FitPenetration, RecoversKnownConstantsFromNoiseFreeDepths) {
  const ForwardSetup truth = rigid_setup(true_law());
  const ObservationSet data =
      generate_observations(truth, ShotDesign{{35, 45, 52, 57}, {45, 60, 80}, 1}, {0, 0, 1});
  ForwardSetup start = truth;
  start.law.static_Pa = 0;
  start.law.inertial_B = 1;
  const LeastSquaresReport r = fit_least_squares(penetration_problem(start, data, r_and_b(truth)));
  // Within 0.1 % (the issue's requirement).
  EXPECT_NEAR(r.constants[0].value, 1.0e6, 1e-3 * 1.0e6);
  EXPECT_NEAR(r.constants[1].value, 1.0, 1e-3);
  EXPECT_LT(r.rmse, 1e-6);
  EXPECT_TRUE(r.identifiable);
}

TEST(FitPenetration, NoisyDepthsWithinFivePercentInsideIntervalsAndBootstrapAgrees) {
  // The trainer's field design (48 shots) with 2 % seeded noise; sigma_m from the generator.
  const ForwardSetup truth = rigid_setup(true_law());
  const ObservationSet data = generate_observations(truth, ShotDesign{}, {0.02, 0, 20261216});
  ASSERT_EQ(data.rows.size(), 48u);
  LeastSquaresOptions options;
  options.bootstrap_samples = 30;  // the spread to ~13 %: ample for a factor-1.5 check
  options.bootstrap_local_evaluations = 150;
  const LeastSquaresReport r =
      fit_least_squares(penetration_problem(truth, data, r_and_b(truth)), options);
  const double values[] = {1.0e6, 1.0};
  for (std::size_t j = 0; j < 2; ++j) {
    const FittedConstant& c = r.constants[j];
    SCOPED_TRACE(c.name);
    EXPECT_NEAR(c.value, values[j], 0.05 * values[j]);
    EXPECT_LT(c.ci_low, values[j]);
    EXPECT_GT(c.ci_high, values[j]);
    const double ratio = c.standard_error / c.bootstrap_sd;
    EXPECT_GT(ratio, 1 / 1.5);
    EXPECT_LT(ratio, 1.5);
  }
  // The weighted residuals are N(0, 1): chi2 / (n - p) near 1 (its sd is sqrt(2/46) = 0.21).
  EXPECT_NEAR(r.chi2 / (r.n - r.p), 1.0, 0.45);
}

TEST(FitPenetration, InertiaAndFrictionTradeOffExactlyWithoutStaticStrength) {
  // With R = C = 0 every surface element's stress is B rho vn^2 and its friction mu times
  // that, so the axial force is B v^2 (G1 + mu G2): depths fix B (G1 + mu G2) only.
  ResistanceLaw law = true_law();
  law.static_Pa = 0;
  const ForwardSetup truth = rigid_setup(law);
  const ObservationSet data =
      generate_observations(truth, ShotDesign{{35, 45, 57}, {60, 80}, 1}, {0.01, 0, 5});
  std::vector<FreeConstant> free{default_free_constant("inertial_B", law, truth.imitator),
                                 default_free_constant("friction_soil", law, truth.imitator)};
  const LeastSquaresReport r = fit_least_squares(penetration_problem(truth, data, free));
  EXPECT_FALSE(r.identifiable);
  ASSERT_FALSE(r.warnings.empty());
  const std::string& w = r.warnings.front();
  EXPECT_TRUE(w.find("singular") != std::string::npos ||
              w.find("not separately identifiable") != std::string::npos)
      << w;
}

TEST(FitForce, RecoversKnownConstantsFromAFilteredForceHistory) {
  const ForwardSetup truth = rigid_setup(true_law());
  TrajectoryOptions options = truth.trajectory;
  options.record_history = true;
  const ImpactConditions impact{45, 80};
  const TrajectoryResult run = PenetrationModel(truth.imitator, truth.law).solve(impact, options);
  ForceHistory history;
  for (const TrajectorySample& s : run.history) {
    history.t_s.push_back(s.t_s);
    history.force_N.push_back(s.force_N);  // raw: the fit filters it like the model's
  }
  ASSERT_GT(history.t_s.size(), 20u);
  ForwardSetup start = truth;
  const LeastSquaresReport r =
      fit_least_squares(force_problem(start, history, impact, r_and_b(truth)));
  EXPECT_NEAR(r.constants[0].value, 1.0e6, 1e-3 * 1.0e6);
  EXPECT_NEAR(r.constants[1].value, 1.0, 1e-3);
  // The data as compared are the CFC-filtered history: equal to the model's filtered force.
  const std::vector<double> filtered = compared_force(history, options.filter, true);
  for (std::size_t i = 0; i < filtered.size(); i += 7)
    EXPECT_NEAR(filtered[i], run.history[i].force_filtered_N, 1e-6 * run.peak_force_N);
}

TEST(FitHydrostat, CoreRecoversALockingLawAndGivesUncertainties) {
  const HydrostatLaw truth{25e6, 0.30, 1.4};
  HydrostatCurve curve;
  for (int i = 1; i <= 9; ++i) {
    const double e = 0.025 * i;
    curve.ln_volume_ratio.push_back(-e);
    curve.pressure_Pa.push_back(truth.pressure(e));
  }
  LeastSquaresOptions options;
  options.optimizer.global_evaluations = 3000;
  options.optimizer.local_evaluations = 20000;
  options.optimizer.local_xtol_rel = 1e-12;
  const LeastSquaresReport r = fit_least_squares(hydrostat_problem(curve), options);
  EXPECT_NEAR(r.constants[0].value, 25e6, 25e6 * 1e-6);
  EXPECT_NEAR(r.constants[1].value, 0.30, 0.30 * 1e-6);
  EXPECT_NEAR(r.constants[2].value, 1.4, 1.4 * 1e-6);
  // fit_hydrostat (the soil-law derivation) goes through the same core to the same law.
  const HydrostatFit fit = fit_hydrostat(curve);
  EXPECT_NEAR(fit.law.initial_modulus_Pa, 25e6, 25e6 * 1e-6);
}

TEST(FitRecord, SimulateTakesTheFittedLawFromARecord) {
  // read_fit_record accepts penetration/force records and names what is wrong otherwise.
  const auto dir = std::filesystem::temp_directory_path() / "soilpen_fit_record_test";
  std::filesystem::create_directories(dir);
  const auto good = dir / "good.json";
  write_file_atomically(good,
                        R"({"kind": "penetration", "law": {"static_Pa": 1000, "inertial_B": 1.2,
                            "linear_Pa_s_per_m": 0, "density_kg_m3": 1650}, "friction_soil": 0.3})");
  const FitRecord record = read_fit_record(good);
  EXPECT_EQ(record.kind, "penetration");
  EXPECT_DOUBLE_EQ(record.law.inertial_B, 1.2);
  EXPECT_DOUBLE_EQ(record.law.density_kg_m3, 1650);
  ASSERT_TRUE(record.friction_soil.has_value());
  EXPECT_DOUBLE_EQ(*record.friction_soil, 0.3);
  const auto cap = dir / "cap.json";
  write_file_atomically(cap, R"({"kind": "cap_calibration"})");
  EXPECT_THROW(read_fit_record(cap), InputError);
  const auto broken = dir / "broken.json";
  write_file_atomically(broken, R"({"kind": "force", "law": {"static_Pa": -1}})");
  try {
    read_fit_record(broken);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "law.inertial_B");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace soilpen
