// The cap calibration records in fits/ are reproduced by the current build: each record's
// fit (`soilpen fit cap` with the inputs, seed, budgets, starts, S1 weight, margins and
// handling constraint and S6 depths the record names) is rerun in-process (calibrate_cap, what the
// command calls) and must give the record's derived law, free constants, threshold and objective
// within 1e-9 relative. The fit is deterministic for a build; any change of the forward model's
// numerics sends its search elsewhere (fits/README.md), and this test says so: refit the record
// with its command and repaste its [cap] (and regenerate tests/golden/cap_fit_reduced.json). The
// records of 8 starts (the default cap's, fits/cap_trainer_s2s6_monotone.json, and the previous
// defaults', fits/cap_trainer_s2s6_safe.json and fits/cap_trainer.json) take ~30-45 s of CPU
// each: label `long` (this executable's).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "soilpen/fitting/cap_calibration.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace soilpen;  // NOLINT(google-build-using-namespace)

bool near(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::abs(b);
}

void expect_record_reproduced(const std::string& name) {
  const fs::path source(SOILPEN_SOURCE_DIR);
  std::ifstream in(source / "fits" / name);
  ASSERT_TRUE(in) << name;
  const json record = json::parse(in);
  for (const char* input : {"soil", "imitator", "hydrostat"}) {
    const json& file = record["inputs"][input];
    EXPECT_EQ(file["sha256"], sha256_file(source / file["path"].get<std::string>()))
        << name << ": " << input << " changed since the record was written: refit it";
  }
  const Soil soil = read_soil(source / record["inputs"]["soil"]["path"].get<std::string>());
  const Imitator imitator =
      read_imitator(source / record["inputs"]["imitator"]["path"].get<std::string>());
  const ResistanceLaw law = derive_soil_law(soil).law;
  EXPECT_TRUE(near(law.inertial_B, record["law"]["inertial_B"])) << name << " B " << law.inertial_B;
  EXPECT_TRUE(near(law.linear_Pa_s_per_m, record["law"]["linear_Pa_s_per_m"]))
      << name << " C " << law.linear_Pa_s_per_m;
  EXPECT_EQ(law.static_Pa, record["law"]["static_Pa"].get<double>()) << name;

  const json& opt = record["optimizer"];
  CapCalibrationOptions options;
  options.seed = opt["seed"];
  options.global_evaluations = opt["global_evaluations"];
  options.local_evaluations = opt["local_evaluations"];
  options.s1_weight = opt.value("s1_weight", 1.0);
  options.interior_margins = opt.value("interior_margins", false);
  options.starts = opt.value("starts", 1);
  // A record without the handling keys predates the handling constraint: its fit ran
  // without it (both parts off).
  options.handling.no_crush_speed_mps = opt.value("handling_no_crush_speed_mps", 0.0);
  options.handling.initiation_limit_mps = opt.value("handling_initiation_limit_mps", 0.0);
  // A record without weakened_depths predates S6's set of deeper cuts: its S6 ran at the
  // deepest cut alone.
  options.checks.weakened_depths = record["study_conditions"].value("weakened_depths", 1);
  const CapCalibration cal = calibrate_cap(imitator, law, options);

  EXPECT_TRUE(near(cal.objective, opt["objective"])) << name << " objective " << cal.objective;
  EXPECT_EQ(cal.evaluations, opt["evaluations"].get<int>()) << name;
  const json& free = record["free_constants"];
  ASSERT_EQ(cal.free_values.size(), free.size());
  for (std::size_t i = 0; i < free.size(); ++i) {
    EXPECT_EQ(cal.free_names[i], free[i]["name"]);
    EXPECT_TRUE(near(cal.free_values[i], free[i]["value"]))
        << name << " " << cal.free_names[i] << " " << cal.free_values[i] << " vs "
        << free[i]["value"];
  }
  EXPECT_TRUE(near(cal.cap.energy_threshold_J, record["cap"]["energy_threshold_J"])) << name;
}

// The previous default cap (data/imitators/trainer_cap_s3s5.toml).
TEST(CapRecord, PreviousDefaultCalibrationIsReproducedByItsCommand) {
  expect_record_reproduced("cap_trainer.json");
}

TEST(CapRecord, S2ToS6CalibrationIsReproducedByItsCommand) {
  expect_record_reproduced("cap_trainer_s2s6.json");
}

// The previous default cap (data/imitators/trainer_cap_s2s6_safe.toml).
TEST(CapRecord, S2ToS6CalibrationUnderTheHandlingConstraintIsReproducedByItsCommand) {
  expect_record_reproduced("cap_trainer_s2s6_safe.json");
}

// The default cap (data/imitators/trainer.toml): S6 at each deeper cut of its set.
TEST(CapRecord, S2ToS6CalibrationAtEveryDeeperCutIsReproducedByItsCommand) {
  expect_record_reproduced("cap_trainer_s2s6_monotone.json");
}

}  // namespace
