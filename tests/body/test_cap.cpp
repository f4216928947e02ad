// Cap crush model and its coupling to the trajectory: limits, conservation and monotonicity.
// (The calibration to the study's results, S1-S6, is not done yet: see the cap issue.)
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "cap_test_setup.hpp"
#include "soilpen/body/cap.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace {

using namespace soilpen;

// The default soil's derived law (R = 0, B ~ 0.82, C ~ 7.9e4 Pa s/m), rounded.
ResistanceLaw sand() {
  ResistanceLaw law;
  law.static_Pa = 0;
  law.inertial_B = 0.82;
  law.linear_Pa_s_per_m = 7.9e4;
  law.density_kg_m3 = 1700;
  return law;
}

// The crush rate solves the massless-face balance A sigma_n(v - vc) = P(vc) in (0, v):
// against a 200-step bisection in long double, within 1e-12 relative plus the problem's own
// condition near the threshold, 16 eps P_s/(A sigma_n(v) - P_s) (vc ~ ((A sigma_n - P_s)/
// P_s)^4: four times the relative rounding of that difference), for every zone, speeds
// from just above the crush threshold v* (A sigma_n(v*) = P_s; v = v* (1 + 10^-k), k = 12..1,
// where vc is tiny and the rate term dominates) to 100 m/s, and first guesses 0, 1e-9 v,
// 0.5 v, 0.999 v. Below the threshold it is exactly 0. (Before this test a first Newton step
// leaving the bisection bracket returned the bracket's midpoint unconverged: 8.4e-4 m/s for
// a root of 5.3e-7 m/s just above the threshold.)
TEST(CapCrushLaw, CrushRateBalancesTheFace) {
  const CapCrushLaw law(test::test_cap());
  const ResistanceLaw soil = sand();
  const double area = 0.25 * std::numbers::pi * 0.030 * 0.030;
  for (int zone = 0; zone < 3; ++zone) {
    const double ps = law.static_resistance_zone(zone);
    // test_cap's face is the 30 mm disc of `area`.
    const double v_star = test::crush_onset_speed(test::test_cap(), soil, zone);
    ASSERT_GT(v_star, 0);
    EXPECT_EQ(law.crush_rate(zone, area, soil, v_star * (1 - 1e-9)), 0.0);
    std::vector<double> speeds;
    for (int k = 12; k >= 1; --k) speeds.push_back(v_star * (1 + std::pow(10.0, -k)));
    for (double v = 2 * v_star; v < 100; v *= 1.5) speeds.push_back(v);
    for (double v : speeds) {
      auto h = [&](long double vc) {
        const long double vn = v - vc;
        return area * (soil.static_Pa + soil.inertial_B * soil.density_kg_m3 * vn * vn +
                       soil.linear_Pa_s_per_m * vn) -
               law.resistance(zone, static_cast<double>(vc));
      };
      long double lo = 0, hi = v;
      for (int i = 0; i < 200; ++i) {
        const long double mid = 0.5L * (lo + hi);
        (h(mid) > 0 ? lo : hi) = mid;
      }
      const double reference = static_cast<double>(0.5L * (lo + hi));
      ASSERT_GT(reference, 0) << v;
      const double excess = area * soil.normal_stress(v) - ps;
      const double tolerance = 1e-12 + 16 * std::numeric_limits<double>::epsilon() * ps / excess;
      for (double start : {0.0, 1e-9 * v, 0.5 * v, 0.999 * v}) {
        const double vc = law.crush_rate(zone, area, soil, v, start);
        EXPECT_LT(std::abs(vc - reference), tolerance * reference)
            << "zone " << zone << " v " << v << " start " << start << ": " << vc << " vs "
            << reference;
      }
    }
  }
}

// sigma0 = sigma_y + E_p eps_r, E_p = E E_t/(E - E_t); P_i = (1 + mu_bc) k sigma0 (t - d)^1.5
// sqrt(D): checked by hand for zone 0.
TEST(CapCrushLaw, AlexanderLoadFromBilinearFlowStress) {
  const CapSpec spec = test::test_cap();
  const CapCrushLaw law(spec);
  const double ep = 70e9 * 1050e6 / (70e9 - 1050e6);
  const double sigma0 = 240e6 + ep * 0.1;
  EXPECT_NEAR(law.flow_stress_Pa(), sigma0, 1e-9 * sigma0);
  const double p0 = 1.15 * 2.0 * sigma0 * std::pow(0.5e-3, 1.5) * std::sqrt(0.030);
  EXPECT_NEAR(law.static_resistance_zone(0), p0, 1e-12 * p0);
  EXPECT_EQ(law.zone_at(0), 0);
  EXPECT_EQ(law.zone_at(0.7e-3), 1);
  EXPECT_EQ(law.zone_at(1.8e-3), 3);
  EXPECT_EQ(law.static_resistance(2e-3), 0.0);
}

// Cowper-Symonds: factor 1 at zero rate, 1 + (eps_dot/D)^(1/q) with eps_dot = v/(4R).
TEST(CapCrushLaw, RateDependenceIsCowperSymonds) {
  const CapCrushLaw law(test::test_cap());
  const double p = law.static_resistance_zone(1);
  EXPECT_EQ(law.resistance(1, 0), p);
  const double v = 20, rate = v / (4 * 0.016);
  EXPECT_NEAR(law.resistance(1, v), p * (1 + std::pow(rate / 6500, 0.25)), 1e-12 * p);
  double last = p;
  for (double vc : {0.1, 1.0, 10.0, 50.0}) {
    EXPECT_GT(law.resistance(1, vc), last);
    last = law.resistance(1, vc);
  }
}

