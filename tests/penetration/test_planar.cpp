// Tests of the planar 3-DOF model (soilpen/planar.hpp): its limit (90 deg = the 1-D model),
// conservation (energy), a hand-computed load at oblique entry, symmetry, mass properties in
// closed form, convergence of the discretisation, and rejected inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <string>

#include "soilpen/body/imitator.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/penetration/planar.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/resistance_law.hpp"
#include "test_support.hpp"

namespace {

using soilpen::Imitator;
using soilpen::ImpactConditions;
using soilpen::NoseShape;
using soilpen::PenetrationModel;
using soilpen::PlanarModel;
using soilpen::PlanarOptions;
using soilpen::PlanarResult;
using soilpen::PlanarState;
using soilpen::PlanarStop;
using soilpen::ResistanceLaw;
using soilpen::TrajectoryOptions;

constexpr double kPi = std::numbers::pi;

double rel_err(double value, double reference) {
  return std::abs(value - reference) / std::abs(reference);
}

Imitator body(NoseShape shape) {
  Imitator im;
  im.name = "planar test body";
  im.mass_kg = 3.2;
  im.diameter_m = 0.082;
  im.length_m = 0.33;
  im.friction_soil = 0.4;
  im.nose.shape = shape;
  im.nose.crh = 1.5;
  im.nose.cone_length_m = 0.06;
  if (shape == NoseShape::tabulated) im.nose.table = {{0.0, 0.01}, {0.03, 0.03}, {0.05, 0.041}};
  return im;
}

// A law with every term: static, inertial and velocity-linear.
ResistanceLaw full_law() {
  ResistanceLaw law;
  law.static_Pa = 0.6e6;
  law.inertial_B = 1.1;
  law.linear_Pa_s_per_m = 1.5e4;
  law.density_kg_m3 = 1700;
  return law;
}

ImpactConditions impact(double v, double angle) {
  ImpactConditions c;
  c.velocity_mps = v;
  c.angle_deg = angle;
  return c;
}

// At 90 deg the planar body moves straight down its axis; the sectors are exact mirror pairs,
// so no lateral load arises, and per sector the wetting line is the 1-D cut s = embedment.
// The cylinder then has vn = 0 everywhere and carries nothing, as in the 1-D model. So the
// two must agree to the integrators' accuracy: 1e-6 relative in depth, with either
// integrator at the default rel_tol (measured: <= 1e-7 with both).
TEST(PlanarVertical, EqualsOneDimensionalModel) {
  for (NoseShape shape : {NoseShape::ogive, NoseShape::cone, NoseShape::hemisphere, NoseShape::flat,
                          NoseShape::tabulated}) {
    const Imitator im = body(shape);
    const PenetrationModel straight(im, full_law());
    const PlanarModel planar(im, full_law());
    TrajectoryOptions one_d;
    one_d.use_cap = false;
    for (double v : {35.0, 57.0}) {
      const auto ref = straight.solve(impact(v, 90), one_d);
      for (auto integrator : {soilpen::PlanarIntegrator::adams, soilpen::PlanarIntegrator::bdf}) {
        PlanarOptions options;
        options.integrator = integrator;
        const PlanarResult r = planar.solve(impact(v, 90), options);
        SCOPED_TRACE(std::string(soilpen::to_string(shape)) + " at " + std::to_string(v) +
                     (integrator == soilpen::PlanarIntegrator::adams ? " adams" : " bdf"));
        EXPECT_LT(rel_err(r.depth_m, ref.depth_m), 1e-6) << r.depth_m << " vs " << ref.depth_m;
        EXPECT_LT(rel_err(r.path_m, ref.path_m), 1e-6);
        EXPECT_LT(rel_err(r.time_s, ref.time_s), 1e-6);
        EXPECT_LT(rel_err(r.soil_work_J, ref.soil_work_J), 1e-6);
        EXPECT_EQ(r.stop_reason, PlanarStop::stop_velocity);
      }
    }
  }
}

// Symmetry: at 90 deg there is no lateral drift and no pitching, with every term of the law
// and friction on: exact zeros with Adams (the sectors are exact mirror pairs, so no
// asymmetry ever arises). BDF's Newton solves (dense LU) leave round-off of ~1e-24 m, and the
// straight vertical path is unstable to pitch in this model (the nose's lateral load acts
// ahead of the centre of mass; measured growth ~23 e-folds in 20 ms), so there the bounds
// are 1 nm, 1e-9 deg and 1e-8 of the axial force (measured: 7e-14 m, 3e-11 deg, 3e-10).
TEST(PlanarVertical, NoLateralDriftOrPitch) {
  const PlanarModel planar(body(NoseShape::ogive), full_law());
  for (auto integrator : {soilpen::PlanarIntegrator::adams, soilpen::PlanarIntegrator::bdf}) {
    PlanarOptions options;
    options.record_history = true;
    options.integrator = integrator;
    const PlanarResult r = planar.solve(impact(45, 90), options);
    const bool exact = integrator == soilpen::PlanarIntegrator::adams;
    SCOPED_TRACE(exact ? "adams" : "bdf");
    EXPECT_LE(std::abs(r.horizontal_m), exact ? 0.0 : 1e-9);
    EXPECT_LE(std::abs(r.final_pitch_deg - 90), exact ? 0.0 : 1e-9);
    EXPECT_LE(r.final_rotational_energy_J, exact ? 0.0 : 1e-12);
    ASSERT_GT(r.history.size(), 10u);
    for (const auto& s : r.history) {
      const double scale = 1e-8 * std::abs(s.force_z_N);
      EXPECT_LE(std::abs(s.force_x_N), exact ? 0.0 : scale);
      EXPECT_LE(std::abs(s.moment_N_m), exact ? 0.0 : scale * 0.082);
    }
  }
}

// Energy: impact energy + gravity work = soil work + final kinetic energy (translation and
// rotation), each integrated by CVODE: balance within 1e-6 of the impact energy, at oblique
// angles where the body rotates.
TEST(PlanarEnergy, BalanceWithRotation) {
  const PlanarModel planar(body(NoseShape::ogive), full_law());
  bool rotated = false;
  for (double angle : {45.0, 60.0, 80.0}) {
    for (double v : {35.0, 57.0}) {
      const PlanarResult r = planar.solve(impact(v, angle));
      SCOPED_TRACE(std::to_string(angle) + " deg, " + std::to_string(v) + " m/s");
      EXPECT_LT(r.energy_balance_rel_error, 1e-6);
      EXPECT_GT(r.soil_work_J, 0.9 * r.impact_energy_J);
      if (std::abs(r.final_pitch_deg - angle) > 1) rotated = true;
    }
  }
  EXPECT_TRUE(rotated) << "the oblique cases should pitch by more than 1 deg";
}

// Pitching moment at oblique entry, by hand. A cone (half-angle tan b = k = a/L) entering at
// theta = 45 deg along its axis, tip at depth h below the surface, only static strength
// (sigma_n = R on every wetted element, vn = u sin(b) > 0 on all of them), no friction.
// A uniform pressure on a closed surface has zero resultant force and moment, so the load on
// the wetted cone patch equals that of the pressure R on the plane cut z = 0 through the
// cone, with the outward normal of the solid below the cut pointing up: the force is R A up
// (-z), applied at the cut's centroid. The cut is an ellipse; on the symmetry plane its ends
// are where the generators at psi = 0 (underside) and psi = pi (top) meet the surface:
//     s0 = h / (sin(theta) - k cos(theta)),   s1 = h / (sin(theta) + k cos(theta)),
// P(s, psi) = T - s e + k s cos(psi) n. The centre C is the midpoint of P(s0, 0), P(s1, pi);
// the semi-major axis is half their distance; the semi-minor axis is the half chord of the
// cone's circle through C normal to the plane of motion: sqrt((k sC)^2 - dC^2), with
// sC = (T - C).e, dC = (C - T).n; area A = pi a_e b_e. The moment about G (at s_c behind the
// tip) of F = -R A z_hat at C, with F_e = -R A sin(theta), F_n = -R A cos(theta) and the
// lever (alpha, beta) = (s_c - sC, dC): M = alpha F_n - beta F_e, negative = nose-up: the
// soil turns the nose towards the surface (the path flattens).
TEST(PlanarLoad, ConeMomentAtObliqueEntryMatchesHandCalculation) {
  Imitator im = body(NoseShape::cone);
  im.friction_soil = 0;
  ResistanceLaw law;
  law.static_Pa = 1e6;
  law.inertial_B = 0;
  law.density_kg_m3 = 1700;
  const PlanarModel planar(im, law);
  const double theta = kPi / 4, h = 0.01, k = 0.041 / 0.06, v = 40;
  const double st = std::sin(theta), ct = std::cos(theta);
  const double sc = planar.mass().centre_of_mass_from_tip_m;

  // Hand calculation in (x, z) with the tip at (0, h).
  const double s0 = h / (st - k * ct), s1 = h / (st + k * ct);
  ASSERT_LT(s0, 0.06);  // the cut lies on the cone (ellipse), not through the shoulder
  const double ex = ct, ez = st, nx = -st, nz = ct;
  const double p0x = -s0 * ex + k * s0 * nx, p0z = h - s0 * ez + k * s0 * nz;
  const double p1x = -s1 * ex - k * s1 * nx, p1z = h - s1 * ez - k * s1 * nz;
  EXPECT_NEAR(p0z, 0, 1e-15);
  EXPECT_NEAR(p1z, 0, 1e-15);
  const double cx = 0.5 * (p0x + p1x), cz = 0.5 * (p0z + p1z);
  const double semi_major = 0.5 * std::hypot(p0x - p1x, p0z - p1z);
  const double s_mid = -(cx * ex + (cz - h) * ez);  // (T - C).e
  const double d_mid = cx * nx + (cz - h) * nz;     // (C - T).n
  const double semi_minor = std::sqrt(k * s_mid * k * s_mid - d_mid * d_mid);
  const double area = kPi * semi_major * semi_minor;
  const double force_e = -law.static_Pa * area * st, force_n = -law.static_Pa * area * ct;
  const double moment = (sc - s_mid) * force_n - d_mid * force_e;
  ASSERT_LT(moment, 0);  // nose-up, by hand

  PlanarState state;
  state.z_m = h;
  state.pitch_rad = theta;
  state.u_mps = v * ct;
  state.w_mps = v * st;
  PlanarOptions fine;
  fine.sectors = 64;
  fine.rings = 16;
  for (const PlanarOptions& options : {PlanarOptions{}, fine}) {
    const soilpen::PlanarLoad load = planar.load(state, options);
    const double tol = options.sectors == 64 ? 2e-4 : 5e-3;
    EXPECT_LT(load.moment_N_m, 0);
    EXPECT_LT(rel_err(load.moment_N_m, moment), tol) << load.moment_N_m << " vs " << moment;
    EXPECT_LT(rel_err(load.force_axial_N, force_e), tol);
    EXPECT_LT(rel_err(load.force_normal_N, force_n), tol);
    EXPECT_NEAR(load.force_x_N / (law.static_Pa * area), 0, tol);  // the force is vertical
    EXPECT_LT(rel_err(load.force_z_N, -law.static_Pa * area), tol);
  }
}

// Events: at a grazing 10 deg the lift and the nose-up moment turn the body out of the soil
// (a ricochet: it never was wholly below the surface); the run stops on the event with the
// lowest point of the body on the surface (the root, to 1e-9 m), the tip's path having turned
// upward, and the energy balance still within 1e-6. At 60 deg the body stays in.
TEST(PlanarEvents, GrazingEntryRicochetsSteepEntryStays) {
  const PlanarModel planar(body(NoseShape::ogive), full_law());
  const PlanarResult r = planar.solve(impact(35, 10));
  EXPECT_EQ(r.stop_reason, PlanarStop::left_soil);
  EXPECT_TRUE(r.left_soil && r.ricochet && r.turned_upward);
  EXPECT_FALSE(r.broached);
  EXPECT_LT(r.final_pitch_deg, 0);  // nose-up past the horizontal
  EXPECT_NEAR(r.depth_m + planar.lowest_point_below_tip(r.final_pitch_deg * kPi / 180), 0, 1e-9);
  EXPECT_LT(r.energy_balance_rel_error, 1e-6);
  const PlanarResult steep = planar.solve(impact(35, 60));
  EXPECT_FALSE(steep.left_soil || steep.turned_upward);
  EXPECT_EQ(steep.stop_reason, PlanarStop::stop_velocity);
  EXPECT_EQ(steep.max_depth_m, steep.depth_m);
}

// The two integrators solve the same ODE: with static strength (R > 0, where the body's
// lateral static resistance is a stiff damping; automatic picks BDF) Adams and BDF agree to
// 1e-5 in depth and 1e-3 deg in pitch (measured here: 5470 Adams vs 880 BDF steps).
TEST(PlanarIntegrators, AdamsAndBdfAgree) {
  const PlanarModel planar(body(NoseShape::ogive), full_law());
  PlanarOptions adams, bdf;
  adams.integrator = soilpen::PlanarIntegrator::adams;
  bdf.integrator = soilpen::PlanarIntegrator::bdf;
  const PlanarResult a = planar.solve(impact(45, 45), adams);
  const PlanarResult b = planar.solve(impact(45, 45), bdf);
  EXPECT_LT(rel_err(b.depth_m, a.depth_m), 1e-5) << a.depth_m << " " << b.depth_m;
  EXPECT_NEAR(b.final_pitch_deg, a.final_pitch_deg, 1e-3);
  EXPECT_LT(a.energy_balance_rel_error, 1e-6);
  EXPECT_LT(b.energy_balance_rel_error, 1e-6);
}

// The discretisation converges: at 45 deg (partial wetting, rotation, body loads) the default
// sectors x rings give the depth and pitch of a 4x finer one within 1e-3.
TEST(PlanarDiscretisation, ObliqueConverges) {
  const PlanarModel planar(body(NoseShape::ogive), full_law());
  PlanarOptions fine;
  fine.sectors = 64;
  fine.rings = 16;
  const PlanarResult coarse = planar.solve(impact(45, 45));
  const PlanarResult ref = planar.solve(impact(45, 45), fine);
  EXPECT_LT(rel_err(coarse.depth_m, ref.depth_m), 1e-3) << coarse.depth_m << " " << ref.depth_m;
  EXPECT_NEAR(coarse.final_pitch_deg, ref.final_pitch_deg, 0.05);
}

// Mass properties of a uniform solid, closed forms: a flat-nosed body is a cylinder,
// s_c = l/2, I = m (3 a^2 + l^2)/12; a cone (length L) + cylinder (length l_c): volumes
// V1 = pi a^2 L/3, V2 = pi a^2 l_c; centroids 3L/4 and L + l_c/2 from the tip.
TEST(PlanarMass, UniformSolidClosedForms) {
  Imitator flat = body(NoseShape::flat);
  const auto mp = soilpen::mass_properties(flat);
  const double a = 0.041, l = 0.33, m = 3.2;
  EXPECT_LT(rel_err(mp.centre_of_mass_from_tip_m, l / 2), 1e-12);
  EXPECT_LT(rel_err(mp.pitch_inertia_kg_m2, m * (3 * a * a + l * l) / 12), 1e-12);
  EXPECT_FALSE(mp.centre_of_mass_given);

  const auto cone = soilpen::mass_properties(body(NoseShape::cone));
  const double L = 0.06, lc = l - L, v1 = kPi * a * a * L / 3, v2 = kPi * a * a * lc;
  EXPECT_LT(
      rel_err(cone.centre_of_mass_from_tip_m, (v1 * 0.75 * L + v2 * (L + lc / 2)) / (v1 + v2)),
      1e-12);

  flat.centre_of_mass_from_tip_m = 0.1;
  flat.pitch_inertia_kg_m2 = 0.05;
  const auto given = soilpen::mass_properties(flat);
  EXPECT_EQ(given.centre_of_mass_from_tip_m, 0.1);
  EXPECT_EQ(given.pitch_inertia_kg_m2, 0.05);
  EXPECT_TRUE(given.centre_of_mass_given && given.pitch_inertia_given);
  flat.length_m = 0.0;
  flat.centre_of_mass_from_tip_m.reset();
  EXPECT_THROW(soilpen::mass_properties(flat), std::invalid_argument);
}

// A model re-targeted to another mass, centre of mass, friction and law is the model built
// for them, to the bit: the same mass properties and the same solve; another shape is refused.
TEST(PlanarMass, RetargetedModelEqualsANewOne) {
  const Imitator base = body(NoseShape::ogive);
  const PlanarModel model(base, full_law());
  Imitator other = base;
  other.mass_kg = 4.1;
  other.centre_of_mass_from_tip_m = 0.12;
  other.friction_soil = 0.25;
  ResistanceLaw law = full_law();
  law.static_Pa = 2e5;
  law.inertial_B = 0.9;
  const PlanarModel built(other, law), retargeted = model.with(other, law);
  EXPECT_EQ(retargeted.mass().mass_kg, built.mass().mass_kg);
  EXPECT_EQ(retargeted.mass().centre_of_mass_from_tip_m, built.mass().centre_of_mass_from_tip_m);
  EXPECT_EQ(retargeted.mass().pitch_inertia_kg_m2, built.mass().pitch_inertia_kg_m2);
  PlanarOptions o;
  o.rel_tol = 1e-6;
  const PlanarResult a = built.solve(impact(45, 40), o), b = retargeted.solve(impact(45, 40), o);
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_EQ(a.final_pitch_deg, b.final_pitch_deg);
  EXPECT_EQ(a.soil_work_J, b.soil_work_J);
  EXPECT_EQ(a.steps, b.steps);
  // Back to the base: the model's own mass properties again (uniform solid).
  EXPECT_EQ(retargeted.with(base, full_law()).mass().pitch_inertia_kg_m2,
            model.mass().pitch_inertia_kg_m2);
  Imitator longer = base;
  longer.length_m = 0.4;
  EXPECT_THROW(model.with(longer, law), std::invalid_argument);
  EXPECT_THROW(model.with(body(NoseShape::cone), law), std::invalid_argument);
  Imitator outside = base;
  outside.centre_of_mass_from_tip_m = 0.5;  // behind the tail
  EXPECT_THROW(model.with(outside, law), std::invalid_argument);
}

TEST(PlanarInvalid, BadOptionsAndInputsRejected) {
  const PlanarModel planar(body(NoseShape::ogive), full_law());
  auto bad = [](auto edit) {
    PlanarOptions o;
    edit(o);
    return o;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const PlanarOptions& o : {
           bad([](PlanarOptions& o) { o.sectors = 1; }),
           bad([](PlanarOptions& o) { o.sectors = 7; }),  // odd: not split at pi/2
           bad([](PlanarOptions& o) { o.rings = 1; }),
           bad([](PlanarOptions& o) { o.stop_velocity_mps = 0; }),
           bad([&](PlanarOptions& o) { o.stop_velocity_mps = nan; }),
           bad([](PlanarOptions& o) { o.static_onset_speed_mps = 0; }),
           bad([](PlanarOptions& o) { o.friction_slip_speed_mps = -1; }),
           bad([](PlanarOptions& o) { o.t_max_s = 0; }),
           bad([](PlanarOptions& o) { o.rel_tol = 0.1; }),
           bad([](PlanarOptions& o) { o.max_steps = 0; }),
       }) {
    EXPECT_FALSE(o.valid());
    EXPECT_THROW(planar.solve(impact(45, 60), o), std::invalid_argument);
  }
  EXPECT_TRUE(PlanarOptions{}.valid());
  EXPECT_THROW(planar.solve(impact(45, 0)), std::invalid_argument);
  EXPECT_THROW(planar.solve(impact(45, 91)), std::invalid_argument);
  EXPECT_THROW(planar.solve(impact(-1, 60)), std::invalid_argument);
  ResistanceLaw law = full_law();
  law.static_Pa = -1;
  EXPECT_THROW(PlanarModel(body(NoseShape::ogive), law), std::invalid_argument);
  PlanarOptions few;
  few.max_steps = 3;
  EXPECT_THROW(planar.solve(impact(45, 60), few), soilpen::NumericalError);
}

// The CLI branch: `simulate --model planar` gives the planar keys (json) and says that the cap
// is not modelled (text); at 90 deg its depth is the 1-D rigid-nose depth (--no-cap) to the
// printed precision (the library test above checks 1e-6); bad combinations exit 2.
TEST(PlanarCli, SimulateModelPlanar) {
  using soilpen::test::describe;
  using soilpen::test::run_cli;
  const auto run = run_cli({"simulate", "--model", "planar", "--velocity", "45,57", "--angle", "60",
                            "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const auto j = nlohmann::json::parse(run.out);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 2u);
  for (const auto& r : j) {
    for (const char* key : {"depth_m", "max_depth_m", "path_m", "final_pitch_deg", "broached",
                            "ricochet", "stop_reason", "energy_balance_rel_error", "cap"})
      EXPECT_TRUE(r.contains(key)) << key;
    EXPECT_EQ(r["model"], "planar");
    EXPECT_LT(r["energy_balance_rel_error"].get<double>(), 1e-6);
  }
  EXPECT_GT(j[1]["depth_m"].get<double>(), j[0]["depth_m"].get<double>());

  const auto text = run_cli({"simulate", "--model", "planar", "--velocity", "45", "--angle", "45"});
  ASSERT_EQ(text.status, 0) << describe(text);
  for (const char* fragment : {"planar", "depth", "final pitch", "left the soil", "stop reason",
                               "not modelled in the planar model"})
    EXPECT_NE(text.out.find(fragment), std::string::npos) << fragment << "\n" << text.out;

  const auto p90 = run_cli(
      {"simulate", "--model", "planar", "--velocity", "45", "--angle", "90", "--format", "json"});
  const auto s90 =
      run_cli({"simulate", "--no-cap", "--velocity", "45", "--angle", "90", "--format", "json"});
  ASSERT_EQ(p90.status, 0) << describe(p90);
  ASSERT_EQ(s90.status, 0) << describe(s90);
  EXPECT_LT(rel_err(nlohmann::json::parse(p90.out)["depth_m"].get<double>(),
                    nlohmann::json::parse(s90.out)["depth_m"].get<double>()),
            1e-6);

  EXPECT_EQ(run_cli({"simulate", "--model", "planar", "--velocity", "45", "--angle", "60",
                     "--stop-velocity", "0"})
                .status,
            2);
  EXPECT_EQ(run_cli({"simulate", "--model", "planar", "--velocity", "45", "--angle", "60", "--plot",
                     "x.svg"})
                .status,
            2);
  EXPECT_EQ(
      run_cli({"simulate", "--model", "sideways", "--velocity", "45", "--angle", "60"}).status, 2);
}

}  // namespace
