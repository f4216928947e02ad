// The bound on the sampled history (TrajectoryOptions::max_samples,
// PlanarOptions::max_samples): a clear error naming --t-max instead of unbounded memory.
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
// a run that stops earlier, or one that keeps no samples (stop_when_cap_settled), is not
// affected.
TEST(SampleBound, ARunSamplingBeyondTheCapIsRefusedNamingTMax) {
  const soilpen::PenetrationModel model(trainer(), dry_sand());
  TrajectoryOptions o;
  o.stop_velocity_mps = 0.05;
  o.t_max_s = 1.0;
  o.max_samples = 2000;  // 0.2 s at 10 kHz
  try {
    model.solve({45, 80}, o);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("t_max_s"), std::string::npos) << m;
    EXPECT_NE(m.find("--t-max"), std::string::npos) << m;
    EXPECT_NE(m.find("max_samples = 2000"), std::string::npos) << m;
  }
  o.t_max_s = 0.1;  // within the cap: the same result as without it
  const TrajectoryResult bounded = model.solve({45, 80}, o);
  o.max_samples = TrajectoryOptions{}.max_samples;
  const TrajectoryResult unbounded = model.solve({45, 80}, o);
  EXPECT_EQ(bounded.depth_m, unbounded.depth_m);
  EXPECT_EQ(bounded.peak_force_filtered_N, unbounded.peak_force_filtered_N);
  o.t_max_s = 1.0;
  o.max_samples = 2000;
  o.stop_when_cap_settled = true;  // no samples: no bound
  EXPECT_NO_THROW(model.solve({45, 80}, o));
  o.max_samples = 1;
  EXPECT_THROW(o.validate(), std::invalid_argument);

  const soilpen::PlanarModel planar(trainer(), dry_sand());
  soilpen::PlanarOptions p;
  p.record_history = true;
  p.max_samples = 50;  // 5 ms at 10 kHz
  try {
    planar.solve({45, 60}, p);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--t-max"), std::string::npos) << e.what();
  }
  p.record_history = false;  // no history: no bound
  EXPECT_NO_THROW(planar.solve({45, 60}, p));
}

// The command line: `simulate --stop-velocity 0.05 --t-max 1e6` grew without limit; now
// exit code 2 naming --t-max, within seconds.
TEST(SampleBound, TheCommandLineRefusesAnUnboundedHistory) {
  const auto run =
      soilpen::test::run_cli({"simulate", "--velocity", "45", "--angle", "80", "--stop-velocity",
                              "0.05", "--t-max", "1e6", "--format", "json"});
  EXPECT_EQ(run.status, 2) << soilpen::test::describe(run);
  EXPECT_NE(run.err.find("--t-max"), std::string::npos) << soilpen::test::describe(run);
}

}  // namespace
