// Tests of the 1-D trajectory (soilpen/trajectory.hpp) against closed forms of
//     m dv/dt = -F(z, v) + m g sin(theta),   dz/dt = v,   dW/dt = F v.
//
// Closed forms (source: docs/validation.md, "Depth for F = c0 + c2 v^2" and
// "Pure inertial law"; they follow from m v dv/dz = -F(v) and m dv/dt = -F(v)):
//  * F = c0 + c2 v^2, stop at v = 0:
//      P = (m/(2 c2)) ln(1 + c2 V0^2/c0),  t = m atan(V0 sqrt(c2/c0)) / sqrt(c0 c2).
//  * F = c0 + c1 v + c2 v^2, Delta = 4 c0 c2 - c1^2 > 0, stop at v = 0:
//      P = (m/(2 c2)) ln((c0 + c1 V0 + c2 V0^2)/c0)
//          - (m c1/(c2 sqrt(Delta))) [atan((2 c2 V0 + c1)/sqrt(Delta)) - atan(c1/sqrt(Delta))].
//  * F = c2 v^2 stopped at v_stop: P = (m/c2) ln(V0/v_stop); and (from m dv/dt = -c2 v^2)
//      v(t) = V0/(1 + c2 V0 t/m), z(t) = (m/c2) ln(1 + c2 V0 t/m), t_stop = (m/c2)(1/vs - 1/V0).
//  * A flat nose (disc of radius a, no axial friction) has F = pi a^2 sigma_n(v) at any
//    embedment: c0 = pi a^2 R, c1 = pi a^2 C, c2 = pi a^2 B rho.
//  * Tangent ogive at full embedment (Forrestal & Luk 1992): F = pi a^2 (R N1 + B rho N2 V^2),
//    N1, N2 from docs/validation.md "Forrestal-type ogive nose factors".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/resistance_law.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace {

using soilpen::Imitator;
using soilpen::ImpactConditions;
using soilpen::NoseShape;
using soilpen::PenetrationModel;
using soilpen::ResistanceLaw;
using soilpen::StopReason;
using soilpen::TrajectoryOptions;
using soilpen::TrajectoryResult;

constexpr double kPi = std::numbers::pi;
constexpr double kMass = 3.2;        // kg
constexpr double kDiameter = 0.082;  // m
constexpr double kA = kDiameter / 2;
constexpr double kArea = kPi * kA * kA;
constexpr double kRho = 1700;  // kg/m^3

double rel_err(double value, double reference) {
  return std::abs(value - reference) / std::abs(reference);
}

Imitator flat_imitator(double friction = 0.4) {
  Imitator imitator;
  imitator.name = "flat test body";
  imitator.mass_kg = kMass;
  imitator.diameter_m = kDiameter;
  imitator.nose.shape = NoseShape::flat;
  imitator.friction_soil = friction;
  return imitator;
}

// The default trainer of data/imitators/trainer.toml: 82 mm, 3.2 kg, ogive CRH 1.5, mu 0.4.
Imitator trainer_imitator() {
  Imitator imitator;
  imitator.name = "trainer";
  imitator.mass_kg = kMass;
  imitator.diameter_m = kDiameter;
  imitator.nose.shape = NoseShape::ogive;
  imitator.nose.crh = 1.5;
  imitator.friction_soil = 0.4;
  return imitator;
}

ResistanceLaw make_law(double R, double B, double C = 0) {
  ResistanceLaw law;
  law.static_Pa = R;
  law.inertial_B = B;
  law.linear_Pa_s_per_m = C;
  law.density_kg_m3 = kRho;
  return law;
}

// Options for the closed forms: no gravity, run to rest, a long physical time bound.
TrajectoryOptions closed_form_options(double stop_velocity = 0) {
  TrajectoryOptions options;
  options.stop_velocity_mps = stop_velocity;
  options.gravity_mps2 = 0;
  options.t_max_s = 10;
  return options;
}

ImpactConditions impact(double velocity, double angle = 90) {
  ImpactConditions conditions;
  conditions.velocity_mps = velocity;
  conditions.angle_deg = angle;
  return conditions;
}

// Forrestal ogive nose factors (docs/validation.md).
double ogive_n1(double psi, double mu) {
  const double phi0 = std::asin((2 * psi - 1) / (2 * psi));
  return 1 + 4 * mu * psi * psi * (kPi / 2 - phi0) - mu * (2 * psi - 1) * std::sqrt(4 * psi - 1);
}
double ogive_n2(double psi, double mu) {
  const double phi0 = std::asin((2 * psi - 1) / (2 * psi));
  return (8 * psi - 1) / (24 * psi * psi) + mu * psi * psi * (kPi / 2 - phi0) -
         mu * (2 * psi - 1) * (6 * psi * psi + 4 * psi - 1) * std::sqrt(4 * psi - 1) /
             (24 * psi * psi);
}

// ---------------------------------------------------------------------------------------
// Flat nose, F = c0 + c2 v^2: P = (m/(2 c2)) ln(1 + c2 V0^2/c0),
// t = m atan(V0 sqrt(c2/c0))/sqrt(c0 c2) (docs/validation.md). Tolerance 1e-6 relative.
TEST(TrajectoryFlatNose, StaticPlusInertialMatchesClosedForm) {
  struct Case {
    double v0, R, B;
  };
  const Case cases[] = {{45, 2e6, 1.0}, {20, 0.5e6, 1.2}, {150, 5e6, 0.8},
                        {5, 1e6, 2.0},  {57, 1e5, 1.0},   {35, 3e6, 3.0}};
  double worst_path = 0, worst_time = 0;
  for (const Case& c : cases) {
    for (double mu : {0.0, 0.4}) {  // a flat disc carries no axial friction
      const PenetrationModel model(flat_imitator(mu), make_law(c.R, c.B));
      const TrajectoryResult r = model.solve(impact(c.v0), closed_form_options());
      const double c0 = kArea * c.R, c2 = kArea * c.B * kRho;
      const double path = kMass / (2 * c2) * std::log1p(c2 * c.v0 * c.v0 / c0);
      const double time = kMass * std::atan(c.v0 * std::sqrt(c2 / c0)) / std::sqrt(c0 * c2);
      SCOPED_TRACE(testing::Message()
                   << "V0 " << c.v0 << " R " << c.R << " B " << c.B << " mu " << mu);
      EXPECT_EQ(r.stop_reason, StopReason::at_rest);
      EXPECT_LT(rel_err(r.path_m, path), 1e-6) << r.path_m << " vs " << path;
      EXPECT_LT(rel_err(r.time_s, time), 1e-6) << r.time_s << " vs " << time;
      EXPECT_LT(std::abs(r.final_velocity_mps), 1e-6 * c.v0);
      EXPECT_DOUBLE_EQ(r.depth_m, r.path_m);  // 90 deg
      worst_path = std::max(worst_path, rel_err(r.path_m, path));
      worst_time = std::max(worst_time, rel_err(r.time_s, time));
    }
  }
  std::printf("  flat c0 + c2 v^2: worst path rel err %.2e, worst time rel err %.2e\n", worst_path,
              worst_time);
}