TEST(CapCrushLaw, InvalidSpecsThrow) {
  CapSpec c = test::test_cap();
  c.zones[1].thickness_m = -1e-3;
  EXPECT_THROW(CapCrushLaw{c}, std::invalid_argument);
  c = test::test_cap();
  c.zones[2].stroke_m = 0;
  EXPECT_THROW(CapCrushLaw{c}, std::invalid_argument);
  c = test::test_cap();
  c.cut_depth_m = 0.7e-3;  // deeper than zone 0's wall
  EXPECT_THROW(CapCrushLaw{c}, std::invalid_argument);
  c = test::test_cap();
  c.stud_travel_threshold_m = 5e-3;  // beyond the stroke
  EXPECT_FALSE(c.valid());
}

// Energy balance with the cap: impact energy + gravity work = soil work + cap energy + final
// kinetic energy, within 1e-6 relative, over the study's velocities and angles.
TEST(CapTrajectory, EnergyBalanceWithCap) {
  const PenetrationModel model(test::trainer_with_cap(test::test_cap()), sand());
  for (double v : {10.0, 35.0, 45.0, 52.0, 57.0, 100.0}) {
    for (double angle : {45.0, 60.0, 80.0, 90.0}) {
      const TrajectoryResult r = model.solve({v, angle});
      ASSERT_TRUE(r.cap.has_value());
      const double balance = r.impact_energy_J + r.gravity_work_J - r.soil_work_J -
                             r.cap->energy_J - r.final_kinetic_energy_J;
      EXPECT_LT(std::abs(balance) / r.impact_energy_J, 1e-6) << v << " m/s " << angle;
      EXPECT_LT(r.energy_balance_rel_error, 1e-6);
      EXPECT_DOUBLE_EQ(r.cap->margin_J, r.cap->criterion_energy_J - r.cap->energy_threshold_J);
      EXPECT_EQ(r.cap->initiated, r.cap->margin_J >= 0);
    }
  }
}

// The cap never crushes beyond its stroke, and never absorbs more than the largest force the
// soil can put on the face (A_f sigma_n(V0)) times the stroke.
TEST(CapTrajectory, CrushAndEnergyBoundedByStroke) {
  const CapSpec spec = test::test_cap();
  const PenetrationModel model(test::trainer_with_cap(spec), sand());
  const double area = 0.25 * std::numbers::pi * spec.face_diameter_m * spec.face_diameter_m;
  for (double v : {35.0, 57.0, 150.0, 300.0}) {
    const TrajectoryResult r = model.solve({v, 80});
    EXPECT_LE(r.cap->crush_m, spec.total_stroke_m() * (1 + 1e-12));
    EXPECT_GE(r.cap->crush_m, 0);
    EXPECT_LE(r.cap->energy_J, area * sand().normal_stress(v) * spec.total_stroke_m());
    EXPECT_EQ(r.cap->stud_displacement_m, r.cap->crush_m);
  }
  // Fast enough to bottom out: the whole stroke, and the stud reached the capsule.
  const TrajectoryResult fast = model.solve({150, 80});
  EXPECT_NEAR(fast.cap->crush_m, spec.total_stroke_m(), 1e-12);
  EXPECT_TRUE(fast.cap->stud_reached_capsule);
  EXPECT_GT(fast.cap->stud_velocity_mps, 0);
}

// A slow impact whose face force never reaches the first zone's load leaves the cap intact.
TEST(CapTrajectory, SlowImpactDoesNotCrush) {
  const PenetrationModel model(test::trainer_with_cap(test::test_cap()), sand());
  const TrajectoryResult r = model.solve({5, 80});
  EXPECT_EQ(r.cap->crush_m, 0);
  EXPECT_EQ(r.cap->energy_J, 0);
  EXPECT_FALSE(r.cap->initiated);
  // Below the stop velocity nothing happens at all.
  const TrajectoryResult still = model.solve({2, 80});
  EXPECT_EQ(still.cap->crush_m, 0);
}

// A thicker cap never crushes more (all zones scaled up).
TEST(CapTrajectory, ThickerCapNeverCrushesMore) {
  for (double v : {35.0, 45.0, 57.0}) {
    double last_crush = 1;
    for (double scale : {0.8, 1.0, 1.2, 1.5, 2.0}) {
      CapSpec spec = test::test_cap();
      for (CapZone& z : spec.zones) z.thickness_m *= scale;
      const TrajectoryResult r =
          PenetrationModel(test::trainer_with_cap(spec), sand()).solve({v, 80});
      EXPECT_LE(r.cap->crush_m, last_crush + 1e-15) << v << " m/s, scale " << scale;
      last_crush = r.cap->crush_m;
    }
  }
}

// --no-cap: the rigid nose alone, bit-identical to an imitator without a cap.
TEST(CapTrajectory, NoCapOptionGivesTheRigidNose) {
  Imitator rigid = test::trainer_with_cap(test::test_cap());
  rigid.cap.reset();
  TrajectoryOptions no_cap;
  no_cap.use_cap = false;
  const TrajectoryResult a =
      PenetrationModel(test::trainer_with_cap(test::test_cap()), sand()).solve({45, 80}, no_cap);
  const TrajectoryResult b = PenetrationModel(rigid, sand()).solve({45, 80});
  EXPECT_FALSE(a.cap.has_value());
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_EQ(a.peak_force_filtered_N, b.peak_force_filtered_N);
}

// The contact force on the cap face peaks early in the penetration (study: at its start).
TEST(CapTrajectory, FaceForcePeaksEarly) {
  const PenetrationModel model(test::trainer_with_cap(test::test_cap()), sand());
  for (double v : {35.0, 45.0, 52.0, 57.0}) {
    const TrajectoryResult r = model.solve({v, 80});
    EXPECT_LT(r.cap->peak_face_force_path_m, 0.1 * r.path_m) << v;
  }
}

}  // namespace
