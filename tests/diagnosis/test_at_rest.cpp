// Depths at rest and slow drops: the stop-velocity convention of an observations CSV, and a
// vertical drop series slower than the default stop velocity diagnosed at rest.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "reference_setup.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/errors.hpp"
#include "test_support.hpp"

namespace soilpen {
namespace {

TEST(AtRest, TheFileStatesItsStopVelocity) {
  const test::TempDir dir;
  test::spit(dir / "rest.csv",
             "# measured at rest\n# stop_velocity_mps = 0\nvelocity_mps,angle_deg,depth_m\n"
             "2,90,0.1\n");
  ASSERT_TRUE(stated_stop_velocity(dir / "rest.csv").has_value());
  EXPECT_EQ(*stated_stop_velocity(dir / "rest.csv"), 0.0);
  test::spit(dir / "none.csv", "# stop_velocity_mps is not stated here\nvelocity_mps\n2\n");
  EXPECT_FALSE(stated_stop_velocity(dir / "none.csv").has_value());
  test::spit(dir / "bad.csv", "# stop_velocity_mps = -1\n");
  EXPECT_THROW(stated_stop_velocity(dir / "bad.csv"), InputError);
  test::spit(dir / "two.csv", "# stop_velocity_mps = 0\n# stop_velocity_mps = 2.5\n");
  EXPECT_THROW(stated_stop_velocity(dir / "two.csv"), InputError);
}

TEST(AtRest, SlowVerticalDropsDiagnoseAtRest) {
  // Drops at 0.5-2 m/s, below the default 2.5 m/s stop (where every model depth is 0): at
  // rest they are centimetres. Clean data at rest give no cause (and no failure),
  // the noise from the replicates.
  ForwardSetup setup = test::rigid_reference_setup();
  setup.trajectory.stop_velocity_mps = 0;
  DiagnosisData data = generate_with_effect(setup, ShotDesign{{0.5, 1.0, 1.5, 2.0}, {90}, 4},
                                            {0.03, 0.0, 41}, HiddenEffect{});
  for (Observation& o : data.observations.rows) {
    EXPECT_GT(o.depth_m, 0.005);
    o.sigma_m = std::nan("");
  }
  data.observations.has_sigma = false;
  DiagnoseOptions options;
  options.candidates = {"overburden", "rate", "datum_offset"};
  const Diagnosis d = diagnose(setup, data, options);
  EXPECT_EQ(d.noise_model.source, "replicates");
  EXPECT_EQ(d.cause, "none") << d.reason;
  EXPECT_GT(d.baseline.report.constants[0].value, 1e3);  // R stays above the at-rest floor
}

}  // namespace
}  // namespace soilpen
