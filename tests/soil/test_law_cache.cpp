// Tests of the derived-law cache (soilpen/law_cache.hpp): a cached law is bit-identical to a
// derived one; an entry is keyed by the inputs (another density, another hydrostat point or
// other options miss it); a corrupted, truncated, foreign or non-finite entry is never
// trusted (the law is derived again and the entry replaced); an unwritable folder still
// gives the derived law; the CLI's simulate gives byte-identical output from the cache.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "soilpen/io/io.hpp"
#include "soilpen/soil/law_cache.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using soilpen::SoilLaw;

soilpen::Soil dry_sand() {
  return soilpen::read_soil(soilpen::default_data_dir() / "soils" / "dry_loose_sand.toml");
}

std::vector<fs::path> entries(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".json") out.push_back(e.path());
  return out;
}

// An entry's text with its content checksum recomputed (as law_cache.cpp writes it): an edit
// that only the value checks can catch.
std::string resealed(nlohmann::json j) {
  j["content_sha256"] =
      soilpen::sha256_hex(nlohmann::json{{"key", j["key"]}, {"soil_law", j["soil_law"]}}.dump());
  return j.dump();
}

// The law derived through the cache, with what was said on stderr.
SoilLaw cached(const soilpen::Soil& soil, const fs::path& dir, std::string& err) {
  testing::internal::CaptureStderr();
  SoilLaw law = soilpen::derive_soil_law_cached(soil, {}, dir);
  err = testing::internal::GetCapturedStderr();
  return law;
}

// The text with the first digit after the last `after` changed (1 -> 2, anything else -> 1).
// The last: the entry's keys are sorted, so "law" (what a run uses) comes after "fit".
std::string one_digit(std::string text, const std::string& after) {
  auto at = text.rfind(after);
  EXPECT_NE(at, std::string::npos) << after;
  at = text.find_first_of("0123456789", at + after.size());
  text[at] = text[at] == '1' ? '2' : '1';
  return text;
}

// Exact equality of everything a command prints from a SoilLaw.
void expect_identical(const SoilLaw& a, const SoilLaw& b) {
  EXPECT_EQ(a.law.static_Pa, b.law.static_Pa);
  EXPECT_EQ(a.law.inertial_B, b.law.inertial_B);
  EXPECT_EQ(a.law.linear_Pa_s_per_m, b.law.linear_Pa_s_per_m);
  EXPECT_EQ(a.law.density_kg_m3, b.law.density_kg_m3);
  EXPECT_EQ(a.from_override, b.from_override);
  ASSERT_TRUE(a.hydrostat && b.hydrostat && a.cavity && b.cavity && a.fit && b.fit);
  EXPECT_EQ(a.hydrostat->law.initial_modulus_Pa, b.hydrostat->law.initial_modulus_Pa);
  EXPECT_EQ(a.hydrostat->law.locking_strain, b.hydrostat->law.locking_strain);
  EXPECT_EQ(a.hydrostat->law.exponent, b.hydrostat->law.exponent);
  EXPECT_EQ(a.hydrostat->rms_residual_Pa, b.hydrostat->rms_residual_Pa);
  EXPECT_EQ(a.hydrostat->evaluations, b.hydrostat->evaluations);
  EXPECT_EQ(a.hydrostat->nlopt_result, b.hydrostat->nlopt_result);
  ASSERT_EQ(a.cavity->points.size(), b.cavity->points.size());
  for (std::size_t i = 0; i < a.cavity->points.size(); ++i) {
    EXPECT_EQ(a.cavity->points[i].velocity_mps, b.cavity->points[i].velocity_mps);
    EXPECT_EQ(a.cavity->points[i].radial_stress_Pa, b.cavity->points[i].radial_stress_Pa);
    EXPECT_EQ(a.cavity->points[i].front_speed_mps, b.cavity->points[i].front_speed_mps);
    EXPECT_EQ(a.cavity->points[i].wall_strain, b.cavity->points[i].wall_strain);
    EXPECT_EQ(a.cavity->points[i].regime, b.cavity->points[i].regime);
  }
  EXPECT_EQ(a.fit->rms_relative_error, b.fit->rms_relative_error);
  EXPECT_EQ(a.fit->max_relative_error, b.fit->max_relative_error);
  EXPECT_EQ(a.fit->points, b.fit->points);
}

