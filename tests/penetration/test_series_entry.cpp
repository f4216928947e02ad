// The rigid entry by Taylor series in the path (TrajectoryIntegrator::series,
// src/penetration/trajectory_series.cpp) against CVODE throughout at rel_tol 1e-12, over the
// robustness sweep's kind of grid: every nose shape, 1-300 m/s, 5-90 deg, with and without
// static strength and the velocity-linear term, stop velocity 2.5 m/s and 0 (with static
// strength). Required: depth, path, time and soil work within 1e-7 relative (floors 1e-12 m,
// 1e-12 s, 1e-12 of the impact energy, for results that are zero), the energy balance within
// 1e-7 and the same stop reason. The series' own error is ~1e-12 per step (its terms are
// summed to 1e-3 rel_tol), far below the bound; a wrong recurrence is far above it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "grid_worst.hpp"
#include "soilpen/body/imitator.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/resistance_law.hpp"

namespace {

using soilpen::Imitator;
using soilpen::ImpactConditions;
using soilpen::NoseShape;
using soilpen::PenetrationModel;
using soilpen::ResistanceLaw;
using soilpen::TrajectoryIntegrator;
using soilpen::TrajectoryOptions;
using soilpen::TrajectoryResult;

Imitator body(NoseShape shape) {
  Imitator imitator;
  imitator.name = soilpen::to_string(shape);
  imitator.mass_kg = 3.2;
  imitator.diameter_m = 0.082;
  imitator.friction_soil = 0.4;
  imitator.nose.shape = shape;
  imitator.nose.crh = 1.5;
  imitator.nose.cone_length_m = 0.09;
  // A blunt tabulated nose: a tip disc of 10 mm radius and two straight segments.
  imitator.nose.table = {{0.0, 0.010}, {0.03, 0.030}, {0.06, 0.041}};
  return imitator;
}

ResistanceLaw law(double R, double C) {
  ResistanceLaw l;
  l.static_Pa = R;
  l.inertial_B = 1.1;
  l.linear_Pa_s_per_m = C;
  l.density_kg_m3 = 1700;
  return l;
}

// |a - b| / (|b| + floor)
double difference(double a, double b, double floor) {
  return std::abs(a - b) / (std::abs(b) + floor);
}

TEST(SeriesEntry, MatchesCvodeOverTheRobustnessGrid) {
  soilpen::test::GridWorst worst;
  int cases = 0;
  for (const NoseShape shape : {NoseShape::ogive, NoseShape::cone, NoseShape::hemisphere,
                                NoseShape::flat, NoseShape::tabulated}) {
    for (const double R : {0.0, 1e6}) {
      for (const double C : {0.0, 5e4}) {
        const PenetrationModel model(body(shape), law(R, C));
        for (const double v : {1.0, 10.0, 45.0, 150.0, 300.0}) {
          for (const double angle : {5.0, 45.0, 90.0}) {
            std::vector<double> stops{2.5};
            if (R > 0) stops.push_back(0.0);
            for (const double stop : stops) {
              TrajectoryOptions o;
              o.stop_velocity_mps = stop;
              o.t_max_s = 0.5;
              o.max_steps = 200000;
              const TrajectoryResult r = model.solve(ImpactConditions{v, angle}, o);
              o.integrator = TrajectoryIntegrator::cvode;
              o.rel_tol = 1e-12;
              const TrajectoryResult ref = model.solve(ImpactConditions{v, angle}, o);
              const std::string what = std::string(soilpen::to_string(shape)) + " R " +
                                       std::to_string(R) + " C " + std::to_string(C) + " V " +
                                       std::to_string(v) + " angle " + std::to_string(angle) +
                                       " stop " + std::to_string(stop);
              SCOPED_TRACE(what);
              ++cases;
              EXPECT_EQ(r.stop_reason, ref.stop_reason);
              const double e0 = r.impact_energy_J;
              const double d = std::max({difference(r.depth_m, ref.depth_m, 1e-12),
                                         difference(r.path_m, ref.path_m, 1e-12),
                                         difference(r.time_s, ref.time_s, 1e-12),
                                         difference(r.soil_work_J, ref.soil_work_J, 1e-12 * e0)});
              EXPECT_LE(d, 1e-7) << "depth " << r.depth_m << " vs " << ref.depth_m << ", time "
                                 << r.time_s << " vs " << ref.time_s << ", work " << r.soil_work_J
                                 << " vs " << ref.soil_work_J;
              EXPECT_LE(r.energy_balance_rel_error, 1e-7);
              worst.note(d, r.energy_balance_rel_error, what);
            }
          }
        }
      }
    }
  }
  std::printf(
      "series entry vs CVODE at 1e-12: %d cases, worst relative difference %.2e (%s), "
      "worst energy balance %.2e\n",
      cases, worst.error, worst.where.c_str(), worst.balance);
}

// The force history and its CFC-filtered peak on the trainer (80 deg, 35/45/57 m/s): every
// sample's time, path, speed and force within 1e-7 of CVODE's at rel_tol 1e-12, and the
// peak force.
TEST(SeriesEntry, HistoryMatchesCvode) {
  const PenetrationModel model(body(NoseShape::ogive), law(5e5, 0));
  for (const double v : {35.0, 45.0, 57.0}) {
    TrajectoryOptions o;
    o.record_history = true;
    const TrajectoryResult r = model.solve(ImpactConditions{v, 80}, o);
    o.integrator = TrajectoryIntegrator::cvode;
    o.rel_tol = 1e-12;
    const TrajectoryResult ref = model.solve(ImpactConditions{v, 80}, o);
    ASSERT_EQ(r.history.size(), ref.history.size()) << v;
    EXPECT_LE(difference(r.peak_force_filtered_N, ref.peak_force_filtered_N, 0), 1e-7) << v;
    // The series takes the force's maximum along each step (a polynomial there); CVODE's
    // peak is the largest of its step ends and samples, so it is compared with CVODE
    // sampled at 10 MHz (0.1 us, over which the force near its peak changes by < 1e-8).
    TrajectoryOptions dense = o;
    dense.record_history = false;
    dense.sample_rate_hz = 1e7;
    const TrajectoryResult fine = model.solve(ImpactConditions{v, 80}, dense);
    EXPECT_GE(r.peak_force_N, fine.peak_force_N * (1 - 1e-9)) << v;
    EXPECT_LE(difference(r.peak_force_N, fine.peak_force_N, 0), 1e-7) << v;
    for (std::size_t i = 0; i < r.history.size(); ++i) {
      const auto &a = r.history[i], &b = ref.history[i];
      // The grid's times are the same; the last sample is the stop, off the grid.
      EXPECT_LE(difference(a.t_s, b.t_s, 1e-12), 1e-9) << v << " sample " << i;
      EXPECT_LE(difference(a.path_m, b.path_m, 1e-9), 1e-7) << v << " sample " << i;
      EXPECT_LE(difference(a.velocity_mps, b.velocity_mps, 1e-9), 1e-7) << v << " sample " << i;
      EXPECT_LE(difference(a.force_N, b.force_N, 1e-6), 1e-7) << v << " sample " << i;
      EXPECT_LE(difference(a.force_filtered_N, b.force_filtered_N, 1e-6), 1e-7)
          << v << " sample " << i;
    }
  }
}

// Without force samples (fits, diagnosis) the end state is the same to the last bit, and the
// filtered peak, which needs the samples, is 0.
TEST(SeriesEntry, WithoutSamplesTheEndStateIsTheSame) {
  const PenetrationModel model(body(NoseShape::ogive), law(5e5, 2e4));
  for (const double v : {35.0, 57.0}) {
    const TrajectoryResult full = model.solve(ImpactConditions{v, 80});
    TrajectoryOptions o;
    o.sample_forces = false;
    const TrajectoryResult lean = model.solve(ImpactConditions{v, 80}, o);
    EXPECT_EQ(lean.depth_m, full.depth_m);
    EXPECT_EQ(lean.path_m, full.path_m);
    EXPECT_EQ(lean.time_s, full.time_s);
    EXPECT_EQ(lean.soil_work_J, full.soil_work_J);
    EXPECT_EQ(lean.peak_force_N, full.peak_force_N);
    EXPECT_GT(full.peak_force_filtered_N, 0);
    EXPECT_EQ(lean.peak_force_filtered_N, 0);
  }
  TrajectoryOptions bad;
  bad.sample_forces = false;
  bad.record_history = true;
  EXPECT_FALSE(bad.valid());
}

}  // namespace
