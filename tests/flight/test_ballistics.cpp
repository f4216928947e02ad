// Tests of the exterior ballistics (soilpen/ballistics.hpp): a point mass with quadratic drag,
//     m dv/dt = -1/2 rho Cd A |v| v - m g e_z,
// launched from (0, 0) at V0 and the elevation theta, stopped where it comes down through the
// target height h.
//
// Sources of the reference values:
//  * Cd = 0 (vacuum), closed forms of the parabola (any mechanics text; from x = V0 cos(th) t,
//    z = V0 sin(th) t - g t^2/2): flight time to z = h on the way down
//        t = (V0 sin(th) + sqrt(V0^2 sin^2(th) - 2 g h)) / g,
//    range V0 cos(th) t (V0^2 sin(2 th)/g at h = 0), impact speed sqrt(V0^2 - 2 g h), impact
//    angle atan(sqrt(V0^2 sin^2(th) - 2 g h) / (V0 cos(th))), apex V0^2 sin^2(th)/(2 g).
//  * With drag: docs/validation.md, "Exterior ballistics at trainer speeds":
//    quadratic drag, 60-120 mm rounds, Cd 0.1-0.3, 35-60 m/s, 45-80 deg: impact speed
//    0.92-0.997 of the muzzle speed, impact angle 0.04-2.2 deg steeper than the firing angle.
//  * The study's grid (docs/validation.md, the source study): 35, 45, 52, 57 m/s x 45, 60, 80 deg;
//    the default round of data/imitators (3.2 kg, 82 mm) with the DragSpec defaults
//    (Cd 0.15, rho 1.225 kg/m^3).
//  * Energy: d/dt (1/2 m v^2 + m g z) = -|F_drag| |v|, so
//        1/2 m V0^2 - 1/2 m v_impact^2 - m g h = drag work > 0.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "soilpen/body/imitator.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/flight/ballistics.hpp"