// A flat disc has no friction weight, so mu must not change anything (bit-for-bit).
TEST(TrajectoryFlatNose, FrictionHasNoEffect) {
  const TrajectoryResult r0 =
      PenetrationModel(flat_imitator(0.0), make_law(2e6, 1.0)).solve(impact(45, 80));
  const TrajectoryResult r1 =
      PenetrationModel(flat_imitator(0.9), make_law(2e6, 1.0)).solve(impact(45, 80));
  EXPECT_EQ(r0.path_m, r1.path_m);
  EXPECT_EQ(r0.time_s, r1.time_s);
}

// Flat nose, F = c0 + c1 v + c2 v^2 with Delta = 4 c0 c2 - c1^2 > 0:
// P = (m/(2c2)) ln((c0 + c1 V0 + c2 V0^2)/c0)
//     - (m c1/(c2 sqrt(Delta))) [atan((2 c2 V0 + c1)/sqrt(Delta)) - atan(c1/sqrt(Delta))]
// (docs/validation.md). Tolerance 1e-6 relative.
TEST(TrajectoryFlatNose, LinearTermMatchesClosedForm) {
  struct Case {
    double v0, R, B, C;
  };
  const Case cases[] = {{45, 2e6, 1.0, 5e4},
                        {150, 5e6, 0.8, 1e5},
                        {20, 1e6, 1.5, 2e4},
                        {57, 3e6, 1.0, 1.4e5},
                        {5, 1e6, 2.0, 1e4}};
  double worst = 0;
  for (const Case& c : cases) {
    const double c0 = kArea * c.R, c1 = kArea * c.C, c2 = kArea * c.B * kRho;
    const double delta = 4 * c0 * c2 - c1 * c1;
    ASSERT_GT(delta, 0);
    const double sd = std::sqrt(delta);
    const double path =
        kMass / (2 * c2) * std::log((c0 + c1 * c.v0 + c2 * c.v0 * c.v0) / c0) -
        kMass * c1 / (c2 * sd) * (std::atan((2 * c2 * c.v0 + c1) / sd) - std::atan(c1 / sd));
    const PenetrationModel model(flat_imitator(), make_law(c.R, c.B, c.C));
    const TrajectoryResult r = model.solve(impact(c.v0), closed_form_options());
    SCOPED_TRACE(testing::Message() << "V0 " << c.v0 << " C " << c.C);
    EXPECT_EQ(r.stop_reason, StopReason::at_rest);
    EXPECT_LT(rel_err(r.path_m, path), 1e-6) << r.path_m << " vs " << path;
    worst = std::max(worst, rel_err(r.path_m, path));
  }
  std::printf("  flat c0 + c1 v + c2 v^2: worst path rel err %.2e\n", worst);
}

// Pure inertial law F = c2 v^2 (R = 0, C = 0), flat nose, no gravity, stopped at v_stop:
// P = (m/c2) ln(V0/v_stop) (docs/validation.md); t = (m/c2)(1/v_stop - 1/V0) from
// m dv/dt = -c2 v^2. Tolerance 1e-6 relative.
TEST(TrajectoryFlatNose, PureInertialMatchesClosedForm) {
  struct Case {
    double v0, v_stop, B;
  };
  const Case cases[] = {{45, 2.5, 1.0}, {150, 5, 0.8}, {35, 1, 1.5}, {5, 2.5, 2.0}};
  double worst_path = 0, worst_time = 0;
  for (const Case& c : cases) {
    const double c2 = kArea * c.B * kRho;
    const double path = kMass / c2 * std::log(c.v0 / c.v_stop);
    const double time = kMass / c2 * (1 / c.v_stop - 1 / c.v0);
    const PenetrationModel model(flat_imitator(), make_law(0, c.B));
    const TrajectoryResult r = model.solve(impact(c.v0), closed_form_options(c.v_stop));
    SCOPED_TRACE(testing::Message() << "V0 " << c.v0 << " v_stop " << c.v_stop);
    EXPECT_EQ(r.stop_reason, StopReason::stop_velocity);
    EXPECT_LT(rel_err(r.path_m, path), 1e-6) << r.path_m << " vs " << path;
    EXPECT_LT(rel_err(r.time_s, time), 1e-6) << r.time_s << " vs " << time;
    EXPECT_LT(rel_err(r.final_velocity_mps, c.v_stop), 1e-6);
    worst_path = std::max(worst_path, rel_err(r.path_m, path));
    worst_time = std::max(worst_time, rel_err(r.time_s, time));
  }
  std::printf("  flat pure inertial: worst path rel err %.2e, worst time rel err %.2e\n",
              worst_path, worst_time);
}

// ---------------------------------------------------------------------------------------
// Ogive trainer at full embedment: model.force(z >= L, V) = pi a^2 (R N1 + rho B N2 V^2)
// (Forrestal & Luk 1992, factors as in docs/validation.md). Tolerance 1e-6 relative.
TEST(TrajectoryOgive, FullEmbedmentForceMatchesForrestal) {
  const double R = 2e6, B = 1.1;
  const PenetrationModel model(trainer_imitator(), make_law(R, B));
  const double L = model.nose().nose_length_m();
  EXPECT_LT(rel_err(L, kA * std::sqrt(4 * 1.5 - 1)), 1e-12);  // L = a sqrt(4 psi - 1)
  const double n1 = ogive_n1(1.5, 0.4), n2 = ogive_n2(1.5, 0.4);
  double worst = 0;
  for (double z : {L, 1.0001 * L, 2 * L, 0.5}) {
    for (double v : {2.5, 5.0, 45.0, 150.0}) {
      const double expected = kArea * (R * n1 + kRho * B * n2 * v * v);
      const double f = model.force(z, v);
      EXPECT_LT(rel_err(f, expected), 1e-6) << "z " << z << " v " << v;
      worst = std::max(worst, rel_err(f, expected));
    }
  }
  std::printf("  ogive full-embedment force: worst rel err %.2e (N1 %.6f, N2 %.6f)\n", worst, n1,
              n2);
}

