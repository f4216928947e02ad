// `soilpen reliability` end to end on the default trainer spec: identical numbers for 1 and
// 2 threads, a run stopped midway and resumed from its checkpoint equal to an uninterrupted
// one, crude Monte Carlo against importance sampling, the 100/100 evidence figures, and bad
// specs and options with exit code 2. Sample counts are small (each sample is one cap solve).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace soilpen {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::describe;
using test::run_cli;

const std::string kSpec =
    (fs::path(SOILPEN_SOURCE_DIR) / "data/uncertainty/trainer_default.toml").string();

json run_json(std::vector<std::string> args) {
  args.insert(args.begin(), "reliability");
  args.insert(args.end(), {"--spec", kSpec, "--format", "json"});
  const test::CliRun run = run_cli(args);
  EXPECT_EQ(run.status, 0) << describe(run);
  EXPECT_EQ(run.err, "") << "no progress bar when stderr is not a terminal";
  return run.status == 0 ? json::parse(run.out) : json::object();
}

/// The numbers of a run, without what legitimately differs (threads, resume bookkeeping).
json numbers(json j) {
  for (const char* k : {"threads", "model_calls", "resumed_from", "checkpoint_warnings"})
    j.erase(k);
  return j;
}

TEST(ReliabilityCli, OneAndTwoThreadsGiveIdenticalJson) {
  for (const std::string method : {"mc", "is"}) {
    const json one = run_json({"--method", method, "--samples", "160", "--threads", "1"});
    const json two = run_json({"--method", method, "--samples", "160", "--threads", "2"});
    ASSERT_TRUE(one.contains("p_failure")) << method;
    EXPECT_EQ(numbers(one), numbers(two)) << method;
    EXPECT_EQ(one["model_calls"], two["model_calls"]);
    EXPECT_EQ(two["threads"], 2);
    for (const char* key : {"p_initiation", "p_failure", "ci_low", "ci_high", "cov", "model_calls",
                            "solver_failures", "seed", "threads"})
      EXPECT_TRUE(one.contains(key)) << method << " lacks " << key;
  }
}

TEST(ReliabilityCli, ResumedFromCheckpointEqualsUninterrupted) {
  const test::TempDir dir;
  for (const std::string method : {"mc", "is"}) {
    const std::string cp = (dir.path() / (method + ".json")).string();
    const json whole = run_json({"--method", method, "--samples", "200", "--seed", "7"});
    // Stopped at 80 samples (a sample limit midway), then resumed to 200.
    const json first =
        run_json({"--method", method, "--samples", "80", "--seed", "7", "--checkpoint", cp});
    ASSERT_TRUE(fs::exists(cp));
    EXPECT_EQ(first["samples"], 80);
    const json resumed =
        run_json({"--method", method, "--samples", "200", "--seed", "7", "--checkpoint", cp});
    EXPECT_EQ(resumed["resumed_from"], 80) << method;
    EXPECT_EQ(numbers(resumed), numbers(whole)) << method;
    // A checkpoint of another run is refused under --checkpoint-strict, naming the differing
    // key; without it the run starts over with a warning saying so.
    const test::CliRun strict =
        run_cli({"reliability", "--spec", kSpec, "--method", method, "--samples", "200", "--seed",
                 "8", "--checkpoint", cp, "--checkpoint-strict"});
    EXPECT_EQ(strict.status, 2) << describe(strict);
    EXPECT_NE(strict.err.find(cp), std::string::npos) << strict.err;
    EXPECT_NE(strict.err.find("seed"), std::string::npos) << strict.err;
    const test::CliRun other = run_cli({"reliability", "--spec", kSpec, "--method", method,
                                        "--samples", "40", "--seed", "8", "--checkpoint", cp});
    EXPECT_EQ(other.status, 0) << describe(other);
    EXPECT_NE(other.err.find(cp), std::string::npos) << other.err;
    EXPECT_NE(other.err.find("seed"), std::string::npos) << other.err;
    EXPECT_NE(other.out.find("starting over"), std::string::npos) << other.out;
  }
}