namespace {

using soilpen::BallisticResult;
using soilpen::BallisticsOptions;
using soilpen::DragSpec;
using soilpen::fly;
using soilpen::LaunchConditions;
using soilpen::NumericalError;

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.80665;
constexpr double kMass = 3.2;                       // kg, the default trainer
constexpr double kDiameter = 0.082;                 // m
constexpr double kVelocities[] = {35, 45, 52, 57};  // m/s, the study's charges
constexpr double kElevations[] = {45, 60, 80};      // deg, the study's firing angles

double rel_err(double value, double reference) {
  return std::abs(value - reference) / std::abs(reference);
}

LaunchConditions launch(double velocity, double elevation, double target_height = 0) {
  LaunchConditions conditions;
  conditions.muzzle_velocity_mps = velocity;
  conditions.elevation_deg = elevation;
  conditions.target_height_m = target_height;
  return conditions;
}

DragSpec drag_with(double cd) {
  DragSpec drag;
  drag.drag_coefficient = cd;
  return drag;
}

// Vacuum closed forms (see the header comment).
struct Vacuum {
  double range, time, speed, angle_deg, apex;
};
Vacuum vacuum(double v0, double elevation_deg, double h) {
  const double th = elevation_deg * kPi / 180;
  const double vz0 = v0 * std::sin(th), vx0 = v0 * std::cos(th);
  const double vz_impact = std::sqrt(vz0 * vz0 - 2 * kG * h);
  const double t = (vz0 + vz_impact) / kG;
  return {vx0 * t, t, std::sqrt(v0 * v0 - 2 * kG * h), std::atan2(vz_impact, vx0) * 180 / kPi,
          vz0 * vz0 / (2 * kG)};
}

// ---------------------------------------------------------------------------------------
// Cd = 0 at h = 0: range V^2 sin(2 th)/g, time 2 V sin(th)/g, impact speed V, impact angle th,
// apex V^2 sin^2(th)/(2 g). Tolerance 1e-8 relative (rel_tol 1e-10 by default).
TEST(BallisticsVacuum, MatchesParabolaAtLaunchHeight) {
  double worst = 0;
  for (double v0 : kVelocities) {
    for (double elevation : kElevations) {
      SCOPED_TRACE(testing::Message() << "V0 " << v0 << " elevation " << elevation);
      const double th = elevation * kPi / 180;
      const BallisticResult r = fly(launch(v0, elevation), kMass, kDiameter, drag_with(0));
      const double range = v0 * v0 * std::sin(2 * th) / kG;
      const double time = 2 * v0 * std::sin(th) / kG;
      const double apex = v0 * v0 * std::sin(th) * std::sin(th) / (2 * kG);
      EXPECT_LT(rel_err(r.range_m, range), 1e-8) << r.range_m << " vs " << range;
      EXPECT_LT(rel_err(r.flight_time_s, time), 1e-8) << r.flight_time_s << " vs " << time;
      EXPECT_LT(rel_err(r.impact_velocity_mps, v0), 1e-8) << r.impact_velocity_mps;
      EXPECT_LT(rel_err(r.impact_angle_deg, elevation), 1e-8) << r.impact_angle_deg;
      EXPECT_LT(rel_err(r.apex_height_m, apex), 1e-8) << r.apex_height_m << " vs " << apex;
      EXPECT_LT(std::abs(r.drag_work_J), 1e-9 * 0.5 * kMass * v0 * v0);
      worst = std::max({worst, rel_err(r.range_m, range), rel_err(r.flight_time_s, time),
                        rel_err(r.impact_velocity_mps, v0), rel_err(r.impact_angle_deg, elevation),
                        rel_err(r.apex_height_m, apex)});
    }
  }
  std::printf("[ballistics] vacuum, h = 0: worst relative error %.3e\n", worst);
}

// Cd = 0 with the target below (h = -5 m, -30 m) and above (h = +10 m, reached on the way
// down; the rising crossing is skipped): the closed forms of the header. Tolerance 1e-8.
TEST(BallisticsVacuum, MatchesParabolaAtTargetHeight) {
  double worst = 0;
  for (double h : {-5.0, -30.0, 10.0}) {
    for (double v0 : kVelocities) {
      for (double elevation : kElevations) {
        SCOPED_TRACE(testing::Message() << "h " << h << " V0 " << v0 << " el " << elevation);
        const Vacuum ref = vacuum(v0, elevation, h);
        const BallisticResult r = fly(launch(v0, elevation, h), kMass, kDiameter, drag_with(0));
        EXPECT_LT(rel_err(r.range_m, ref.range), 1e-8) << r.range_m << " vs " << ref.range;
        EXPECT_LT(rel_err(r.flight_time_s, ref.time), 1e-8);
        EXPECT_LT(rel_err(r.impact_velocity_mps, ref.speed), 1e-8);
        EXPECT_LT(rel_err(r.impact_angle_deg, ref.angle_deg), 1e-8);
        EXPECT_LT(rel_err(r.apex_height_m, ref.apex), 1e-8);
        worst = std::max({worst, rel_err(r.range_m, ref.range), rel_err(r.flight_time_s, ref.time),
                          rel_err(r.impact_velocity_mps, ref.speed),
                          rel_err(r.impact_angle_deg, ref.angle_deg),
                          rel_err(r.apex_height_m, ref.apex)});
      }
    }
  }
  std::printf("[ballistics] vacuum, h != 0: worst relative error %.3e\n", worst);
}

// ---------------------------------------------------------------------------------------
// Drag, the default round on the study's 4 x 3 grid: impact speed 0.9-1.0 of the muzzle speed
// and the impact angle 0-3 deg steeper than the elevation (the header's "within ~1-8 %, ~2
// deg"); the tighter docs/validation.md bands 0.92-0.997 and 0.04-2.2 deg too.
TEST(BallisticsDrag, DefaultRoundOnStudyGridWithinBands) {
  double ratio_min = 1, ratio_max = 0, steeper_min = 90, steeper_max = -90;
  for (double v0 : kVelocities) {
    for (double elevation : kElevations) {
      SCOPED_TRACE(testing::Message() << "V0 " << v0 << " elevation " << elevation);
      const BallisticResult r = fly(launch(v0, elevation), kMass, kDiameter, DragSpec{});
      const Vacuum ref = vacuum(v0, elevation, 0);
      const double ratio = r.impact_velocity_mps / v0;
      const double steeper = r.impact_angle_deg - elevation;
      EXPECT_GT(ratio, 0.9);
      EXPECT_LT(ratio, 1.0);
      EXPECT_GT(steeper, 0.0);
      EXPECT_LT(steeper, 3.0);
      EXPECT_GE(ratio, 0.92);
      EXPECT_LE(ratio, 0.997);
      EXPECT_GE(steeper, 0.04);
      EXPECT_LE(steeper, 2.2);
      // Drag shortens everything against the vacuum.
      EXPECT_LT(r.range_m, ref.range);
      EXPECT_LT(r.apex_height_m, ref.apex);
      EXPECT_LT(r.flight_time_s, ref.time);
      EXPECT_GT(r.range_m, 0.0);
      ratio_min = std::min(ratio_min, ratio);
      ratio_max = std::max(ratio_max, ratio);
      steeper_min = std::min(steeper_min, steeper);
      steeper_max = std::max(steeper_max, steeper);
      std::printf(
          "[ballistics] Cd 0.15 V0 %4.0f el %2.0f: range %7.2f m, t %6.3f s, "
          "v/V0 %.5f, +%.4f deg, apex %6.2f m\n",
          v0, elevation, r.range_m, r.flight_time_s, ratio, steeper, r.apex_height_m);
    }
  }
  std::printf("[ballistics] study grid, Cd 0.15: v/V0 %.5f-%.5f, steeper by %.4f-%.4f deg\n",
              ratio_min, ratio_max, steeper_min, steeper_max);
}

// docs/validation.md's whole scope for the default round: Cd 0.1-0.3, 35-60 m/s, 45-80 deg.
// Bands 0.92-0.997 (speed ratio) and 0.04-2.2 deg (steeper).
TEST(BallisticsDrag, ReferenceNumbersScopeWithinBands) {
  double ratio_min = 1, ratio_max = 0, steeper_min = 90, steeper_max = -90;
  for (double cd : {0.1, 0.15, 0.2, 0.3}) {
    for (double v0 : {35.0, 45.0, 52.0, 57.0, 60.0}) {
      for (double elevation : {45.0, 60.0, 70.0, 80.0}) {
        SCOPED_TRACE(testing::Message() << "Cd " << cd << " V0 " << v0 << " el " << elevation);
        const BallisticResult r = fly(launch(v0, elevation), kMass, kDiameter, drag_with(cd));
        const double ratio = r.impact_velocity_mps / v0;
        const double steeper = r.impact_angle_deg - elevation;
        EXPECT_GE(ratio, 0.92);
        EXPECT_LE(ratio, 0.997);
        EXPECT_GE(steeper, 0.04);
        EXPECT_LE(steeper, 2.2);
        ratio_min = std::min(ratio_min, ratio);
        ratio_max = std::max(ratio_max, ratio);
        steeper_min = std::min(steeper_min, steeper);
        steeper_max = std::max(steeper_max, steeper);
      }
    }
  }
  std::printf(
      "[ballistics] Cd 0.1-0.3, 35-60 m/s, 45-80 deg: v/V0 %.5f-%.5f, steeper by "
      "%.4f-%.4f deg\n",
      ratio_min, ratio_max, steeper_min, steeper_max);
}

// More drag, shorter and slower: range and impact speed strictly decrease with Cd (a property
// of m dv/dt = -k |v| v - m g: at every speed the deceleration grows with k), and the impact
// angle grows steeper.
TEST(BallisticsDrag, RangeAndSpeedDecreaseWithCd) {
  const double cds[] = {0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0};
  for (double v0 : kVelocities) {
    for (double elevation : kElevations) {
      SCOPED_TRACE(testing::Message() << "V0 " << v0 << " elevation " << elevation);
      BallisticResult previous = fly(launch(v0, elevation), kMass, kDiameter, drag_with(cds[0]));
      for (std::size_t i = 1; i < std::size(cds); ++i) {
        const BallisticResult r = fly(launch(v0, elevation), kMass, kDiameter, drag_with(cds[i]));
        EXPECT_LT(r.range_m, previous.range_m) << "Cd " << cds[i];
        EXPECT_LT(r.impact_velocity_mps, previous.impact_velocity_mps) << "Cd " << cds[i];
        EXPECT_GT(r.impact_angle_deg, previous.impact_angle_deg) << "Cd " << cds[i];
        EXPECT_LT(r.apex_height_m, previous.apex_height_m) << "Cd " << cds[i];
        previous = r;
      }
    }
  }
}

// The reference area: an explicit area equal to pi d^2/4 gives the same flight; twice the
// area is twice the Cd (only Cd A enters). Tolerance 1e-12 relative (identical equations).
TEST(BallisticsDrag, ReferenceAreaEntersOnlyAsCdTimesArea) {
  DragSpec explicit_area;
  explicit_area.reference_area_m2 = 0.25 * kPi * kDiameter * kDiameter;
  const BallisticResult a = fly(launch(52, 60), kMass, kDiameter, DragSpec{});
  const BallisticResult b = fly(launch(52, 60), kMass, kDiameter, explicit_area);
  EXPECT_LT(rel_err(b.range_m, a.range_m), 1e-12);
  EXPECT_LT(rel_err(b.impact_velocity_mps, a.impact_velocity_mps), 1e-12);
  DragSpec double_area = explicit_area;
  double_area.reference_area_m2 *= 2;
  const BallisticResult c = fly(launch(52, 60), kMass, kDiameter, double_area);
  const BallisticResult d = fly(launch(52, 60), kMass, kDiameter, drag_with(0.3));
  EXPECT_LT(rel_err(c.range_m, d.range_m), 1e-12);
  EXPECT_LT(rel_err(c.impact_velocity_mps, d.impact_velocity_mps), 1e-12);
  // The diameter then does not matter; with area 0 it does (a bigger calibre, more drag).
  const BallisticResult e = fly(launch(52, 60), kMass, 0.12, double_area);
  EXPECT_LT(rel_err(e.range_m, c.range_m), 1e-12);
  const BallisticResult f = fly(launch(52, 60), kMass, 0.12, DragSpec{});
  EXPECT_LT(f.range_m, a.range_m);
}

// ---------------------------------------------------------------------------------------
// Energy: 1/2 m V0^2 - 1/2 m v^2 - m g h = drag work (integrated alongside, dW/dt = |F| |v|),
// > 0 and growing with Cd. Tolerance 5e-8 of the muzzle energy: the global error of the
// integration, measured at about 70 x rel_tol (6.7e-9 at the default 1e-10; 8e-11 at 1e-12),
// i.e. < 1e-5 of the drag work itself (>= ~1 % of the muzzle energy here).
TEST(BallisticsEnergy, KineticEnergyLossIsTheDragWork) {
  double worst = 0;
  for (double h : {0.0, -5.0, 8.0}) {
    for (double v0 : kVelocities) {
      for (double elevation : kElevations) {
        double previous_loss = 0;
        for (double cd : {0.05, 0.15, 0.3, 0.6}) {
          SCOPED_TRACE(testing::Message()
                       << "h " << h << " V0 " << v0 << " el " << elevation << " Cd " << cd);
          const BallisticResult r = fly(launch(v0, elevation, h), kMass, kDiameter, drag_with(cd));
          const double e0 = 0.5 * kMass * v0 * v0;
          const double e1 = 0.5 * kMass * r.impact_velocity_mps * r.impact_velocity_mps;
          const double loss = e0 - e1 - kMass * kG * h;
          EXPECT_GT(loss, 0.0);
          EXPECT_GT(r.drag_work_J, 0.0);
          EXPECT_LT(std::abs(loss - r.drag_work_J), 5e-8 * e0) << loss << " vs " << r.drag_work_J;
          EXPECT_GT(loss, previous_loss);
          previous_loss = loss;
          worst = std::max(worst, std::abs(loss - r.drag_work_J) / e0);
        }
      }
    }
  }
  std::printf("[ballistics] energy balance: worst |loss - drag work| / E0 = %.3e\n", worst);
}

// ---------------------------------------------------------------------------------------
TEST(BallisticsValidation, InvalidInputsThrowInvalidArgument) {
  const DragSpec drag;
  for (double elevation : {0.0, 90.0, 95.0, -10.0, std::numeric_limits<double>::quiet_NaN()})
    EXPECT_THROW(fly(launch(45, elevation), kMass, kDiameter, drag), std::invalid_argument)
        << elevation;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double v0 : {nan, inf, 0.0, -45.0})
    EXPECT_THROW(fly(launch(v0, 60), kMass, kDiameter, drag), std::invalid_argument) << v0;
  EXPECT_THROW(fly(launch(45, 60, nan), kMass, kDiameter, drag), std::invalid_argument);
  EXPECT_THROW(fly(launch(45, 60, -inf), kMass, kDiameter, drag), std::invalid_argument);

