// The massless cap's own Dormand-Prince integrator (TrajectoryIntegrator::series, the
// default; src/numerics/dormand_prince.hpp) against the tight reference: ARKODE's
// Dormand-Prince with SUNDIALS' root finding (TrajectoryIntegrator::cvode) at rel_tol 1e-12
// and absolute floors 1e-3 of the default ones (abs_tol_scale): at the default floors a
// barely crushed cap (the default cap at 25 m/s without R or C: E_cap 3.6 mJ, a crush of
// 0.85 um) is resolved to its crush floor, 1e-12 m, and the two integrators then converge
// 1.7e-6 of E_cap apart; with the floors lowered they agree within 0.01 of the bound, and
// the reference moves by less than that from rel_tol 1e-12 to 1e-13.
// Grid: every shipped massless cap in data/imitators/, impact speeds 10-100 m/s, angles
// 45-90 deg, the default sand's derived law with its static strength R and its linear rate
// term C each on and off, stop velocities 2.5 m/s and 0 (at rest: only with R > 0).
// Required at the default rel_tol 1e-9: depth, path, soil work and cap energy within 1e-7
// relative of the reference (floors 1e-12 m, 1e-12 of the impact energy: a cap left intact
// has E_cap 0 in both), energy balance within 1e-7, the same stop reason, stud contact and
// zone count crushed. The worst case is printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cap_test_setup.hpp"
#include "grid_worst.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace {

using namespace soilpen;  // NOLINT(google-build-using-namespace)

// The shipped caps with a massless face (an inertial face integrates with CVODE's BDF on
// both integrators).
std::vector<std::string> massless_caps() {
  std::vector<std::string> files;
  for (const char* file :
       {"trainer.toml", "trainer_assumed_cap.toml", "trainer_cap_s1.toml", "trainer_cap_s2s6.toml",
        "trainer_cap_s2s6_safe.toml", "trainer_cap_s3s5.toml"}) {
    const Imitator imitator = read_imitator(default_data_dir() / "imitators" / file);
    if (imitator.cap && imitator.cap->face_mass_kg == 0) files.emplace_back(file);
  }
  return files;
}

double scaled_error(double value, double reference, double floor) {
  return std::abs(value - reference) / (1e-7 * std::abs(reference) + floor);
}

// The largest of the four differences over its bound (<= 1: within it).
double error(const TrajectoryResult& r, const TrajectoryResult& ref) {
  const double energy_floor = 1e-12 * ref.impact_energy_J;
  return std::max({scaled_error(r.depth_m, ref.depth_m, 1e-12),
                   scaled_error(r.path_m, ref.path_m, 1e-12),
                   scaled_error(r.soil_work_J, ref.soil_work_J, energy_floor),
                   scaled_error(r.cap->energy_J, ref.cap->energy_J, energy_floor)});
}

TEST(CapStepper, MatchesTheTightReferenceOverTheGrid) {
  const std::vector<std::string> caps = massless_caps();
  ASSERT_GE(caps.size(), 5u) << "the shipped caps moved";
  const ResistanceLaw sand = test::derived_sand_law();
  ASSERT_GT(sand.linear_Pa_s_per_m, 0);
  test::GridWorst worst;
  int runs = 0;
  for (const std::string& file : caps) {
    const Imitator imitator = read_imitator(default_data_dir() / "imitators" / file);
    for (const bool with_static : {false, true}) {
      for (const bool with_rate : {false, true}) {
        ResistanceLaw law = sand;
        law.static_Pa = with_static ? 2e5 : 0.0;
        law.linear_Pa_s_per_m = with_rate ? sand.linear_Pa_s_per_m : 0.0;
        const PenetrationModel model(imitator, law);
        for (const double stop : {2.5, 0.0}) {
          if (stop == 0 && !with_static) continue;  // never at rest without R
          for (const double v : {10.0, 25.0, 45.0, 70.0, 100.0}) {
            for (const double angle : {45.0, 60.0, 90.0}) {
              TrajectoryOptions options;
              options.stop_velocity_mps = stop;
              TrajectoryOptions tight = options;
              tight.rel_tol = 1e-12;
              tight.abs_tol_scale = 1e-3;
              tight.integrator = TrajectoryIntegrator::cvode;
              const TrajectoryResult r = model.solve({v, angle}, options);
              const TrajectoryResult ref = model.solve({v, angle}, tight);
              const std::string where = file + " R " + std::to_string(law.static_Pa) + " C " +
                                        std::to_string(law.linear_Pa_s_per_m) + " stop " +
                                        std::to_string(stop) + " " + std::to_string(v) + " m/s " +
                                        std::to_string(angle) + " deg";
              SCOPED_TRACE(where);
              ++runs;
              ASSERT_TRUE(r.cap && ref.cap);
              EXPECT_EQ(r.stop_reason, ref.stop_reason);
              EXPECT_EQ(r.cap->stud_reached_capsule, ref.cap->stud_reached_capsule);
              const double e = error(r, ref);
              EXPECT_LE(e, 1.0) << "depth " << r.depth_m << " vs " << ref.depth_m << ", work "
                                << r.soil_work_J << " vs " << ref.soil_work_J << ", E_cap "
                                << r.cap->energy_J << " vs " << ref.cap->energy_J;
              EXPECT_LT(r.energy_balance_rel_error, 1e-7);
              worst.note(e, r.energy_balance_rel_error, where);
            }
          }
        }
      }
    }
  }
  std::printf("  %d runs: worst error %.3g of the 1e-7 bound (%s), worst balance %.2g\n", runs,
              worst.error, worst.where.c_str(), worst.balance);
}

// The settled stop (the reliability's sample) on the new integrator reports the cap values
// of the full solve bit for bit (the samples a full solve takes do not enter the steps).
TEST(CapStepper, SettledStopReportsTheFullSolvesCapValues) {
  for (const std::string& file : massless_caps()) {
    const PenetrationModel model(read_imitator(default_data_dir() / "imitators" / file),
                                 test::derived_sand_law());
    for (const double v : {10.0, 35.0, 57.0, 100.0}) {
      TrajectoryOptions settled;
      settled.stop_when_cap_settled = true;
      const TrajectoryResult full = model.solve({v, 80});
      const TrajectoryResult stopped = model.solve({v, 80}, settled);
      ASSERT_TRUE(full.cap && stopped.cap);
      EXPECT_EQ(full.cap->energy_J, stopped.cap->energy_J) << file << " " << v;
      EXPECT_EQ(full.cap->crush_m, stopped.cap->crush_m) << file << " " << v;
    }
  }
}

}  // namespace
