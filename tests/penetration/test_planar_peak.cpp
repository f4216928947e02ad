// The planar model's peak force, computed with or without the history, and the depth-only
// solve without force samples.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "shipped_model.hpp"
#include "soilpen/body/imitator.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/invariants.hpp"
#include "soilpen/penetration/planar.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"
#include "test_support.hpp"

namespace {

using soilpen::ImpactConditions;
using soilpen::NumericalError;
using soilpen::ResultInvariants;
using soilpen::TrajectoryOptions;
using soilpen::TrajectoryResult;

using soilpen::test::dry_sand;
using soilpen::test::trainer;
// The planar model's peak force comes from the step ends and the sample grid whether or not
// the history is kept: the same value both ways, and not 0.
TEST(PlanarPeakForce, ThePeakIsTheSameWithAndWithoutTheHistory) {
  const soilpen::PlanarModel model(trainer(), dry_sand());
  for (const double angle : {45.0, 90.0}) {
    soilpen::PlanarOptions o;
    const soilpen::PlanarResult bare = model.solve({45, angle}, o);
    o.record_history = true;
    const soilpen::PlanarResult kept = model.solve({45, angle}, o);
    EXPECT_GT(bare.peak_force_N, 1000) << angle;
    EXPECT_EQ(bare.peak_force_N, kept.peak_force_N) << angle;
    double from_history = 0;
    for (const auto& s : kept.history)
      from_history = std::max(from_history, std::hypot(s.force_x_N, s.force_z_N));
    EXPECT_GE(kept.peak_force_N, from_history) << angle;
    EXPECT_LE(kept.peak_force_N, 1.05 * from_history) << angle;
  }
  const auto run = soilpen::test::run_cli(
      {"simulate", "--velocity", "45", "--angle", "60", "--model", "planar", "--format", "json"});
  ASSERT_EQ(run.status, 0) << soilpen::test::describe(run);
  EXPECT_EQ(run.out.find("\"peak_force_N\": 0.0"), std::string::npos) << run.out;
}

// Without force samples (the diagnosis's depth-only solves) the integration is the same to
// the bit, in both integrators (R > 0: BDF), and only the peak force is left out; a recorded
// history needs the samples, so that combination names the field.
TEST(PlanarPeakForce, DepthOnlySolveIsTheSameTrajectoryWithoutThePeak) {
  soilpen::ResistanceLaw strong = dry_sand();
  strong.static_Pa = 2e5;
  for (const soilpen::ResistanceLaw& law : {dry_sand(), strong}) {
    const soilpen::PlanarModel model(trainer(), law);
    for (const double angle : {30.0, 60.0}) {
      soilpen::PlanarOptions o;
      const soilpen::PlanarResult full = model.solve({45, angle}, o);
      o.sample_forces = false;
      const soilpen::PlanarResult bare = model.solve({45, angle}, o);
      EXPECT_EQ(bare.depth_m, full.depth_m) << angle;
      EXPECT_EQ(bare.max_depth_m, full.max_depth_m) << angle;
      EXPECT_EQ(bare.path_m, full.path_m) << angle;
      EXPECT_EQ(bare.time_s, full.time_s) << angle;
      EXPECT_EQ(bare.soil_work_J, full.soil_work_J) << angle;
      EXPECT_EQ(bare.final_pitch_deg, full.final_pitch_deg) << angle;
      EXPECT_EQ(bare.steps, full.steps) << angle;
      EXPECT_EQ(bare.peak_force_N, 0.0) << angle;
      EXPECT_GT(full.peak_force_N, 1000) << angle;
    }
  }
  soilpen::PlanarOptions o;
  o.sample_forces = false;
  o.record_history = true;
  try {
    o.validate();
    ADD_FAILURE() << "record_history without sample_forces was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample_forces"), std::string::npos) << e.what();
  }
}

}  // namespace