  EXPECT_THROW(fly(launch(45, 60), kMass, kDiameter, drag_with(-0.1)), std::invalid_argument);
  EXPECT_THROW(fly(launch(45, 60), kMass, kDiameter, drag_with(nan)), std::invalid_argument);
  DragSpec bad_area;
  bad_area.reference_area_m2 = -1e-3;
  EXPECT_THROW(fly(launch(45, 60), kMass, kDiameter, bad_area), std::invalid_argument);
  DragSpec bad_density;
  bad_density.air_density_kg_m3 = -1;
  EXPECT_THROW(fly(launch(45, 60), kMass, kDiameter, bad_density), std::invalid_argument);
  bad_density.air_density_kg_m3 = inf;
  EXPECT_THROW(fly(launch(45, 60), kMass, kDiameter, bad_density), std::invalid_argument);

  for (double mass : {0.0, -3.2, nan})
    EXPECT_THROW(fly(launch(45, 60), mass, kDiameter, drag), std::invalid_argument) << mass;
  for (double diameter : {0.0, -0.082, nan})
    EXPECT_THROW(fly(launch(45, 60), kMass, diameter, drag), std::invalid_argument) << diameter;

  BallisticsOptions options;
  options.gravity_mps2 = 0;
  EXPECT_THROW(fly(launch(45, 60), kMass, kDiameter, drag, options), std::invalid_argument);
  options = {};
  options.rel_tol = 0;
  EXPECT_THROW(fly(launch(45, 60), kMass, kDiameter, drag, options), std::invalid_argument);
  options = {};
  options.max_steps = 0;
  EXPECT_THROW(fly(launch(45, 60), kMass, kDiameter, drag, options), std::invalid_argument);

