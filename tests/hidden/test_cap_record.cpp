// The cap calibration records in fits/ against the current build. A record is reproduced bit
// for bit by the build of the commit that wrote it (`git log -1 -- fits/<record>`): the fit is
// deterministic for a build. Its search is not robust to the forward model's numerics (CRS
// compares objective values of a piecewise smooth objective with flat parts, so a change of
// the model at the 1e-8 level ends it elsewhere on the same plateau: fits/README.md), so a
// later build is not held to the record's bits. What the shipped caps rest on is checked,
// per record:
// 1. The record's cap (the imitator TOML it is pasted into; tests/io/test_io.cpp checks the
//    same doubles), evaluated by this build: the same study checks met and missed, every
//    check's value and the objective within 1e-5 of the record's (relative; absolute below
//    1). Between builds whose forward model agrees within 1e-7 of each result (the solver's
//    accuracy, TrajectoryOptions::rel_tol), S6's least gain, a difference of two margins
//    ~20x its size, moves by ~1e-6 of itself. S3's value, where on the path the face force
//    peaks, is read at the step ends and samples, so it moves with the steps: within 0.005
//    of the path (its target is <= 0.1).
// 2. The record's fit (`soilpen fit cap` with the inputs, seed, budgets, starts, S1 weight,
//    margins, handling constraint and S6 depths the record names, rerun in-process with
//    calibrate_cap, what the command calls): an objective at most 1e-3 above the record's
//    (relative) with the same checks met, so the command still calibrates as well.
// The records of 8 starts (the default cap's, fits/cap_trainer_s2s6_monotone.json, and the
// previous defaults', fits/cap_trainer_s2s6_safe.json and fits/cap_trainer.json) take ~30-45 s
// of CPU each: label `long` (this executable's).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

CapCalibrationOptions record_options(const json& record) {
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
  return options;
}

bool same_met_set(const StudyChecks& checks, const json& recorded) {
  if (checks.checks.size() != recorded.size()) return false;
  for (std::size_t i = 0; i < recorded.size(); ++i)
    if (checks.checks[i].met() != recorded[i]["met"].get<bool>()) return false;
  return true;
}

// record: the file in fits/; imitator: the TOML in data/imitators/ its cap is pasted into.
void expect_record_holds(const std::string& name, const std::string& imitator_file) {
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
  const ResistanceLaw law = derive_soil_law(soil).law;
  EXPECT_TRUE(near(law.inertial_B, record["law"]["inertial_B"])) << name << " B " << law.inertial_B;
  EXPECT_TRUE(near(law.linear_Pa_s_per_m, record["law"]["linear_Pa_s_per_m"]))
      << name << " C " << law.linear_Pa_s_per_m;
  EXPECT_EQ(law.static_Pa, record["law"]["static_Pa"].get<double>()) << name;
  const CapCalibrationOptions options = record_options(record);
  const double recorded_objective = record["optimizer"]["objective"];
  const json& recorded_checks = record["study_checks"];

  // 1. The record's cap on this build.
  const Imitator shipped = read_imitator(source / "data" / "imitators" / imitator_file);
  ASSERT_TRUE(shipped.cap) << imitator_file;
  EXPECT_EQ(shipped.cap->energy_threshold_J, record["cap"]["energy_threshold_J"].get<double>())
      << imitator_file << " holds another cap than " << name;
  const StudyChecks checks = evaluate_study_checks(shipped, law, options.checks);
  const HandlingCheck handling =
      evaluate_handling(shipped, law, options.handling, options.checks.angle_deg);
  ASSERT_EQ(checks.checks.size(), recorded_checks.size()) << name;
  EXPECT_TRUE(same_met_set(checks, recorded_checks)) << name << ": the shipped cap's checks";
  for (std::size_t i = 0; i < checks.checks.size(); ++i) {
    const StudyCheck& check = checks.checks[i];
    const double value = recorded_checks[i]["value"];
    EXPECT_EQ(check.id, recorded_checks[i]["id"]);
    const double tolerance = check.id == "S3" ? 0.005 : 1e-5 * std::max(1.0, std::abs(value));
    EXPECT_NEAR(check.value, value, tolerance) << name << " " << check.id;
  }
  const double objective = calibration_objective(checks, handling, options);
  EXPECT_NEAR(objective, recorded_objective, 1e-5 * std::max(1.0, recorded_objective)) << name;

  // 2. The record's fit rerun on this build.
  const Imitator assumed =
      read_imitator(source / record["inputs"]["imitator"]["path"].get<std::string>());
  const CapCalibration cal = calibrate_cap(assumed, law, options);
  EXPECT_LE(cal.objective, recorded_objective * (1 + 1e-3))
      << name << ": the command now ends at " << cal.objective;
  EXPECT_TRUE(same_met_set(cal.checks, recorded_checks)) << name << ": the rerun's checks";
  std::printf("  %s: shipped cap objective %.9g, rerun %.9g, record %.9g\n", name.c_str(),
              objective, cal.objective, recorded_objective);
}

// The previous default cap (data/imitators/trainer_cap_s3s5.toml).
TEST(CapRecord, PreviousDefaultCalibrationHoldsOnThisBuild) {
  expect_record_holds("cap_trainer.json", "trainer_cap_s3s5.toml");
}

TEST(CapRecord, S2ToS6CalibrationHoldsOnThisBuild) {
  expect_record_holds("cap_trainer_s2s6.json", "trainer_cap_s2s6.toml");
}

// The previous default cap (data/imitators/trainer_cap_s2s6_safe.toml).
TEST(CapRecord, S2ToS6CalibrationUnderTheHandlingConstraintIsReproducedByItsCommand) {
  expect_record_holds("cap_trainer_s2s6_safe.json", "trainer_cap_s2s6_safe.toml");
}

// The default cap (data/imitators/trainer.toml): S6 at each deeper cut of its set.
TEST(CapRecord, S2ToS6CalibrationAtEveryDeeperCutIsReproducedByItsCommand) {
  expect_record_holds("cap_trainer_s2s6_monotone.json", "trainer.toml");
}

}  // namespace