// Ogive trainer: beyond full embedment the force is c0 + c2 v^2 with c0 = pi a^2 R N1 - m g s
// (gravity along the path s = sin(theta) lowers the net static resistance), c2 = pi a^2 B rho
// N2, so the path after the entry phase is (m/(2 c2)) ln(1 + c2 V1^2/c0), V1 the speed at
// full embedment z = L (closed form as for the flat nose, docs/validation.md). V1 is
// computed independently of the integrator: u = v^2 obeys du/dz = (2/m)(m g s - F(z, sqrt u))
// over 0 <= z <= L, integrated by classical RK4 in z with model.force(). Total
// P = L + (m/(2 c2)) ln(1 + c2 V1^2/c0). Tolerance 1e-6 relative, plus the energy balance.
TEST(TrajectoryOgive, PathAfterEntryMatchesFlatClosedForm) {
  const double R = 2e6, B = 1.1;
  const PenetrationModel model(trainer_imitator(), make_law(R, B));
  const double L = model.nose().nose_length_m();
  const double n1 = ogive_n1(1.5, 0.4), n2 = ogive_n2(1.5, 0.4);
  double worst = 0;
  for (double gravity : {0.0, 9.80665}) {
    for (double v0 : {35.0, 45.0, 57.0, 150.0}) {
      const double angle = 80;
      const double s = std::sin(angle * kPi / 180);
      const double drive = gravity * s;
      auto du_dz = [&](double z, double u) {
        return 2.0 / kMass * (kMass * drive - model.force(z, std::sqrt(u)));
      };
      const int n = 40000;
      const double h = L / n;
      double u = v0 * v0;
      for (int i = 0; i < n; ++i) {
        const double z = i * h;
        const double k1 = du_dz(z, u);
        const double k2 = du_dz(z + h / 2, u + h / 2 * k1);
        const double k3 = du_dz(z + h / 2, u + h / 2 * k2);
        const double k4 = du_dz(z + h, u + h * k3);
        u += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      }
      ASSERT_GT(u, 0);
      const double c0 = kArea * R * n1 - kMass * drive;
      const double c2 = kArea * B * kRho * n2;
      ASSERT_GT(c0, 0);
      const double path = L + kMass / (2 * c2) * std::log1p(c2 * u / c0);

      TrajectoryOptions options = closed_form_options();
      options.gravity_mps2 = gravity;
      const TrajectoryResult r = model.solve(impact(v0, angle), options);
      SCOPED_TRACE(testing::Message() << "V0 " << v0 << " g " << gravity);
      EXPECT_EQ(r.stop_reason, StopReason::at_rest);
      EXPECT_GT(r.path_m, L);
      EXPECT_LT(rel_err(r.path_m, path), 1e-6) << r.path_m << " vs " << path;
      EXPECT_LT(rel_err(r.soil_work_J, r.impact_energy_J + r.gravity_work_J), 1e-6);
      worst = std::max(worst, rel_err(r.path_m, path));
    }
  }
  std::printf("  ogive entry + closed form: worst path rel err %.2e\n", worst);
}

// ---------------------------------------------------------------------------------------
// Energy balance, from dW/dt = F v and m dv/dt = -F + m g s: 1/2 m V0^2 + m g s P = W +
// 1/2 m v_end^2 exactly; checked independently (< 1e-6 of the impact energy) and via the
// reported energy_balance_rel_error (< 1e-6). Also depth = P sin(theta) exactly and gravity
// work = m g sin(theta) P (1e-14 relative). Default options (stop at 2.5 m/s) except
// t_max = 0.5 s; with R = 0 at steep angles the trainer's terminal speed sqrt(m g s/c2)
// (about 3.2 m/s) exceeds 2.5 m/s, so those runs end at t_max; the balance still holds.
TEST(TrajectoryEnergy, BalanceAndGeometryOnGrid) {
  struct LawCase {
    double R, C;
  };
  const LawCase laws[] = {{0, 0}, {2e6, 0}, {0, 5e4}, {2e6, 5e4}};
  double worst = 0, worst_reported = 0;
  int runs = 0;
  for (const LawCase& lc : laws) {
    const PenetrationModel model(trainer_imitator(), make_law(lc.R, 1.1, lc.C));
    for (double v0 : {5.0, 35.0, 57.0, 150.0}) {
      for (double angle : {10.0, 45.0, 80.0, 90.0}) {
        TrajectoryOptions options;
        options.t_max_s = 0.5;
        const TrajectoryResult r = model.solve(impact(v0, angle), options);
        SCOPED_TRACE(testing::Message()
                     << "R " << lc.R << " C " << lc.C << " V0 " << v0 << " angle " << angle);
        const double s = std::sin(angle * kPi / 180);
        const double e0 = 0.5 * kMass * v0 * v0;
        EXPECT_DOUBLE_EQ(r.impact_energy_J, e0);
        EXPECT_EQ(r.depth_m, r.path_m * s);
        EXPECT_LT(std::abs(r.gravity_work_J - kMass * options.gravity_mps2 * s * r.path_m),
                  1e-14 * r.gravity_work_J);
        EXPECT_DOUBLE_EQ(r.final_kinetic_energy_J,
                         0.5 * kMass * r.final_velocity_mps * r.final_velocity_mps);
        const double balance =
            std::abs(e0 + r.gravity_work_J - r.soil_work_J - r.final_kinetic_energy_J) / e0;
        EXPECT_LT(balance, 1e-6);
        EXPECT_LT(r.energy_balance_rel_error, 1e-6);
        EXPECT_GT(r.path_m, 0);
        if (r.stop_reason == StopReason::stop_velocity) {
          EXPECT_LT(std::abs(r.final_velocity_mps - 2.5), 1e-6);
        } else {
          EXPECT_EQ(r.stop_reason, StopReason::t_max);
          EXPECT_EQ(lc.R, 0);  // only a law without static strength may fail to stop
          EXPECT_DOUBLE_EQ(r.time_s, 0.5);
        }
        worst = std::max(worst, balance);
        worst_reported = std::max(worst_reported, r.energy_balance_rel_error);
        ++runs;
      }
    }
  }
  std::printf("  energy balance over %d runs: worst independent %.2e, worst reported %.2e\n", runs,
              worst, worst_reported);
}

