// Tests of the soilpen command line: run the real binary, capture stdout, stderr and the exit
// status, and check the output (JSON keys, finite values, history CSV) and the exit codes and
// messages for bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/io/io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace soilpen::test;  // NOLINT(google-build-using-namespace)

namespace {

const fs::path kSoilDir = soilpen::default_data_dir() / "soils";
const fs::path kSoilToml = kSoilDir / "dry_loose_sand.toml";
const fs::path kHydrostatCsv = kSoilDir / "dry_loose_sand_hydrostat.csv";

/// The run must fail with exit code 2 and a "soilpen: error:" message containing every
/// fragment.
void expect_bad_input(const CliRun& run, std::initializer_list<std::string> fragments) {
  EXPECT_EQ(run.status, 2) << describe(run);
  EXPECT_NE(run.err.find("soilpen: error: "), std::string::npos) << describe(run);
  for (const auto& fragment : fragments) {
    EXPECT_NE(run.err.find(fragment), std::string::npos) << "stderr lacks '" << fragment << "'\n"
                                                         << describe(run);
  }
  EXPECT_EQ(run.out.find("nan"), std::string::npos) << describe(run);
}

json parse_json(const CliRun& run) {
  try {
    return json::parse(run.out);
  } catch (const json::exception& e) {
    ADD_FAILURE() << "stdout is not JSON: " << e.what() << "\n" << describe(run);
    return json();
  }
}

const std::vector<std::string> kResultNumberKeys = {"depth_m",
                                                    "path_m",
                                                    "time_s",
                                                    "impact_velocity_mps",
                                                    "impact_angle_deg",
                                                    "impact_energy_J",
                                                    "soil_work_J",
                                                    "gravity_work_J",
                                                    "final_velocity_mps",
                                                    "final_kinetic_energy_J",
                                                    "energy_balance_rel_error",
                                                    "peak_force_N",
                                                    "peak_force_filtered_N"};

/// One simulate record: every key present, every number finite, consistent values.
void check_result(const json& r, double velocity_mps, double angle_deg) {
  ASSERT_TRUE(r.is_object()) << r.dump(2);
  for (const auto& key : kResultNumberKeys) {
    ASSERT_TRUE(r.contains(key)) << "missing key " << key << "\n" << r.dump(2);
    ASSERT_TRUE(r[key].is_number()) << key << "\n" << r.dump(2);
    EXPECT_TRUE(std::isfinite(r[key].get<double>())) << key;
  }
  ASSERT_TRUE(r.contains("stop_reason"));
  ASSERT_TRUE(r["stop_reason"].is_string());
  EXPECT_FALSE(r["stop_reason"].get<std::string>().empty());
  EXPECT_GT(r["depth_m"].get<double>(), 0);
  EXPECT_GE(r["path_m"].get<double>(), r["depth_m"].get<double>());
  EXPECT_GT(r["time_s"].get<double>(), 0);
  EXPECT_LT(r["energy_balance_rel_error"].get<double>(), 1e-6);
  EXPECT_GT(r["peak_force_N"].get<double>(), 0);
  EXPECT_DOUBLE_EQ(r["impact_velocity_mps"].get<double>(), velocity_mps);
  EXPECT_DOUBLE_EQ(r["impact_angle_deg"].get<double>(), angle_deg);

  ASSERT_TRUE(r.contains("law")) << r.dump(2);
  const json& law = r["law"];
  for (const char* key : {"static_Pa", "inertial_B", "linear_Pa_s_per_m", "density_kg_m3"}) {
    ASSERT_TRUE(law.contains(key)) << "missing law key " << key;
    ASSERT_TRUE(law[key].is_number()) << key;
    EXPECT_TRUE(std::isfinite(law[key].get<double>())) << key;
  }
  ASSERT_TRUE(law.contains("source"));
  EXPECT_EQ(law["source"], "derived");
  EXPECT_DOUBLE_EQ(law["density_kg_m3"].get<double>(), 1700.0);

  ASSERT_TRUE(r.contains("cap")) << r.dump(2);
  EXPECT_TRUE(r["cap"].is_boolean()) << r.dump(2);

  ASSERT_TRUE(r.contains("soil"));
  ASSERT_TRUE(r.contains("imitator"));
  EXPECT_NE(r["soil"].get<std::string>().find("dry_loose_sand.toml"), std::string::npos);
  EXPECT_NE(r["imitator"].get<std::string>().find("trainer.toml"), std::string::npos);
}

const fs::path kImitatorToml = soilpen::default_data_dir() / "imitators" / "trainer.toml";
// The trainer with the cap assumed before calibration (the bad-input tests edit its text).
const fs::path kCapFixtureToml =
    soilpen::default_data_dir() / "imitators" / "trainer_assumed_cap.toml";

/// The total crush stroke of the default trainer's (calibrated) cap.
const double kCapStroke_m = soilpen::read_imitator(kImitatorToml).cap.value().total_stroke_m();

const std::vector<std::string> kCapNumberKeys = {
    "cap_energy_J",          "cap_energy_fraction",
    "cap_crush_m",           "cap_crush_complete_at_depth_m",
    "stud_displacement_m",   "stud_velocity_mps",
    "cap_peak_face_force_N", "criterion_energy_J",
    "energy_threshold_J",    "margin_J"};

/// A simulate record without a cap: "cap" false and none of the cap keys.
void check_no_cap(const json& r) {
  ASSERT_TRUE(r.contains("cap")) << r.dump(2);
  ASSERT_TRUE(r["cap"].is_boolean()) << r.dump(2);
  EXPECT_FALSE(r["cap"].get<bool>());
  for (const auto& key : kCapNumberKeys) EXPECT_FALSE(r.contains(key)) << key << "\n" << r.dump(2);
  EXPECT_FALSE(r.contains("initiated")) << r.dump(2);
}

/// A simulate record of the trainer with its cap: every cap key present, finite and
/// consistent.
void check_cap(const json& r) {
  ASSERT_TRUE(r.contains("cap")) << r.dump(2);
  ASSERT_TRUE(r["cap"].is_boolean()) << r.dump(2);
  ASSERT_TRUE(r["cap"].get<bool>()) << "no cap result (is the cap coupled?)\n" << r.dump(2);
  for (const auto& key : kCapNumberKeys) {
    ASSERT_TRUE(r.contains(key)) << "missing key " << key << "\n" << r.dump(2);
    ASSERT_TRUE(r[key].is_number()) << key << "\n" << r.dump(2);
    EXPECT_TRUE(std::isfinite(r[key].get<double>())) << key;
  }
  ASSERT_TRUE(r.contains("initiated")) << r.dump(2);
  ASSERT_TRUE(r["initiated"].is_boolean()) << r.dump(2);

  const double crush = r["cap_crush_m"].get<double>();
  EXPECT_GE(crush, 0);
  EXPECT_LE(crush, kCapStroke_m * (1 + 1e-12));
  EXPECT_GE(r["cap_energy_J"].get<double>(), 0);
  EXPECT_GE(r["cap_energy_fraction"].get<double>(), 0);
  EXPECT_LE(r["cap_energy_fraction"].get<double>(), 1);
  EXPECT_GE(r["cap_peak_face_force_N"].get<double>(), 0);
  EXPECT_DOUBLE_EQ(r["energy_threshold_J"].get<double>(),
                   soilpen::read_imitator(kImitatorToml).cap.value().energy_threshold_J);
  const double criterion = r["criterion_energy_J"].get<double>();
  const double margin = r["margin_J"].get<double>();
  EXPECT_NEAR(margin, criterion - r["energy_threshold_J"].get<double>(), 1e-12);
  EXPECT_EQ(r["initiated"].get<bool>(), margin >= 0) << r.dump(2);
}

/// Copies the default soil TOML and its hydrostat CSV into `dir`; returns the TOML's path.
fs::path copy_soil(const TempDir& dir) {
  fs::copy_file(kSoilToml, dir / "dry_loose_sand.toml");
  fs::copy_file(kHydrostatCsv, dir / "dry_loose_sand_hydrostat.csv");
  return dir / "dry_loose_sand.toml";
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Success paths
// ---------------------------------------------------------------------------------------

TEST(Cli, SimulateDefaultJsonHasAllKeys) {
  const CliRun run = run_cli({"simulate", "--velocity", "45", "--angle", "80", "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const json r = parse_json(run);
  check_result(r, 45, 80);
  EXPECT_EQ(run.out.find("nan"), std::string::npos);
  EXPECT_EQ(run.out.find("null"), std::string::npos);
}

TEST(Cli, SimulateTextHasUnits) {
  const CliRun run = run_cli({"simulate", "--velocity", "35", "--angle", "60"});
  ASSERT_EQ(run.status, 0) << describe(run);
  for (const char* fragment : {"depth", " m\n", "m/s", "kN", " J\n", "stop reason"}) {
    EXPECT_NE(run.out.find(fragment), std::string::npos) << fragment << "\n" << run.out;
  }
  EXPECT_EQ(run.out.find("nan"), std::string::npos) << run.out;
}

TEST(Cli, SimulateVelocityListGivesArray) {
  const CliRun run =
      run_cli({"simulate", "--velocity", "35,45,52,57", "--angle", "80", "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const json r = parse_json(run);
  ASSERT_TRUE(r.is_array()) << run.out;
  ASSERT_EQ(r.size(), 4u);
  const double v[] = {35, 45, 52, 57};
  for (std::size_t i = 0; i < r.size(); ++i) check_result(r[i], v[i], 80);
  // Faster impacts go deeper.
  for (std::size_t i = 1; i < r.size(); ++i) {
    EXPECT_GT(r[i]["depth_m"].get<double>(), r[i - 1]["depth_m"].get<double>());
  }
}

TEST(Cli, SimulateHistoryWritesCsv) {
  const TempDir dir;
  const fs::path csv = dir / "history.csv";
  const CliRun run = run_cli({"simulate", "--velocity", "45", "--angle", "80", "--history",
                              csv.string(), "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  ASSERT_TRUE(fs::exists(csv)) << describe(run);
  const std::string text = slurp(csv);
  std::istringstream lines(text);
  std::string line;
  ASSERT_TRUE(std::getline(lines, line));
  EXPECT_EQ(line.rfind("# ", 0), 0u) << line;
  EXPECT_NE(line.find("soilpen"), std::string::npos) << line;
  EXPECT_NE(line.find(SOILPEN_VERSION), std::string::npos) << line;
  EXPECT_NE(line.find("--history"), std::string::npos) << line;
  ASSERT_TRUE(std::getline(lines, line));
  EXPECT_EQ(line,
            "t_s,path_m,depth_m,velocity_mps,acceleration_mps2,force_N,force_filtered_N,"
            "cap_force_N,cap_force_filtered_N,cap_crush_m,cap_energy_J");
  int rows = 0;
  double last_t = -1;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 10) << line;
    const double t = std::stod(line.substr(0, line.find(',')));
    EXPECT_GT(t, last_t) << line;
    last_t = t;
    EXPECT_EQ(line.find("nan"), std::string::npos) << line;
  }
  EXPECT_GT(rows, 10);
  // The same rows must be readable by the library's own CSV reader.
  const soilpen::CsvTable table = soilpen::read_csv(csv, {"t_s", "depth_m", "force_N"});
  EXPECT_EQ(static_cast<int>(table.rows.size()), rows);
}

TEST(Cli, SimulateDefaultHasCapKeys) {
  const CliRun run = run_cli({"simulate", "--velocity", "45", "--angle", "80", "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  check_cap(parse_json(run));

  const CliRun list =
      run_cli({"simulate", "--velocity", "35,45,57", "--angle", "80", "--format", "json"});
  ASSERT_EQ(list.status, 0) << describe(list);
  const json r = parse_json(list);
  ASSERT_TRUE(r.is_array()) << list.out;
  for (const json& record : r) check_cap(record);
}

TEST(Cli, SimulateNoCapOmitsCapKeys) {
  const CliRun run =
      run_cli({"simulate", "--velocity", "45", "--angle", "80", "--no-cap", "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const json r = parse_json(run);
  check_result(r, 45, 80);
  check_no_cap(r);

  const CliRun text = run_cli({"simulate", "--velocity", "45", "--angle", "80", "--no-cap"});
  ASSERT_EQ(text.status, 0) << describe(text);
  EXPECT_NE(text.out.find("--no-cap"), std::string::npos) << text.out;
  EXPECT_EQ(text.out.find("margin"), std::string::npos) << text.out;
}

TEST(Cli, SimulateWithoutCapTableOmitsCapKeys) {
  const TempDir dir;
  const std::string text = slurp(kImitatorToml);
  const auto pos = text.find("\n[cap]\n");
  ASSERT_NE(pos, std::string::npos);
  const fs::path imitator = dir / "no_cap.toml";
  spit(imitator, text.substr(0, pos + 1));
  const CliRun run = run_cli({"simulate", "--velocity", "45", "--angle", "80", "--imitator",
                              imitator.string(), "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  check_no_cap(parse_json(run));
}

TEST(Cli, SimulateTextHasCapBlock) {
  const CliRun run = run_cli({"simulate", "--velocity", "45", "--angle", "80"});
  ASSERT_EQ(run.status, 0) << describe(run);
  for (const char* fragment : {"  cap\n", "cap energy", "cap crush", " mm\n", "stud velocity",
                               "peak face force", "energy threshold", "margin", "initiated"}) {
    EXPECT_NE(run.out.find(fragment), std::string::npos) << fragment << "\n" << run.out;
  }
  EXPECT_EQ(run.out.find("nan"), std::string::npos) << run.out;
}

TEST(Cli, SimulateHistoryHasCapColumns) {
  const TempDir dir;
  const fs::path csv = dir / "history.csv";
  const CliRun run = run_cli({"simulate", "--velocity", "45", "--angle", "80", "--history",
                              csv.string(), "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const soilpen::CsvTable table = soilpen::read_csv(
      csv, {"t_s", "cap_force_N", "cap_force_filtered_N", "cap_crush_m", "cap_energy_J"});
  ASSERT_GT(table.rows.size(), 10u);
  const std::vector<double> crush = table.values("cap_crush_m");
  const std::vector<double> energy = table.values("cap_energy_J");
  const std::vector<double> force = table.values("cap_force_N");
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    EXPECT_GE(crush[i], 0) << "row " << i;
    EXPECT_LE(crush[i], kCapStroke_m * (1 + 1e-12)) << "row " << i;
    EXPECT_GE(energy[i], 0) << "row " << i;
    EXPECT_GE(force[i], 0) << "row " << i;
    if (i > 0) {
      // Crush and dissipated energy never go back.
      EXPECT_GE(crush[i], crush[i - 1] - 1e-15) << "row " << i;
      EXPECT_GE(energy[i], energy[i - 1] * (1 - 1e-12) - 1e-12) << "row " << i;
    }
  }
  const json r = parse_json(run);
  check_cap(r);
  EXPECT_LE(energy.back(), r["cap_energy_J"].get<double>() * (1 + 1e-9) + 1e-12);

  // With --no-cap the columns stay, all zero.
  const fs::path no_cap_csv = dir / "no_cap.csv";
  const CliRun no_cap = run_cli({"simulate", "--velocity", "45", "--angle", "80", "--no-cap",
                                 "--history", no_cap_csv.string()});
  ASSERT_EQ(no_cap.status, 0) << describe(no_cap);
  const soilpen::CsvTable off = soilpen::read_csv(no_cap_csv, {"cap_force_N", "cap_energy_J"});
  for (const char* column :
       {"cap_force_N", "cap_force_filtered_N", "cap_crush_m", "cap_energy_J"}) {
    for (const double x : off.values(column)) EXPECT_EQ(x, 0.0) << column;
  }
}

TEST(Cli, LawJsonHasKeysAndTable) {
  const CliRun run = run_cli({"law", "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const json r = parse_json(run);
  ASSERT_TRUE(r.is_object()) << run.out;
  ASSERT_TRUE(r.contains("law"));
  for (const char* key : {"static_Pa", "inertial_B", "linear_Pa_s_per_m", "density_kg_m3"}) {
    ASSERT_TRUE(r["law"].contains(key)) << key;
    EXPECT_TRUE(std::isfinite(r["law"][key].get<double>())) << key;
  }
  EXPECT_EQ(r["law"]["source"], "derived");
  EXPECT_NE(r["soil"].get<std::string>().find("dry_loose_sand.toml"), std::string::npos);

  ASSERT_TRUE(r.contains("resistance_fit")) << run.out;
  for (const char* key : {"rms_relative_error", "max_relative_error", "points"}) {
    ASSERT_TRUE(r["resistance_fit"].contains(key)) << key;
  }
  EXPECT_GT(r["resistance_fit"]["points"].get<int>(), 0);

  ASSERT_TRUE(r.contains("hydrostat")) << run.out;
  for (const char* key : {"initial_modulus_Pa", "locking_strain", "exponent", "rms_residual_Pa",
                          "modulus_at_max_data_Pa", "nlopt_result"}) {
    ASSERT_TRUE(r["hydrostat"].contains(key)) << key;
  }
  EXPECT_GT(r["hydrostat"]["initial_modulus_Pa"].get<double>(), 0);

  ASSERT_TRUE(r.contains("cavity_expansion")) << run.out;
  const json& table = r["cavity_expansion"]["table"];
  ASSERT_TRUE(table.is_array());
  ASSERT_GT(table.size(), 2u);
  EXPECT_EQ(static_cast<int>(table.size()), r["resistance_fit"]["points"].get<int>());
  double last_v = 0;
  for (const json& row : table) {
    for (const char* key :
         {"velocity_mps", "radial_stress_Pa", "law_stress_Pa", "front_speed_mps"}) {
      ASSERT_TRUE(row.contains(key)) << key;
      EXPECT_TRUE(std::isfinite(row[key].get<double>())) << key;
    }
    ASSERT_TRUE(row.contains("regime"));
    EXPECT_TRUE(row["regime"].is_string());
    EXPECT_GT(row["velocity_mps"].get<double>(), last_v);
    last_v = row["velocity_mps"].get<double>();
    EXPECT_GT(row["radial_stress_Pa"].get<double>(), 0);
  }
}

TEST(Cli, LawTextRuns) {
  const CliRun run = run_cli({"law"});
  ASSERT_EQ(run.status, 0) << describe(run);
  for (const char* fragment : {"R (static)", "B (inertial)", "hydrostat", "NLopt", "regime"}) {
    EXPECT_NE(run.out.find(fragment), std::string::npos) << fragment << "\n" << run.out;
  }
}

TEST(Cli, LawOverrideSoilPrintsOnlyTheLaw) {
  const TempDir dir;
  const fs::path soil = dir / "override.toml";
  spit(soil, replace(slurp(kSoilToml), "[hydrostat]\n",
                     "[resistance]\nstatic_Pa = 2.0e5\ninertial_B = 1.1\n\n[hydrostat]\n"));
  copy_soil(dir);
  const CliRun run = run_cli({"law", "--soil", soil.string(), "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const json r = parse_json(run);
  EXPECT_EQ(r["law"]["source"], "override");
  EXPECT_DOUBLE_EQ(r["law"]["static_Pa"].get<double>(), 2.0e5);
  EXPECT_DOUBLE_EQ(r["law"]["inertial_B"].get<double>(), 1.1);
  EXPECT_FALSE(r.contains("cavity_expansion"));
  EXPECT_FALSE(r.contains("hydrostat"));

  // With static strength the body can be run to rest.
  const CliRun sim = run_cli({"simulate", "--velocity", "35", "--angle", "90", "--soil",
                              soil.string(), "--stop-velocity", "0", "--format", "json"});
  ASSERT_EQ(sim.status, 0) << describe(sim);
  const json s = parse_json(sim);
  EXPECT_EQ(s["law"]["source"], "override");
  EXPECT_GT(s["depth_m"].get<double>(), 0);
}

TEST(Cli, HelpAndVersionExitZero) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--help"}, std::vector<std::string>{"simulate", "--help"},
        std::vector<std::string>{"law", "--help"}}) {
    const CliRun run = run_cli(args);
    EXPECT_EQ(run.status, 0) << describe(run);
    EXPECT_NE(run.out.find("--"), std::string::npos) << describe(run);
  }
  const CliRun help = run_cli({"simulate", "--help"});
  for (const char* option : {"--velocity", "--angle", "--soil", "--imitator", "--stop-velocity",
                             "--t-max", "--history", "--no-cap", "--format"}) {
    EXPECT_NE(help.out.find(option), std::string::npos) << option << "\n" << help.out;
  }
  const CliRun version = run_cli({"--version"});
  EXPECT_EQ(version.status, 0) << describe(version);
  EXPECT_NE(version.out.find(SOILPEN_VERSION), std::string::npos) << describe(version);
}

// ---------------------------------------------------------------------------------------
// Bad input: exit 2 with a message naming the option or file
// ---------------------------------------------------------------------------------------

TEST(Cli, AngleZeroIsRejected) {
  expect_bad_input(run_cli({"simulate", "--velocity", "45", "--angle", "0"}),
                   {"--angle", "(0, 90]"});
}

TEST(Cli, Angle95IsRejected) {
  expect_bad_input(run_cli({"simulate", "--velocity", "45", "--angle", "95"}),
                   {"--angle", "(0, 90]", "95"});
}

TEST(Cli, NegativeVelocityIsRejected) {
  expect_bad_input(run_cli({"simulate", "--velocity", "-5", "--angle", "80"}),
                   {"--velocity", "> 0"});
  expect_bad_input(run_cli({"simulate", "--velocity=45,-5", "--angle", "80"}),
                   {"--velocity", "> 0"});
}

TEST(Cli, NanVelocityIsRejected) {
  expect_bad_input(run_cli({"simulate", "--velocity", "nan", "--angle", "80"}),
                   {"--velocity", "finite"});
}

TEST(Cli, BadTmaxAndStopVelocityAreRejected) {
  expect_bad_input(run_cli({"simulate", "--velocity", "45", "--angle", "80", "--t-max", "0"}),
                   {"--t-max", "> 0"});
  expect_bad_input(
      run_cli({"simulate", "--velocity", "45", "--angle", "80", "--stop-velocity", "-1"}),
      {"--stop-velocity", ">= 0"});
}

TEST(Cli, StopVelocityZeroOnCohesionlessSoilIsRejected) {
  const CliRun run =
      run_cli({"simulate", "--velocity", "45", "--angle", "80", "--stop-velocity", "0"});
  expect_bad_input(run, {"--stop-velocity", "static strength", "never"});
}

TEST(Cli, HistoryWithSeveralVelocitiesIsRejected) {
  const TempDir dir;
  expect_bad_input(run_cli({"simulate", "--velocity", "35,45", "--angle", "80", "--history",
                            (dir / "h.csv").string()}),
                   {"--history", "single"});
  EXPECT_FALSE(fs::exists(dir / "h.csv"));
}

TEST(Cli, MissingSoilFileIsNamed) {
  const TempDir dir;
  const fs::path missing = dir / "no_such_soil.toml";
  expect_bad_input(
      run_cli({"simulate", "--velocity", "45", "--angle", "80", "--soil", missing.string()}),
      {missing.string()});
  expect_bad_input(run_cli({"law", "--soil", missing.string()}), {missing.string()});
}

TEST(Cli, MalformedSoilTomlNamesFileAndLine) {
  const TempDir dir;
  const fs::path soil = copy_soil(dir);
  const std::string original = slurp(soil);
  const std::string broken =
      replace(original, "shear_modulus_MPa = 1.84", "shear_modulus_MPa = 1.84 MPa");
  spit(soil, broken);
  const int line = line_of(broken, "shear_modulus_MPa = 1.84 MPa");
  expect_bad_input(
      run_cli({"simulate", "--velocity", "45", "--angle", "80", "--soil", soil.string()}),
      {soil.string() + ":" + std::to_string(line)});

  // A well-formed file with a value of the wrong type: the key is named too.
  const std::string wrong_type =
      replace(original, "shear_modulus_MPa = 1.84", "shear_modulus_MPa = \"soft\"");
  spit(soil, wrong_type);
  expect_bad_input(run_cli({"law", "--soil", soil.string()}),
                   {soil.string() + ":" + std::to_string(line), "shear_modulus_MPa"});
}

TEST(Cli, NonMonotoneHydrostatIsRejected) {
  const TempDir dir;
  const fs::path soil = copy_soil(dir);
  const fs::path csv = dir / "dry_loose_sand_hydrostat.csv";
  const std::string broken = replace(slurp(csv), "-0.24,9.210", "-0.24,4.000");
  spit(csv, broken);
  const int line = line_of(broken, "-0.24,4.000");
  expect_bad_input(
      run_cli({"simulate", "--velocity", "45", "--angle", "80", "--soil", soil.string()}),
      {csv.string() + ":" + std::to_string(line), "pressure"});
}

TEST(Cli, BadCapTableNamesFileLineAndKey) {
  const TempDir dir;
  const fs::path imitator = dir / "trainer.toml";
  const std::string broken = replace(slurp(kCapFixtureToml), "zone_stroke_mm = [0.7, 0.6, 0.5]",
                                     "zone_stroke_mm = [0.7, 0.6]");
  spit(imitator, broken);
  const int line = line_of(broken, "zone_stroke_mm = [0.7, 0.6]");
  expect_bad_input(
      run_cli({"simulate", "--velocity", "45", "--angle", "80", "--imitator", imitator.string(),
               "--format", "json"}),
      {imitator.string() + ":" + std::to_string(line), "cap.zone_stroke_mm", "exactly 3"});

  // Still rejected with --no-cap: a bad input file is never silently accepted.
  const std::string negative =
      replace(slurp(kCapFixtureToml), "cut_depth_mm = 0.1", "cut_depth_mm = -0.1");
  spit(imitator, negative);
  expect_bad_input(
      run_cli({"simulate", "--velocity", "45", "--angle", "80", "--imitator", imitator.string(),
               "--no-cap"}),
      {imitator.string() + ":" + std::to_string(line_of(negative, "cut_depth_mm = -0.1")),
       "cap.cut_depth_mm", ">= 0"});
}

// Bad cap inputs through the binary: a negative zone thickness, a negative stroke and cuts
// deeper than the thinnest zone each exit 2 naming the file, line, key and what was expected.
TEST(Cli, BadCapValuesExitTwoNamingTheKey) {
  const TempDir dir;
  const fs::path imitator = dir / "trainer.toml";
  struct Case {
    std::string from, to, key, expected;
  };
  const std::vector<Case> cases = {
      {"zone_thickness_mm = [0.6, 0.8, 1.0]", "zone_thickness_mm = [0.6, -0.8, 1.0]",
       "cap.zone_thickness_mm[1]", "wall thickness > 0"},
      {"zone_stroke_mm = [0.7, 0.6, 0.5]", "zone_stroke_mm = [0.7, -0.6, 0.5]",
       "cap.zone_stroke_mm[1]", "crush stroke > 0"},
      {"cut_depth_mm = 0.1 ", "cut_depth_mm = 0.7 ", "cap.cut_depth_mm",
       "less than every zone thickness"},
      // The inertial face's mass: >= 0 and below the imitator's 3.2 kg.
      {"stud_travel_threshold_mm = 0.0", "face_mass_g = -1.0", "cap.face_mass_g",
       "face mass >= 0 in g"},
      {"stud_travel_threshold_mm = 0.0", "face_mass_g = nan", "cap.face_mass_g",
       "face mass >= 0 in g"},
      {"stud_travel_threshold_mm = 0.0", "face_mass_g = 3200.0", "cap.face_mass_g",
       "below the imitator's mass_kg = 3.2 kg"},
  };
  for (const Case& c : cases) {
    const std::string broken = replace(slurp(kCapFixtureToml), c.from, c.to);
    spit(imitator, broken);
    expect_bad_input(
        run_cli({"simulate", "--velocity", "45", "--angle", "80", "--imitator", imitator.string()}),
        {imitator.string() + ":" + std::to_string(line_of(broken, c.to)), c.key, c.expected});
  }
  // 0 m/s is not an impact.
  expect_bad_input(run_cli({"simulate", "--velocity", "0", "--angle", "80"}),
                   {"--velocity", "> 0"});
}

TEST(Cli, UnknownOptionIsRejected) {
  expect_bad_input(run_cli({"simulate", "--velocity", "45", "--angle", "80", "--bogus"}),
                   {"--bogus"});
  expect_bad_input(run_cli({"frobnicate"}), {"frobnicate"});
}

TEST(Cli, MissingRequiredOptionAndBadFormatAreRejected) {
  expect_bad_input(run_cli({"simulate", "--velocity", "45"}), {"--angle"});
  expect_bad_input(run_cli({"simulate", "--velocity", "abc", "--angle", "80"}), {"--velocity"});
  expect_bad_input(run_cli({"law", "--format", "xml"}), {"--format"});
  expect_bad_input(run_cli({}), {"subcommand"});
}