TEST(LawCache, HitIsBitIdenticalToDerivation) {
  const soilpen::test::TempDir dir;
  const soilpen::Soil soil = dry_sand();
  const SoilLaw derived = soilpen::derive_soil_law(soil);
  const SoilLaw first = soilpen::derive_soil_law_cached(soil, {}, dir.path());
  ASSERT_EQ(entries(dir.path()).size(), 1u);
  const SoilLaw second = soilpen::derive_soil_law_cached(soil, {}, dir.path());
  expect_identical(first, derived);
  expect_identical(second, derived);
  // The entry is what the second call read: replace its law by another valid one, with its
  // checksum made to match, and the call returns that (so the hit really comes from the file).
  const fs::path entry = entries(dir.path()).front();
  auto j = nlohmann::json::parse(soilpen::test::slurp(entry));
  j["soil_law"]["law"]["inertial_B"] = 2.5;
  soilpen::test::spit(entry, resealed(j));
  EXPECT_EQ(soilpen::derive_soil_law_cached(soil, {}, dir.path()).law.inertial_B, 2.5);
}

TEST(LawCache, KeyFollowsTheInputs) {
  const soilpen::Soil soil = dry_sand();
  const std::string key = soilpen::law_cache_key_text(soil);
  ASSERT_FALSE(key.empty());
  EXPECT_EQ(key, soilpen::law_cache_key_text(dry_sand()));
  soilpen::Soil denser = soil;
  denser.mat14.density_kg_m3 *= 1 + 1e-15;
  EXPECT_NE(key, soilpen::law_cache_key_text(denser));
  soilpen::Soil other_curve = soil;
  other_curve.hydrostat->pressure_Pa.back() *= 1.001;
  EXPECT_NE(key, soilpen::law_cache_key_text(other_curve));
  soilpen::SoilLawOptions options;
  options.cavity.samples += 1;
  EXPECT_NE(key, soilpen::law_cache_key_text(soil, options));
  options = {};
  options.linear_term = false;
  EXPECT_NE(key, soilpen::law_cache_key_text(soil, options));
}

TEST(LawCache, BadEntriesAreNeverTrusted) {
  const soilpen::test::TempDir dir;
  const soilpen::Soil soil = dry_sand();
  const SoilLaw derived = soilpen::derive_soil_law(soil);
  soilpen::derive_soil_law_cached(soil, {}, dir.path());
  const fs::path entry = entries(dir.path()).front();
  const std::string good = soilpen::test::slurp(entry);
  auto with = [&](auto edit) {
    auto j = nlohmann::json::parse(good);
    edit(j);
    return j.dump();
  };
  const std::vector<std::string> bad{
      "",
      "not json at all",
      good.substr(0, good.size() / 2),  // truncated
      with(                             // a foreign key
          [](auto& j) { j["key"] = "another input"; }),
      with(  // B written as null (NaN)
          [](auto& j) { j["soil_law"]["law"]["inertial_B"] = nullptr; }),
      with(  // an invalid law
          [](auto& j) { j["soil_law"]["law"]["inertial_B"] = -1.0; }),
      with(  // an empty table
          [](auto& j) { j["soil_law"]["cavity"]["points"] = nlohmann::json::array(); }),
      with(  // no fit
          [](auto& j) { j["soil_law"].erase("fit"); }),
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    soilpen::test::spit(entry, bad[i]);
    std::string err;
    expect_identical(cached(soil, dir.path(), err), derived);
    // Replaced by a good entry again, with a note naming the file (an empty file too).
    EXPECT_EQ(soilpen::test::slurp(entry), good) << "case " << i;
    EXPECT_NE(err.find(entry.string()), std::string::npos) << "case " << i << ": " << err;
  }
  std::string err;
  cached(soil, dir.path(), err);
  EXPECT_EQ(err, "") << "a good entry is used without a word";
}

