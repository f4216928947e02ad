// The uncertainty spec's distributions are checked when the spec is read, not after a run:
// parameters whose moments are not finite (a standard deviation of 1e308, a Weibull shape of
// 1e-3), or for which the transform x(u) = F^-1(Phi(u)) is not accurate over the sampled
// range |u| <= 8 (overflow, underflow to 0, a spread lost at the mean's precision) are an
// InputError naming the file, the line and the key. Parameters well inside the ranges read,
// and their transforms round-trip.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "soilpen/errors.hpp"
#include "soilpen/reliability/uncertainty.hpp"
#include "test_support.hpp"

namespace soilpen {
namespace {

namespace fs = std::filesystem;

const fs::path kDefaultSpec =
    fs::path(SOILPEN_SOURCE_DIR) / "data" / "uncertainty" / "trainer_default.toml";

struct Case {
  std::string from, to, key, fragment;
};

// The default spec with `from` replaced by `to`, its soil and imitator paths made absolute so
// that it reads from a temporary folder.
std::string edited(const std::string& from, const std::string& to) {
  std::string text = test::slurp(kDefaultSpec);
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on `"..." + std::string`.
  std::string data = "\"";
  data += (kDefaultSpec.parent_path() / "..").string();
  data += '/';
  text = test::replace(text, "\"../", data);
  text = test::replace(text, "\"../", data);
  return test::replace(text, from, to);
}

TEST(UncertaintySpecRanges, OutOfRangeParametersNameFileLineAndKey) {
  const std::vector<Case> cases = {
      {"sd = 1.05", "sd = 1e308", "input.impact_velocity_mps.sd", "finite variance"},
      {"sd = 1.05", "sd = 1e200", "input.impact_velocity_mps.sd", "finite variance"},
      {"mean = 35.0", "mean = 1e200", "input.impact_velocity_mps.mean", "1e150"},
      {"sd = 0.48", "sd = 1e-300", "input.energy_threshold_J.sd", "precision of mean"},
      {"shape = 24.0", "shape = 1e-3", "input.cap_yield_stress_MPa.shape", "[0.1, 1e4]"},
      {"shape = 24.0", "shape = 0.05", "input.cap_yield_stress_MPa.shape", "[0.1, 1e4]"},
      {"shape = 24.0", "shape = 1e6", "input.cap_yield_stress_MPa.shape", "[0.1, 1e4]"},
      {"scale = 244.0", "scale = 1e300", "input.cap_yield_stress_MPa.scale", "1e150"},
      // x = scale (6e-16)^10 at u = -8 underflows to 0.
      {"scale = 244.0\nshape = 24.0", "scale = 1e-200\nshape = 0.1",
       "input.cap_yield_stress_MPa.shape", "|u| = 8"},
      // A coefficient of variation of 1e150: exp(lambda - 8 zeta) underflows to 0.
      {"mean = 1.0\nsd = 0.10", "mean = 1e-200\nsd = 1e-50", "input.law_inertial_scale.sd",
       "small enough"},
      {"lower = 0.3\nupper = 0.5", "lower = -1e308\nupper = 1e308", "input.friction_soil.lower",
       "1e150"},
      {"mean = 0.10\nsd = 0.01", "mean = 0.10\nsd = 1e-30", "input.cut_depth_mm.sd",
       "precision of mean"},
  };
  const test::TempDir dir;
  const fs::path file = dir / "spec.toml";
  for (const Case& c : cases) {
    SCOPED_TRACE(c.to);
    const std::string text = edited(c.from, c.to);
    test::spit(file, text);
    try {
      (void)read_uncertainty_spec(file);
      ADD_FAILURE() << "no error for " << c.key;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file.string());
      EXPECT_EQ(e.key(), c.key) << e.what();
      const std::string key_line = c.key.substr(c.key.rfind('.') + 1) + " = ";
      // The line of the key in the edited block.
      const auto block = text.find("[" + c.key.substr(0, c.key.rfind('.')) + "]");
      ASSERT_NE(block, std::string::npos);
      const auto at = text.find(key_line, block);
      EXPECT_EQ(e.line(), 1 + std::count(text.begin(), text.begin() + at, '\n')) << e.what();
      EXPECT_NE(e.expected().find(c.fragment), std::string::npos) << e.what();
    }
  }
}

TEST(UncertaintySpecRanges, ParametersInsideTheRangesReadAndRoundTrip) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"shape = 24.0", "shape = 0.1"},
      {"shape = 24.0", "shape = 1e4"},
      {"sd = 1.05", "sd = 1e-6"},
      {"sd = 1.05", "sd = 1e100"},
      {"scale = 244.0", "scale = 1e-100"},
      {"mean = 1.0\nsd = 0.10", "mean = 1.0\nsd = 10.0"},
      {"lower = 0.3\nupper = 0.5", "lower = -1e100\nupper = 1e100"},
  };
  const test::TempDir dir;
  const fs::path file = dir / "spec.toml";
  for (const auto& [from, to] : cases) {
    SCOPED_TRACE(to);
    test::spit(file, edited(from, to));
    const UncertaintySpec spec = read_uncertainty_spec(file);
    for (const RandomInput& in : spec.inputs) {
      // u -> x -> u within 1e-6 over |u| <= 5 (where the double cdf keeps the digits).
      for (double u : {-5.0, -2.0, 0.0, 2.0, 5.0}) {
        const double x = in.distribution.from_standard_normal(u);
        ASSERT_TRUE(std::isfinite(x)) << to_string(in.name) << " u = " << u;
        if (in.distribution.kind == DistributionKind::truncated_normal) continue;  // clamped
        EXPECT_NEAR(in.distribution.to_standard_normal(x), u, 1e-6) << to_string(in.name);
      }
    }
  }
}

}  // namespace
}  // namespace soilpen
