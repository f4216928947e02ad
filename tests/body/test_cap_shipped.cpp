// Issue 3's "what it must show" on the caps that ship in data/imitators (the default
// trainer.toml, trainer_cap_s1.toml, trainer_cap_s2s6.toml) with the default soil's derived
// law; tests/body/test_cap.cpp shows the same on a hand-made test cap. Energy balance within 1e-6
// relative; crush within [0, total stroke] (to the crush state's absolute tolerance, 1e-12
// m); zero crush and energy as the impact speed goes to 0+ (0 itself is not an impact: exit
// 2, tests/cli/test_cli.cpp); a thicker cap (every zone scaled up) never crushes more; the
// default cap is intact after a 5 m/s (handling) impact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "cap_test_setup.hpp"
#include "soilpen/fitting/cap_calibration.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace {

using namespace soilpen;  // NOLINT(google-build-using-namespace)

const std::vector<std::string> kCaps = {"trainer.toml", "trainer_cap_s3s5.toml",
                                        "trainer_cap_s1.toml", "trainer_cap_s2s6.toml",
                                        "trainer_cap_s2s6_safe.toml"};

Imitator shipped(const std::string& file) {
  return read_imitator(default_data_dir() / "imitators" / file);
}

TEST(ShippedCaps, EnergyBalanceWithinOneInAMillionAndCrushWithinTheStroke) {
  for (const std::string& file : kCaps) {
    const Imitator imitator = shipped(file);
    const PenetrationModel model(imitator, test::derived_sand_law());
    const double stroke = imitator.cap->total_stroke_m();
    for (double v : {10.0, 35.0, 45.0, 52.0, 57.0, 100.0}) {
      for (double angle : {45.0, 60.0, 80.0, 90.0}) {
        const TrajectoryResult r = model.solve({v, angle});
        ASSERT_TRUE(r.cap.has_value());
        const double balance = r.impact_energy_J + r.gravity_work_J - r.soil_work_J -
                               r.cap->energy_J - r.final_kinetic_energy_J;
        EXPECT_LT(std::abs(balance) / r.impact_energy_J, 1e-6)
            << file << " " << v << " m/s " << angle << " deg";
        EXPECT_LE(r.cap->crush_m, stroke + 1e-12) << file << " " << v << " " << angle;
        EXPECT_GE(r.cap->crush_m, -1e-12) << file << " " << v << " " << angle;
        EXPECT_GE(r.cap->energy_J, -1e-9 * r.impact_energy_J) << file << " " << v;
      }
    }
  }
}

// Below the first zone's crush onset speed v* (the face force at the impact speed, the
// highest it meets, A_f sigma_n(v*) = P_s of zone 0) the cap is left intact, down to 0+;
// just above it the cap crushes (the fits put v* anywhere from ~2 m/s up: the S2-S6 cap's
// thin first zone starts crushing at 2.45 m/s). The stop velocity is at most half the
// impact speed, so that a solve runs at every speed here.
TEST(ShippedCaps, NoCrushAsTheImpactSpeedGoesToZero) {
  for (const std::string& file : kCaps) {
    const Imitator imitator = shipped(file);
    const PenetrationModel model(imitator, test::derived_sand_law());
    const double v_star = test::crush_onset_speed(*imitator.cap, test::derived_sand_law(), 0);
    ASSERT_GT(v_star, 0.01) << file;
    auto solve = [&](double v) {
      TrajectoryOptions options;
      options.stop_velocity_mps = std::min(options.stop_velocity_mps, 0.5 * v);
      return model.solve({v, 80}, options);
    };
    for (double v : {1e-3, 0.01 * v_star, 0.5 * v_star, 0.999 * v_star}) {
      const TrajectoryResult r = solve(v);
      EXPECT_EQ(r.cap->crush_m, 0) << file << " " << v << " m/s";
      EXPECT_EQ(r.cap->energy_J, 0) << file << " " << v << " m/s";
      EXPECT_FALSE(r.cap->initiated) << file << " " << v << " m/s";
    }
    const TrajectoryResult r = solve(1.01 * v_star);
    EXPECT_GT(r.cap->crush_m, 0) << file << " just above the onset, " << 1.01 * v_star << " m/s";
    std::printf("%s: crush onset at %.3f m/s\n", file.c_str(), v_star);
  }
}

