// Counts, seeds and numbers on the command line are parsed strictly, whatever the option:
// an integer option takes digits only within its type (no sign: "-5" would wrap round to
// 2^64 - 5 in an unsigned count and run for ever; 2^64 would clamp to 2^64 - 1), a count
// where zero means nothing takes at least 1, and a floating-point option a finite number
// (nan is the "not given" of several options). Each case exits 2 quickly, naming the option
// and what was expected.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "soilpen/io/io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace soilpen::test;  // NOLINT(google-build-using-namespace)

namespace {

const fs::path kData = soilpen::default_data_dir();
const std::string kHydrostat = (kData / "soils" / "dry_loose_sand_hydrostat.csv").string();
const std::string kObservations = (kData / "observations" / "trainer_field_generated.csv").string();

/// As run_cli, bounded by 120 s (a wrapped count would run for ever): status 124 then.
CliRun run_bounded(const std::vector<std::string>& args) {
  const TempDir capture;
  std::string command = "timeout 120 " + shell_quote(SOILPEN_CLI_PATH);
  for (const std::string& a : args) command += " " + shell_quote(a);
  command += " >" + shell_quote((capture / "out").string());
  command += " 2>" + shell_quote((capture / "err").string());
  const int raw = std::system(command.c_str());
  CliRun run;
  if (raw != -1 && WIFEXITED(raw)) run.status = WEXITSTATUS(raw);
  run.out = slurp(capture / "out");
  run.err = slurp(capture / "err");
  return run;
}

struct Case {
  std::vector<std::string> args;
  std::string option;    ///< must be named
  std::string expected;  ///< a fragment of what was expected
};

const std::vector<std::string> kSim = {"simulate", "--velocity", "45", "--angle", "60"};

std::vector<std::string> sim(std::vector<std::string> extra) {
  std::vector<std::string> a = kSim;
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

const std::vector<Case> kCases = {
    // Unsigned counts and seeds: a sign, zero where zero means nothing, out of range.
    {{"reliability", "--samples", "-5"}, "--samples", "no sign"},
    {{"reliability", "--method", "is", "--samples", "-5"}, "--samples", "no sign"},
    {{"reliability", "--method", "subset", "--samples", "-1"}, "--samples", "no sign"},
    {{"reliability", "--method", "sobol", "--samples", "-1"}, "--samples", "no sign"},
    {{"reliability", "--samples", "0"}, "--samples", "[1, "},
    {{"reliability", "--method", "subset", "--samples", "18446744073709551610"},
     "--samples",
     "[1, "},
    {{"reliability", "--samples", "18446744073709551616"}, "--samples", "out of range"},
    {{"reliability", "--seed", "-1"}, "--seed", "no sign"},
    {{"reliability", "--seed", "18446744073709551616"}, "--seed", "out of range"},
    {{"reliability", "--threads", "+2"}, "--threads", "no sign"},
    {{"table", "--spec-samples", "-1"}, "--spec-samples", "no sign"},
    {{"table", "--spec-samples", "0"}, "--spec-samples", "[1, "},
    {{"table", "--seed", "-1"}, "--seed", "no sign"},
    {{"fit", "cap", "--global-evals", "-1"}, "--global-evals", "no sign"},
    {{"fit", "cap", "--starts", "1e3"}, "--starts", "digits only"},
    {{"fit", "cap", "--seed", "4294967296"}, "--seed", "out of range"},
    {{"fit", "hydrostat", "--data", kHydrostat, "--global-evals", "-1"},
     "--global-evals",
     "no sign"},
    {{"fit", "hydrostat", "--data", kHydrostat, "--local-evals", "-1"},
     "--local-evals",
     "no sign"},
    {{"fit", "penetration", "--data", kObservations, "--bootstrap", "-3"},
     "--bootstrap",
     "no sign"},
    {{"generate", "--replicates", "1.5"}, "--replicates", "digits only"},
    {{"generate", "--replicates", "0"}, "--replicates", "[1, "},
    {{"generate", "--seed", "-7"}, "--seed", "no sign"},
    {{"diagnose", "--data", kObservations, "--threads", "-1"}, "--threads", "no sign"},
    {{"diagnose", "--power", "--design", "x.toml", "--repeats", "0"}, "--repeats", "[1, "},
    // Floating-point numbers: nan and inf are not numbers given.
    {{"generate", "--static-Pa", "nan"}, "--static-Pa", "finite"},
    {{"generate", "--inertial-B", "inf"}, "--inertial-B", "finite"},
    {{"generate", "--values", "0.05,nan", "--effect", "surface_layer"}, "--values", "finite"},
    {{"generate", "--no-cap", "--effect", "oblique_rotation", "--values", "0.3"},
     "--values",
     "outside the body"},
    {{"diagnose", "--data", kObservations, "--linear-Pa-s-per-m", "nan"},
     "--linear-Pa-s-per-m",
     "finite"},
    {{"diagnose", "--data", kObservations, "--static-Pa", "-inf"}, "--static-Pa", "finite"},
    {sim({"--compare", "young", "--young-s", "nan"}), "--young-s", "finite"},
    {sim({"--compare", "young", "--young-n", "NaN"}), "--young-n", "finite"},
    {{"simulate", "--velocity", "45,nan", "--angle", "60"}, "--velocity", "finite"},
    {{"simulate", "--velocity", "45", "--angle", "nan"}, "--angle", "finite"},
    {sim({"--t-max", "inf"}), "--t-max", "finite"},
    {sim({"--stop-velocity", "1e999"}), "--stop-velocity", "finite"},
    {sim({"--stop-velocity", "0x10"}), "--stop-velocity", "a number"},
    {{"table", "--angles", "45,inf"}, "--angles", "finite"},
    {{"table", "--target-height-m", "nan"}, "--target-height-m", "finite"},
    {{"reliability", "--target-cov", "nan"}, "--target-cov", "finite"},
    {{"reliability", "--prior-weight", "inf"}, "--prior-weight", "finite"},
    {{"fit", "cap", "--s1-weight", "nan"}, "--s1-weight", "finite"},
    {{"fit", "force", "--data", "f.csv", "--velocity", "nan", "--angle", "60"},
     "--velocity",
     "finite"},
};

TEST(CliNumbers, NonsenseIsRefusedNamingTheOption) {
  for (const Case& c : kCases) {
    std::string line;
    for (const std::string& a : c.args) line += a + " ";
    SCOPED_TRACE(line);
    const CliRun run = run_bounded(c.args);
    EXPECT_EQ(run.status, 2) << describe(run);
    EXPECT_NE(run.err.find("soilpen: error: "), std::string::npos) << describe(run);
    EXPECT_NE(run.err.find(c.option), std::string::npos) << describe(run);
    EXPECT_NE(run.err.find("expected"), std::string::npos) << describe(run);
    EXPECT_NE(run.err.find(c.expected), std::string::npos) << describe(run);
    EXPECT_TRUE(run.out.empty()) << describe(run);
  }
  EXPECT_GE(kCases.size(), 40u);
}

TEST(CliNumbers, LimitsOfTheTypeAreAccepted) {
  // The largest seed of each type is a seed, and a '+' sign is part of a number.
  const CliRun mc = run_bounded({"reliability", "--samples", "20", "--seed",
                                 "18446744073709551615", "--format", "json"});
  ASSERT_EQ(mc.status, 0) << describe(mc);
  const nlohmann::json j = nlohmann::json::parse(mc.out);
  EXPECT_EQ(j.at("seed").get<std::uint64_t>(), 18446744073709551615ull);
  EXPECT_EQ(j.at("samples").get<std::uint64_t>(), 20u);

  const CliRun plus = run_bounded({"simulate", "--velocity", "+45", "--angle", "60", "--format",
                                   "json", "--no-cap"});
  ASSERT_EQ(plus.status, 0) << describe(plus);
  const CliRun plain = run_bounded({"simulate", "--velocity", "45", "--angle", "60", "--format",
                                    "json", "--no-cap"});
  ASSERT_EQ(plain.status, 0) << describe(plain);
  EXPECT_EQ(plus.out, plain.out);

  const CliRun seed32 = run_bounded({"fit", "hydrostat", "--data", kHydrostat, "--seed",
                                     "4294967295", "--out", "/dev/null", "--format", "json"});
  EXPECT_EQ(seed32.status, 0) << describe(seed32);
}

}  // namespace
