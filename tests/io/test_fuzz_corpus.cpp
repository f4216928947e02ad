// The fuzzers' saved inputs as regression tests: every file under tests/fuzz/corpus/<target>/
// (seeds) and tests/fuzz/regressions/<target>/ (inputs that once crashed a reader, kept with
// the fix) goes through the reader of its target in the ordinary build, which must return
// or throw InputError naming the file, never anything else (tools/fuzz runs the same readers
// under libFuzzer with ASan and UBSan). Seeds that are real data must read cleanly; the
// seeds of a known bad class (toml_deep_*: nesting beyond the bound) must be refused.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include "soilpen/body/imitator.hpp"
#include "soilpen/fitting/observations.hpp"
#include "soilpen/flight/ballistics.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/young.hpp"
#include "soilpen/reliability/uncertainty.hpp"
#include "soilpen/soil/hydrostat.hpp"
#include "soilpen/soil/soil.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kFuzz = fs::path(SOILPEN_SOURCE_DIR) / "tests" / "fuzz";

using Reader = std::function<void(const fs::path&)>;

const std::map<std::string, Reader>& readers() {
  static const std::map<std::string, Reader> r = {
      {"fuzz_read_soil", [](const fs::path& p) { (void)soilpen::read_soil(p); }},
      {"fuzz_read_imitator", [](const fs::path& p) { (void)soilpen::read_imitator(p); }},
      {"fuzz_read_charges", [](const fs::path& p) { (void)soilpen::read_charges(p); }},
      {"fuzz_read_young", [](const fs::path& p) { (void)soilpen::read_young_s_numbers(p); }},
      {"fuzz_read_csv",
       [](const fs::path& p) {
         (void)soilpen::read_csv(p, {"t_s", "force_N"});
       }},
      {"fuzz_read_uncertainty_spec",
       [](const fs::path& p) { (void)soilpen::read_uncertainty_spec(p); }},
      {"fuzz_read_hydrostat_csv", [](const fs::path& p) { (void)soilpen::read_hydrostat_csv(p); }},
      {"fuzz_read_observations", [](const fs::path& p) { (void)soilpen::read_observations(p); }},
      {"fuzz_read_force_history", [](const fs::path& p) { (void)soilpen::read_force_history(p); }},
      {"fuzz_read_shot_history", [](const fs::path& p) { (void)soilpen::read_shot_history(p); }},
  };
  return r;
}

// Seeds of a class of bad input that must be refused (they start the fuzzer where a reader
// once broke): TOML nested far beyond the bound (toml_deep_*), which overflowed the stack.
bool refused_seed(const fs::path& p) {
  return p.filename().string().rfind("toml_deep_", 0) == 0;
}

// Runs every input of `kind` (corpus or regressions); returns how many were read.
int run_inputs(const std::string& kind, int* accepted) {
  int count = 0;
  const fs::path base = kFuzz / kind;
  if (!fs::is_directory(base)) return 0;
  for (const auto& dir : fs::directory_iterator(base)) {
    const std::string target = dir.path().filename().string();
    const auto it = readers().find(target);
    EXPECT_NE(it, readers().end()) << "no reader for " << dir.path();
    if (it == readers().end()) continue;
    for (const auto& entry : fs::directory_iterator(dir.path())) {
      // As in fuzz/fuzz_support.hpp: the input beside a valid hydrostat h.csv.
      const soilpen::test::TempDir tmp;
      soilpen::test::spit(tmp / "h.csv", "ln_volume_ratio,pressure_MPa\n0,0\n-0.1,1.0\n-0.2,3.0\n");
      const fs::path input = tmp / entry.path().filename().string();
      fs::copy_file(entry.path(), input);
      try {
        it->second(input);
        EXPECT_FALSE(refused_seed(entry.path())) << entry.path() << ": accepted";
        ++*accepted;
      } catch (const soilpen::InputError& e) {
        EXPECT_EQ(e.file(), input.string()) << entry.path() << ": " << e.what();
        std::printf("%s: InputError: %s\n", entry.path().c_str(), e.what());
      } catch (const std::exception& e) {
        ADD_FAILURE() << entry.path() << ": not an InputError: " << e.what();
      }
      ++count;
    }
  }
  return count;
}

TEST(FuzzCorpus, SeedsReadCleanly) {
  int accepted = 0, refused = 0;
  const int n = run_inputs("corpus", &accepted);
  for (const auto& dir : fs::directory_iterator(kFuzz / "corpus"))
    for (const auto& entry : fs::directory_iterator(dir.path()))
      refused += refused_seed(entry.path());
  EXPECT_GE(n, 6);
  EXPECT_GE(refused, 20) << "the deep-nesting seeds of the five TOML targets";
  EXPECT_EQ(accepted, n - refused) << "every other seed is a valid input";
}

// Every libFuzzer target (fuzz/fuzz_*.cpp) has its reader here and a non-empty seed corpus,
// so that a new target cannot go without the corpus tools/fuzz starts from.
TEST(FuzzCorpus, EveryTargetHasAReaderAndSeeds) {
  int targets = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(SOILPEN_SOURCE_DIR) / "fuzz")) {
    const fs::path& p = entry.path();
    if (p.extension() != ".cpp" || p.stem().string().rfind("fuzz_", 0) != 0) continue;
    ++targets;
    const std::string target = p.stem().string();
    EXPECT_TRUE(readers().count(target)) << "no reader in this test for " << target;
    const fs::path seeds = kFuzz / "corpus" / target;
    EXPECT_TRUE(fs::is_directory(seeds) && !fs::is_empty(seeds)) << "no seeds in " << seeds;
  }
  EXPECT_EQ(targets, static_cast<int>(readers().size()));
}

// Each regression input is bad input that a reader once accepted or crashed on: it must now
// be rejected with an InputError.
TEST(FuzzCorpus, RegressionInputsAreRejected) {
  int accepted = 0;
  const int n = run_inputs("regressions", &accepted);
  EXPECT_GE(n, 1);
  EXPECT_EQ(accepted, 0);
}

}  // namespace
