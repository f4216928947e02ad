// Tests of the cap calibration itself (calibrate_cap, cap_calibration.hpp): the threshold it
// derives from the cap energy at 35 m/s is never negative, also for a cap that just fails to
// crush there (the S2-S6 fit with seeds 6 and 7 stopped on such a cap).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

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

}  // namespace
