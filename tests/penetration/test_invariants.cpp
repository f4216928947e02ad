// The invariants every forward-model result satisfies (invariants.hpp): each violation
// named with its values, a property test over a seeded random grid of impacts on the
// 1-D model, and the planar model's results.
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
// The message of the NumericalError check_invariants throws ("" if none).
std::string violation(const ResultInvariants& r) {
  try {
    soilpen::check_invariants(r);
  } catch (const NumericalError& e) {
    return e.what();
  }
  return "";
}

ResultInvariants sound() {
  ResultInvariants r;
  r.model = "trajectory";
  r.depth_m = 0.2;
  r.path_m = 0.21;
  r.soil_work_J = 3000;
  r.impact_energy_J = 3240;
  r.energy_balance_rel_error = 1e-9;
  return r;
}
TEST(ResultInvariants, EachViolationIsNamedWithItsValues) {
  EXPECT_EQ(violation(sound()), "");
  ResultInvariants r = sound();
  r.depth_m = -19.79;
  EXPECT_NE(violation(r).find("'depth >= 0'"), std::string::npos) << violation(r);
  EXPECT_NE(violation(r).find("-19.79"), std::string::npos) << violation(r);
  r.depth_checked = false;  // the planar body that left the soil
  EXPECT_EQ(violation(r), "");
  r = sound();
  r.path_m = -0.5;
  EXPECT_NE(violation(r).find("'path >= 0'"), std::string::npos) << violation(r);
  r = sound();
  r.soil_work_J = -100;
  EXPECT_NE(violation(r).find("'soil work >= 0'"), std::string::npos) << violation(r);
  r = sound();
  r.depth_m = std::nan("");
  EXPECT_NE(violation(r).find("'finite values'"), std::string::npos) << violation(r);
  r = sound();
  r.energy_balance_rel_error = 1e-3;
  EXPECT_NE(violation(r).find("'energy balance'"), std::string::npos) << violation(r);
  // A slow impact (1 mm/s): gravity puts in 1e4 x the impact energy, and the balance is
  // judged against what was put in (the trainer's case: 1.5e-10 J of 0.022 J).
  r = sound();
  r.impact_energy_J = 1.6e-6;
  r.gravity_work_J = 0.0223;
  r.soil_work_J = 0.0223;
  r.energy_balance_rel_error = 9.3e-5;
  EXPECT_EQ(violation(r), "");
  r.energy_balance_rel_error = 1e3;  // 1.6e-3 J of 0.022 J
  EXPECT_NE(violation(r).find("'energy balance'"), std::string::npos) << violation(r);
  r = sound();
  const std::vector<double> path = {0, 0.1, 0.2, 0.18};
  r.path_samples = path;
  EXPECT_NE(violation(r).find("non-decreasing"), std::string::npos) << violation(r);
  const std::vector<double> rising = {0, 0.1, 0.2, 0.21};
  r.path_samples = rising;
  EXPECT_EQ(violation(r), "");
  EXPECT_EQ(soilpen::energy_tolerance_for(1e-9), 1e-5);
  EXPECT_EQ(soilpen::energy_tolerance_for(1e-4), 1e-2);
}

// Property: over a seeded random grid of impacts on the trainer in dry sand (with and
// without the cap), speeds 1-300 m/s (log-uniform), angles 5-90 deg, stop velocities
// 0.01-2.5 m/s (log-uniform) and t_max 1e-3-100 s (log-uniform), every solve returns a result
// that satisfies the invariants (the solve checks them and throws NumericalError naming one
// otherwise: the count of those must be zero), and the depth does not decrease when t_max
// grows (the same impact solved to t_max / 3). The force is sampled at 4 kHz (13 x CFC 300;
// the options accept 10 x) to keep the 100 s runs cheap; the invariants do not depend
// on the rate.
TEST(ResultInvariants, PropertyGridOfSpeedsAnglesStopsAndTMax) {
  const soilpen::PenetrationModel model(trainer(), dry_sand());
  std::mt19937_64 engine(20261218);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto log_uniform = [&](double lo, double hi) { return lo * std::pow(hi / lo, unit(engine)); };
  constexpr int kCases = 48;
  int violations = 0, solves = 0;
  for (int i = 0; i < kCases; ++i) {
    const double v = log_uniform(1, 300), angle = 5 + 85 * unit(engine);
    const double stop = log_uniform(0.01, 2.5), t_max = log_uniform(1e-3, 100);
    for (const bool cap : {false, true}) {
      TrajectoryOptions o;
      o.use_cap = cap;
      o.stop_velocity_mps = stop;
      o.t_max_s = t_max;
      o.sample_rate_hz = 4000;
      TrajectoryOptions shorter = o;
      shorter.t_max_s = t_max / 3;
      const std::string what = "v " + std::to_string(v) + " m/s, angle " + std::to_string(angle) +
                               " deg, stop " + std::to_string(stop) + " m/s, t_max " +
                               std::to_string(t_max) + " s, cap " + std::to_string(cap);
      try {
        const TrajectoryResult a = model.solve({v, angle}, o);
        const TrajectoryResult b = model.solve({v, angle}, shorter);
        solves += 2;
        EXPECT_GE(a.depth_m, b.depth_m - 1e-9) << what;
        EXPECT_GE(b.depth_m, 0) << what;
      } catch (const NumericalError& e) {
        ++violations;
        ADD_FAILURE() << what << ": " << e.what();
      }
    }
  }
  EXPECT_EQ(violations, 0);
  EXPECT_EQ(solves, 4 * kCases);
}

// The planar model checks the invariants that apply to it (no depth check once the body has
// left the soil): a small grid of speeds and angles on the default options.
TEST(ResultInvariants, PlanarResultsPassTheirInvariants) {
  const soilpen::PlanarModel model(trainer(), dry_sand());
  for (const double v : {10.0, 45.0, 120.0})
    for (const double angle : {20.0, 60.0, 90.0}) {
      soilpen::PlanarOptions o;
      o.stop_velocity_mps = 0.5;
      EXPECT_NO_THROW(model.solve({v, angle}, o)) << v << " m/s, " << angle << " deg";
    }
}

// The sampled history is bounded by TrajectoryOptions::max_samples: a run that would sample
// more fails with std::invalid_argument (exit code 2) naming t_max_s / --t-max and the cap;

}  // namespace
