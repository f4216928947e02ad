// validate() of the options structs the command line builds (table, ballistics, launch,
// cap calibration, shot design and depth noise of generate, Young's inputs): the defaults are
// valid, and each wrong field is named with what it should be and its value; valid() agrees.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "soilpen/diagnosis/synthetic.hpp"
#include "soilpen/fitting/cap_calibration.hpp"
#include "soilpen/flight/ballistics.hpp"
#include "soilpen/flight/table.hpp"
#include "soilpen/penetration/young.hpp"

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Each mutation of the valid `base` must throw std::invalid_argument whose message starts
/// with `where` ("Struct.field") and ": expected ", and holds "got <value>" when `got` is
/// given; the unmutated base must be valid, and valid() must agree.
template <typename Options>
void check(
    const Options& base,
    const std::vector<std::tuple<std::function<void(Options&)>, std::string, std::string>>& cases) {
  EXPECT_NO_THROW(base.validate());
  EXPECT_TRUE(base.valid());
  for (const auto& [mutate, where, got] : cases) {
    Options o = base;
    mutate(o);
    try {
      o.validate();
      ADD_FAILURE() << where << ": no exception";
    } catch (const std::invalid_argument& e) {
      const std::string why = e.what();
      EXPECT_EQ(why.rfind(where + ": expected ", 0), 0u) << where << ": " << why;
      if (!got.empty()) {
        EXPECT_NE(why.find("got " + got), std::string::npos) << why;
      }
    }
    EXPECT_FALSE(o.valid()) << where;
  }
}

using soilpen::BallisticsOptions;
using soilpen::CapCalibrationOptions;
using soilpen::DepthNoise;
using soilpen::LaunchConditions;
using soilpen::ShotDesign;
using soilpen::TableOptions;
using soilpen::YoungInputs;

TEST(OptionsValidate, TableOptions) {
  check<TableOptions>(TableOptions{}, {{[](TableOptions& o) { o.firing_angles_deg.clear(); },
                                        "TableOptions.firing_angles_deg", "none"},
                                       {[](TableOptions& o) {
                                          o.firing_angles_deg = {45, 95};
                                        },
                                        "TableOptions.firing_angles_deg[1]", "95"},
                                       {[](TableOptions& o) { o.firing_angles_deg = {0}; },
                                        "TableOptions.firing_angles_deg[0]", "0"},
                                       {[](TableOptions& o) { o.firing_angles_deg = {kNaN}; },
                                        "TableOptions.firing_angles_deg[0]", "nan"},
                                       {[](TableOptions& o) { o.target_height_m = kInf; },
                                        "TableOptions.target_height_m", "inf"},
                                       {[](TableOptions& o) { o.ballistics.gravity_mps2 = 0; },
                                        "BallisticsOptions.gravity_mps2", "0"}});
}

TEST(OptionsValidate, BallisticsAndLaunch) {
  check<BallisticsOptions>(
      BallisticsOptions{},
      {{[](BallisticsOptions& o) { o.gravity_mps2 = -9.8; }, "BallisticsOptions.gravity_mps2",
        "-9.8"},
       {[](BallisticsOptions& o) { o.rel_tol = 1e-3; }, "BallisticsOptions.rel_tol", "0.001"},
       {[](BallisticsOptions& o) { o.rel_tol = kNaN; }, "BallisticsOptions.rel_tol", "nan"},
       {[](BallisticsOptions& o) { o.max_steps = 0; }, "BallisticsOptions.max_steps", "0"}});
  check<LaunchConditions>(
      LaunchConditions{},
      {{[](LaunchConditions& o) { o.muzzle_velocity_mps = 0; },
        "LaunchConditions.muzzle_velocity_mps", "0"},
       {[](LaunchConditions& o) { o.elevation_deg = 90; }, "LaunchConditions.elevation_deg", "90"},
       {[](LaunchConditions& o) { o.target_height_m = kNaN; }, "LaunchConditions.target_height_m",
        "nan"}});
}

TEST(OptionsValidate, CapCalibrationOptions) {
  check<CapCalibrationOptions>(
      CapCalibrationOptions{},
      {{[](CapCalibrationOptions& o) { o.global_evaluations = 0; },
        "CapCalibrationOptions.global_evaluations", "0"},
       {[](CapCalibrationOptions& o) { o.local_evaluations = -1; },
        "CapCalibrationOptions.local_evaluations", "-1"},
       {[](CapCalibrationOptions& o) { o.s1_weight = kNaN; }, "CapCalibrationOptions.s1_weight",
        "nan"},
       {[](CapCalibrationOptions& o) { o.starts = 0; }, "CapCalibrationOptions.starts", "0"},
       {[](CapCalibrationOptions& o) { o.starts = 1001; }, "CapCalibrationOptions.starts",
        "1001"}});
}

TEST(OptionsValidate, ShotDesignAndDepthNoise) {
  check<ShotDesign>(
      ShotDesign{},
      {{[](ShotDesign& o) { o.velocities_mps.clear(); }, "ShotDesign.velocities_mps", ""},
       {[](ShotDesign& o) {
          o.velocities_mps = {35, -1};
        },
        "ShotDesign.velocities_mps", ""},
       {[](ShotDesign& o) { o.angles_deg = {95}; }, "ShotDesign.angles_deg", ""},
       {[](ShotDesign& o) { o.angles_deg.clear(); }, "ShotDesign.angles_deg", ""},
       {[](ShotDesign& o) { o.replicates = 0; }, "ShotDesign.replicates", ""}});
  check<DepthNoise>(DepthNoise{},
                    {{[](DepthNoise& o) { o.relative = 0.5; }, "DepthNoise.relative", ""},
                     {[](DepthNoise& o) { o.relative = kNaN; }, "DepthNoise.relative", ""},
                     {[](DepthNoise& o) { o.absolute_m = -0.01; }, "DepthNoise.absolute_m", ""}});
}

TEST(OptionsValidate, YoungInputs) {
  const YoungInputs base{2.0, 0.8, 4.5, 0.082};
  check<YoungInputs>(
      base,
      {{[](YoungInputs& o) { o.s_number = 0; }, "YoungInputs.s_number", "0"},
       {[](YoungInputs& o) { o.nose_coefficient = kNaN; }, "YoungInputs.nose_coefficient", "nan"},
       {[](YoungInputs& o) { o.mass_kg = -1; }, "YoungInputs.mass_kg", "-1"},
       {[](YoungInputs& o) { o.diameter_m = kInf; }, "YoungInputs.diameter_m", "inf"}});
}

}  // namespace
