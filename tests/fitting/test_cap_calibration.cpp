// Tests of the cap calibration itself (calibrate_cap, cap_calibration.hpp): the threshold it
// derives from the cap energy at 35 m/s is never negative, also for a cap that just fails to
// crush there (the S2-S6 fit with seeds 6 and 7 stopped on such a cap); the handling
// constraint holds for every cap a fit returns; S6 is a term of the fit's objective, and its
// miss is the worst over a set of deeper cuts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "cap_test_setup.hpp"
#include "soilpen/fitting/cap_calibration.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace {

using namespace soilpen;  // NOLINT(google-build-using-namespace)

/// trainer_assumed_cap.toml with the cap the seed-6 S2-S6 fit stopped at (`soilpen fit cap
/// --imitator data/imitators/trainer_assumed_cap.toml --s1-weight 0.001 --interior-margins
/// --seed 6` before the fix; printed to 8 digits), with collapse coefficient k. The zones
/// share the face's diameter, as in the calibration's candidates.
Imitator seed6_cap(double k) {
  Imitator imitator = read_imitator(default_data_dir() / "imitators" / "trainer_assumed_cap.toml");
  CapSpec& cap = *imitator.cap;
  cap.collapse_coefficient = k;
  cap.face_diameter_m = 70.805425e-3;
  const double stroke_mm[3] = {1.2506815, 0.44803741, 0.93803406};
  const double thickness_mm[3] = {1.3536455, 1.6696052, 2.0};
  for (int i = 0; i < 3; ++i) {
    cap.zones[i].stroke_m = stroke_mm[i] * 1e-3;
    cap.zones[i].thickness_m = thickness_mm[i] * 1e-3;
    cap.zones[i].diameter_m = cap.face_diameter_m;
  }
  cap.energy_threshold_J = 0;
  return imitator;
}

TEST(CapCalibrationThreshold, IsTheCapEnergyAt35ButNeverBelowZero) {
  EXPECT_EQ(calibrated_threshold_J(4.5), 4.5);
  EXPECT_EQ(calibrated_threshold_J(0.0), 0.0);
  EXPECT_EQ(calibrated_threshold_J(-6.5e-12), 0.0);
  EXPECT_THROW(calibrated_threshold_J(std::nan("")), NumericalError);
}

// Caps around the one the seed-6 fit stopped at, k from -0.1 % to +0.15 %: the crush onset
// at 35 m/s. Under CVODE's Adams method (before the cap solve moved to Dormand-Prince) the
// raw cap energy there went from 3.6e-10 J through a few 1e-12 J below 0 (the ODE state's
// round-off, within its tolerance of 1e-9 of the impact energy) to 0 as k rose; the
// negative threshold made the cap invalid inside the objective and the fit stopped with
// "NLopt rejected the fit setup: nlopt invalid argument" (the threshold is now
// max(0, raw energy): IsTheCapEnergyAt35ButNeverBelowZero). Dormand-Prince takes the onset
// smoothly (9.8e-10 J at -0.1 % down to 7e-24 J at +0.103 %, measured, and exactly 0 beyond). Each
// cap of the scan calibrates from there (one evaluation: the start point), with that threshold.
TEST(CapCalibrationThreshold, ACapThatJustFailsToCrushAt35CalibratesWithAThresholdOfZero) {
  CapCalibrationOptions options;
  options.global_evaluations = 1;  // CRS2 evaluates its start point first
  options.local_evaluations = 0;
  options.s1_weight = 0.001;
  options.interior_margins = true;
  // A threshold of 0 J initiates at every speed, which the handling constraint refuses (the
  // fit would throw); this test is about the threshold alone.
  options.handling.initiation_limit_mps = 0;
  int intact = 0, barely = 0;
  for (int i = 0; i <= 25; ++i) {
    const double k = 3.7534174 * (0.999 + 0.0001 * i);
    const Imitator imitator = seed6_cap(k);
    const double raw =
        PenetrationModel(imitator, test::derived_sand_law()).solve({35, 80}).cap->energy_J;
    EXPECT_LT(raw, 1e-6) << "k = " << k << ": the cap crushes at 35 m/s; the onset moved";
    const double impact_energy = 0.5 * imitator.mass_kg * 35 * 35;
    EXPECT_GE(raw, -1e-9 * impact_energy) << "k = " << k << ": below the ODE's tolerance";
    if (raw == 0) ++intact;
    if (raw > 0) ++barely;
    CapCalibration cal;
    ASSERT_NO_THROW(cal = calibrate_cap(imitator, test::derived_sand_law(), options))
        << "k = " << k;
    EXPECT_EQ(cal.cap.energy_threshold_J, std::max(0.0, raw)) << "k = " << k;
    EXPECT_TRUE(cal.cap.valid()) << "k = " << k;
    EXPECT_EQ(cal.evaluations, 1);
  }
  // The scan crosses the onset: caps that barely crush and caps left intact.
  EXPECT_GT(intact, 0);
  EXPECT_GT(barely, 0);
}

