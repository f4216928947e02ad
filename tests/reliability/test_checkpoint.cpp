// Checkpoints of the sampling methods (checkpoint.hpp), on a linear limit state with a known
// answer: a resume of the same run continues bit for bit; a checkpoint of another run (an
// input file, the program or an option changed) or with edited content starts over with a
// warning, or is refused under `strict`; malformed tallies (wrong types, negative or 2^64
// counts, failures > samples, off the batch structure, non-finite sums) are InputErrors
// naming the file and the key; a checkpoint holding more samples than asked for is reported
// as it is, with a warning; a link, a FIFO or an input file is refused as a checkpoint. End
// to end: a resume after the imitator file changed starts over and gives the new model's
// number, not a mix.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "soilpen/errors.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/reliability/checkpoint.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "test_support.hpp"

namespace soilpen {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

// g = 1.2 - (u0 + u1)/sqrt(2): P_f = Phi(-1.2) = 0.115, so a batch of 64 holds failures.
double g(std::span<const double> u) {
  return 1.2 - (u[0] + u[1]) / std::sqrt(2.0);
}

constexpr int kD = 2;

MonteCarloOptions mc(std::uint64_t max_samples) {
  MonteCarloOptions o;
  o.seed = 11;
  o.batch = 64;
  o.max_samples = max_samples;
  return o;
}

CheckpointOptions checkpoint(const fs::path& file) {
  CheckpointOptions c;
  c.file = file;
  c.identity = {{"spec_sha256", "a"}, {"imitator_sha256", "b"}, {"program", "p"}};
  return c;
}

// A run of `o` through the checkpoint `c`: load, run, save after each batch.
MonteCarloResult run(const CheckpointOptions& c, const MonteCarloOptions& o,
                     std::vector<std::string>* warnings = nullptr) {
  const ThreadEvaluator ev(1);
  const Resume<MonteCarloState> r = load_checkpoint(c, o, kD);
  if (warnings) *warnings = r.warnings;
  return crude_monte_carlo(kD, g, ev, o, r.state ? &*r.state : nullptr,
                           [&](const MonteCarloState& s) { save_checkpoint(c, o, kD, s); });
}

json read(const fs::path& f) {
  return json::parse(test::slurp(f));
}

// The checkpoint with `edit` applied and its checksum made to match again: only the
// consistency checks stand between such a file and the result.
void edit_resealed(const fs::path& f, const std::function<void(json&)>& edit) {
  json j = read(f);
  edit(j);
  // Resealed only when the edit left every part (an erased key stays erased).
  if (j.contains("format") && j.contains("identity") && j.contains("state") &&
      j.contains("content_sha256")) {
    const json content = {
        {"format", j["format"]}, {"identity", j["identity"]}, {"state", j["state"]}};
    j["content_sha256"] = sha256_hex(content.dump());
  }
  test::spit(f, j.dump(1));
}

void expect_input_error(const std::function<void()>& call, const fs::path& file,
                        const std::string& key, const std::string& fragment = "") {
  try {
    call();
    ADD_FAILURE() << "no InputError for " << key;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.key(), key) << e.what();
    if (!fragment.empty()) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

TEST(Checkpoint, ResumeOfTheSameRunContinuesBitForBit) {
  const test::TempDir dir;
  const CheckpointOptions c = checkpoint(dir / "cp.json");
  const ThreadEvaluator ev(1);
  const MonteCarloResult whole = crude_monte_carlo(kD, g, ev, mc(320));
  // Stopped at 100 (a short last batch), resumed to 320.
  EXPECT_EQ(run(c, mc(100)).state.samples, 100u);
  std::vector<std::string> warnings;
  const MonteCarloResult resumed = run(c, mc(320), &warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(resumed.model_calls, 220u);
  EXPECT_EQ(resumed.state.failures, whole.state.failures);
  EXPECT_EQ(resumed.p_failure, whole.p_failure);
  // The short batch is made up to the batch structure: 100 -> 128 -> 192 ... 320.
  EXPECT_EQ(read(c.file)["state"]["samples"], 320);
  EXPECT_NO_THROW(load_checkpoint(c, mc(320), kD));
}

TEST(Checkpoint, AnotherRunStartsOverWithAWarningOrIsRefusedWhenStrict) {
  const test::TempDir dir;
  const ThreadEvaluator ev(1);
  const MonteCarloResult fresh = crude_monte_carlo(kD, g, ev, mc(192));
  struct Case {
    const char* what;
    std::function<void(CheckpointOptions&, MonteCarloOptions&)> change;
  };
  const std::vector<Case> cases = {
      {"imitator_sha256",
       [](CheckpointOptions& c, MonteCarloOptions&) { c.identity[1].second += "-changed"; }},
      {"spec_sha256",
       [](CheckpointOptions& c, MonteCarloOptions&) { c.identity[0].second += "-changed"; }},
      {"program",
       [](CheckpointOptions& c, MonteCarloOptions&) { c.identity[2].second += "-rebuilt"; }},
      {"soil_sha256", [](CheckpointOptions& c,
                         MonteCarloOptions&) { c.identity.emplace_back("soil_sha256", "s"); }},
      {"seed", [](CheckpointOptions&, MonteCarloOptions& o) { o.seed = 12; }},
      {"batch", [](CheckpointOptions&, MonteCarloOptions& o) { o.batch = 32; }},
      {"confidence", [](CheckpointOptions&, MonteCarloOptions& o) { o.confidence = 0.9; }},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.what);
    const CheckpointOptions base = checkpoint(dir / (std::string(k.what) + ".json"));
    run(base, mc(128));
    CheckpointOptions c = base;
    MonteCarloOptions o = mc(192);
    k.change(c, o);
    c.strict = true;
    const std::string before = test::slurp(c.file);
    expect_input_error([&] { load_checkpoint(c, o, kD); }, c.file, "", k.what);
    EXPECT_EQ(test::slurp(c.file), before) << "a refused checkpoint is left as it was";
    c.strict = false;
    std::vector<std::string> warnings;
    const MonteCarloResult r = run(c, o, &warnings);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find(k.what), std::string::npos) << warnings[0];
    EXPECT_NE(warnings[0].find(c.file.string()), std::string::npos) << warnings[0];
    EXPECT_EQ(r.model_calls, 192u) << "started over";
    const std::string what = k.what;
    if (what != "seed" && what != "batch" && what != "confidence") {
      EXPECT_EQ(r.state.failures, fresh.state.failures);
    }
  }
}

TEST(Checkpoint, EditedContentOrTheOldFormatStartsOver) {
  const test::TempDir dir;
  const CheckpointOptions c = checkpoint(dir / "cp.json");
  // Edits that keep the tallies consistent: only the checksum tells.
  const std::vector<std::function<void(json&)>> edits = {
      [](json& j) { j["state"]["failures"] = j["state"]["failures"].get<int>() + 1; },
      [](json& j) { j["state"]["failures"] = j["state"]["failures"].get<int>() - 1; },
      [](json& j) { j["identity"]["program"] = "p2"; },
      [](json& j) { j["content_sha256"] = std::string(64, '0'); },
      [](json& j) { j["format"] = "soilpen-reliability-checkpoint-1"; },
  };
  for (std::size_t i = 0; i < edits.size(); ++i) {
    SCOPED_TRACE(i);
    run(c, mc(128));
    json j = read(c.file);
    edits[i](j);
    test::spit(c.file, j.dump(1));
    CheckpointOptions strict = c;
    strict.strict = true;
    expect_input_error([&] { load_checkpoint(strict, mc(192), kD); }, c.file, "");
    std::vector<std::string> warnings;
    EXPECT_EQ(run(c, mc(192), &warnings).model_calls, 192u);
    EXPECT_EQ(warnings.size(), 1u);
    fs::remove(c.file);
  }
}

TEST(Checkpoint, MalformedTalliesAreInputErrorsNamingTheKey) {
  const test::TempDir dir;
  const CheckpointOptions c = checkpoint(dir / "cp.json");
  struct Case {
    const char* key;
    std::function<void(json&)> edit;
  };
  const std::vector<Case> cases = {
      {"state.samples", [](json& j) { j["state"]["samples"] = 129; }},  // off the batches
      {"state.samples", [](json& j) { j["state"]["samples"] = -128; }},
      {"state.samples",
       [](json& j) { j["state"]["samples"] = json::parse("18446744073709551616"); }},
      {"state.samples", [](json& j) { j["state"]["samples"] = "128"; }},
      {"state.samples", [](json& j) { j["state"]["samples"] = 128.5; }},
      {"state.samples", [](json& j) { j["state"].erase("samples"); }},
      {"state.samples", [](json& j) { j["state"]["samples"] = 0; }},
      {"state.samples", [](json& j) { j["state"]["samples"] = 192; }},  // > max_samples
      {"state.max_samples", [](json& j) { j["state"]["max_samples"] = nullptr; }},
      {"state.failures", [](json& j) { j["state"]["failures"] = 129; }},
      {"state.failures", [](json& j) { j["state"]["failures"] = -1; }},
      {"state.failures", [](json& j) { j["state"]["failures"] = std::uint64_t{1} << 60; }},
      {"state.solver_failures", [](json& j) { j["state"]["solver_failures"] = 3; }},
      {"state.solver_failures[0].index",
       [](json& j) {
         j["state"]["solver_failures"] =
             json::parse(R"([{"index": 500, "u": [0, 0], "message": "x"}])");
       }},
      {"state.solver_failures[0].u",
       [](json& j) {
         j["state"]["solver_failures"] = json::parse(R"([{"index": 5, "u": [0], "message": "x"}])");
       }},
      {"state.solver_failures[1].index",
       [](json& j) {
         j["state"]["solver_failures"] = json::parse(
             R"([{"index": 5, "u": [0, 0], "message": "x"}, {"index": 5, "u": [0, 0], "message": "x"}])");
       }},
      {"identity.program", [](json& j) { j["identity"]["program"] = 3; }},
      {"state", [](json& j) { j.erase("state"); }},
      {"content_sha256", [](json& j) { j.erase("content_sha256"); }},
      {"format", [](json& j) { j["format"] = "something else"; }},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.key);
    run(c, mc(128));
    edit_resealed(c.file, k.edit);
    for (const bool strict : {false, true}) {
      CheckpointOptions o = c;
      o.strict = strict;
      expect_input_error([&] { load_checkpoint(o, mc(192), kD); }, c.file, k.key);
    }
    fs::remove(c.file);
  }
  test::spit(c.file, "{\"format\": ");  // not JSON
  expect_input_error([&] { load_checkpoint(c, mc(192), kD); }, c.file, "", "JSON");
}

