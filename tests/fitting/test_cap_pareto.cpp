// Tests of the Pareto front of the S1-S6 misses (cap_pareto.hpp): dominance, a small front
// that is non-dominated, safe, reproducible from its seed and real (each point's violations
// are those of evaluate_study_checks at its cap), and the safe S2-S6 cap the full front found
// under the energy criterion (docs/physics.md, the cap section).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>

#include "cap_test_setup.hpp"
#include "soilpen/fitting/cap_pareto.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace {

using namespace soilpen;  // NOLINT(google-build-using-namespace)

TEST(CapPareto, DominanceIsStrictAndComponentwise) {
  const std::array<double, 6> a{0, 1, 0, 0, 2, 0}, b{0, 1, 0, 0, 3, 0}, c{1, 0, 0, 0, 0, 0};
  EXPECT_TRUE(dominates(a, b));
  EXPECT_FALSE(dominates(b, a));
  EXPECT_FALSE(dominates(a, a));  // equal: neither dominates
  EXPECT_FALSE(dominates(a, c));
  EXPECT_FALSE(dominates(c, a));
}

CapParetoOptions small_front(std::uint32_t seed) {
  CapParetoOptions options;
  options.seed = seed;
  options.samples = 48;
  options.refinements = 2;
  options.local_evaluations = 15;
  return options;
}

// A small front from the assumed cap (48 samples, 2 refinements of 15; ~80 caps): no point
// dominates another, every point meets the handling constraint (onset >= 5 m/s), its
// violations are those evaluate_study_checks gives for its cap (exactly: the same solves),
// the points come by results met, most first; the same seed gives the same front bit for
// bit, another seed another front.
TEST(CapPareto, SmallFrontIsNonDominatedSafeAndReproducible) {
  const Imitator imitator =
      read_imitator(default_data_dir() / "imitators" / "trainer_assumed_cap.toml");
  const ResistanceLaw& law = test::derived_sand_law();
  const CapParetoFront front = cap_pareto_front(imitator, law, small_front(7));
  ASSERT_FALSE(front.points.empty());
  EXPECT_GT(front.evaluations, 48);
  EXPECT_LE(front.feasible, front.evaluations);
  for (std::size_t i = 0; i < front.points.size(); ++i) {
    const CapParetoPoint& p = front.points[i];
    for (std::size_t j = 0; j < front.points.size(); ++j)
      EXPECT_FALSE(dominates(front.points[j].violation, p.violation)) << j << " over " << i;
    if (i > 0) {
      EXPECT_LE(p.met(), front.points[i - 1].met()) << i;
    }
    Imitator candidate = imitator;
    candidate.cap = p.cap;
    EXPECT_GE(cap_crush_onset_speed_mps(p.cap, law), 5.0) << i;
    EXPECT_TRUE(evaluate_handling(candidate, law, HandlingOptions{}, 80).met()) << i;
    const StudyChecks checks = evaluate_study_checks(candidate, law);
    for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(p.violation[k], checks.checks[k].violation) << i;
  }
  const CapParetoFront again = cap_pareto_front(imitator, law, small_front(7));
  ASSERT_EQ(again.points.size(), front.points.size());
  for (std::size_t i = 0; i < front.points.size(); ++i)
    EXPECT_EQ(again.points[i].values, front.points[i].values) << i;
  const CapParetoFront other = cap_pareto_front(imitator, law, small_front(8));
  EXPECT_NE(other.points.front().values, front.points.front().values);
}

// The cap the full front found meeting S2-S6 and the handling constraint under the energy
// criterion (`soilpen fit cap --pareto --pareto-samples 4096 --pareto-refinements 28
// --pareto-local-evals 150 --imitator data/imitators/trainer_assumed_cap.toml`, seed
// 20261213; its free constants and threshold printed to 17 digits). Measured: S2 0.78 %, S3
// 0.028, S4 spread 0.153, S5 +54 % at 45 m/s, S6 +1.13 J; S1 missed (the crush ends after
// 3.7-11.9 mm); crush onset 8.31 m/s; margins -6.92 J at 21 m/s and -0.28 J at 31.5 m/s
// (threshold 16.36 J). None of these is near its bound. The front was searched with S6 at
// the 0.2 mm cut alone, the check of before S6's set, and is checked so.
TEST(CapPareto, TheFrontsSafeS2ToS6CapUnderTheEnergyCriterion) {
  Imitator imitator = read_imitator(default_data_dir() / "imitators" / "trainer_assumed_cap.toml");
  CapSpec& cap = *imitator.cap;
  cap.collapse_coefficient = 2.6844176347331627;
  cap.face_diameter_m = 80.30388126596308e-3;
  const double stroke_mm[3] = {0.6390738437967174, 1.105115759732063, 0.31554600160134094};
  const double thickness_mm[3] = {0.6428875956164664, 1.0402484227042632, 1.7843982489149501};
  for (int i = 0; i < 3; ++i) {
    cap.zones[i].stroke_m = stroke_mm[i] * 1e-3;
    cap.zones[i].thickness_m = thickness_mm[i] * 1e-3;
    cap.zones[i].diameter_m = cap.face_diameter_m;
  }
  cap.energy_threshold_J = 16.358130479570296;
  const ResistanceLaw& law = test::derived_sand_law();
  StudyCheckOptions one_depth;  // S6 as the front was searched: the 0.2 mm cut alone
  one_depth.weakened_depths = 1;
  const StudyChecks checks = evaluate_study_checks(imitator, law, one_depth);
  EXPECT_FALSE(checks.checks[0].met());
  for (std::size_t k = 1; k < 6; ++k) EXPECT_TRUE(checks.checks[k].met()) << checks.checks[k].id;
  EXPECT_GT(checks.weakened_margin_35_J - checks.margin_J[0], 0.5);  // S6, J
  // Over S6's set of deeper cuts it misses S6: -1.07, -1.10, +0.80, +1.13 J at 0.05-0.2 mm.
  const StudyChecks set = evaluate_study_checks(imitator, law);
  EXPECT_FALSE(set.checks[5].met());
  EXPECT_LT(set.weakened_least_gain_J, -0.5);
  std::printf("S6 over the set: gains");
  for (double m : set.weakened_margins_35_J) std::printf(" %+.4g", m - set.margin_J[0]);
  std::printf(" J\n");
  const HandlingCheck h = evaluate_handling(imitator, law, HandlingOptions{}, 80);
  EXPECT_TRUE(h.met());
  EXPECT_GT(h.crush_onset_mps, 7.0);
  const TrajectoryResult r = PenetrationModel(imitator, law).solve({5.0, 90});
  EXPECT_EQ(r.cap->crush_m, 0);
}

}  // namespace