// The handling constraint, constructed case: the S2-S6 cap (trainer_cap_s2s6.toml) crushes
// from 2.45 m/s, and its fit with S1 weighted 0.001 (the S2-S6 calibration's weighting) on a
// small budget (60 + 20 evaluations, seed 1) starts there. Without the constraint the fit
// returns a cap that crushes at 5 m/s (measured: onset 3.9 m/s); with it the fit either
// returns a cap whose onset is at or above 5 m/s, with zero crush and cap energy at 5 m/s (90
// deg), or throws NumericalError; it never returns an unsafe cap. Every start that lands on
// an unsafe cap scores above kInfeasiblePenalty.
TEST(CapCalibrationHandling, AFitNeverReturnsACapThatCrushesAtFiveMetresPerSecond) {
  const Imitator start = read_imitator(default_data_dir() / "imitators" / "trainer_cap_s2s6.toml");
  const ResistanceLaw& law = test::derived_sand_law();
  ASSERT_LT(cap_crush_onset_speed_mps(*start.cap, law), 5.0);  // the constructed case
  CapCalibrationOptions options;
  options.seed = 1;
  options.global_evaluations = 60;
  options.local_evaluations = 20;
  options.s1_weight = 0.001;
  CapCalibrationOptions unconstrained = options;
  unconstrained.handling.no_crush_speed_mps = 0;
  unconstrained.handling.initiation_limit_mps = 0;
  const CapCalibration free_fit = calibrate_cap(start, law, unconstrained);
  EXPECT_LT(cap_crush_onset_speed_mps(free_fit.cap, law), 5.0)
      << "the unconstrained fit no longer ends on an unsafe cap: the case tests nothing";
  try {
    const CapCalibration cal = calibrate_cap(start, law, options);
    EXPECT_TRUE(cal.handling.met());
    EXPECT_LT(cal.objective, kInfeasiblePenalty);
    EXPECT_GE(cal.handling.crush_onset_mps, 5.0);
    Imitator fitted = start;
    fitted.cap = cal.cap;
    const TrajectoryResult r = PenetrationModel(fitted, law).solve({5.0, 90});
    EXPECT_EQ(r.cap->crush_m, 0);
    EXPECT_EQ(r.cap->energy_J, 0);
    EXPECT_FALSE(r.cap->initiated);
    std::printf("constrained fit: onset %.3f m/s, objective %.4g (unconstrained %.3f m/s, %.4g)\n",
                cal.handling.crush_onset_mps, cal.objective,
                cap_crush_onset_speed_mps(free_fit.cap, law), free_fit.objective);
  } catch (const NumericalError& e) {
    std::printf("constrained fit refused: %s\n", e.what());
  }
}

// The onset speed is the root of A_f sigma_n(v) = (1 + mu_bc) P_1: the face force there
// equals zone 1's static resistance to 1e-12, and the massless face crushes just above it,
// not just below (1 % either side).
TEST(CapCalibrationHandling, CrushOnsetIsWhereTheFaceForceReachesTheFirstZone) {
  const Imitator imitator = read_imitator(default_data_dir() / "imitators" / "trainer.toml");
  const ResistanceLaw& law = test::derived_sand_law();
  const double v = cap_crush_onset_speed_mps(*imitator.cap, law);
  const double d = imitator.cap->face_diameter_m;
  const double face = 0.25 * std::numbers::pi * d * d * law.normal_stress(v);
  const double p1 = CapCrushLaw(*imitator.cap).static_resistance_zone(0);
  EXPECT_NEAR(face, p1, 1e-12 * p1);
  const PenetrationModel model(imitator, law);
  EXPECT_EQ(model.solve({0.99 * v, 90}).cap->crush_m, 0);
  EXPECT_GT(model.solve({1.01 * v, 90}).cap->crush_m, 0);
  // The default cap meets the constraint (onset 9.00 m/s; no initiation at 21 and 31.5 m/s).
  const HandlingCheck h = evaluate_handling(imitator, law, HandlingOptions{}, 80);
  EXPECT_TRUE(h.met()) << h.violation;
  EXPECT_FALSE(h.initiated_below[0]);
  EXPECT_FALSE(h.initiated_below[1]);
}

