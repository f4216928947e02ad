// The stud-capsule criterion (criterion = "stud_contact", include/soilpen/body/cap.hpp) on the
// default cap (data/imitators/trainer.toml) and the default soil's derived law: the stud rides
// the massless face, so the trajectory does not depend on its mass; it strikes the capsule at
// the crush rate when the crush reaches the gap and delivers 1/2 m_s v_contact^2; no contact,
// no initiation. The stud values here are test values, not the shipped ones.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cap_test_setup.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace {

using namespace soilpen;  // NOLINT(google-build-using-namespace)

Imitator with_stud(double mass_kg, double gap_m, double threshold_J) {
  Imitator imitator = read_imitator(default_data_dir() / "imitators" / "trainer.toml");
  imitator.cap->criterion = InitiationCriterion::stud_contact;
  imitator.cap->stud = StudContact{mass_kg, gap_m, threshold_J};
  return imitator;
}

double stroke() {
  return read_imitator(default_data_dir() / "imitators" / "trainer.toml").cap->total_stroke_m();
}

// With the gap at the total stroke the stud meets the capsule where the cap-energy criterion's
// stud event already is (the end of the stroke): the same solve, bit for bit, and the same
// contact speed; only the criterion's figure and threshold differ. At 45 m/s and above the
// default cap crushes its whole stroke (at 35 m/s 0.92 of 1.04 mm: no contact there).
TEST(StudContact, GapAtTheStrokeEndLeavesTheTrajectoryUnchanged) {
  const Imitator energy = read_imitator(default_data_dir() / "imitators" / "trainer.toml");
  const Imitator stud = with_stud(2e-3, stroke(), 0.01);
  for (double v : {45.0, 57.0, 100.0}) {
    const TrajectoryResult a = PenetrationModel(energy, test::derived_sand_law()).solve({v, 80});
    const TrajectoryResult b = PenetrationModel(stud, test::derived_sand_law()).solve({v, 80});
    EXPECT_EQ(a.depth_m, b.depth_m) << v;
    EXPECT_EQ(a.cap->energy_J, b.cap->energy_J) << v;
    EXPECT_EQ(a.cap->stud_velocity_mps, b.cap->stud_velocity_mps) << v;
    EXPECT_EQ(a.cap->criterion, InitiationCriterion::cap_energy);
    EXPECT_EQ(b.cap->criterion, InitiationCriterion::stud_contact);
    ASSERT_TRUE(b.cap->stud_reached_capsule) << v;
    const double vc = b.cap->stud_velocity_mps;
    EXPECT_GT(vc, 0) << v;
    EXPECT_LT(vc, v) << v;
    EXPECT_EQ(b.cap->criterion_energy_J, 0.5 * 2e-3 * vc * vc) << v;
    EXPECT_EQ(b.cap->energy_threshold_J, 0.01);
    EXPECT_EQ(b.cap->margin_J, b.cap->criterion_energy_J - 0.01);
    EXPECT_EQ(b.cap->initiated, b.cap->margin_J >= 0) << v;
  }
}

// The stud's mass does not enter the trajectory (it rides the massless face): twice the mass,
// the same solve bit for bit and exactly twice the contact energy (a product by 2 is exact).
TEST(StudContact, ContactEnergyIsLinearInTheStudMassAlone) {
  const double gap = 0.5 * stroke();
  const TrajectoryResult a =
      PenetrationModel(with_stud(1e-3, gap, 0.01), test::derived_sand_law()).solve({45, 80});
  const TrajectoryResult b =
      PenetrationModel(with_stud(2e-3, gap, 0.01), test::derived_sand_law()).solve({45, 80});
  ASSERT_TRUE(a.cap->stud_reached_capsule);
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_EQ(a.cap->stud_velocity_mps, b.cap->stud_velocity_mps);
  EXPECT_EQ(b.cap->criterion_energy_J, 2 * a.cap->criterion_energy_J);
}

// Early contact: with the gap at 1 % of zone 1's stroke (4 um) the body has slowed by
// ~F t/m = 8e-4 m/s at most when the stud arrives (face force < 40 kN, 4 um at > 5 m/s of
// crush), so v_contact is the massless-face rate at the impact speed, the root of
// A_f sigma_n(V - v_c) = P_1(v_c) (CapCrushLaw::crush_rate), to 1e-3 relative; it is below
// that rate (the body only slows, and the rate rises with the body's speed).
TEST(StudContact, EarlyContactSpeedIsTheMasslessFaceRateAtImpact) {
  const Imitator imitator = with_stud(2e-3, 0.01 * 0.4173899001249446e-3, 0.01);
  const CapCrushLaw law(*imitator.cap);
  const double d = imitator.cap->face_diameter_m;
  const double area = 0.25 * std::numbers::pi * d * d;
  for (double v : {35.0, 45.0, 57.0}) {
    const TrajectoryResult r = PenetrationModel(imitator, test::derived_sand_law()).solve({v, 80});
    ASSERT_TRUE(r.cap->stud_reached_capsule) << v;
    const double at_impact = law.crush_rate(0, area, test::derived_sand_law(), v);
    EXPECT_NEAR(r.cap->stud_velocity_mps, at_impact, 1e-3 * at_impact) << v;
    EXPECT_LE(r.cap->stud_velocity_mps, at_impact * (1 + 1e-9)) << v;
  }
}

// No contact, no initiation: at 5 m/s the default cap does not crush (its first zone yields
// from 7.7 m/s, test_cap_shipped.cpp), so the stud never closes the gap: criterion energy 0,
// margin minus the threshold, not initiated, even with a tiny threshold.
TEST(StudContact, NoContactNoInitiation) {
  const Imitator imitator = with_stud(2e-3, 0.5 * stroke(), 1e-9);
  const TrajectoryResult r = PenetrationModel(imitator, test::derived_sand_law()).solve({5, 90});
  EXPECT_EQ(r.cap->crush_m, 0);
  EXPECT_FALSE(r.cap->stud_reached_capsule);
  EXPECT_EQ(r.cap->criterion_energy_J, 0);
  EXPECT_EQ(r.cap->margin_J, -1e-9);
  EXPECT_FALSE(r.cap->initiated);
}

// The spec's own checks (the reader reports the same with file, line and key).
TEST(StudContact, InvalidStudValuesAreNamed) {
  const auto reason = [](double mass, double gap, double threshold) {
    const char* why = with_stud(mass, gap, threshold).cap->invalid_reason();
    return std::string(why ? why : "");
  };
  EXPECT_EQ(reason(2e-3, 0.5 * stroke(), 0.01), "");
  EXPECT_NE(reason(-1e-3, 0.5 * stroke(), 0.01).find("stud mass"), std::string::npos);
  EXPECT_NE(reason(2e-3, 1.5 * stroke(), 0.01).find("stud gap"), std::string::npos);
  EXPECT_NE(reason(2e-3, 0.5 * stroke(), 0).find("capsule threshold"), std::string::npos);
  Imitator both = with_stud(2e-3, 0.5 * stroke(), 0.01);
  both.cap->stud_travel_threshold_m = 0.2e-3;
  EXPECT_NE(std::string(both.cap->invalid_reason()).find("stud travel"), std::string::npos);
  EXPECT_THROW(CapCrushLaw{*both.cap}, std::invalid_argument);
}

}  // namespace