// Handling safety: the default cap (trainer.toml) is intact after a 5 m/s impact (a drop of
// v^2/(2 g) = 1.27 m) into the default soil, at 90 and at 45 deg. Why it is not a knife
// edge: the massless face meets its highest force at the impact speed (sigma_n rises with
// speed and the body only slows), A_f sigma_n(5 m/s) = 2.15 kN, 0.52 of zone 1's static
// resistance (1 + mu_bc) P_1 = 4.12 kN; zone 1 starts to crush only from v* = 9.00 m/s (a
// 4.1 m drop; the previous defaults, trainer_cap_s2s6_safe.toml: 1.60 kN, 0.79 of 2.04 kN,
// 6.24 m/s; trainer_cap_s3s5.toml: 2.19 kN, 0.62 of 3.53 kN, 7.72 m/s). The test asks v* >= 6 m/s
// (1.2 x the handling speed, 1.8 m), so a cap that passes does so with a margin, and then zero
// crush and zero cap energy exactly (no zone ever reaches its load), and the face's peak equal to
// the closed form A_f sigma_n(5) to 1e-9. The S2-S6 cap (trainer_cap_s2s6.toml) fails this: it
// crushes 1.18 mm and takes 1.35 J at 5 m/s (its first zone yields from 2.45 m/s).
TEST(ShippedCaps, DefaultCapIsIntactAfterAFiveMetrePerSecondImpact) {
  const Imitator imitator = shipped("trainer.toml");
  const ResistanceLaw& law = test::derived_sand_law();
  const double v_star = test::crush_onset_speed(*imitator.cap, law, 0);
  EXPECT_GE(v_star, 6.0);
  const double v = 5.0;
  const double d = imitator.cap->face_diameter_m;
  const double face_peak = 0.25 * std::numbers::pi * d * d * law.normal_stress(v);
  EXPECT_LT(face_peak, CapCrushLaw(*imitator.cap).static_resistance_zone(0));
  const PenetrationModel model(imitator, law);
  for (double angle : {90.0, 45.0}) {
    const TrajectoryResult r = model.solve({v, angle});
    ASSERT_TRUE(r.cap.has_value());
    EXPECT_EQ(r.cap->crush_m, 0) << angle << " deg";
    EXPECT_EQ(r.cap->energy_J, 0) << angle << " deg";
    EXPECT_FALSE(r.cap->initiated) << angle << " deg";
    EXPECT_NEAR(r.cap->peak_face_force_N, face_peak, 1e-9 * face_peak) << angle << " deg";
  }
  std::printf("trainer.toml at 5 m/s: face %.4g kN, zone 1 load %.4g kN, onset %.3f m/s\n",
              face_peak * 1e-3, CapCrushLaw(*imitator.cap).static_resistance_zone(0) * 1e-3,
              v_star);
}

// The caps of fits made under the handling constraint (trainer.toml: onset 9.00 m/s;
// trainer_cap_s2s6_safe.toml: 6.24 m/s) are intact after a 5 m/s impact, at 90 and 45 deg,
// and meet the constraint as the fit evaluates it (no initiation at 21 and 31.5 m/s either).
TEST(ShippedCaps, ShippedCapsFromAConstrainedFitAreIntactAtFiveMetresPerSecond) {
  const ResistanceLaw& law = test::derived_sand_law();
  for (const char* file : {"trainer.toml", "trainer_cap_s2s6_safe.toml"}) {
    SCOPED_TRACE(file);
    const Imitator imitator = shipped(file);
    EXPECT_GE(cap_crush_onset_speed_mps(*imitator.cap, law), 6.0);
    EXPECT_TRUE(evaluate_handling(imitator, law, HandlingOptions{}, 80).met());
    const PenetrationModel model(imitator, law);
    for (double angle : {90.0, 45.0}) {
      const TrajectoryResult r = model.solve({5.0, angle});
      EXPECT_EQ(r.cap->crush_m, 0) << angle << " deg";
      EXPECT_EQ(r.cap->energy_J, 0) << angle << " deg";
      EXPECT_FALSE(r.cap->initiated) << angle << " deg";
    }
  }
}

TEST(ShippedCaps, AThickerCapNeverCrushesMore) {
  for (const std::string& file : kCaps) {
    for (double v : {35.0, 45.0, 57.0}) {
      double last_crush = 1;
      for (double scale : {0.8, 1.0, 1.2, 1.5, 2.0}) {
        Imitator imitator = shipped(file);
        for (CapZone& z : imitator.cap->zones) z.thickness_m *= scale;
        const TrajectoryResult r =
            PenetrationModel(imitator, test::derived_sand_law()).solve({v, 80});
        EXPECT_LE(r.cap->crush_m, last_crush + 1e-15) << file << " " << v << " m/s x" << scale;
        last_crush = r.cap->crush_m;
      }
    }
  }
}

}  // namespace
