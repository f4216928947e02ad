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

/// Each mutation of the valid `base` must be reported as starting with `field` and holding
/// `got` (the value); the unmutated base must be valid.
template <typename Options>
void check(
    const Options& base,
    const std::vector<std::tuple<std::function<void(Options&)>, std::string, std::string>>& cases) {
  EXPECT_EQ(base.validate(), "");
  EXPECT_TRUE(base.valid());
  for (const auto& [mutate, field, got] : cases) {
    Options o = base;
    mutate(o);
    const std::string why = o.validate();
    EXPECT_EQ(why.rfind(field + ": expected ", 0), 0u) << field << ": " << why;
    EXPECT_NE(why.find("got " + got), std::string::npos) << why;
    EXPECT_FALSE(o.valid()) << why;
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
  check<TableOptions>(
      TableOptions{},
      {{[](TableOptions& o) { o.firing_angles_deg.clear(); }, "firing_angles_deg", "none"},
       {[](TableOptions& o) {
          o.firing_angles_deg = {45, 95};
        },
        "firing_angles_deg[1]", "95"},
       {[](TableOptions& o) { o.firing_angles_deg = {0}; }, "firing_angles_deg[0]", "0"},
       {[](TableOptions& o) { o.firing_angles_deg = {kNaN}; }, "firing_angles_deg[0]", "nan"},
       {[](TableOptions& o) { o.target_height_m = kInf; }, "target_height_m", "inf"},
       {[](TableOptions& o) { o.ballistics.gravity_mps2 = 0; }, "ballistics.gravity_mps2", "0"}});
}

TEST(OptionsValidate, BallisticsAndLaunch) {
  check<BallisticsOptions>(
      BallisticsOptions{},
      {{[](BallisticsOptions& o) { o.gravity_mps2 = -9.8; }, "gravity_mps2", "-9.8"},
       {[](BallisticsOptions& o) { o.rel_tol = 1e-3; }, "rel_tol", "0.001"},
       {[](BallisticsOptions& o) { o.rel_tol = kNaN; }, "rel_tol", "nan"},
       {[](BallisticsOptions& o) { o.max_steps = 0; }, "max_steps", "0"}});
  check<LaunchConditions>(
      LaunchConditions{},
      {{[](LaunchConditions& o) { o.muzzle_velocity_mps = 0; }, "muzzle_velocity_mps", "0"},
       {[](LaunchConditions& o) { o.elevation_deg = 90; }, "elevation_deg", "90"},
       {[](LaunchConditions& o) { o.target_height_m = kNaN; }, "target_height_m", "nan"}});
}

TEST(OptionsValidate, CapCalibrationOptions) {
  check<CapCalibrationOptions>(
      CapCalibrationOptions{},
      {{[](CapCalibrationOptions& o) { o.global_evaluations = 0; }, "global_evaluations", "0"},
       {[](CapCalibrationOptions& o) { o.local_evaluations = -1; }, "local_evaluations", "-1"},
       {[](CapCalibrationOptions& o) { o.s1_weight = kNaN; }, "s1_weight", "nan"},
       {[](CapCalibrationOptions& o) { o.starts = 0; }, "starts", "0"},
       {[](CapCalibrationOptions& o) { o.starts = 1001; }, "starts", "1001"}});
}

// ShotDesign and DepthNoise throw std::invalid_argument naming "Type.field".
template <typename Options>
void check_throwing(
    const Options& base, const std::string& type,
    const std::vector<std::pair<std::function<void(Options&)>, std::string>>& cases) {
  EXPECT_NO_THROW(base.validate());
  for (const auto& [mutate, field] : cases) {
    Options o = base;
    mutate(o);
    try {
      o.validate();
      ADD_FAILURE() << field << ": no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(type + "." + field + ": expected ", 0), 0u) << e.what();
    }
    EXPECT_FALSE(o.valid()) << field;
  }
}

TEST(OptionsValidate, ShotDesignAndDepthNoise) {
  check_throwing<ShotDesign>(ShotDesign{}, "ShotDesign",
                             {{[](ShotDesign& o) { o.velocities_mps.clear(); }, "velocities_mps"},
                              {[](ShotDesign& o) {
                                 o.velocities_mps = {35, -1};
                               },
                               "velocities_mps"},
                              {[](ShotDesign& o) { o.angles_deg = {95}; }, "angles_deg"},
                              {[](ShotDesign& o) { o.angles_deg.clear(); }, "angles_deg"},
                              {[](ShotDesign& o) { o.replicates = 0; }, "replicates"}});
  check_throwing<DepthNoise>(DepthNoise{}, "DepthNoise",
                             {{[](DepthNoise& o) { o.relative = 0.5; }, "relative"},
                              {[](DepthNoise& o) { o.relative = kNaN; }, "relative"},
                              {[](DepthNoise& o) { o.absolute_m = -0.01; }, "absolute_m"}});
}

TEST(OptionsValidate, YoungInputs) {
  const YoungInputs base{2.0, 0.8, 4.5, 0.082};
  check<YoungInputs>(
      base, {{[](YoungInputs& o) { o.s_number = 0; }, "s_number", "0"},
             {[](YoungInputs& o) { o.nose_coefficient = kNaN; }, "nose_coefficient", "nan"},
             {[](YoungInputs& o) { o.mass_kg = -1; }, "mass_kg", "-1"},
             {[](YoungInputs& o) { o.diameter_m = kInf; }, "diameter_m", "inf"}});
}

}  // namespace