// S6 is a fitted result: the objective is the sum of the six checks' violations (S1 by its
// weight), so the S6 miss of the cap of fits/cap_trainer.json (trainer_cap_s3s5.toml, the
// previous default: least gain -1.47 J at 35 m/s, 0.1 mm deeper, violation 0.162) is in it, and
// removing S6's violation lowers the objective by exactly that amount. The handling
// penalty lifts an unsafe cap above every safe one.
TEST(CapCalibrationObjective, SixIsATermOfTheObjective) {
  const Imitator imitator =
      read_imitator(default_data_dir() / "imitators" / "trainer_cap_s3s5.toml");
  const ResistanceLaw& law = test::derived_sand_law();
  const StudyChecks checks = evaluate_study_checks(imitator, law);
  const HandlingCheck safe = evaluate_handling(imitator, law, HandlingOptions{}, 80);
  const CapCalibrationOptions options;
  const auto s6 = std::find_if(checks.checks.begin(), checks.checks.end(),
                               [](const StudyCheck& c) { return c.id == "S6"; });
  ASSERT_NE(s6, checks.checks.end());
  ASSERT_GT(s6->violation, 0.05);  // the cap of fits/cap_trainer.json misses S6
  EXPECT_DOUBLE_EQ(calibration_objective(checks, safe, options), checks.total_violation());
  StudyChecks without = checks;
  for (StudyCheck& c : without.checks)
    if (c.id == "S6") c.violation = 0;
  EXPECT_NEAR(
      calibration_objective(checks, safe, options) - calibration_objective(without, safe, options),
      s6->violation, 1e-15);
  HandlingCheck unsafe = safe;
  unsafe.violation = 0.2;
  EXPECT_GE(calibration_objective(without, unsafe, options), kInfeasiblePenalty);
}

// S6 is the study's claim, not one depth's: the weakened cap runs at each of the set's deeper
// cuts (0.05, 0.1, 0.15, 0.2 mm by default), the violation is the worst of the per-depth
// shortfalls (the margin lost over the threshold, plus 0.01) and the value the least gain,
// each checked here against solves of the weakened caps run apart. The cap of
// trainer_cap_s2s6_safe.toml (the safe S2-S6 fit under the one-depth S6) tells the set from
// its deepest cut: +1.06 J at 0.2 mm meets the one-depth check, while 0.05-0.15 mm lose
// 1.12, 1.87, 1.04 J (its zone 3 stays intact until 0.2 mm), a miss of 0.168 over the set.
// Either side is far from the threshold of a miss (0.5 J and 0.1 asked).
TEST(CapStudyS6, TheMissIsTheWorstOverTheSetOfDeeperCuts) {
  const StudyCheckOptions options;
  const std::vector<double> cuts = options.weakened_extra_cuts_m();
  ASSERT_EQ(cuts.size(), 4u);
  for (std::size_t k = 0; k < cuts.size(); ++k)
    EXPECT_NEAR(cuts[k], 0.05e-3 * static_cast<double>(k + 1), 1e-18) << k;
  EXPECT_EQ(cuts.back(), options.weakened_extra_cut_m);

  const Imitator imitator =
      read_imitator(default_data_dir() / "imitators" / "trainer_cap_s2s6_safe.toml");
  const ResistanceLaw& law = test::derived_sand_law();
  const StudyChecks checks = evaluate_study_checks(imitator, law, options);
  const double threshold = imitator.cap->initiation_threshold_J();
  const double margin_35 = PenetrationModel(imitator, law).solve({35, 80}).cap->margin_J;
  ASSERT_EQ(checks.weakened_margins_35_J.size(), cuts.size());
  EXPECT_EQ(checks.weakened_extra_cuts_m, cuts);
  double worst = 0, least_gain = 1e300;
  for (std::size_t k = 0; k < cuts.size(); ++k) {
    Imitator weakened = imitator;
    weakened.cap->cut_depth_m += cuts[k];
    const double margin = PenetrationModel(weakened, law).solve({35, 80}).cap->margin_J;
    EXPECT_DOUBLE_EQ(checks.weakened_margins_35_J[k], margin) << k;
    const double gain = margin - margin_35;
    least_gain = std::min(least_gain, gain);
    worst = std::max(worst, gain > 0 ? 0.0 : -gain / threshold + 0.01);
  }
  const StudyCheck& s6 = checks.checks.at(5);
  ASSERT_EQ(s6.id, "S6");
  EXPECT_DOUBLE_EQ(s6.violation, worst);
  EXPECT_DOUBLE_EQ(s6.value, least_gain);
  EXPECT_EQ(checks.weakened_margin_35_J, checks.weakened_margins_35_J.back());
  EXPECT_GT(s6.violation, 0.1);  // the set: 0.1 mm deeper loses 1.87 J
  std::printf("S6 over the set: least gain %.4g J, violation %.4g\n", s6.value, s6.violation);

  // The deepest cut alone (the records written before the set): met, +1.06 J.
  StudyCheckOptions one = options;
  one.weakened_depths = 1;
  const StudyChecks deepest = evaluate_study_checks(imitator, law, one);
  EXPECT_TRUE(deepest.checks.at(5).met()) << deepest.checks.at(5).value;
  EXPECT_GT(deepest.checks.at(5).value, 0.5);
  EXPECT_EQ(deepest.weakened_margin_35_J, checks.weakened_margin_35_J);

  StudyCheckOptions bad = options;
  bad.weakened_depths = 0;
  try {
    evaluate_study_checks(imitator, law, bad);
    ADD_FAILURE() << "weakened_depths = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("weakened_depths"), std::string::npos) << e.what();
  }
}

}  // namespace
