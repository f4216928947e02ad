// Deep nesting in TOML (table headers, dotted keys, arrays, inline tables): toml++ recursed
// until the stack overflowed (SIGSEGV); now check_toml_nesting refuses it ahead of the
// parser with an InputError naming the file, the line and the bound kMaxTomlNesting, in
// every TOML reader. The bound is exact for each shape, levels of different shapes add up,
// and brackets, braces and dots in strings and comments (or side by side) do not count.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/flight/ballistics.hpp"
#include "soilpen/io/toml_nesting.hpp"
#include "soilpen/penetration/young.hpp"
#include "soilpen/reliability/uncertainty.hpp"
#include "soilpen/soil/soil.hpp"
#include "test_support.hpp"

namespace soilpen {
namespace {

namespace fs = std::filesystem;

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

// The four shapes of nesting, `depth` levels deep (as check_toml_nesting counts them).
std::string header_dots(int depth) {
  return "[" + repeat("a.", depth - 1) + "a]\n";
}
std::string dotted_key(int depth) {
  return repeat("a.", depth - 1) + "a = 1\n";
}
std::string arrays(int depth) {  // a = [[...[1]...]]: the key, then depth - 1 arrays
  return "a = " + repeat("[", depth - 1) + "1" + repeat("]", depth - 1) + "\n";
}
std::string inline_tables(int depth) {  // a = {a = ... {a = 1}}: depth - 1 inline tables
  return "a = " + repeat("{a = ", depth - 1) + "1" + repeat("}", depth - 1) + "\n";
}

const std::vector<std::pair<const char*, std::function<std::string(int)>>> kShapes = {
    {"header", header_dots},
    {"dotted key", dotted_key},
    {"arrays", arrays},
    {"inline tables", inline_tables}};

void expect_nesting_error(const std::function<void()>& call, const std::string& file, int line) {
  try {
    call();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(e.expected().find(std::to_string(kMaxTomlNesting)), std::string::npos) << e.what();
    EXPECT_NE(e.expected().find("nested"), std::string::npos) << e.what();
  }
}

TEST(TomlNesting, TheBoundIsExactForEveryShape) {
  for (const auto& [name, shape] : kShapes) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(check_toml_nesting(shape(kMaxTomlNesting), "f.toml"));
    expect_nesting_error([&] { check_toml_nesting(shape(kMaxTomlNesting + 1), "f.toml"); },
                         "f.toml", 1);
  }
  // Levels add up: a header of 16 parts with a key of 17 parts is 33.
  const std::string mixed = "[" + repeat("a.", 15) + "a]\n" + repeat("b.", 16) + "b = 1\n";
  expect_nesting_error([&] { check_toml_nesting(mixed, "f.toml"); }, "f.toml", 2);
  // So do arrays of an inline table with a dotted key: a, 10 arrays, 22 parts = 33.
  const std::string array_of_tables =
      "a = " + repeat("[", 10) + "{" + repeat("k.", 21) + "k = 1}" + repeat("]", 10) + "\n";
  expect_nesting_error([&] { check_toml_nesting(array_of_tables, "f.toml"); }, "f.toml", 1);
}

TEST(TomlNesting, StringsCommentsAndSiblingsDoNotCount) {
  const std::string deep = repeat("[{a.", 100);
  const std::string text =
      "# " + deep + "\n" + "s = \"" + deep + "\"\n" + "l = '" + deep + "'\n" + "m = \"\"\"\n" +
      deep + "\n\"\"\"\n" + "n = '''" + deep + "'''\n" + "e = \"\\\"" + deep + "\"\n" + "[t]\n" +
      "w = {" + repeat("k.a = 1, ", 200) + "z = 1}\n" + "v = [" + repeat("[1], ", 200) +
      "2.5, 1979-05-27]\n" + "[" + repeat("a.", 29) + "a]\n" + "x.y = 1.5\n";  // 30 + 2 = 32 levels
  EXPECT_NO_THROW(check_toml_nesting(text, "f.toml"));
  // Multi-line arrays carry their level across lines; the line named is the deep one.
  const std::string multiline = "a = [\n" + repeat("[\n", kMaxTomlNesting) + "1" + "]\n";
  // a (1), the [ on line 1 (2), the [ on line n (n + 1): 33 on line 32.
  expect_nesting_error([&] { check_toml_nesting(multiline, "f.toml"); }, "f.toml", kMaxTomlNesting);
}

// Every TOML reader, with each shape 50000 levels deep (which overflowed the stack before
// the bound) on line 3 of the file: an InputError naming the file, line 3 and the bound.
TEST(TomlNesting, EveryTomlReaderRefusesDeepFiles) {
  const std::vector<std::pair<const char*, std::function<void(const fs::path&)>>> readers = {
      {"soil", [](const fs::path& p) { (void)read_soil(p); }},
      {"imitator", [](const fs::path& p) { (void)read_imitator(p); }},
      {"charges", [](const fs::path& p) { (void)read_charges(p); }},
      {"young", [](const fs::path& p) { (void)read_young_s_numbers(p); }},
      {"uncertainty spec", [](const fs::path& p) { (void)read_uncertainty_spec(p); }},
      {"campaign", [](const fs::path& p) { (void)read_campaign_design(p); }},
  };
  const test::TempDir dir;
  const fs::path file = dir / "deep.toml";
  for (const auto& [shape_name, shape] : kShapes) {
    test::spit(file, "# deep\nname = \"x\"\n" + shape(50000));
    for (const auto& [reader_name, read] : readers) {
      SCOPED_TRACE(std::string(reader_name) + ", " + shape_name);
      expect_nesting_error([&] { read(file); }, file.string(), 3);
    }
  }
}

}  // namespace
}  // namespace soilpen
