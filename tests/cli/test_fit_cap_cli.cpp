// Tests of `soilpen fit cap`: run the real binary with a small evaluation budget (the default
// calibration takes seconds; these runs take a fraction of one each), then check the record
// (keys, input hashes, bounds), reproducibility for a seed, that the printed [cap] table
// reproduces the recorded runs when pasted into the imitator TOML, and the exit codes for
// bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "soilpen/io/io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace soilpen::test;  // NOLINT(google-build-using-namespace)

namespace {

const fs::path kSoilToml = soilpen::default_data_dir() / "soils" / "dry_loose_sand.toml";
const fs::path kImitatorToml = soilpen::default_data_dir() / "imitators" / "trainer.toml";

/// `soilpen fit cap` with the small test budget, writing to `out`, plus `extra` arguments.
CliRun run_fit_cap(const fs::path& out, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"fit", "cap",           "--out", out.string(), "--global-evals",
                                   "40",  "--local-evals", "10"};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_cli(args);
}

json parse(const std::string& text, const std::string& what) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    ADD_FAILURE() << what << " is not JSON: " << e.what() << "\n" << text;
    return json::object();
  }
}

void expect_number_keys(const json& object, const std::vector<std::string>& keys,
                        const std::string& where) {
  for (const auto& key : keys) {
    ASSERT_TRUE(object.contains(key)) << where << " lacks '" << key << "'";
    EXPECT_TRUE(object[key].is_number()) << where << "." << key << " = " << object[key];
  }
}

/// The [cap] table printed in the text summary: from the "[cap]" line to the next blank line.
std::string printed_cap_table(const std::string& out) {
  const auto begin = out.find("\n[cap]\n");
  EXPECT_NE(begin, std::string::npos) << "no [cap] table in\n" << out;
  if (begin == std::string::npos) return "";
  const auto end = out.find("\n\n", begin + 1);
  return out.substr(begin + 1, end == std::string::npos ? std::string::npos : end - begin);
}

/// trainer.toml up to (not including) its [cap] table, which is its last table.
std::string imitator_without_cap() {
  const std::string text = slurp(kImitatorToml);
  const auto cap = text.find("\n[cap]\n");
  EXPECT_NE(cap, std::string::npos) << kImitatorToml << " has no [cap] table";
  return text.substr(0, cap + 1);
}