TEST(Checkpoint, ImportanceSamplingSumsAreChecked) {
  const test::TempDir dir;
  const CheckpointOptions c = checkpoint(dir / "is.json");
  ImportanceOptions o;
  o.seed = 3;
  o.batch = 64;
  o.max_samples = 128;
  const std::vector<double> centre = {0.85, 0.85};
  const ThreadEvaluator ev(1);
  auto run_is = [&](const ImportanceOptions& opt) {
    const Resume<ImportanceState> r = load_checkpoint(c, opt, kD, centre);
    return importance_sampling(
        kD, g, ev, centre, opt, r.state ? &*r.state : nullptr,
        [&](const ImportanceState& s) { save_checkpoint(c, opt, kD, centre, s); });
  };
  ImportanceOptions longer = o;
  longer.max_samples = 256;
  const ImportanceResult whole = importance_sampling(kD, g, ev, centre, longer);
  run_is(o);
  EXPECT_EQ(run_is(longer).p_failure, whole.p_failure);
  const std::vector<std::pair<const char*, std::function<void(json&)>>> cases = {
      {"state.sum_w", [](json& j) { j["state"]["sum_w"] = nullptr; }},  // a NaN is written as null
      {"state.sum_w", [](json& j) { j["state"]["sum_w"] = -1.0; }},
      {"state.sum_w2",
       [](json& j) { j["state"]["sum_w2"] = j["state"]["sum_w2"].get<double>() / 1e6; }},
      {"state.hits", [](json& j) { j["state"]["hits"] = 300; }},
      {"state.sum_w", [](json& j) { j["state"]["hits"] = 0; }},
  };
  for (const auto& [key, edit] : cases) {
    SCOPED_TRACE(key);
    fs::remove(c.file);
    run_is(o);
    edit_resealed(c.file, edit);
    expect_input_error([&] { load_checkpoint(c, longer, kD, centre); }, c.file, key);
  }
  // Another centre (the design point moved): another run.
  fs::remove(c.file);
  run_is(o);
  const std::vector<double> moved = {0.9, 0.8};
  EXPECT_EQ(load_checkpoint(c, longer, kD, moved).warnings.size(), 1u);
}