  // Zero drag and zero air density are valid (vacuum).
  DragSpec no_air;
  no_air.air_density_kg_m3 = 0;
  EXPECT_NO_THROW(fly(launch(45, 60), kMass, kDiameter, no_air));
}

// A target above the apex: above the vacuum apex (checked before the flight), and between the
// apex with drag and the vacuum apex (found at the apex root).
TEST(BallisticsValidation, UnreachableTargetThrowsNumericalError) {
  const Vacuum ref = vacuum(45, 60, 0);
  EXPECT_THROW(fly(launch(45, 60, ref.apex + 1), kMass, kDiameter, DragSpec{}), NumericalError);
  EXPECT_THROW(fly(launch(45, 60, ref.apex), kMass, kDiameter, drag_with(0)), NumericalError);
  const BallisticResult r = fly(launch(45, 60), kMass, kDiameter, DragSpec{});
  ASSERT_LT(r.apex_height_m, ref.apex);
  const double between = 0.5 * (r.apex_height_m + ref.apex);
  try {
    fly(launch(45, 60, between), kMass, kDiameter, DragSpec{});
    ADD_FAILURE() << "expected NumericalError";
  } catch (const NumericalError& error) {
    EXPECT_NE(std::string(error.what()).find("never reaches the target height"), std::string::npos)
        << error.what();
  }
  // Just below the apex with drag it comes down there.
  const BallisticResult near =
      fly(launch(45, 60, r.apex_height_m - 0.01), kMass, kDiameter, DragSpec{});
  EXPECT_GT(near.range_m, 0.0);
  EXPECT_LT(near.range_m, r.range_m);
}

// Never hang: a step bound too small for the flight throws NumericalError.
TEST(BallisticsValidation, StepBoundThrowsNumericalError) {
  BallisticsOptions options;
  options.max_steps = 5;
  EXPECT_THROW(fly(launch(45, 60), kMass, kDiameter, DragSpec{}, options), NumericalError);
  // The solver is reused afterwards (thread_local): a normal flight still works.
  const BallisticResult r = fly(launch(45, 60), kMass, kDiameter, drag_with(0));
  EXPECT_LT(rel_err(r.range_m, vacuum(45, 60, 0).range), 1e-8);
}

}  // namespace