TEST(FitCapCli, WritesTheRecordWithItsProvenance) {
  const TempDir dir;
  const fs::path out = dir / "cap.json";
  const CliRun run = run_fit_cap(out, {"--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  ASSERT_TRUE(fs::exists(out)) << describe(run);
  const json record = parse(slurp(out), out.string());
  EXPECT_EQ(record, parse(run.out, "stdout")) << "--format json prints the record";

  for (const char* key :
       {"kind", "soilpen_version", "created_utc", "command", "provenance", "inputs", "law",
        "optimizer", "free_constants", "cap", "study_checks", "runs", "all_met"}) {
    ASSERT_TRUE(record.contains(key)) << "record lacks '" << key << "'";
  }
  EXPECT_EQ(record["kind"], "cap_calibration");
  EXPECT_EQ(record["soilpen_version"], SOILPEN_VERSION);
  EXPECT_TRUE(std::regex_match(record["created_utc"].get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")))
      << record["created_utc"];
  const std::string command = record["command"];
  EXPECT_EQ(command.rfind("soilpen fit cap --out ", 0), 0u) << command;
  EXPECT_NE(command.find("--global-evals 40 --local-evals 10 --format json"), std::string::npos)
      << command;
  EXPECT_NE(record["provenance"].get<std::string>().find("not a measurement"), std::string::npos);

  // The inputs: the defaults, with the hashes of their bytes.
  const json& inputs = record["inputs"];
  EXPECT_EQ(inputs["soil"]["path"], kSoilToml.string());
  EXPECT_EQ(inputs["imitator"]["path"], kImitatorToml.string());
  EXPECT_EQ(inputs["imitator"]["sha256"], soilpen::sha256_file(kImitatorToml));
  EXPECT_EQ(inputs["soil"]["sha256"], soilpen::sha256_file(kSoilToml));
  ASSERT_TRUE(inputs.contains("hydrostat")) << "the default soil has a hydrostat";
  const fs::path hydrostat = inputs["hydrostat"]["path"].get<std::string>();
  EXPECT_TRUE(fs::exists(hydrostat)) << hydrostat;
  EXPECT_EQ(inputs["hydrostat"]["sha256"], soilpen::sha256_file(hydrostat));

  expect_number_keys(record["law"],
                     {"static_Pa", "inertial_B", "linear_Pa_s_per_m", "density_kg_m3"}, "law");

  const json& opt = record["optimizer"];
  EXPECT_EQ(opt["global"], "GN_CRS2_LM");
  EXPECT_EQ(opt["local"], "LN_BOBYQA");
  EXPECT_EQ(opt["seed"], 20261213);
  EXPECT_EQ(opt["global_evaluations"], 40);
  EXPECT_EQ(opt["local_evaluations"], 10);
  ASSERT_TRUE(opt["evaluations"].is_number_integer()) << opt;
  EXPECT_GT(opt["evaluations"].get<int>(), 0);
  EXPECT_LE(opt["evaluations"].get<int>(), 50);
  EXPECT_TRUE(opt["result"].is_string()) << opt;
  expect_number_keys(opt, {"objective"}, "optimizer");

  // Free constants inside their bounds.
  const json& free = record["free_constants"];
  ASSERT_TRUE(free.is_array());
  EXPECT_EQ(free.size(), 8u);
  for (const json& c : free) {
    ASSERT_TRUE(c.contains("name") && c["name"].is_string()) << c;
    expect_number_keys(c, {"value", "lower", "upper"}, c["name"].get<std::string>());
    EXPECT_LT(c["lower"].get<double>(), c["upper"].get<double>()) << c;
    EXPECT_GE(c["value"].get<double>(), c["lower"].get<double>()) << c;
    EXPECT_LE(c["value"].get<double>(), c["upper"].get<double>()) << c;
  }
  EXPECT_EQ(free[0]["name"], "collapse_coefficient");
  EXPECT_EQ(free[0]["value"], record["cap"]["collapse_coefficient"]);

  // The cap: every [cap] key of the imitator TOML.
  const json& cap = record["cap"];
  expect_number_keys(cap,
                     {"face_diameter_mm", "cut_depth_mm", "collapse_coefficient",
                      "yield_stress_MPa", "tangent_modulus_MPa", "youngs_modulus_MPa",
                      "representative_plastic_strain", "cowper_symonds_D_per_s", "cowper_symonds_q",
                      "friction_body_cap", "energy_threshold_J", "stud_travel_threshold_mm"},
                     "cap");
  for (const char* key : {"zone_thickness_mm", "zone_diameter_mm", "zone_stroke_mm"}) {
    ASSERT_TRUE(cap.contains(key) && cap[key].is_array()) << cap;
    EXPECT_EQ(cap[key].size(), 3u) << key;
  }
  EXPECT_EQ(cap.size(), 15u) << cap;
  EXPECT_GT(cap["energy_threshold_J"].get<double>(), 0);

  // S1-S6, in order; "met" is a zero violation.
  const json& checks = record["study_checks"];
  ASSERT_EQ(checks.size(), 6u) << checks;
  bool all_met = true;
  for (std::size_t i = 0; i < checks.size(); ++i) {
    const json& c = checks[i];
    std::string id = "S";  // appended: GCC 12 warns falsely (-Wrestrict) on "S" + string
    id += std::to_string(i + 1);
    EXPECT_EQ(c["id"], id);
    EXPECT_TRUE(c["description"].is_string()) << c;
    expect_number_keys(c, {"value", "violation"}, c["id"].get<std::string>());
    ASSERT_TRUE(c["met"].is_boolean()) << c;
    EXPECT_EQ(c["met"].get<bool>(), c["violation"].get<double>() == 0) << c;
    all_met = all_met && c["met"].get<bool>();
  }
  EXPECT_EQ(record["all_met"], all_met);

  const json& runs = record["runs"];
  ASSERT_EQ(runs.size(), 4u) << runs;
  const double velocities[] = {35, 45, 52, 57};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    expect_number_keys(
        runs[i], {"velocity_mps", "crush_m", "complete_depth_m", "energy_J", "margin_J", "depth_m"},
        "runs");
    EXPECT_EQ(runs[i]["velocity_mps"].get<double>(), velocities[i]);
  }
}

TEST(FitCapCli, SameSeedSameFreeConstants) {
  const TempDir dir;
  const CliRun first = run_fit_cap(dir / "first.json", {"--seed", "7"});
  const CliRun second = run_fit_cap(dir / "second.json", {"--seed", "7"});
  ASSERT_EQ(first.status, 0) << describe(first);
  ASSERT_EQ(second.status, 0) << describe(second);
  const json a = parse(slurp(dir / "first.json"), "first record");
  const json b = parse(slurp(dir / "second.json"), "second record");
  EXPECT_EQ(a["optimizer"]["seed"], 7);
  EXPECT_EQ(a["free_constants"], b["free_constants"]);
  EXPECT_EQ(a["cap"], b["cap"]);
  EXPECT_EQ(a["study_checks"], b["study_checks"]);

  // The text summary: the checks, the runs, the table to paste and where the record went.
  for (const std::string fragment : {"free constants", "energy threshold", "study checks", "S1",
                                     "S6", "runs at 80 deg", "[cap]", "record: "}) {
    EXPECT_NE(first.out.find(fragment), std::string::npos) << "summary lacks '" << fragment << "'\n"
                                                           << first.out;
  }
  EXPECT_NE(first.out.find("record: " + (dir / "first.json").string()), std::string::npos)
      << first.out;
}

// The calibration is reproducible: a reduced-budget rerun (2 starts of 60 + 20 evaluations)
// reproduces its reference, tests/golden/cap_fit_reduced.json, written by the command in
// its "command" key (run from the source folder). Tolerance 1e-9 relative on every free
// constant, the objective and each start's objective: the fit is deterministic (the same
// build gives the same bits), while a run whose search path diverged (any change of the
// forward model's numerics, e.g. the derived law's B by 1e-6) ends elsewhere by 1e-2 or more
// (fits/README.md). When this fails after an intended change of the model's numerics: run
// tools/refit_cap --golden (regenerates this reference; the records and the shipped caps
// stay, and CapRecord.* checks that they still hold).
TEST(FitCapCli, ReducedBudgetRerunReproducesItsReference) {
  const fs::path source(SOILPEN_SOURCE_DIR);
  const json reference =
      parse(slurp(source / "tests" / "golden" / "cap_fit_reduced.json"), "cap_fit_reduced.json");
  for (const char* input : {"soil", "imitator", "hydrostat"}) {
    const json& in = reference["inputs"][input];
    EXPECT_EQ(in["sha256"], soilpen::sha256_file(source / in["path"].get<std::string>()))
        << input << " changed since the reference was written: regenerate it";
  }
  const TempDir dir;
  const fs::path out = dir / "cap.json";
  const CliRun run = run_cli(
      {"fit", "cap", "--imitator", (source / "data/imitators/trainer_assumed_cap.toml").string(),
       "--soil", (source / "data/soils/dry_loose_sand.toml").string(), "--global-evals", "60",
       "--local-evals", "20", "--starts", "2", "--out", out.string(), "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const json rerun = parse(slurp(out), out.string());
  EXPECT_EQ(reference["command"],
            "soilpen fit cap --imitator data/imitators/trainer_assumed_cap.toml --soil "
            "data/soils/dry_loose_sand.toml --global-evals 60 --local-evals 20 --starts 2 --out "
            "tests/golden/cap_fit_reduced.json");
  const auto near = [](const json& a, const json& b) {
    return std::abs(a.get<double>() - b.get<double>()) <= 1e-9 * std::abs(b.get<double>());
  };
  const json& ref_opt = reference["optimizer"];
  const json& opt = rerun["optimizer"];
  EXPECT_EQ(opt["best_seed"], ref_opt["best_seed"]);
  EXPECT_EQ(opt["evaluations"], ref_opt["evaluations"]);
  EXPECT_TRUE(near(opt["objective"], ref_opt["objective"]))
      << opt["objective"] << " vs " << ref_opt["objective"];
  ASSERT_EQ(opt["start_objectives"].size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(near(opt["start_objectives"][i], ref_opt["start_objectives"][i])) << i;
  }
  ASSERT_EQ(rerun["free_constants"].size(), reference["free_constants"].size());
  for (std::size_t i = 0; i < reference["free_constants"].size(); ++i) {
    const json& a = rerun["free_constants"][i];
    const json& b = reference["free_constants"][i];
    EXPECT_EQ(a["name"], b["name"]);
    EXPECT_TRUE(near(a["value"], b["value"]))
        << b["name"] << ": " << a["value"] << " vs " << b["value"];
  }
  EXPECT_TRUE(near(rerun["cap"]["energy_threshold_J"], reference["cap"]["energy_threshold_J"]));
}

TEST(FitCapCli, PastedCapTableReproducesTheRecordedRuns) {
  const TempDir dir;
  const fs::path out = dir / "cap.json";
  const CliRun fit = run_fit_cap(out);
  ASSERT_EQ(fit.status, 0) << describe(fit);
  const json record = parse(slurp(out), out.string());
  const fs::path pasted = dir / "pasted.toml";
  spit(pasted, imitator_without_cap() + printed_cap_table(fit.out));

  const CliRun sim = run_cli({"simulate", "--velocity", "35,45,52,57", "--angle", "80",
                              "--imitator", pasted.string(), "--format", "json"});
  ASSERT_EQ(sim.status, 0) << describe(sim) << "\n--- pasted:\n" << slurp(pasted);
  const json results = parse(sim.out, "simulate output");
  const json& runs = record["runs"];
  ASSERT_EQ(results.size(), runs.size()) << results;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const json& r = results[i];
    const json& expected = runs[i];
    EXPECT_DOUBLE_EQ(r["impact_velocity_mps"].get<double>(),
                     expected["velocity_mps"].get<double>());
    EXPECT_DOUBLE_EQ(r["energy_threshold_J"].get<double>(),
                     record["cap"]["energy_threshold_J"].get<double>());
    EXPECT_DOUBLE_EQ(r["cap_energy_J"].get<double>(), expected["energy_J"].get<double>());
    EXPECT_DOUBLE_EQ(r["cap_crush_m"].get<double>(), expected["crush_m"].get<double>());
    EXPECT_DOUBLE_EQ(r["margin_J"].get<double>(), expected["margin_J"].get<double>());
    EXPECT_DOUBLE_EQ(r["depth_m"].get<double>(), expected["depth_m"].get<double>());
  }
}

TEST(FitCapCli, MissingImitatorIsBadInput) {
  const TempDir dir;
  const fs::path out = dir / "cap.json";
  const CliRun run = run_fit_cap(out, {"--imitator", (dir / "no_such.toml").string()});
  EXPECT_EQ(run.status, 2) << describe(run);
  EXPECT_NE(run.err.find("soilpen: error: "), std::string::npos) << describe(run);
  EXPECT_NE(run.err.find("no_such.toml"), std::string::npos) << describe(run);
  EXPECT_FALSE(fs::exists(out));
}

TEST(FitCapCli, ImitatorWithoutCapIsBadInput) {
  const TempDir dir;
  const fs::path imitator = dir / "capless.toml";
  spit(imitator, imitator_without_cap());
  const CliRun run = run_fit_cap(dir / "cap.json", {"--imitator", imitator.string()});
  EXPECT_EQ(run.status, 2) << describe(run);
  EXPECT_NE(run.err.find("capless.toml"), std::string::npos) << describe(run);
  EXPECT_NE(run.err.find("[cap]"), std::string::npos) << describe(run);
}

TEST(FitCapCli, BadOptionsAreBadInput) {
  const TempDir dir;
  const CliRun no_folder = run_fit_cap(dir / "missing" / "cap.json");
  EXPECT_EQ(no_folder.status, 2) << describe(no_folder);
  EXPECT_NE(no_folder.err.find("--out"), std::string::npos) << describe(no_folder);
  const CliRun onto_folder = run_fit_cap(dir.path());
  EXPECT_EQ(onto_folder.status, 2) << describe(onto_folder);
  const CliRun no_global = run_fit_cap(dir / "cap.json", {"--global-evals", "0"});
  EXPECT_EQ(no_global.status, 2) << describe(no_global);
  EXPECT_NE(no_global.err.find("--global-evals"), std::string::npos) << describe(no_global);
  const CliRun negative_local = run_fit_cap(dir / "cap.json", {"--local-evals", "-1"});
  EXPECT_EQ(negative_local.status, 2) << describe(negative_local);
  const CliRun bad_seed = run_fit_cap(dir / "cap.json", {"--seed", "-3"});
  EXPECT_EQ(bad_seed.status, 2) << describe(bad_seed);
  const CliRun bad_format = run_fit_cap(dir / "cap.json", {"--format", "xml"});
  EXPECT_EQ(bad_format.status, 2) << describe(bad_format);
  for (const char* weight : {"-1", "nan", "inf"}) {
    const CliRun bad_weight = run_fit_cap(dir / "cap.json", {"--s1-weight", weight});
    EXPECT_EQ(bad_weight.status, 2) << describe(bad_weight);
    EXPECT_NE(bad_weight.err.find("--s1-weight"), std::string::npos) << describe(bad_weight);
  }
  for (const char* starts : {"0", "-2", "1001", "two"}) {
    const CliRun bad_starts = run_fit_cap(dir / "cap.json", {"--starts", starts});
    EXPECT_EQ(bad_starts.status, 2) << describe(bad_starts);
    EXPECT_NE(bad_starts.err.find("--starts"), std::string::npos) << describe(bad_starts);
  }
  EXPECT_FALSE(fs::exists(dir / "cap.json"));
}

TEST(FitCapCli, FitWithoutTargetIsBadInput) {
  const CliRun run = run_cli({"fit"});
  EXPECT_EQ(run.status, 2) << describe(run);
  EXPECT_NE(run.err.find("soilpen: error: fit needs a target"), std::string::npos) << describe(run);
  EXPECT_NE(run.err.find("cap"), std::string::npos) << describe(run);
  const CliRun unknown = run_cli({"fit", "nonsense"});
  EXPECT_EQ(unknown.status, 2) << describe(unknown);
  const CliRun help = run_cli({"fit", "cap", "--help"});
  EXPECT_EQ(help.status, 0) << describe(help);
  EXPECT_NE(help.out.find("--global-evals"), std::string::npos) << describe(help);
}

}  // namespace

namespace {

// `fit cap --check`: the study checks of the imitator's [cap] as given, nothing written. The
// default cap meets S3-S5 (tests/body/test_cap_study.cpp); every run's cap energy is below its
// massless-face ceiling; --out is refused with --check.
TEST(FitCapCli, CheckEvaluatesTheGivenCapWithoutWriting) {
  const CliRun run = run_cli({"fit", "cap", "--check", "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const json j = parse(run.out, "fit cap --check");
  EXPECT_EQ(j["kind"], "cap_study_checks");
  ASSERT_EQ(j["study_checks"].size(), 6u);
  for (const json& c : j["study_checks"]) {
    const std::string id = c["id"];
    if (id == "S3" || id == "S4" || id == "S5") {
      EXPECT_TRUE(c["met"].get<bool>()) << id;
    }
  }
  // S6 over its set of deeper cuts, beside the deepest cut's keys of before.
  EXPECT_EQ(j["weakened_extra_cut_mm"].get<double>(), 0.2);
  ASSERT_EQ(j["weakened_extra_cuts_mm"].size(), 4u);
  for (int k = 0; k < 4; ++k)  // 0.2 mm k / 4 in doubles: 0.15 reads 0.15000000000000002
    EXPECT_NEAR(j["weakened_extra_cuts_mm"][k].get<double>(), 0.05 * (k + 1), 1e-12) << k;
  ASSERT_EQ(j["weakened_margins_35_J"].size(), 4u);
  EXPECT_EQ(j["weakened_margins_35_J"][3], j["weakened_margin_35_J"]);
  EXPECT_EQ(j["study_checks"][5]["value"], j["weakened_least_gain_J"]);
  const double margin_35 = j["runs"][0]["margin_J"].get<double>();
  double least = 1e300;
  for (const json& m : j["weakened_margins_35_J"])
    least = std::min(least, m.get<double>() - margin_35);
  EXPECT_DOUBLE_EQ(j["weakened_least_gain_J"].get<double>(), least);
  const CliRun one = run_cli({"fit", "cap", "--check", "--s6-depths", "1", "--format", "json"});
  ASSERT_EQ(one.status, 0) << describe(one);
  const json k = parse(one.out, "fit cap --check --s6-depths 1");
  EXPECT_EQ(k["weakened_extra_cuts_mm"], json::parse("[0.2]"));
  EXPECT_DOUBLE_EQ(k["study_checks"][5]["value"].get<double>(),
                   j["weakened_margin_35_J"].get<double>() - margin_35);

  ASSERT_EQ(j["runs"].size(), 4u);
  for (const json& r : j["runs"]) {
    EXPECT_LE(r["energy_J"].get<double>(), r["ceiling_at_complete_J"].get<double>());
    EXPECT_GT(r["ceiling_face_speed_mps"].get<double>(), 0.0);
    EXPECT_LT(r["ceiling_face_speed_mps"].get<double>(), r["velocity_mps"].get<double>());
  }
  const CliRun text =
      run_cli({"fit", "cap", "--check", "--imitator",
               (soilpen::default_data_dir() / "imitators" / "trainer_cap_s1.toml").string()});
  ASSERT_EQ(text.status, 0) << describe(text);
  EXPECT_NE(text.out.find("4 of 6 met"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("massless-face ceiling"), std::string::npos) << text.out;

  const TempDir dir;
  const fs::path out = dir.path() / "never.json";
  const CliRun bad = run_cli({"fit", "cap", "--check", "--out", out.string()});
  EXPECT_EQ(bad.status, 2) << describe(bad);
  EXPECT_NE(bad.err.find("--out"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(out));
}

// `fit cap --pareto`: no record unless --out; with --out the front as JSON (kind
// cap_pareto_front, the search's figures, every point safe); bad search or handling options
// exit 2 naming the option; --pareto with --check is refused.
TEST(FitCapCli, ParetoWritesTheFrontOnlyWhereAsked) {
  const TempDir dir;
  const fs::path out = dir / "front.json";
  const CliRun run =
      run_cli({"fit", "cap", "--pareto", "--pareto-samples", "24", "--pareto-refinements", "1",
               "--pareto-local-evals", "10", "--out", out.string()});
  ASSERT_EQ(run.status, 0) << describe(run);
  EXPECT_NE(run.out.find("non-dominated caps"), std::string::npos) << run.out;
  const json front = parse(slurp(out), out.string());
  EXPECT_EQ(front["kind"], "cap_pareto_front");
  EXPECT_EQ(front["search"]["samples"], 24);
  EXPECT_EQ(front["criterion"], "cap_energy");
  ASSERT_FALSE(front["points"].empty());
  for (const json& p : front["points"]) EXPECT_GE(p["crush_onset_mps"].get<double>(), 5.0);
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"--pareto", "--pareto-samples", "0"},
        std::vector<std::string>{"--pareto", "--pareto-local-evals", "0"},
        std::vector<std::string>{"--handling-speed", "-1"},
        std::vector<std::string>{"--s6-depths", "0"},
        std::vector<std::string>{"--initiation-limit", "nan"}}) {
    std::vector<std::string> args{"fit", "cap", "--out", (dir / "x.json").string()};
    args.insert(args.end(), bad.begin(), bad.end());
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.status, 2) << bad[bad.size() - 2] << "\n" << describe(r);
    EXPECT_NE(r.err.find(bad[bad.size() - 2]), std::string::npos) << r.err;
  }
  const CliRun both = run_cli({"fit", "cap", "--pareto", "--check"});
  EXPECT_EQ(both.status, 2) << describe(both);
  EXPECT_FALSE(fs::exists(dir / "x.json"));
}

// A fit whose best cap violates the handling constraint fails rather than return it: no cap
// within the bounds has its crush onset at 1000 m/s (the default's is 7.72 m/s), so the fit
// exits 1 naming the constraint and writes no record.
TEST(FitCapCli, AFitThatFindsNoSafeCapFailsAndWritesNothing) {
  const TempDir dir;
  const fs::path out = dir / "cap.json";
  const CliRun run = run_cli({"fit", "cap", "--handling-speed", "1000", "--global-evals", "5",
                              "--local-evals", "0", "--out", out.string()});
  EXPECT_EQ(run.status, 1) << describe(run);
  EXPECT_NE(run.err.find("handling constraint"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