// Vertical depth = path sin(theta) exactly, gravity work = m g sin(theta) P (1e-14
// relative). Without gravity the motion along the path does not depend on the angle (the
// closed forms above contain none), so the path is the same at 10 and 90 deg (1e-12).
TEST(TrajectoryGeometry, DepthIsPathTimesSine) {
  const PenetrationModel model(flat_imitator(), make_law(1e6, 1.0));
  for (double angle : {1.0, 10.0, 30.0, 45.0, 60.0, 80.0, 89.0, 90.0}) {
    const TrajectoryResult r = model.solve(impact(45, angle));
    const double s = std::sin(angle * kPi / 180);
    EXPECT_EQ(r.depth_m, r.path_m * s) << angle;
    EXPECT_LT(std::abs(r.gravity_work_J - kMass * 9.80665 * s * r.path_m), 1e-14 * r.gravity_work_J)
        << angle;
  }
  TrajectoryOptions no_gravity = closed_form_options(2.5);
  const TrajectoryResult a = model.solve(impact(45, 10), no_gravity);
  const TrajectoryResult b = model.solve(impact(45, 90), no_gravity);
  EXPECT_LT(rel_err(a.path_m, b.path_m), 1e-12);
  EXPECT_LT(rel_err(a.depth_m, b.depth_m * std::sin(10 * kPi / 180)), 1e-12);
}

// ---------------------------------------------------------------------------------------
// t_max stop: a pure inertial law cannot stop within 1 ms (the trainer slows from 45 m/s to
// about 40 m/s); reason t_max at time 1 ms (1e-15 s). For the flat nose without gravity the
// state there is the closed form v(t) = V0/(1 + c2 V0 t/m), z(t) = (m/c2) ln(1 + c2 V0 t/m)
// (from m dv/dt = -c2 v^2), 1e-6 relative.
TEST(TrajectoryStop, TmaxStopsPureInertialLaw) {
  TrajectoryOptions options;
  options.t_max_s = 1e-3;
  const TrajectoryResult r =
      PenetrationModel(trainer_imitator(), make_law(0, 1.1)).solve(impact(45, 80), options);
  EXPECT_EQ(r.stop_reason, StopReason::t_max);
  EXPECT_NEAR(r.time_s, 1e-3, 1e-15);
  EXPECT_GT(r.final_velocity_mps, 2.5);

  TrajectoryOptions flat = closed_form_options(2.5);
  flat.t_max_s = 1e-3;
  const TrajectoryResult f =
      PenetrationModel(flat_imitator(), make_law(0, 1.0)).solve(impact(45), flat);
  const double c2 = kArea * kRho, k = 1 + c2 * 45 * 1e-3 / kMass;
  EXPECT_EQ(f.stop_reason, StopReason::t_max);
  EXPECT_NEAR(f.time_s, 1e-3, 1e-15);
  EXPECT_LT(rel_err(f.final_velocity_mps, 45 / k), 1e-6);
  EXPECT_LT(rel_err(f.path_m, kMass / c2 * std::log(k)), 1e-6);
  std::printf("  t_max 1 ms flat: v rel err %.2e, path rel err %.2e\n",
              rel_err(f.final_velocity_mps, 45 / k), rel_err(f.path_m, kMass / c2 * std::log(k)));
}

// ---------------------------------------------------------------------------------------
// Monotonicity (trainer, default options, 80 deg): depth strictly increases with impact
// velocity and strictly decreases with B and with R.
TEST(TrajectoryMonotonicity, DepthVersusVelocityBAndR) {
  const PenetrationModel base(trainer_imitator(), make_law(1e6, 1.1, 1e4));
  double previous = 0;
  for (double v0 : {3.0, 5.0, 10.0, 20.0, 35.0, 45.0, 57.0, 80.0, 110.0, 150.0}) {
    const double d = base.solve(impact(v0, 80)).depth_m;
    EXPECT_GT(d, previous) << "V0 " << v0;
    previous = d;
  }
  previous = std::numeric_limits<double>::infinity();
  for (double B : {0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 5.0}) {
    const double d =
        PenetrationModel(trainer_imitator(), make_law(1e6, B, 1e4)).solve(impact(45, 80)).depth_m;
    EXPECT_LT(d, previous) << "B " << B;
    previous = d;
  }
  previous = std::numeric_limits<double>::infinity();
  for (double R : {0.0, 1e4, 1e5, 5e5, 1e6, 2e6, 5e6, 1e7}) {
    const double d =
        PenetrationModel(trainer_imitator(), make_law(R, 1.1, 1e4)).solve(impact(45, 80)).depth_m;
    EXPECT_LT(d, previous) << "R " << R;
    previous = d;
  }
}

// ---------------------------------------------------------------------------------------
// Peak force and history. Flat nose, R > 0: F = pi a^2 (R + B rho v^2) decreases with v, and v
// decreases monotonically, so the raw peak is at t = 0, pi a^2 (R + B rho V0^2) (1e-12
// relative). Measured: the ratio of the filtered to the raw peak, 0.978 here (45 m/s, 80 deg,
// R = 2 MPa). Why it is a little below 1: the CFC 300 filter is zero phase and the record is
// padded before t = 0 with its first value, so at t = 0 it averages the constant padding
// with the falling force just after impact, y(0) ~ F0 + F'(0) * int_0^inf t h(t) dt, with
// F'(0) = -2 c2 V0 F0/m ~ -7.3 MN/s; the measured 2.2 % drop is a kernel moment of ~0.09 ms,
// short against the ~16 ms stop. Hence filtered <= raw and within 5 % of it.
TEST(TrajectoryForceHistory, PeakFilteredForceFlatNose) {
  const double R = 2e6, B = 1.0, v0 = 45;
  const PenetrationModel model(flat_imitator(), make_law(R, B));
  TrajectoryOptions options;
  options.record_history = true;
  const TrajectoryResult r = model.solve(impact(v0, 80), options);
  const double raw_peak = kArea * (R + B * kRho * v0 * v0);
  EXPECT_LT(rel_err(r.peak_force_N, raw_peak), 1e-12);
  ASSERT_FALSE(r.history.empty());
  EXPECT_EQ(r.history.front().t_s, 0.0);
  EXPECT_LT(rel_err(r.history.front().force_N, raw_peak), 1e-12);
  const auto raw_max =
      std::max_element(r.history.begin(), r.history.end(),
                       [](const auto& x, const auto& y) { return x.force_N < y.force_N; });
  EXPECT_EQ(raw_max - r.history.begin(), 0);  // the raw maximum is the first sample

  const double ratio = r.peak_force_filtered_N / r.peak_force_N;
  std::printf("  flat nose: raw peak %.6g N, filtered peak %.6g N, ratio %.5f\n", r.peak_force_N,
              r.peak_force_filtered_N, ratio);
  EXPECT_GT(ratio, 0.95);
  EXPECT_LE(ratio, 1.0 + 1e-12);
  double filtered_max = 0;
  bool differs = false;
  for (const auto& sample : r.history) {
    EXPECT_TRUE(std::isfinite(sample.force_filtered_N));
    filtered_max = std::max(filtered_max, sample.force_filtered_N);
    differs = differs || sample.force_filtered_N != sample.force_N;
  }
  EXPECT_TRUE(differs);  // the filtered column is not a copy of the raw one
  EXPECT_DOUBLE_EQ(filtered_max, r.peak_force_filtered_N);
}