// An entry changed by hand, even by one digit of B or C, fails its checksum and is replaced;
// values that cannot be a derived law are refused even with a matching checksum.
TEST(LawCache, ChangedOrInvalidEntriesAreReplaced) {
  const soilpen::test::TempDir dir;
  const soilpen::Soil soil = dry_sand();
  const SoilLaw derived = soilpen::derive_soil_law(soil);
  soilpen::derive_soil_law_cached(soil, {}, dir.path());
  const fs::path entry = entries(dir.path()).front();
  const std::string good = soilpen::test::slurp(entry);
  auto with = [&](auto edit) {
    auto j = nlohmann::json::parse(good);
    edit(j);
    return resealed(j);
  };
  const std::vector<std::pair<std::string, std::string>> bad{
      {"checksum", one_digit(good, "\"inertial_B\":")},
      {"checksum", one_digit(good, "\"linear_Pa_s_per_m\":")},
      {"checksum", one_digit(good, "\"static_Pa\":")},
      {"checksum", one_digit(good, "\"initial_modulus_Pa\":")},
      {"checksum", one_digit(good, "\"content_sha256\":")},
      {"checksum",
       [&] {
         auto j = nlohmann::json::parse(good);
         j.erase("content_sha256");
         return j.dump();
       }()},
      {"invalid", with([](auto& j) { j["soil_law"]["law"]["inertial_B"] = -1.0; })},
      {"invalid", with([](auto& j) { j["soil_law"]["law"]["static_Pa"] = "many"; })},
      {"invalid", with([](auto& j) { j["soil_law"]["hydrostat"]["exponent"] = nullptr; })},
      {"invalid", with([](auto& j) { j["soil_law"]["cavity"]["points"][0] = 3; })},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    SCOPED_TRACE(i);
    soilpen::test::spit(entry, bad[i].second);
    std::string err;
    expect_identical(cached(soil, dir.path(), err), derived);
    EXPECT_EQ(soilpen::test::slurp(entry), good);
    EXPECT_NE(err.find(entry.string()), std::string::npos) << err;
    EXPECT_NE(err.find(bad[i].first == "checksum" ? "checksum" : "invalid"), std::string::npos)
        << err;
  }
}

// Only a regular file is read as an entry: a FIFO (which would block a read), a link to
// /dev/zero (endless), a link to a good entry, or a file over the size bound are not used;
// the law is derived, and a path that is not a regular file is left in place.
TEST(LawCache, OnlyBoundedRegularFilesAreRead) {
  const soilpen::test::TempDir dir;
  const soilpen::Soil soil = dry_sand();
  const SoilLaw derived = soilpen::derive_soil_law(soil);
  soilpen::derive_soil_law_cached(soil, {}, dir.path());
  const fs::path entry = entries(dir.path()).front();
  const std::string good = soilpen::test::slurp(entry);
  const fs::path elsewhere = dir / "good_copy";
  soilpen::test::spit(elsewhere, good);
  const std::vector<std::pair<const char*, std::function<void()>>> cases{
      {"fifo", [&] { ASSERT_EQ(::mkfifo(entry.c_str(), 0600), 0); }},
      {"link to /dev/zero", [&] { fs::create_symlink("/dev/zero", entry); }},
      {"link to a FIFO",
       [&] {
         const fs::path f = dir / "a_fifo";
         if (!fs::exists(f)) {
           ASSERT_EQ(::mkfifo(f.c_str(), 0600), 0);
         }
         fs::create_symlink(f, entry);
       }},
      {"link to a good entry", [&] { fs::create_symlink(elsewhere, entry); }},
  };
  for (const auto& [what, make] : cases) {
    SCOPED_TRACE(what);
    fs::remove(entry);
    make();
    std::string err;
    expect_identical(cached(soil, dir.path(), err), derived);
    EXPECT_NE(err.find(entry.string()), std::string::npos) << err;
    EXPECT_FALSE(fs::is_regular_file(fs::symlink_status(entry))) << "left in place";
  }
  // Over the bound (4 MiB): not read, replaced.
  fs::remove(entry);
  soilpen::test::spit(entry, good + std::string(5 << 20, ' '));
  std::string err;
  expect_identical(cached(soil, dir.path(), err), derived);
  EXPECT_NE(err.find("bytes"), std::string::npos) << err;
  EXPECT_EQ(soilpen::test::slurp(entry), good);
}

TEST(LawCache, UnwritableFolderStillDerives) {
  const soilpen::test::TempDir dir;
  const fs::path file = dir / "a_file";
  soilpen::test::spit(file, "x");
  const soilpen::Soil soil = dry_sand();
  // The cache folder lies below a regular file: it cannot be created.
  expect_identical(soilpen::derive_soil_law_cached(soil, {}, file / "cache"),
                   soilpen::derive_soil_law(soil));
  // No cache at all.
  expect_identical(soilpen::derive_soil_law_cached(soil, {}, std::nullopt),
                   soilpen::derive_soil_law(soil));
}