TEST(ReliabilityCli, CrudeMonteCarloAgreesWithImportanceSampling) {
  // The default spec (35 m/s) has P_f of order 0.4: both sampling methods apply. Agreement
  // within 3 combined standard errors. (FORM is not expected to agree here: the cap energy
  // has a plateau where the crush stops in a zone, so g is far from linear.)
  const json mc = run_json({"--method", "mc", "--samples", "600", "--threads", "2"});
  const json is = run_json({"--method", "is", "--samples", "400", "--threads", "2"});
  const double pm = mc["p_failure"], pi = is["p_failure"];
  const double sm = pm * mc["cov"].get<double>(), si = pi * is["cov"].get<double>();
  EXPECT_NEAR(pm, pi, 3 * std::hypot(sm, si));
  EXPECT_GT(pm, 0.05);
  EXPECT_LT(pm, 0.95);
}

TEST(ReliabilityCli, EvidenceFiguresOfTheHundredOfHundredRecord) {
  const json j = run_json({"--method", "form", "--evidence", "100/100", "--prior-weight", "0"});
  ASSERT_TRUE(j.contains("evidence"));
  const json& e = j["evidence"];
  EXPECT_NEAR(e["reliability_lower_bound"].get<double>(), 0.97049, 5e-6);
  EXPECT_NEAR(e["posterior_lower_bound"].get<double>(), 0.97077, 5e-6);  // Beta(101, 1)
  const double pf = j["p_failure"];
  EXPECT_NEAR(e["record_probability"].get<double>(), std::pow(1 - pf, 100), 1e-12);
  EXPECT_EQ(e["contradicts_model"], std::pow(1 - pf, 100) < 0.05);
  ASSERT_TRUE(j.contains("beta"));
  ASSERT_TRUE(j.contains("design_point"));
  ASSERT_TRUE(j.contains("importance"));
  double sum = 0;
  for (const auto& [k, v] : j["importance"].items()) sum += v.get<double>();
  EXPECT_NEAR(sum, 1.0, 1e-12);  // squared direction cosines
}

TEST(ReliabilityCli, FormWarnsAboutTheKinkAt45mps) {
  // At 45 m/s HL-RF converges to a local design point, beta = 6.53, on a smooth stretch of
  // g while crude MC finds P_f of a few 1e-3 behind kinks (README): the design-point search
  // finds a failure point nearer (beta 2.70, HL-RF's result kept under form_local, with a
  // warning), and the check finds a kink nearer than it (on the ray to the searched point,
  // |u| = 1.79, g = 8.6 J). (Re-derived for the default cap of
  // fits/cap_trainer_s2s6_monotone.json, 2026-12-18; with the previous default,
  // fits/cap_trainer_s2s6_safe.json, HL-RF gave 5.31 and the search 2.17; with
  // fits/cap_trainer.json 3.62 and 2.13.)
  const std::string spec =
      (fs::path(SOILPEN_SOURCE_DIR) / "data/uncertainty/trainer_45mps.toml").string();
  const test::CliRun run = run_cli(
      {"reliability", "--spec", spec, "--method", "form", "--threads", "2", "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const json j = json::parse(run.out);
  EXPECT_NEAR(j["form_local"]["beta"].get<double>(), 6.53, 0.01);
  EXPECT_TRUE(j["design_point_search"]["moved"].get<bool>());
  const double beta = j["beta"].get<double>();
  EXPECT_LT(beta, 3.0);  // well inside HL-RF's local beta
  EXPECT_GT(beta, 1.0);
  EXPECT_LE(j["g_at_design_point_J"].get<double>(), 0);
  EXPECT_NEAR(j["p_failure"].get<double>(), 0.5 * std::erfc(beta / std::sqrt(2.0)), 1e-12);
  EXPECT_FALSE(j["form_check"]["smooth"].get<bool>());
  ASSERT_GE(j["warnings"].size(), 2u);
  EXPECT_NE(j["warnings"][0].get<std::string>().find("local design point"), std::string::npos);
  EXPECT_NE(j["warnings"][1].get<std::string>().find("not reliable"), std::string::npos);
  // A kink (a slope jump while g is still well above 0) nearer than the design point.
  bool kink = false;
  for (const json& f : j["form_check"]["findings"])
    kink |= f["kind"] == "slope_jump" && f["radius_u"].get<double>() < beta &&
            f["g_J"].get<double>() > 1;
  EXPECT_TRUE(kink) << j["form_check"].dump();
  // FORM's calls (2d + 1 per gradient) plus the search's and the check's.
  EXPECT_GT(j["model_calls"].get<std::uint64_t>(),
            j["form_check"]["model_calls"].get<std::uint64_t>() +
                j["design_point_search"]["model_calls"].get<std::uint64_t>() + 23);
  // --local-form: HL-RF's point alone, as before the search.
  const test::CliRun local = run_cli({"reliability", "--spec", spec, "--method", "form",
                                      "--local-form", "--threads", "2", "--format", "json"});
  ASSERT_EQ(local.status, 0) << describe(local);
  const json l = json::parse(local.out);
  EXPECT_NEAR(l["beta"].get<double>(), 6.53, 0.01);
  EXPECT_FALSE(l.contains("design_point_search"));
  EXPECT_FALSE(l.contains("form_local"));
}

TEST(ReliabilityCli, BadSpecsAndOptionsExitTwoNamingFileAndKey) {
  const std::string text = test::slurp(kSpec);
  const test::TempDir dir;
  struct Case {
    std::string from, to, key;
  };
  const std::vector<Case> cases = {
      {"[input.friction_soil]", "[input.soil_friction]", "input.soil_friction"},
      {"sd = 0.03", "sd = -0.03", "input.zone_thickness_scale.sd"},
      {"lower = 0.10\nupper = 0.20", "lower = 0.20\nupper = 0.10", "input.friction_body_cap.upper"},
  };
  for (const Case& c : cases) {
    const fs::path file = dir.path() / "trainer.toml";
    test::spit(file, test::replace(text, c.from, c.to));
    const test::CliRun run = run_cli({"reliability", "--spec", file.string(), "--method", "form"});
    EXPECT_EQ(run.status, 2) << describe(run);
    EXPECT_NE(run.err.find(file.string()), std::string::npos) << run.err;
    EXPECT_NE(run.err.find(c.key), std::string::npos) << run.err;
  }
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--method", "mcmc"},
                                              {"--evidence", "101/100"},
                                              {"--evidence", "all"},
                                              {"--threads", "0"},
                                              {"--method", "form", "--checkpoint", "x"}}) {
    std::vector<std::string> args{"reliability", "--spec", kSpec};
    args.insert(args.end(), bad.begin(), bad.end());
    const test::CliRun run = run_cli(args);
    EXPECT_EQ(run.status, 2) << describe(run);
    EXPECT_NE(run.err.find(bad.front()), std::string::npos) << run.err;
  }
}