// History (record_history): one sample per 1/sample_rate from t = 0, strictly increasing and
// evenly spaced (1e-9 of a period) except the last, which is the stop itself (spacing
// <= 1/sample_rate); raw and filtered force are columns of the same samples, so the filtered
// history has the raw one's length: floor(t_stop fs) + 1 samples, + 1 off-grid stop sample.
// Each row satisfies depth = path sin(theta) and a = -F/m + g sin(theta).
TEST(TrajectoryForceHistory, SamplesEvenlySpaced) {
  for (double rate : {10e3, 25e3}) {
    const PenetrationModel model(trainer_imitator(), make_law(1e6, 1.1, 1e4));
    TrajectoryOptions options;
    options.record_history = true;
    options.sample_rate_hz = rate;
    const TrajectoryResult r = model.solve(impact(45, 80), options);
    const double dt = 1 / rate;
    const auto& h = r.history;
    ASSERT_GE(h.size(), 3u);
    const std::size_t on_grid = static_cast<std::size_t>(std::floor(r.time_s / dt)) + 1;
    EXPECT_TRUE(h.size() == on_grid || h.size() == on_grid + 1) << h.size() << " " << on_grid;
    EXPECT_EQ(h.front().t_s, 0.0);
    EXPECT_DOUBLE_EQ(h.back().t_s, r.time_s);
    for (std::size_t i = 1; i < h.size(); ++i) {
      const double gap = h[i].t_s - h[i - 1].t_s;
      EXPECT_GT(gap, 0) << i;
      if (i + 1 < h.size()) {
        EXPECT_NEAR(gap, dt, 1e-9 * dt) << i;
      } else {
        EXPECT_LE(gap, dt * (1 + 1e-9));
      }
    }
    const double s = std::sin(80 * kPi / 180);
    for (const auto& sample : h) {
      EXPECT_EQ(sample.depth_m, sample.path_m * s);
      EXPECT_NEAR(sample.acceleration_mps2, -sample.force_N / kMass + 9.80665 * s,
                  1e-12 * std::abs(sample.force_N / kMass) + 1e-12);
    }
    options.record_history = false;
    const TrajectoryResult plain = model.solve(impact(45, 80), options);  // without history
    EXPECT_TRUE(plain.history.empty());
    EXPECT_EQ(plain.path_m, r.path_m);
    EXPECT_EQ(plain.peak_force_filtered_N, r.peak_force_filtered_N);
  }
}

// ---------------------------------------------------------------------------------------
TEST(TrajectoryInvalid, BadInputsThrow) {
  const PenetrationModel model(trainer_imitator(), make_law(1e6, 1.1));
  EXPECT_THROW(model.solve(impact(45, 0)), std::invalid_argument);
  EXPECT_THROW(model.solve(impact(45, 95)), std::invalid_argument);
  EXPECT_THROW(model.solve(impact(45, -10)), std::invalid_argument);
  EXPECT_THROW(model.solve(impact(-1, 80)), std::invalid_argument);
  EXPECT_THROW(model.solve(impact(0, 80)), std::invalid_argument);
  EXPECT_THROW(model.solve(impact(std::numeric_limits<double>::quiet_NaN(), 80)),
               std::invalid_argument);
  EXPECT_THROW(model.solve(impact(45, std::numeric_limits<double>::quiet_NaN())),
               std::invalid_argument);
  TrajectoryOptions negative_stop;
  negative_stop.stop_velocity_mps = -1;
  EXPECT_THROW(model.solve(impact(45, 80), negative_stop), std::invalid_argument);
  TrajectoryOptions zero_t_max;
  zero_t_max.t_max_s = 0;
  EXPECT_THROW(model.solve(impact(45, 80), zero_t_max), std::invalid_argument);
  EXPECT_NO_THROW(model.solve(impact(45, 90)));  // 90 deg is inside (0, 90]
}

// An impact slower than the stop velocity is already stopped: zero path, zero time, no
// soil work, the impact energy kept as kinetic energy.
TEST(TrajectoryInvalid, BelowStopVelocityGivesZeroPath) {
  const PenetrationModel model(trainer_imitator(), make_law(1e6, 1.1));
  for (double v0 : {1.0, 2.0, 2.5}) {
    const TrajectoryResult r = model.solve(impact(v0, 80));
    EXPECT_EQ(r.path_m, 0) << v0;
    EXPECT_EQ(r.depth_m, 0) << v0;
    EXPECT_EQ(r.time_s, 0) << v0;
    EXPECT_EQ(r.soil_work_J, 0) << v0;
    EXPECT_EQ(r.stop_reason, StopReason::stop_velocity) << v0;
    EXPECT_EQ(r.final_velocity_mps, v0);
    EXPECT_EQ(r.energy_balance_rel_error, 0) << v0;
  }
}

// The step bound: with max_steps = 10 a long run (pure inertial law, t_max 1 s) throws
// soilpen::NumericalError instead of running on.
TEST(TrajectoryBounded, MaxStepsThrowsNumericalError) {
  const PenetrationModel model(trainer_imitator(), make_law(0, 1.1));
  TrajectoryOptions options;
  options.max_steps = 10;
  options.t_max_s = 1;
  options.closed_form_tail = false;  // the bound applies to the integrated run
  EXPECT_THROW(model.solve(impact(150, 80), options), soilpen::NumericalError);
  // The same run with the default bound completes.
  options.max_steps = TrajectoryOptions{}.max_steps;
  EXPECT_NO_THROW(model.solve(impact(150, 80), options));
}

}  // namespace