TEST(Checkpoint, MoreSamplesHeldThanAskedForIsReportedAsItIs) {
  const test::TempDir dir;
  const CheckpointOptions c = checkpoint(dir / "cp.json");
  const MonteCarloResult held = run(c, mc(256));
  const Resume<MonteCarloState> r = load_checkpoint(c, mc(100), kD);
  EXPECT_TRUE(r.holds_more_than_asked);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("256"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[0].find("100"), std::string::npos) << r.warnings[0];
  const MonteCarloResult again = run(c, mc(100));
  EXPECT_EQ(again.model_calls, 0u);
  EXPECT_EQ(again.state.samples, 256u);
  EXPECT_EQ(again.p_failure, held.p_failure);
  EXPECT_FALSE(load_checkpoint(c, mc(256), kD).holds_more_than_asked);
}

TEST(Checkpoint, OnlyARegularFileThatIsNoInputIsACheckpoint) {
  const test::TempDir dir;
  const fs::path fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_input_error([&] { load_checkpoint(checkpoint(fifo), mc(64), kD); }, fifo, "");
  const fs::path to_zero = dir / "zero.json";
  fs::create_symlink("/dev/zero", to_zero);
  expect_input_error([&] { load_checkpoint(checkpoint(to_zero), mc(64), kD); }, to_zero, "");
  const fs::path folder = dir / "folder";
  fs::create_directory(folder);
  expect_input_error([&] { load_checkpoint(checkpoint(folder), mc(64), kD); }, folder, "");
  const fs::path input = dir / "spec.toml";
  test::spit(input, "name = 'x'\n");
  CheckpointOptions c = checkpoint(input);
  c.inputs = {input};
  expect_input_error([&] { load_checkpoint(c, mc(64), kD); }, input, "", "input");
  EXPECT_EQ(test::slurp(input), "name = 'x'\n");
}

