// `soilpen table`: the default 4 x 3 table against its golden baseline (within a
// tolerance), the formats, and bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "soilpen/io/io.hpp"
#include "test_support.hpp"

namespace {

using namespace soilpen::test;
namespace fs = std::filesystem;

const fs::path kGolden = fs::path(SOILPEN_SOURCE_DIR) / "tests" / "golden" / "table_default.csv";

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  return cells;
}

// Rows of a CSV text without its '#' comment lines.
std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') rows.push_back(split(line));
  return rows;
}

// The default table equals the golden one: text cells exactly, numbers within 1e-6
// relative (absolute 1e-9 for values near zero, e.g. a margin on the limit). The solvers run
// at rel_tol 1e-9 / 1e-10, so a genuine change of the model shows far above this.
TEST(TableCli, DefaultTableMatchesGolden) {
  const CliRun run = run_cli({"table", "--format", "csv"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const auto got = csv_rows(run.out);
  const auto want = csv_rows(slurp(kGolden));
  ASSERT_EQ(got.size(), 13u) << run.out;  // header + 4 charges x 3 angles
  ASSERT_EQ(got.size(), want.size());
  ASSERT_EQ(got[0], want[0]);
  for (std::size_t i = 1; i < got.size(); ++i) {
    ASSERT_EQ(got[i].size(), want[i].size()) << "row " << i;
    for (std::size_t j = 0; j < got[i].size(); ++j) {
      char* end = nullptr;
      const double w = std::strtod(want[i][j].c_str(), &end);
      const bool numeric = end != want[i][j].c_str() && *end == '\0';
      if (!numeric) {
        EXPECT_EQ(got[i][j], want[i][j]) << "row " << i << " column " << got[0][j];
        continue;
      }
      const double g = std::stod(got[i][j]);
      EXPECT_NEAR(g, w, std::max(1e-6 * std::abs(w), 1e-9))
          << "row " << i << " column " << got[0][j];
    }
  }
}

// JSON: a list of objects with SI-suffixed keys, one per charge x angle.
TEST(TableCli, JsonHasTheKeys) {
  const CliRun run = run_cli({"table", "--format", "json", "--angles", "45,80"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const auto rows = nlohmann::json::parse(run.out);
  ASSERT_TRUE(rows.is_array());
  ASSERT_EQ(rows.size(), 8u);
  for (const auto& r : rows) {
    for (const char* key :
         {"charge", "muzzle_velocity_mps", "firing_angle_deg", "range_m", "flight_time_s",
          "impact_velocity_mps", "impact_angle_deg", "depth_m", "path_m", "peak_force_filtered_N",
          "cap_energy_J", "margin_J", "initiated"})
      EXPECT_TRUE(r.contains(key)) << key;
    EXPECT_GT(r["depth_m"].get<double>(), 0);
    EXPECT_LE(r["impact_velocity_mps"].get<double>(), r["muzzle_velocity_mps"].get<double>());
  }
}

// Several soils: one block of rows each, in the order given.
TEST(TableCli, SeveralSoilsGiveOneBlockEach) {
  const fs::path soils = soilpen::default_data_dir() / "soils";
  const CliRun run =
      run_cli({"table", "--format", "json", "--angles", "60", "--soil",
               (soils / "dry_loose_sand.toml").string(), (soils / "wet_sand.toml").string()});
  ASSERT_EQ(run.status, 0) << describe(run);
  const auto rows = nlohmann::json::parse(run.out);
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[0]["soil"], "dry loose sand");
  EXPECT_NE(rows[4]["soil"], "dry loose sand");
  // Wet sand resists more: shallower at the same charge.
  EXPECT_LT(rows[4]["depth_m"].get<double>(), rows[0]["depth_m"].get<double>());
}

// Text and Markdown: aligned, units in the header.
TEST(TableCli, TextAndMarkdown) {
  const CliRun text = run_cli({"table"});
  ASSERT_EQ(text.status, 0) << describe(text);
  EXPECT_NE(text.out.find("range m"), std::string::npos);
  EXPECT_NE(text.out.find("margin J"), std::string::npos);
  const CliRun md = run_cli({"table", "--format", "md"});
  ASSERT_EQ(md.status, 0) << describe(md);
  EXPECT_EQ(md.out.rfind("| soil", 0), 0u) << md.out;
  EXPECT_NE(md.out.find("|:--"), std::string::npos);
}

TEST(TableCli, BadInputsExitTwo) {
  const TempDir dir("soilpen_table_test_");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  spit(dir / "bad_charges.toml", "[[charge]]\nname = \"charge 1\"\nmuzzle_velocity_mps = -35.0\n");
  const std::vector<Case> cases = {
      {{"table", "--soil", "no_such_soil.toml"}, "no_such_soil.toml"},
      {{"table", "--angles", "0,45"}, "--angles"},
      {{"table", "--angles", "45,95"}, "--angles"},
      {{"table", "--charges", (dir / "bad_charges.toml").string()}, "muzzle_velocity_mps"},
      {{"table", "--format", "xml"}, "format"},
  };
  for (const Case& c : cases) {
    const CliRun run = run_cli(c.args);
    EXPECT_EQ(run.status, 2) << describe(run);
    EXPECT_NE(run.err.find(c.message), std::string::npos) << describe(run);
  }
}

}  // namespace