namespace {

// Stop velocity 0 is meaningful only when the soil can hold the body (R > 0).
TEST(TrajectoryInvalid, StopAtRestNeedsStaticStrength) {
  const PenetrationModel cohesionless(trainer_imitator(), make_law(0, 1.1, 5e4));
  EXPECT_THROW(cohesionless.solve(impact(45, 80), closed_form_options(0)), std::invalid_argument);
  const PenetrationModel frictional(trainer_imitator(), make_law(2e5, 1.1));
  EXPECT_NO_THROW(frictional.solve(impact(45, 80), closed_form_options(0)));
}

// At rest the last history sample carries the static resistance pi a^2 R (flat nose), not
// the zero force of v = 0 exactly, and the final speed is exactly 0.
TEST(TrajectoryForceHistory, AtRestLastSampleHoldsStaticForce) {
  const double R = 2e5;
  const PenetrationModel model(flat_imitator(), make_law(R, 1.1));
  TrajectoryOptions options = closed_form_options(0);
  options.record_history = true;
  const TrajectoryResult result = model.solve(impact(30), options);
  ASSERT_EQ(result.stop_reason, StopReason::at_rest);
  EXPECT_EQ(result.final_velocity_mps, 0.0);
  ASSERT_FALSE(result.history.empty());
  EXPECT_NEAR(result.history.back().force_N, kArea * R, 1e-9 * kArea * R);
  EXPECT_EQ(result.history.back().velocity_mps, 0.0);
}

// ---------------------------------------------------------------------------------------
// Convergence study of the default tolerance (TrajectoryOptions::rel_tol = 1e-9): the
// trainer (data/imitators/trainer.toml) in the derived dry-sand law at 80 deg, 35/45/57 m/s,
// the rigid nose and with the cap. Against a rel_tol 1e-12 reference, the default run's
// depth, soil work and cap energy agree within 1e-6 relative, and its energy balance holds
// within 1e-6 (measured: <= 5.0e-9, the cap's energy at 45 m/s, rigid <= 9.4e-10; balance
// <= 6.1e-12). The whole study, rel_tol 1e-6 ... 1e-12, is printed (the steps show what a
// tolerance costs: with the cap every tolerance from 1e-6 on is within 6.4e-9, in 13-21
// steps; the rigid entry is a series, the same at every tolerance); only the default is
// asserted.
TEST(TrajectoryConvergence, DefaultToleranceAgainstTightReference) {
  EXPECT_EQ(TrajectoryOptions{}.rel_tol, 1e-9) << "the study below was made for 1e-9";
  const soilpen::Soil soil =
      soilpen::read_soil(soilpen::default_data_dir() / "soils" / "dry_loose_sand.toml");
  const PenetrationModel model(
      soilpen::read_imitator(soilpen::default_data_dir() / "imitators" / "trainer.toml"),
      soilpen::derive_soil_law(soil).law);
  double worst = 0;
  for (const bool cap : {false, true}) {
    for (const double v : {35.0, 45.0, 57.0}) {
      TrajectoryOptions tight;
      tight.use_cap = cap;
      tight.rel_tol = 1e-12;
      tight.integrator = soilpen::TrajectoryIntegrator::cvode;  // the reference throughout
      const TrajectoryResult reference = model.solve(impact(v, 80), tight);
      for (const double tol : {1e-6, 1e-7, 1e-8, 1e-9, 1e-10}) {
        TrajectoryOptions o;
        o.use_cap = cap;
        o.rel_tol = tol;
        const TrajectoryResult r = model.solve(impact(v, 80), o);
        const double d_depth = rel_err(r.depth_m, reference.depth_m);
        const double d_work = rel_err(r.soil_work_J, reference.soil_work_J);
        const double d_cap = cap ? rel_err(r.cap->energy_J, reference.cap->energy_J) : 0.0;
        std::printf(
            "  %s %2.0f m/s rel_tol %.0e: %3ld steps, depth %.1e, work %.1e, cap %.1e, "
            "balance %.1e\n",
            cap ? "cap  " : "rigid", v, tol, r.steps, d_depth, d_work, d_cap,
            r.energy_balance_rel_error);
        if (tol != TrajectoryOptions{}.rel_tol) continue;
        EXPECT_LT(d_depth, 1e-6) << v << " m/s, cap " << cap;
        EXPECT_LT(d_work, 1e-6) << v << " m/s, cap " << cap;
        EXPECT_LT(d_cap, 1e-6) << v << " m/s, cap " << cap;
        EXPECT_LT(r.energy_balance_rel_error, 1e-6) << v << " m/s, cap " << cap;
        worst = std::max({worst, d_depth, d_work, d_cap});
      }
    }
  }
  std::printf("  default rel_tol %.0e: worst relative difference %.2e (bound 1e-6)\n",
              TrajectoryOptions{}.rel_tol, worst);
}

// ---------------------------------------------------------------------------------------
// Regression: a stop at rest (v_stop = 0) where a large linear term C makes the speed decay
// slowly and the static strength holds the body. The force law drops its static part at
// v = 0, so the right-hand side jumps there; CVODE used to shrink its steps without end and
// throw the step-bound NumericalError (2 of the 3360 runs of the robustness sweep: R = 1e4 Pa,
// B = 0.1 or 10, C = 1e6 Pa s/m, the trainer without its cap, 10 m/s, 90 deg).
//  * Flat nose, gravity on, CVODE for the whole run (closed_form_tail = false): with
//    c0' = c0 - m g > 0 and c1^2 > 4 c0' c2 the force c0' + c1 v + c2 v^2 has the real roots
//    r1 > r2 (both < 0), and from m v dv/dz = -F, m dv/dt = -F
//      P = m/(c2 (r1 - r2)) [r1 ln((V0 - r1)/(-r1)) - r2 ln((V0 - r2)/(-r2))],
//      t = m/(c2 (r1 - r2)) [ln((V0 - r1)/(-r1)) - ln((V0 - r2)/(-r2))];
//    path and time within 1e-6 relative, stop reason at_rest, final speed exactly 0.
//  * The trainer cases of the sweep: at rest within a few hundred steps, energy balance within
//    1e-6, the static force at rest holds the body (>= m g), and the depth agrees with a
//    rel_tol 1e-12 run within 1e-6 relative.
TEST(TrajectoryStop, AtRestWithLargeLinearTermIsARoot) {
  const double R = 1e4, B = 0.1, C = 1e6, g = 9.80665, V0 = 10;
  {
    const PenetrationModel model(flat_imitator(), make_law(R, B, C));
    TrajectoryOptions options;
    options.stop_velocity_mps = 0;
    options.closed_form_tail = false;
    const TrajectoryResult r = model.solve(impact(V0), options);
    const double c0 = kArea * R - kMass * g, c1 = kArea * C, c2 = kArea * B * kRho;
    ASSERT_GT(c0, 0);
    const double disc = std::sqrt(c1 * c1 - 4 * c0 * c2);
    const double r1 = (-c1 + disc) / (2 * c2), r2 = (-c1 - disc) / (2 * c2);
    const double l1 = std::log((V0 - r1) / -r1), l2 = std::log((V0 - r2) / -r2);
    const double path = kMass / (c2 * (r1 - r2)) * (r1 * l1 - r2 * l2);
    const double time = kMass / (c2 * (r1 - r2)) * (l1 - l2);
    EXPECT_EQ(r.stop_reason, StopReason::at_rest);
    EXPECT_EQ(r.final_velocity_mps, 0.0);
    EXPECT_LT(rel_err(r.path_m, path), 1e-6) << r.path_m << " vs " << path;
    EXPECT_LT(rel_err(r.time_s, time), 1e-6) << r.time_s << " vs " << time;
  }
  const Imitator trainer = trainer_imitator();
  for (const double b : {0.1, 10.0}) {
    const PenetrationModel model(trainer, make_law(R, b, C));
    TrajectoryOptions options;
    options.stop_velocity_mps = 0;
    options.use_cap = false;
    const TrajectoryResult r = model.solve(impact(V0), options);
    EXPECT_EQ(r.stop_reason, StopReason::at_rest) << "B = " << b;
    EXPECT_EQ(r.final_velocity_mps, 0.0);
    EXPECT_LT(r.steps, 1000) << "B = " << b;
    EXPECT_LT(r.energy_balance_rel_error, 1e-6) << "B = " << b;
    EXPECT_GE(model.force(r.path_m, std::numeric_limits<double>::min()), kMass * g) << "B = " << b;
    TrajectoryOptions tight = options;
    tight.rel_tol = 1e-12;
    tight.integrator = soilpen::TrajectoryIntegrator::cvode;
    const TrajectoryResult reference = model.solve(impact(V0), tight);
    EXPECT_LT(rel_err(r.depth_m, reference.depth_m), 1e-6) << "B = " << b;
  }
}

}  // namespace