// End to end on copies of the trainer's files: a checkpoint written with one imitator and
// resumed after the imitator file changed starts over (exit 0, a warning naming the file and
// imitator_sha256) and gives what the new imitator gives alone; --checkpoint-strict refuses
// (exit 2). The JSON says when the checkpoint holds more samples than asked for.
TEST(Checkpoint, CliResumeAfterTheImitatorChangedStartsOver) {
  const test::TempDir dir;
  const fs::path data = fs::path(SOILPEN_SOURCE_DIR) / "data";
  std::string spec = test::slurp(data / "uncertainty/trainer_default.toml");
  const fs::path spec_file = dir / "spec.toml", imitator = dir / "imitator.toml";
  std::string soil_name, imitator_name;
  {
    // Point the spec at copies of its soil and imitator (and the soil's hydrostat).
    for (const std::string& key : {std::string("soil"), std::string("imitator")}) {
      const auto at = spec.find("\n" + key + " = \"");
      ASSERT_NE(at, std::string::npos) << key;
      const auto open = spec.find('"', at) + 1, close = spec.find('"', open);
      const fs::path original =
          fs::weakly_canonical(data / "uncertainty" / spec.substr(open, close - open));
      const fs::path copy = key == "soil" ? dir / "soil.toml" : imitator;
      fs::copy_file(original, copy);
      spec.replace(open, close - open, copy.filename().string());
      if (key == "soil") {
        for (const auto& e : fs::directory_iterator(original.parent_path()))
          if (e.path().extension() == ".csv") fs::copy_file(e.path(), dir / e.path().filename());
      }
    }
    test::spit(spec_file, spec);
  }
  const fs::path cp = dir / "cp.json";
  auto rel = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"reliability", "--spec", spec_file.string(), "--samples", "48",
                                     "--seed",      "5",      "--format",         "json"};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::run_cli(args);
  };
  const test::CliRun first = rel({"--checkpoint", cp.string()});
  ASSERT_EQ(first.status, 0) << test::describe(first);
  // A heavier body: the same spec, another model.
  std::string body = test::slurp(imitator);
  const auto mass = body.find("mass_kg");
  ASSERT_NE(mass, std::string::npos);
  const auto eq = body.find('=', mass), end = body.find('\n', eq);
  const double m = std::stod(body.substr(eq + 1, end - eq - 1));
  body.replace(eq + 1, end - eq - 1, " " + std::to_string(1.5 * m));
  test::spit(imitator, body);
  const test::CliRun strict = rel({"--checkpoint", cp.string(), "--checkpoint-strict"});
  EXPECT_EQ(strict.status, 2) << test::describe(strict);
  EXPECT_NE(strict.err.find(cp.string()), std::string::npos) << strict.err;
  EXPECT_NE(strict.err.find("imitator_sha256"), std::string::npos) << strict.err;
  const test::CliRun resumed = rel({"--checkpoint", cp.string()});
  ASSERT_EQ(resumed.status, 0) << test::describe(resumed);
  EXPECT_NE(resumed.err.find("imitator_sha256"), std::string::npos) << resumed.err;
  EXPECT_NE(resumed.err.find(cp.string()), std::string::npos) << resumed.err;
  const test::CliRun alone = rel({});
  ASSERT_EQ(alone.status, 0) << test::describe(alone);
  const json r = json::parse(resumed.out), a = json::parse(alone.out);
  EXPECT_EQ(r["resumed_from"], 0);
  EXPECT_EQ(r["p_failure"], a["p_failure"]);
  EXPECT_EQ(r["failures"], a["failures"]);
  EXPECT_EQ(r["checkpoint_warnings"].size(), 1u);
  // Asking for fewer samples than the checkpoint holds.
  const test::CliRun fewer =
      test::run_cli({"reliability", "--spec", spec_file.string(), "--samples", "16", "--seed", "5",
                     "--format", "json", "--checkpoint", cp.string()});
  ASSERT_EQ(fewer.status, 0) << test::describe(fewer);
  const json f = json::parse(fewer.out);
  EXPECT_EQ(f["samples"], 48);
  EXPECT_EQ(f["samples_requested"], 16);
  EXPECT_EQ(f["p_failure"], a["p_failure"]);
  EXPECT_NE(fewer.err.find("48"), std::string::npos) << fewer.err;
}

}  // namespace
}  // namespace soilpen
