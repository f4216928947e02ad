// The inertial cap face (CapSpec::face_mass_kg, include/soilpen/body/cap.hpp): the energy
// balance of the coupled solve, a closed form under constant loads, and the limit of a
// vanishing face mass (the massless face of today's default).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "cap_test_setup.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace {

using namespace soilpen;  // NOLINT(google-build-using-namespace)

Imitator shipped_with_face(double face_mass_kg) {
  Imitator imitator = read_imitator(default_data_dir() / "imitators" / "trainer.toml");
  imitator.cap->face_mass_kg = face_mass_kg;
  return imitator;
}

// Energy in = soil work + cap energy (crush and the bottoming-out impact) + final kinetic
// energy of face and body, within 1e-6 of the impact energy, over 10-100 m/s x 45-90 deg.
TEST(CapFaceMass, EnergyBalanceWithinOneInAMillion) {
  for (double face_g : {2.0, 5.0}) {
    const Imitator imitator = shipped_with_face(face_g * 1e-3);
    const PenetrationModel model(imitator, test::derived_sand_law());
    for (double v : {10.0, 35.0, 45.0, 57.0, 100.0}) {
      for (double angle : {45.0, 60.0, 90.0}) {
        const TrajectoryResult r = model.solve({v, angle});
        ASSERT_TRUE(r.cap.has_value());
        const double balance = r.impact_energy_J + r.gravity_work_J - r.soil_work_J -
                               r.cap->energy_J - r.final_kinetic_energy_J;
        EXPECT_LT(std::abs(balance) / r.impact_energy_J, 1e-6)
            << face_g << " g " << v << " " << angle;
        EXPECT_LT(r.energy_balance_rel_error, 1e-6);
        EXPECT_LE(r.cap->crush_m, imitator.cap->total_stroke_m() + 1e-12);
      }
    }
  }
}

// Constant loads: a face as wide as the body (the body's nose then never meets the soil),
// a soil of static strength only (sigma_n = R), no gravity, and a rate-insensitive cap
// (Cowper-Symonds D -> infinity): the face is pushed back by F_s = A_f R, the wall carries P,
// so the crush grows as a t^2/2 with a = (F_s - P)/m_f - P/M_b until it bottoms out at h.
// Then the face strikes the body (momentum kept) and 1/2 mu (a T)^2 = mu a h is lost, so
// E_cap = P h + mu a h = h F_s M_b/M: the whole of the face's push N goes into the cap. The body
// has travelled v0 T - (P/M_b) T^2/2 when the crush ends.
TEST(CapFaceMass, ConstantLoadsCrushInClosedForm) {
  CapSpec cap = test::test_cap();
  cap.face_diameter_m = 0.082;
  for (CapZone& z : cap.zones) z = CapZone{0.8e-3, 0.030, 0.6e-3};
  cap.cowper_symonds_D_per_s = 1e280;
  cap.face_mass_kg = 5e-3;
  const Imitator imitator = test::trainer_with_cap(cap);
  ResistanceLaw soil;
  soil.static_Pa = 1e6;
  soil.inertial_B = 0;
  soil.linear_Pa_s_per_m = 0;
  soil.density_kg_m3 = 1700;
  const double area = 0.25 * std::numbers::pi * cap.face_diameter_m * cap.face_diameter_m;
  const double fs = area * soil.static_Pa, p = CapCrushLaw(cap).static_resistance_zone(0);
  ASSERT_GT(fs, 1.5 * p);  // crushes, well clear of the onset
  const double m = imitator.mass_kg, mf = cap.face_mass_kg, mb = m - mf;
  const double h = cap.total_stroke_m();
  const double a = (fs - p) / mf - p / mb, T = std::sqrt(2 * h / a);
  const double v0 = 100;
  ASSERT_GT(v0, (fs - p) / mf * T);  // the face still moves when the cap bottoms out
  TrajectoryOptions options;
  options.gravity_mps2 = 0;
  const TrajectoryResult r = PenetrationModel(imitator, soil).solve({v0, 90.0}, options);
  ASSERT_TRUE(r.cap.has_value());
  EXPECT_NEAR(r.cap->crush_m, h, 1e-12);
  EXPECT_NEAR(r.cap->energy_J, h * fs * mb / m, 1e-7 * h * fs);
  EXPECT_NEAR(r.cap->crush_complete_at_depth_m, v0 * T - 0.5 * p / mb * T * T, 1e-9);
  EXPECT_LT(r.energy_balance_rel_error, 1e-8);
}

// m_f -> 0: the cap energy and the crush's end tend to the massless face's, the differences
// of first order in m_f (halving the mass halves them, to within 20 %): at 45 m/s, 60 deg on
// the default cap, E_cap +0.054 J/g of 13.34 J, the crush's end 0.106 mm/g shallower.
TEST(CapFaceMass, VanishingFaceMassTendsToTheMasslessFace) {
  const TrajectoryResult massless =
      PenetrationModel(shipped_with_face(0), test::derived_sand_law()).solve({45.0, 60.0});
  std::vector<double> diff, depth;
  for (double face_g : {1.0, 0.5, 0.25}) {
    const TrajectoryResult r =
        PenetrationModel(shipped_with_face(face_g * 1e-3), test::derived_sand_law())
            .solve({45.0, 60.0});
    diff.push_back(r.cap->energy_J - massless.cap->energy_J);
    EXPECT_NEAR(r.cap->crush_m, massless.cap->crush_m, 1e-9);
    depth.push_back(massless.cap->crush_complete_at_depth_m - r.cap->crush_complete_at_depth_m);
    EXPECT_LT(std::abs(depth.back()), 0.15e-3 * face_g);
  }
  EXPECT_NEAR(depth[1] / depth[0], 0.5, 0.1);
  EXPECT_NEAR(depth[2] / depth[1], 0.5, 0.1);
  ASSERT_GT(diff[0], 0);
  EXPECT_LT(diff[0], 0.01 * massless.cap->energy_J);
  EXPECT_NEAR(diff[1] / diff[0], 0.5, 0.1);
  EXPECT_NEAR(diff[2] / diff[1], 0.5, 0.1);
}

}  // namespace