namespace {

// ---------------------------------------------------------------------------------------
// The closed-form tail (TrajectoryOptions::closed_form_tail, the exact Riccati solution once
// the force depends on the speed alone) against CVODE integrating the same tail
// (closed_form_tail = false), both at rel_tol 1e-12. Laws giving each sign of s = alpha/gamma - b^2
// (R > 0: s > 0; R = 0 with gravity: s < 0, a terminal speed), stops at 2.5 m/s, at rest
// (v = 0, R > 0) and at t_max; the trainer's ogive, a flat nose, and the trainer with its
// cap. Path, time, final speed, soil work (the closed form takes it from the work-energy
// identity, CVODE integrates F v), the filtered peak and every history sample (time, path,
// speed, force) agree within 1e-8 relative (floors 1e-12 m, 1e-9 m/s): the integrated run's
// own error at rel_tol 1e-12 is far below that, a wrong formula far above.
TEST(TrajectoryClosedFormTail, MatchesIntegratedTail) {
  struct LawCase {
    double R, B, C, stop;
  };
  const LawCase laws[] = {
      {0, 0.82, 7.9e4, 2.5}, {2e6, 1.1, 0, 2.5}, {2e6, 1.1, 5e4, 0}, {0, 1.1, 0, 2.5}};
  Imitator with_cap =
      soilpen::read_imitator(soilpen::default_data_dir() / "imitators" / "trainer.toml");
  const Imitator bodies[] = {trainer_imitator(), flat_imitator(), with_cap};
  double worst = 0;
  int tails = 0;
  for (const Imitator& body : bodies) {
    for (const LawCase& lc : laws) {
      const PenetrationModel model(body, make_law(lc.R, lc.B, lc.C));
      for (double v0 : {10.0, 45.0, 150.0}) {
        for (double angle : {30.0, 90.0}) {
          TrajectoryOptions options;
          options.stop_velocity_mps = lc.stop;
          options.record_history = true;
          options.t_max_s = 0.05;
          options.rel_tol = 1e-12;  // both: the entry before the tail is the same run
          const TrajectoryResult fast = model.solve(impact(v0, angle), options);
          options.closed_form_tail = false;
          const TrajectoryResult ref = model.solve(impact(v0, angle), options);
          SCOPED_TRACE(testing::Message() << body.name << " R " << lc.R << " C " << lc.C << " stop "
                                          << lc.stop << " V0 " << v0 << " angle " << angle);
          tails += fast.steps < ref.steps;
          EXPECT_EQ(fast.stop_reason, ref.stop_reason);
          // |a - b| <= 1e-8 |b| + floor, the floors 10 x CVODE's absolute tolerances.
          auto check = [&](const char* what, double a, double b, double floor) {
            const double e = std::abs(a - b) / (1e-8 * std::abs(b) + floor);
            worst = std::max(worst, e);
            EXPECT_LE(e, 1.0) << what << " " << a << " vs " << b;
          };
          check("path", fast.path_m, ref.path_m, 1e-8);
          // At rest the integrated stop time is off by up to ~4e-10 s (seen at rel_tol 1e-12,
          // not at 1e-11 or 1e-13): the force jumps to 0 at v = 0, which the integrator steps
          // across before it locates the root; hence the floor 1e-9 s there.
          const double time_floor = lc.stop == 0 ? 1e-9 : 1e-10;
          check("time", fast.time_s, ref.time_s, time_floor);
          check("speed", fast.final_velocity_mps, ref.final_velocity_mps, 1e-8);
          check("work", fast.soil_work_J, ref.soil_work_J, 1e-8 * fast.impact_energy_J);
          check("peak", fast.peak_force_N, ref.peak_force_N, 0);
          check("filtered peak", fast.peak_force_filtered_N, ref.peak_force_filtered_N, 0);
          // The entry's CVODE error (the work's absolute floor 1e-9 E0 accumulates over its
          // steps); the tail keeps the balance exactly.
          EXPECT_LT(fast.energy_balance_rel_error, 1e-7);
          ASSERT_EQ(fast.history.size(), ref.history.size());
          for (std::size_t i = 0; i < fast.history.size(); ++i) {
            const auto &a = fast.history[i], &b = ref.history[i];
            check("sample time", a.t_s, b.t_s, time_floor);
            check("sample path", a.path_m, b.path_m, 1e-8);
            check("sample speed", a.velocity_mps, b.velocity_mps, 1e-8);
            check("sample force", a.force_N, b.force_N, 1e-8 * fast.peak_force_N);
          }
          if (fast.cap) {
            check("cap energy", fast.cap->energy_J, ref.cap->energy_J, 1e-12);
            check("face peak", fast.cap->peak_face_force_N, ref.cap->peak_face_force_N, 0);
          }
        }
      }
    }
  }
  EXPECT_GT(tails, 50);  // the closed form did take over in most runs
  std::printf("  closed-form tail vs CVODE: worst |diff| / tolerance %.2f (%d tails)\n", worst,
              tails);
}

// The degenerate tail s = 0 (double root of the force balance): a flat nose without gravity
// and C = 2 sqrt(R B rho) has F = c2 (v + b)^2, b = C/(2 B rho), so m dv/dt = -c2 (v + b)^2:
// 1/(v + b) = 1/(V0 + b) + c2 t/m and P = (m/c2) ln((V0 + b)/(v + b)) - b t. Also s of either
// sign at 1e-9 of b^2 (C scaled by 1 -+ 5e-10), where the tan/tanh ratios take their series:
// those stay within 1e-8 of the double-root result (the perturbation itself moves time and
// path by ~5e-10; a formula dividing by the tiny k would be far off). Tolerance 1e-10
// relative at s = 0 (all closed forms, no integrator).
TEST(TrajectoryClosedFormTail, DegenerateDoubleRoot) {
  const double R = 2e6, B = 1.1;
  for (double scale : {1.0, 1 - 5e-10, 1 + 5e-10}) {
    const double C = 2 * std::sqrt(R * B * kRho) * scale;
    const PenetrationModel model(flat_imitator(), make_law(R, B, C));
    const double c2 = kArea * B * kRho, b = C / (2 * B * kRho);
    for (double stop : {0.0, 2.5}) {
      const double v0 = 45;
      const TrajectoryResult r = model.solve(impact(v0), closed_form_options(stop));
      const double time = kMass / c2 * (1 / (stop + b) - 1 / (v0 + b));
      const double path = kMass / c2 * std::log((v0 + b) / (stop + b)) - b * time;
      SCOPED_TRACE(testing::Message() << "scale " << scale << " stop " << stop);
      EXPECT_EQ(r.steps, 0);  // all in closed form
      const double tolerance = scale == 1.0 ? 1e-10 : 1e-8;
      EXPECT_LT(rel_err(r.time_s, time), tolerance);
      EXPECT_LT(rel_err(r.path_m, path), tolerance);
      EXPECT_EQ(r.final_velocity_mps, stop);
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Model reuse for the Monte Carlo: PenetrationModel::with_imitator keeps the nose's rings and
// rebuilds only the load-moment table; it must give exactly (bit for bit) the answer of a
// model built from scratch, for a changed friction, mass, cap and law, with and without the
// cap, on the trainer (ogive) and a tabulated nose. Tolerance: none (EXPECT_EQ on doubles).
namespace {
void expect_identical(const TrajectoryResult& a, const TrajectoryResult& b) {
  EXPECT_EQ(a.depth_m, b.depth_m);
  EXPECT_EQ(a.time_s, b.time_s);
  EXPECT_EQ(a.soil_work_J, b.soil_work_J);
  EXPECT_EQ(a.final_velocity_mps, b.final_velocity_mps);
  EXPECT_EQ(a.peak_force_N, b.peak_force_N);
  EXPECT_EQ(a.peak_force_filtered_N, b.peak_force_filtered_N);
  EXPECT_EQ(a.steps, b.steps);
  ASSERT_EQ(a.cap.has_value(), b.cap.has_value());
  if (a.cap) {
    EXPECT_EQ(a.cap->energy_J, b.cap->energy_J);
    EXPECT_EQ(a.cap->crush_m, b.cap->crush_m);
    EXPECT_EQ(a.cap->margin_J, b.cap->margin_J);
  }
}
}  // namespace

TEST(TrajectoryModelReuse, WithImitatorIsBitIdenticalToANewModel) {
  const Imitator trainer =
      soilpen::read_imitator(soilpen::default_data_dir() / "imitators" / "trainer.toml");
  ASSERT_TRUE(trainer.cap.has_value());
  Imitator tabulated = trainer_imitator();
  tabulated.nose.shape = NoseShape::tabulated;
  tabulated.nose.table = {{0.0, 0.004}, {0.03, 0.02}, {0.07, 0.036}, {0.1, kA}};
  for (const Imitator& base : {trainer, tabulated}) {
    const PenetrationModel nominal(base, make_law(2e5, 1.1, 300));
    for (const double friction : {0.4, 0.3, 0.47}) {
      Imitator changed = base;
      changed.friction_soil = friction;
      changed.mass_kg = base.mass_kg * 1.05;
      if (changed.cap) changed.cap->yield_stress_Pa *= 0.97;
      const ResistanceLaw law = make_law(1.7e5, 1.25, 450);
      const PenetrationModel fresh(changed, law);
      const PenetrationModel reused = nominal.with_imitator(changed, law);
      double g_fresh[3], g_reused[3];
      for (const double z : {0.01, 0.05, 0.2}) {
        fresh.nose().load_moments(z, g_fresh);
        reused.nose().load_moments(z, g_reused);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(g_fresh[k], g_reused[k]);
      }
      for (const bool use_cap : {false, true}) {
        TrajectoryOptions options;
        options.use_cap = use_cap;
        expect_identical(fresh.solve(impact(45, 80), options),
                         reused.solve(impact(45, 80), options));
      }
    }
  }
  Imitator other_nose = trainer;
  other_nose.nose.crh = 2.0;
  EXPECT_THROW(
      (void)PenetrationModel(trainer, make_law(0, 1.2)).with_imitator(other_nose, make_law(0, 1.2)),
      std::invalid_argument);
  Imitator negative_friction = trainer;
  negative_friction.friction_soil = -0.1;
  EXPECT_THROW((void)PenetrationModel(trainer, make_law(0, 1.2))
                   .with_imitator(negative_friction, make_law(0, 1.2)),
               std::invalid_argument);
}
