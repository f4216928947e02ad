// The cap's initiation criterion on the command line: `simulate` and `table` name the criterion
// and report its figure; the stud-capsule criterion's bad values exit 2 naming file, line and
// key. The imitator is the default trainer.toml with the criterion's keys added (test values).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "soilpen/io/io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace soilpen::test;  // NOLINT(google-build-using-namespace)

namespace {

const fs::path kTrainer = soilpen::default_data_dir() / "imitators" / "trainer.toml";
const std::string kStudLine = "stud_travel_threshold_mm = 0.0";

/// trainer.toml with its stud travel line (with its comment) replaced by `lines`, in `dir`.
fs::path trainer_with(const TempDir& dir, const std::string& lines) {
  std::string text = slurp(kTrainer);
  const auto begin = text.find(kStudLine);
  EXPECT_NE(begin, std::string::npos);
  text.replace(begin, text.find('\n', begin) - begin, lines);
  const fs::path file = dir / "trainer.toml";
  spit(file, text);
  return file;
}

const std::string kStudContact =
    "criterion = \"stud_contact\"\nstud_mass_g = 2.0\nstud_gap_mm = 0.5\ncapsule_threshold_J = "
    "0.01";

TEST(CapCriterionCli, SimulateNamesTheCriterionAndItsFigure) {
  const CliRun plain =
      run_cli({"simulate", "--velocity", "45", "--angle", "80", "--format", "json"});
  ASSERT_EQ(plain.status, 0) << describe(plain);
  const json p = json::parse(plain.out);
  EXPECT_EQ(p["criterion"], "cap_energy");
  EXPECT_EQ(p["criterion_energy_J"], p["cap_energy_J"]);

  const TempDir dir;
  const fs::path file = trainer_with(dir, kStudContact);
  const CliRun run = run_cli({"simulate", "--velocity", "45", "--angle", "80", "--imitator",
                              file.string(), "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const json r = json::parse(run.out);
  EXPECT_EQ(r["criterion"], "stud_contact");
  EXPECT_TRUE(r["stud_reached_capsule"].get<bool>());
  const double vc = r["stud_velocity_mps"].get<double>();
  EXPECT_GT(vc, 0);
  EXPECT_DOUBLE_EQ(r["criterion_energy_J"].get<double>(), 0.5 * 2e-3 * vc * vc);
  EXPECT_EQ(r["energy_threshold_J"].get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(r["margin_J"].get<double>(), r["criterion_energy_J"].get<double>() - 0.01);
  EXPECT_EQ(r["initiated"].get<bool>(), r["margin_J"].get<double>() >= 0);
  // The cap energy is reported beside it, unchanged in meaning.
  EXPECT_GT(r["cap_energy_J"].get<double>(), r["criterion_energy_J"].get<double>());

  const CliRun text =
      run_cli({"simulate", "--velocity", "45", "--angle", "80", "--imitator", file.string()});
  ASSERT_EQ(text.status, 0) << describe(text);
  EXPECT_NE(text.out.find("stud_contact (1/2 m_stud v_contact^2 >= threshold)"), std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("capsule threshold        0.01 J"), std::string::npos) << text.out;
}

TEST(CapCriterionCli, TableAddsTheStudEnergyColumn) {
  const TempDir dir;
  const fs::path file = trainer_with(dir, kStudContact);
  const CliRun run = run_cli({"table", "--angles", "80", "--imitator", file.string()});
  ASSERT_EQ(run.status, 0) << describe(run);
  EXPECT_NE(run.out.find("stud E J  margin J"), std::string::npos) << run.out;
  const CliRun js =
      run_cli({"table", "--angles", "80", "--imitator", file.string(), "--format", "json"});
  ASSERT_EQ(js.status, 0) << describe(js);
  for (const json& row : json::parse(js.out)) {
    EXPECT_EQ(row["criterion"], "stud_contact");
    EXPECT_LT(row["criterion_energy_J"].get<double>(), row["cap_energy_J"].get<double>());
  }
  const CliRun plain = run_cli({"table", "--angles", "80"});
  ASSERT_EQ(plain.status, 0) << describe(plain);
  EXPECT_EQ(plain.out.find("stud E J"), std::string::npos) << plain.out;
}

TEST(CapCriterionCli, BadStudValuesExitTwoNamingFileLineAndKey) {
  struct Case {
    std::string lines, needle, key;
  };
  const std::vector<Case> cases = {
      {"criterion = \"stud_contact\"\nstud_mass_g = 2.0\nstud_gap_mm = 5.0\ncapsule_threshold_J = "
       "0.01",
       "stud_gap_mm = 5.0", "cap.stud_gap_mm"},
      {"criterion = \"stud_contact\"\nstud_mass_g = -2.0\nstud_gap_mm = 0.5\ncapsule_threshold_J = "
       "0.01",
       "stud_mass_g = -2.0", "cap.stud_mass_g"},
      {"criterion = \"stud_contact\"\nstud_mass_g = 2.0\nstud_gap_mm = 0.5\ncapsule_threshold_J = "
       "0",
       "capsule_threshold_J = 0", "cap.capsule_threshold_J"},
      {"criterion = \"stud\"", "criterion = ", "cap.criterion"},
  };
  for (const Case& c : cases) {
    const TempDir dir;
    const fs::path file = trainer_with(dir, c.lines);
    const CliRun run =
        run_cli({"simulate", "--velocity", "45", "--angle", "80", "--imitator", file.string()});
    EXPECT_EQ(run.status, 2) << describe(run);
    const std::string where =
        file.string() + ":" + std::to_string(line_of(slurp(file), c.needle)) + ":";
    EXPECT_NE(run.err.find(where), std::string::npos) << where << "\n" << describe(run);
    EXPECT_NE(run.err.find("'" + c.key + "'"), std::string::npos) << describe(run);
    EXPECT_TRUE(run.out.empty()) << describe(run);
  }
}

}  // namespace