TEST(ReliabilityCli, TableWithSpecAddsTheInitiationProbability) {
  const test::CliRun run = run_cli({"table", "--spec", kSpec, "--angles", "80", "--spec-samples",
                                    "60", "--threads", "2", "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const json rows = json::parse(run.out);
  ASSERT_EQ(rows.size(), 4u);  // four charges at one angle
  for (const json& r : rows) {
    const double p = r["p_initiation"];
    EXPECT_LE(r["p_initiation_ci_low"].get<double>(), p);
    EXPECT_GE(r["p_initiation_ci_high"].get<double>(), p);
    EXPECT_EQ(r["spec_samples"], 60);
  }
  // The 35 m/s charge sits at the calibrated threshold: P(initiation) well inside (0, 1).
  // From 45 m/s the nominal margin is 3.6-4.2 J (7.5 sd of the threshold's scatter), but the
  // other inputs move g through kinks: crude MC gives P(no initiation) = 0.0065 (95 % CI
  // 0.0035-0.011; 2000 samples, seed 1) at 45 m/s. Of 60 samples 0.4 are expected to fail;
  // at most 3 (P(initiation) >= 0.95) fails with probability 0.07 % for that P_f, and
  // passes with probability 14 % for a cap with P_f = 0.1, 2 % for 0.15 (binomial).
  // (Measured with this seed: 59, 60, 60 of 60 initiate at 45, 52, 57 m/s.)
  EXPECT_GT(rows[0]["p_initiation"].get<double>(), 0.2);
  EXPECT_LT(rows[0]["p_initiation"].get<double>(), 0.95);
  for (int i = 1; i < 4; ++i) EXPECT_GE(rows[i]["p_initiation"].get<double>(), 0.95) << i;
  const test::CliRun csv = run_cli(
      {"table", "--spec", kSpec, "--angles", "80", "--spec-samples", "20", "--format", "csv"});
  ASSERT_EQ(csv.status, 0) << describe(csv);
  EXPECT_NE(csv.out.substr(0, csv.out.find('\n')).find(",p_initiation"), std::string::npos);
}

}  // namespace
}  // namespace soilpen