TEST(LawCache, SimulateOutputIsTheSameFromTheCache) {
  const soilpen::test::TempDir dir;
  // The cache directory the test process was given (CMake points it into the build tree).
  const char* given = std::getenv("XDG_CACHE_HOME");
  const std::string previous = given ? given : "";
  ASSERT_EQ(setenv("XDG_CACHE_HOME", dir.path().c_str(), 1), 0);
  const std::vector<std::string> args{"simulate", "--velocity", "45",  "--angle",
                                      "80",       "--format",   "json"};
  const auto first = soilpen::test::run_cli(args);
  ASSERT_EQ(first.status, 0) << soilpen::test::describe(first);
  EXPECT_EQ(entries(dir / "soilpen").size(), 1u);
  const auto second = soilpen::test::run_cli(args);
  ASSERT_EQ(second.status, 0) << soilpen::test::describe(second);
  EXPECT_EQ(first.out, second.out);
  ASSERT_EQ(setenv("SOILPEN_LAW_CACHE", "off", 1), 0);
  const auto uncached = soilpen::test::run_cli(args);
  unsetenv("SOILPEN_LAW_CACHE");
  if (given)
    setenv("XDG_CACHE_HOME", previous.c_str(), 1);
  else
    unsetenv("XDG_CACHE_HOME");
  ASSERT_EQ(uncached.status, 0) << soilpen::test::describe(uncached);
  EXPECT_EQ(first.out, uncached.out);
}

// A cache entry whose C (then B) was changed by one digit: simulate prints what it prints
// with the cache off, and a note naming the entry.
TEST(LawCache, SimulateIgnoresAnEditedEntry) {
  const soilpen::test::TempDir dir;
  const char* given = std::getenv("XDG_CACHE_HOME");
  const std::string previous = given ? given : "";
  ASSERT_EQ(setenv("XDG_CACHE_HOME", dir.path().c_str(), 1), 0);
  const std::vector<std::string> args{"simulate", "--velocity", "45",  "--angle",
                                      "80",       "--format",   "json"};
  const auto first = soilpen::test::run_cli(args);
  ASSERT_EQ(first.status, 0) << soilpen::test::describe(first);
  ASSERT_EQ(entries(dir / "soilpen").size(), 1u);
  const fs::path entry = entries(dir / "soilpen").front();
  for (const char* key : {"\"linear_Pa_s_per_m\":", "\"inertial_B\":"}) {
    soilpen::test::spit(entry, one_digit(soilpen::test::slurp(entry), key));
    const auto edited = soilpen::test::run_cli(args);
    ASSERT_EQ(edited.status, 0) << soilpen::test::describe(edited);
    EXPECT_EQ(edited.out, first.out) << key;
    EXPECT_NE(edited.err.find(entry.string()), std::string::npos) << edited.err;
  }
  if (given)
    setenv("XDG_CACHE_HOME", previous.c_str(), 1);
  else
    unsetenv("XDG_CACHE_HOME");
}

}  // namespace

// The cache entry's hydrostat object is hydrostat_fit_json of the fit (the one writer, shared
// with `soilpen law --format json`), and reads back to the same numbers, key for key.
TEST(LawCache, HydrostatEntryIsTheSharedJson) {
  const soilpen::test::TempDir dir;
  const soilpen::Soil soil = dry_sand();
  const SoilLaw first = soilpen::derive_soil_law_cached(soil, {}, dir.path());
  ASSERT_TRUE(first.hydrostat.has_value());
  ASSERT_EQ(entries(dir.path()).size(), 1u);
  const auto j = nlohmann::json::parse(soilpen::test::slurp(entries(dir.path()).front()));
  EXPECT_EQ(j.at("soil_law").at("hydrostat"), soilpen::hydrostat_fit_json(*first.hydrostat));
  EXPECT_EQ(j.at("soil_law").at("hydrostat").size(), 9u);
  const SoilLaw second = soilpen::derive_soil_law_cached(soil, {}, dir.path());
  ASSERT_TRUE(second.hydrostat.has_value());
  EXPECT_EQ(soilpen::hydrostat_fit_json(*second.hydrostat),
            soilpen::hydrostat_fit_json(*first.hydrostat));
}
