// Tests of the input layer: the real data files, and one test per kind of bad input, each
// checking that the error names the file, the line and the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "soilpen/body/imitator.hpp"
#include "soilpen/flight/ballistics.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/hydrostat.hpp"
#include "soilpen/soil/resistance_law.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

#ifndef SOILPEN_SOURCE_DIR
#define SOILPEN_SOURCE_DIR "."
#endif

namespace fs = std::filesystem;
using soilpen::InputError;

namespace {

const fs::path kData = fs::path(SOILPEN_SOURCE_DIR) / "data";
const fs::path kSoilToml = kData / "soils" / "dry_loose_sand.toml";
const fs::path kHydrostatCsv = kData / "soils" / "dry_loose_sand_hydrostat.csv";
const fs::path kImitatorToml = kData / "imitators" / "trainer.toml";
// The trainer with the cap values assumed before the calibration: the bad-input tests edit
// copies of its text, independent of the calibrated numbers in kImitatorToml.
const fs::path kCapFixtureToml = kData / "imitators" / "trainer_assumed_cap.toml";

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// `text` with the first occurrence of `from` replaced by `to` (which must exist).
std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "template lacks '" << from << "'";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

/// 1-based line of the first occurrence of `needle` in `text`.
int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << "text lacks '" << needle << "'";
  if (pos == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

/// Runs `f`, which must throw InputError whose message contains every fragment.
InputError expect_input_error(const std::function<void()>& f,
                              std::initializer_list<std::string> fragments) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string message = e.what();
    for (const auto& fragment : fragments) {
      EXPECT_NE(message.find(fragment), std::string::npos)
          << "message '" << message << "' lacks '" << fragment << "'";
    }
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a non-InputError: " << e.what();
    return InputError("", 0, "", "");
  }
  ADD_FAILURE() << "did not throw";
  return InputError("", 0, "", "");
}

std::string at_line(const fs::path& file, int line) {
  return file.filename().string() + ":" + std::to_string(line) + ":";
}

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("soilpen_test_io_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(counter++) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    spit(path, text);
    return path;
  }

  /// A soil TOML in the temp folder, next to a copy of the real hydrostat CSV.
  fs::path write_soil(const std::string& text) const {
    fs::copy_file(kHydrostatCsv, dir_ / kHydrostatCsv.filename(),
                  fs::copy_options::overwrite_existing);
    return write("soil.toml", text);
  }

  fs::path dir_;
};

// ---------------------------------------------------------------------------------------
// InputError
// ---------------------------------------------------------------------------------------

TEST(InputErrorTest, MessageFormat) {
  EXPECT_STREQ(InputError("a.toml", 3, "mat14.a2", "a number").what(),
               "a.toml:3: key 'mat14.a2': expected a number");
  EXPECT_STREQ(InputError("a.toml", 0, "mat14.a2", "a number").what(),
               "a.toml: key 'mat14.a2': expected a number");
  EXPECT_STREQ(InputError("a.toml", 7, "", "valid TOML").what(), "a.toml:7: expected valid TOML");
  const InputError e("f", 2, "k", "x");
  EXPECT_EQ(e.file(), "f");
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.key(), "k");
  EXPECT_EQ(e.expected(), "x");
}

// ---------------------------------------------------------------------------------------
// The real data files
// ---------------------------------------------------------------------------------------

TEST(IoRealData, DryLooseSandAsPrinted) {
  const soilpen::Soil soil = soilpen::read_soil(kSoilToml);
  EXPECT_EQ(soil.name, "dry loose sand");
  EXPECT_EQ(soil.source, kSoilToml.string());
  EXPECT_EQ(soil.mat14.density_kg_m3, 1700.0);
  EXPECT_DOUBLE_EQ(soil.mat14.shear_modulus_Pa, 1.84e6);
  EXPECT_DOUBLE_EQ(soil.mat14.bulk_unloading_Pa, 69e6);
  EXPECT_EQ(soil.mat14.a0_Pa2, 0.0);
  EXPECT_EQ(soil.mat14.a1_Pa, 0.0);
  EXPECT_EQ(soil.mat14.a2, 0.3);
  EXPECT_DOUBLE_EQ(soil.mat14.pressure_cutoff_Pa, -50e6);
  EXPECT_EQ(soil.mat14.vcr, 0.0);
  EXPECT_EQ(soil.mat14.ref, 0.0);
  EXPECT_FALSE(soil.resistance_override.has_value());
  ASSERT_TRUE(soil.hydrostat.has_value());
  const soilpen::HydrostatCurve& h = *soil.hydrostat;
  ASSERT_EQ(h.ln_volume_ratio.size(), 10u);
  ASSERT_EQ(h.pressure_Pa.size(), 10u);
  EXPECT_EQ(h.ln_volume_ratio.front(), 0.0);
  EXPECT_EQ(h.pressure_Pa.front(), 0.0);
  EXPECT_DOUBLE_EQ(h.ln_volume_ratio.back(), -0.35);
  EXPECT_DOUBLE_EQ(h.pressure_Pa.back(), 15.594e6);
  EXPECT_EQ(fs::path(h.source).filename(), "dry_loose_sand_hydrostat.csv");
}

TEST(IoRealData, CorrectedShearModulusVariant) {
  const soilpen::Soil soil = soilpen::read_soil(kData / "soils" / "dry_loose_sand_G30.toml");
  EXPECT_DOUBLE_EQ(soil.mat14.shear_modulus_Pa, 30e6);
  EXPECT_TRUE(soil.hydrostat.has_value());
}

TEST(IoRealData, HydrostatCsvDirectly) {
  const soilpen::HydrostatCurve h = soilpen::read_hydrostat_csv(kHydrostatCsv);
  ASSERT_EQ(h.pressure_Pa.size(), 10u);
  EXPECT_DOUBLE_EQ(h.pressure_Pa[1], 1.188e6);
  EXPECT_DOUBLE_EQ(h.ln_volume_ratio[1], -0.04);
  EXPECT_EQ(h.source, kHydrostatCsv.string());
}

TEST(IoRealData, TrainerImitator) {
  const soilpen::Imitator im = soilpen::read_imitator(kCapFixtureToml);
  EXPECT_EQ(im.name, "trainer");
  EXPECT_EQ(im.source, kCapFixtureToml.string());
  EXPECT_DOUBLE_EQ(im.mass_kg, 3.2);
  EXPECT_DOUBLE_EQ(im.diameter_m, 0.082);
  EXPECT_DOUBLE_EQ(im.length_m, 0.33);
  EXPECT_DOUBLE_EQ(im.friction_soil, 0.4);
  EXPECT_EQ(im.nose.shape, soilpen::NoseShape::ogive);
  EXPECT_DOUBLE_EQ(im.nose.crh, 1.5);
  EXPECT_TRUE(im.nose.table.empty());

  ASSERT_TRUE(im.cap.has_value());
  const soilpen::CapSpec& cap = *im.cap;
  EXPECT_DOUBLE_EQ(cap.face_diameter_m, 0.030);
  const double thickness[] = {0.6e-3, 0.8e-3, 1.0e-3};
  const double diameter[] = {0.030, 0.032, 0.034};
  const double stroke[] = {0.7e-3, 0.6e-3, 0.5e-3};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(cap.zones[i].thickness_m, thickness[i]) << i;
    EXPECT_DOUBLE_EQ(cap.zones[i].diameter_m, diameter[i]) << i;
    EXPECT_DOUBLE_EQ(cap.zones[i].stroke_m, stroke[i]) << i;
  }
  EXPECT_NEAR(cap.total_stroke_m(), 1.8e-3, 1e-15);
  EXPECT_DOUBLE_EQ(cap.cut_depth_m, 0.1e-3);
  EXPECT_DOUBLE_EQ(cap.collapse_coefficient, 6.0);
  EXPECT_DOUBLE_EQ(cap.yield_stress_Pa, 240e6);
  EXPECT_DOUBLE_EQ(cap.tangent_modulus_Pa, 1050e6);
  EXPECT_DOUBLE_EQ(cap.youngs_modulus_Pa, 70e9);
  EXPECT_DOUBLE_EQ(cap.representative_plastic_strain, 0.1);
  EXPECT_DOUBLE_EQ(cap.cowper_symonds_D_per_s, 6500.0);
  EXPECT_DOUBLE_EQ(cap.cowper_symonds_q, 4.0);
  EXPECT_DOUBLE_EQ(cap.friction_body_cap, 0.15);
  EXPECT_DOUBLE_EQ(cap.energy_threshold_J, 5.0);
  EXPECT_EQ(cap.stud_travel_threshold_m, 0.0);
  EXPECT_TRUE(cap.valid());
}

TEST(IoRealData, DefaultDataDir) {
  const char* old = std::getenv("SOILPEN_DATA_DIR");
  const std::string saved = old ? old : "";
  ::unsetenv("SOILPEN_DATA_DIR");
  EXPECT_EQ(soilpen::default_data_dir(), fs::path(SOILPEN_SOURCE_DIR "/data"));
  ::setenv("SOILPEN_DATA_DIR", "/somewhere/else", 1);
  EXPECT_EQ(soilpen::default_data_dir(), fs::path("/somewhere/else"));
  if (old) {
    ::setenv("SOILPEN_DATA_DIR", saved.c_str(), 1);
  } else {
    ::unsetenv("SOILPEN_DATA_DIR");
  }
}

// ---------------------------------------------------------------------------------------
// Soil TOML: good variants
// ---------------------------------------------------------------------------------------

TEST_F(IoTest, SoilIntegersAcceptedAsNumbers) {
  const std::string text =
      replace(slurp(kSoilToml), "density_kg_m3 = 1700.0", "density_kg_m3 = 1700");
  const soilpen::Soil soil = soilpen::read_soil(write_soil(text));
  EXPECT_EQ(soil.mat14.density_kg_m3, 1700.0);
}

TEST_F(IoTest, SoilResistanceOnly) {
  std::string text = slurp(kSoilToml);
  text = replace(text, "[hydrostat]", "[resistance]\nstatic_Pa = 2.0e5\ninertial_B = 1.2\n#");
  text = replace(text, "file = \"dry_loose_sand_hydrostat.csv\"", "");
  const soilpen::Soil soil = soilpen::read_soil(write("soil.toml", text));
  EXPECT_FALSE(soil.hydrostat.has_value());
  ASSERT_TRUE(soil.resistance_override.has_value());
  EXPECT_EQ(soil.resistance_override->static_Pa, 2.0e5);
  EXPECT_EQ(soil.resistance_override->inertial_B, 1.2);
  EXPECT_EQ(soil.resistance_override->linear_Pa_s_per_m, 0.0);
  EXPECT_EQ(soil.resistance_override->density_kg_m3, 1700.0);
}

TEST_F(IoTest, SoilResistanceWithLinearTermAndHydrostat) {
  const std::string text = slurp(kSoilToml) +
                           "\n[resistance]\nstatic_Pa = 0\ninertial_B = 1\n"
                           "linear_Pa_s_per_m = 3.5e3\n";
  const soilpen::Soil soil = soilpen::read_soil(write_soil(text));
  EXPECT_TRUE(soil.hydrostat.has_value());
  ASSERT_TRUE(soil.resistance_override.has_value());
  EXPECT_EQ(soil.resistance_override->linear_Pa_s_per_m, 3.5e3);
}

// ---------------------------------------------------------------------------------------
// Soil TOML: bad input
// ---------------------------------------------------------------------------------------

TEST_F(IoTest, SoilMalformedToml) {
  const std::string text = replace(slurp(kSoilToml), "a2 = 0.3", "a2 = = 0.3");
  const fs::path file = write_soil(text);
  const InputError e = expect_input_error([&] { soilpen::read_soil(file); },
                                          {at_line(file, line_of(text, "a2 = = 0.3")), "TOML"});
  EXPECT_EQ(e.line(), line_of(text, "a2 = = 0.3"));
}

TEST_F(IoTest, SoilUnreadableFile) {
  const fs::path file = dir_ / "does_not_exist.toml";
  expect_input_error([&] { soilpen::read_soil(file); }, {"does_not_exist.toml", "readable"});
}

TEST_F(IoTest, SoilMissingKey) {
  const std::string text = replace(slurp(kSoilToml), "shear_modulus_MPa = 1.84", "");
  const fs::path file = write_soil(text);
  const InputError e =
      expect_input_error([&] { soilpen::read_soil(file); },
                         {at_line(file, line_of(text, "[mat14]")), "key 'mat14.shear_modulus_MPa'",
                          "a finite number > 0 in MPa"});
  EXPECT_EQ(e.key(), "mat14.shear_modulus_MPa");
}

TEST_F(IoTest, SoilMissingTable) {
  std::string text = slurp(kSoilToml);
  text = text.substr(0, text.find("[mat14]")) + text.substr(text.find("[hydrostat]"));
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); }, {"soil.toml", "key 'mat14'"});
}

TEST_F(IoTest, SoilMissingName) {
  const std::string text = replace(slurp(kSoilToml), "name = \"dry loose sand\"", "");
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); }, {"soil.toml", "key 'name'", "string"});
}

TEST_F(IoTest, SoilWrongType) {
  const std::string text =
      replace(slurp(kSoilToml), "shear_modulus_MPa = 1.84", "shear_modulus_MPa = \"1.84\"");
  const fs::path file = write_soil(text);
  expect_input_error(
      [&] { soilpen::read_soil(file); },
      {at_line(file, line_of(text, "shear_modulus_MPa = \"1.84\"")),
       "key 'mat14.shear_modulus_MPa'", "a finite number > 0 in MPa", "got a string"});
}

TEST_F(IoTest, SoilTableOfWrongType) {
  std::string text = slurp(kSoilToml);
  text = "hydrostat = \"x.csv\"\n" + text.substr(0, text.find("[hydrostat]"));
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); },
                     {at_line(file, 1), "key 'hydrostat'", "a table"});
}

TEST_F(IoTest, SoilNegativeDensity) {
  const std::string text =
      replace(slurp(kSoilToml), "density_kg_m3 = 1700.0", "density_kg_m3 = -1700.0");
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); },
                     {at_line(file, line_of(text, "density_kg_m3 = -1700.0")),
                      "key 'mat14.density_kg_m3'", "> 0", "-1700"});
}

TEST_F(IoTest, SoilPositiveCutoffRejected) {
  const std::string text =
      replace(slurp(kSoilToml), "pressure_cutoff_MPa = -50.0", "pressure_cutoff_MPa = 5.0");
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); },
                     {at_line(file, line_of(text, "pressure_cutoff_MPa = 5.0")),
                      "key 'mat14.pressure_cutoff_MPa'", "<= 0"});
}

TEST_F(IoTest, SoilNaN) {
  const std::string text = replace(slurp(kSoilToml), "a2 = 0.3", "a2 = nan");
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); }, {at_line(file, line_of(text, "a2 = nan")),
                                                         "key 'mat14.a2'", "a finite number"});
}

TEST_F(IoTest, SoilInfinity) {
  const std::string text = replace(slurp(kSoilToml), "vcr = 0.0", "vcr = -inf");
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); },
                     {at_line(file, line_of(text, "vcr = -inf")), "key 'mat14.vcr'", "finite"});
}

TEST_F(IoTest, SoilUnknownKey) {
  const std::string text =
      replace(slurp(kSoilToml), "shear_modulus_MPa = 1.84", "shear_modulus_Mpa = 1.84");
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); },
                     {at_line(file, line_of(text, "shear_modulus_Mpa")),
                      "key 'mat14.shear_modulus_Mpa'", "did you mean 'shear_modulus_MPa'"});
}

TEST_F(IoTest, SoilUnknownTopLevelTable) {
  const std::string text = slurp(kSoilToml) + "\n[hydrostatt]\nfile = \"x.csv\"\n";
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); },
                     {at_line(file, line_of(text, "[hydrostatt]")), "key 'hydrostatt'"});
}

TEST_F(IoTest, SoilResistanceMissingInertialB) {
  const std::string text = slurp(kSoilToml) + "\n[resistance]\nstatic_Pa = 1e5\n";
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); },
                     {at_line(file, line_of(text, "[resistance]")), "key 'resistance.inertial_B'"});
}

TEST_F(IoTest, SoilResistanceNegativeLinearTerm) {
  const std::string text = slurp(kSoilToml) +
                           "\n[resistance]\nstatic_Pa = 1e5\ninertial_B = 1\n"
                           "linear_Pa_s_per_m = -1\n";
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); },
                     {at_line(file, line_of(text, "linear_Pa_s_per_m = -1")),
                      "key 'resistance.linear_Pa_s_per_m'", ">= 0"});
}

TEST_F(IoTest, SoilNeitherHydrostatNorResistance) {
  std::string text = slurp(kSoilToml);
  text = text.substr(0, text.find("[hydrostat]"));
  const fs::path file = write_soil(text);
  expect_input_error([&] { soilpen::read_soil(file); }, {"soil.toml", "hydrostat", "resistance"});
}

TEST_F(IoTest, SoilHydrostatErrorNamesTheCsv) {
  std::string csv = slurp(kHydrostatCsv);
  csv = replace(csv, "-0.16,5.528", "-0.16,5.5x8");
  write("bad_hydrostat.csv", csv);
  const std::string text =
      replace(slurp(kSoilToml), "dry_loose_sand_hydrostat.csv", "bad_hydrostat.csv");
  const fs::path file = write("soil.toml", text);
  expect_input_error(
      [&] { soilpen::read_soil(file); },
      {"bad_hydrostat.csv:" + std::to_string(line_of(csv, "5.5x8")) + ":", "key 'pressure_MPa'"});
}

TEST_F(IoTest, SoilHydrostatFileMissing) {
  const std::string text =
      replace(slurp(kSoilToml), "dry_loose_sand_hydrostat.csv", "no_such_file.csv");
  const fs::path file = write("soil.toml", text);
  expect_input_error([&] { soilpen::read_soil(file); }, {"no_such_file.csv", "readable"});
}

// ---------------------------------------------------------------------------------------
// CSV
// ---------------------------------------------------------------------------------------

TEST_F(IoTest, CsvCommentsBlanksAndSpaces) {
  const fs::path file = write("t.csv", "# comment\n\n  a , b \n1, 2\n  # another\n\n3,4e1\r\n");
  const soilpen::CsvTable t = soilpen::read_csv(file, {"a", "b"});
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.columns[0], "a");
  EXPECT_EQ(t.columns[1], "b");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1][1], 40.0);
  EXPECT_EQ(t.line_numbers[0], 4);
  EXPECT_EQ(t.line_numbers[1], 7);
  EXPECT_EQ(t.values("a"), (std::vector<double>{1.0, 3.0}));
  EXPECT_TRUE(t.has_column("b"));
  EXPECT_FALSE(t.has_column("c"));
  expect_input_error([&] { (void)t.column("c"); }, {"t.csv", "key 'c'"});
}

TEST_F(IoTest, CsvNonNumericCell) {
  const fs::path file = write("t.csv", "a,b\n1,2\n3,abc\n");
  const InputError e = expect_input_error(
      [&] {
        soilpen::read_csv(file, {"a", "b"});
      },
      {"t.csv:3:", "key 'b'", "'abc'"});
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "b");
}

TEST_F(IoTest, CsvTrailingGarbageInCell) {
  const fs::path file = write("t.csv", "a,b\n1,2.5e\n");
  expect_input_error([&] { soilpen::read_csv(file, {}); }, {"t.csv:2:", "key 'b'"});
}

TEST_F(IoTest, CsvNanCell) {
  const fs::path file = write("t.csv", "a,b\nnan,2\n");
  expect_input_error([&] { soilpen::read_csv(file, {}); },
                     {"t.csv:2:", "key 'a'", "a finite number"});
}

TEST_F(IoTest, CsvRaggedRow) {
  const fs::path file = write("t.csv", "a,b\n1,2\n3,4,5\n");
  expect_input_error([&] { soilpen::read_csv(file, {}); }, {"t.csv:3:", "2 cells", "got 3"});
}

TEST_F(IoTest, CsvShortRow) {
  const fs::path file = write("t.csv", "a,b\n1\n");
  expect_input_error([&] { soilpen::read_csv(file, {}); }, {"t.csv:2:", "2 cells", "got 1"});
}

TEST_F(IoTest, CsvEmpty) {
  const fs::path file = write("t.csv", "");
  expect_input_error([&] { soilpen::read_csv(file, {}); }, {"t.csv", "header"});
  const fs::path comments = write("c.csv", "# only a comment\n\n");
  expect_input_error([&] { soilpen::read_csv(comments, {}); }, {"c.csv", "header"});
}

TEST_F(IoTest, CsvHeaderOnly) {
  const fs::path file = write("t.csv", "# c\na,b\n");
  expect_input_error([&] { soilpen::read_csv(file, {"a"}); }, {"t.csv:2:", "data row"});
}

TEST_F(IoTest, CsvMissingColumn) {
  const fs::path file = write("t.csv", "# c\nln_volume_ratio,pressure\n0,0\n-0.1,1\n");
  expect_input_error([&] { soilpen::read_hydrostat_csv(file); },
                     {"t.csv:2:", "key 'pressure_MPa'", "column"});
}

TEST_F(IoTest, CsvDuplicateColumn) {
  const fs::path file = write("t.csv", "a,a\n1,2\n");
  expect_input_error([&] { soilpen::read_csv(file, {}); }, {"t.csv:1:", "key 'a'", "unique"});
}

// ---------------------------------------------------------------------------------------
// Hydrostat CSV
// ---------------------------------------------------------------------------------------

TEST_F(IoTest, HydrostatNonMonotonePressure) {
  const std::string csv = replace(slurp(kHydrostatCsv), "-0.20,7.280", "-0.20,5.000");
  const fs::path file = write("h.csv", csv);
  expect_input_error([&] { soilpen::read_hydrostat_csv(file); },
                     {at_line(file, line_of(csv, "-0.20,5.000")), "key 'pressure_MPa'",
                      "expected pressure increasing with compression"});
}

TEST_F(IoTest, HydrostatNonMonotoneVolume) {
  const std::string csv = replace(slurp(kHydrostatCsv), "-0.20,7.280", "-0.15,7.280");
  const fs::path file = write("h.csv", csv);
  expect_input_error(
      [&] { soilpen::read_hydrostat_csv(file); },
      {at_line(file, line_of(csv, "-0.15,7.280")), "key 'ln_volume_ratio'", "decreasing"});
}

TEST_F(IoTest, HydrostatPositiveVolumeRatio) {
  const fs::path file = write("h.csv", "ln_volume_ratio,pressure_MPa\n0.01,0\n-0.1,1\n");
  expect_input_error([&] { soilpen::read_hydrostat_csv(file); },
                     {"h.csv:2:", "key 'ln_volume_ratio'", "<= 0"});
}

TEST_F(IoTest, HydrostatNegativePressure) {
  const fs::path file = write("h.csv", "ln_volume_ratio,pressure_MPa\n0,-1\n-0.1,1\n");
  expect_input_error([&] { soilpen::read_hydrostat_csv(file); },
                     {"h.csv:2:", "key 'pressure_MPa'", ">= 0"});
}

TEST_F(IoTest, HydrostatTooManyPoints) {
  const std::string csv = slurp(kHydrostatCsv) + "-0.38,17.7\n";
  const fs::path file = write("h.csv", csv);
  expect_input_error([&] { soilpen::read_hydrostat_csv(file); },
                     {at_line(file, line_of(csv, "-0.38,17.7")), "at most 10", "got 11"});
}

TEST_F(IoTest, HydrostatTooFewPoints) {
  const fs::path file = write("h.csv", "ln_volume_ratio,pressure_MPa\n0,0\n");
  expect_input_error([&] { soilpen::read_hydrostat_csv(file); }, {"h.csv:2:", "at least 2"});
}

TEST_F(IoTest, HydrostatColumnsInAnyOrderWithExtras) {
  const fs::path file =
      write("h.csv", "note,pressure_MPa,ln_volume_ratio\n1,0,0\n2,1.5,-0.1\n3,2.5,-0.2\n");
  const soilpen::HydrostatCurve h = soilpen::read_hydrostat_csv(file);
  ASSERT_EQ(h.pressure_Pa.size(), 3u);
  EXPECT_DOUBLE_EQ(h.pressure_Pa[2], 2.5e6);
  EXPECT_DOUBLE_EQ(h.ln_volume_ratio[2], -0.2);
}

// ---------------------------------------------------------------------------------------
// Imitator TOML
// ---------------------------------------------------------------------------------------

std::string with_nose(const std::string& nose_body) {
  std::string text = slurp(kCapFixtureToml);
  return text.substr(0, text.find("[nose]")) + "[nose]\n" + nose_body;
}

TEST_F(IoTest, ImitatorTabulatedProfile) {
  const std::string text =
      with_nose("shape = \"tabulated\"\nprofile_mm = [[0.0, 0.0], [10.0, 20.0], [40, 41.0]]\n");
  const soilpen::Imitator im = soilpen::read_imitator(write("im.toml", text));
  EXPECT_EQ(im.nose.shape, soilpen::NoseShape::tabulated);
  ASSERT_EQ(im.nose.table.size(), 3u);
  EXPECT_DOUBLE_EQ(im.nose.table[1].first, 0.010);
  EXPECT_DOUBLE_EQ(im.nose.table[1].second, 0.020);
  EXPECT_DOUBLE_EQ(im.nose.table[2].second, 0.041);
}

TEST_F(IoTest, ImitatorConeHemisphereFlat) {
  const soilpen::Imitator cone =
      soilpen::read_imitator(write("c.toml", with_nose("shape = \"cone\"\ncone_length_mm = 60\n")));
  EXPECT_EQ(cone.nose.shape, soilpen::NoseShape::cone);
  EXPECT_DOUBLE_EQ(cone.nose.cone_length_m, 0.060);
  EXPECT_EQ(
      soilpen::read_imitator(write("h.toml", with_nose("shape = \"hemisphere\"\n"))).nose.shape,
      soilpen::NoseShape::hemisphere);
  EXPECT_EQ(soilpen::read_imitator(write("f.toml", with_nose("shape = \"flat\"\n"))).nose.shape,
            soilpen::NoseShape::flat);
}

// [drag] is read (no longer ignored): the tests of its values and bad inputs are in the
// "Imitator [drag] table" section at the end of the file.
TEST_F(IoTest, ImitatorDragReadAlongsideCap) {
  const soilpen::Imitator im = soilpen::read_imitator(kCapFixtureToml);
  EXPECT_EQ(im.name, "trainer");
  EXPECT_TRUE(im.cap.has_value());
  EXPECT_TRUE(im.drag.has_value());
}

// The optional mass properties for the planar model: absent by default (derived there),
// read in SI when given, out of range rejected with file, line and key.
TEST_F(IoTest, ImitatorMassPropertiesOptional) {
  const soilpen::Imitator plain = soilpen::read_imitator(kCapFixtureToml);
  EXPECT_FALSE(plain.centre_of_mass_from_tip_m.has_value());
  EXPECT_FALSE(plain.pitch_inertia_kg_m2.has_value());

  const std::string base = slurp(kCapFixtureToml);
  const std::string given = replace(base, "friction_soil = 0.4",
                                    "friction_soil = 0.4\ncentre_of_mass_from_tip_mm = 150\n"
                                    "pitch_inertia_kg_m2 = 0.031");
  const soilpen::Imitator im = soilpen::read_imitator(write("mp.toml", given));
  ASSERT_TRUE(im.centre_of_mass_from_tip_m.has_value());
  ASSERT_TRUE(im.pitch_inertia_kg_m2.has_value());
  EXPECT_DOUBLE_EQ(*im.centre_of_mass_from_tip_m, 0.150);
  EXPECT_DOUBLE_EQ(*im.pitch_inertia_kg_m2, 0.031);

  const std::string beyond =
      replace(base, "friction_soil = 0.4", "friction_soil = 0.4\ncentre_of_mass_from_tip_mm = 400");
  const fs::path f1 = write("beyond.toml", beyond);
  expect_input_error([&] { soilpen::read_imitator(f1); },
                     {at_line(f1, line_of(beyond, "centre_of_mass_from_tip_mm")),
                      "centre_of_mass_from_tip_mm", "length_mm = 330", "got 400"});
  const std::string negative =
      replace(base, "friction_soil = 0.4", "friction_soil = 0.4\npitch_inertia_kg_m2 = -0.1");
  const fs::path f2 = write("negative.toml", negative);
  expect_input_error([&] { soilpen::read_imitator(f2); },
                     {at_line(f2, line_of(negative, "pitch_inertia_kg_m2")), "pitch_inertia_kg_m2",
                      "> 0 in kg m^2", "got -0.1"});
}

// ---------------------------------------------------------------------------------------
// Imitator [cap] table
// ---------------------------------------------------------------------------------------

/// The trainer TOML with the [cap] table (and everything after it) removed.
std::string without_cap() {
  const std::string text = slurp(kCapFixtureToml);
  const auto pos = text.find("\n[cap]\n");
  EXPECT_NE(pos, std::string::npos);
  return text.substr(0, pos + 1);
}

TEST_F(IoTest, ImitatorWithoutCapHasNone) {
  const soilpen::Imitator im = soilpen::read_imitator(write("im.toml", without_cap()));
  EXPECT_FALSE(im.cap.has_value());
}

TEST_F(IoTest, CapOptionalStudThresholdAndIntegers) {
  std::string text = replace(slurp(kCapFixtureToml), "stud_travel_threshold_mm = 0.0", "");
  text = replace(text, "energy_threshold_J = 5.0", "energy_threshold_J = 7");
  text = replace(text, "zone_stroke_mm = [0.7, 0.6, 0.5]", "zone_stroke_mm = [1, 1, 1]");
  const soilpen::Imitator im = soilpen::read_imitator(write("im.toml", text));
  ASSERT_TRUE(im.cap.has_value());
  EXPECT_EQ(im.cap->stud_travel_threshold_m, 0.0);
  EXPECT_DOUBLE_EQ(im.cap->energy_threshold_J, 7.0);
  EXPECT_DOUBLE_EQ(im.cap->zones[2].stroke_m, 1e-3);

  // A stud threshold equal to the total stroke is allowed and stays valid in SI.
  const std::string full = replace(slurp(kCapFixtureToml), "stud_travel_threshold_mm = 0.0",
                                   "stud_travel_threshold_mm = 1.8");
  const soilpen::Imitator im_full = soilpen::read_imitator(write("full.toml", full));
  ASSERT_TRUE(im_full.cap.has_value());
  EXPECT_TRUE(im_full.cap->valid());
  EXPECT_NEAR(im_full.cap->stud_travel_threshold_m, 1.8e-3, 1e-15);
}

TEST_F(IoTest, CapNegativeThickness) {
  const std::string text = replace(slurp(kCapFixtureToml), "zone_thickness_mm = [0.6, 0.8, 1.0]",
                                   "zone_thickness_mm = [0.6, -0.8, 1.0]");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "zone_thickness_mm = [0.6, -0.8")),
                      "key 'cap.zone_thickness_mm[1]'", "> 0", "-0.8"});
}

TEST_F(IoTest, CapZeroStrokeNamesEntryAndItsLine) {
  const std::string text = replace(slurp(kCapFixtureToml), "zone_stroke_mm = [0.7, 0.6, 0.5]",
                                   "zone_stroke_mm = [\n  0.7,\n  0.6,\n  0.0,\n]");
  const fs::path file = write("im.toml", text);
  expect_input_error(
      [&] { soilpen::read_imitator(file); },
      {at_line(file, line_of(text, "  0.0,")), "key 'cap.zone_stroke_mm[2]'", "> 0", "got 0"});
}

TEST_F(IoTest, CapZoneArrayWrongLength) {
  const std::string text = replace(slurp(kCapFixtureToml), "zone_diameter_mm = [30.0, 32.0, 34.0]",
                                   "zone_diameter_mm = [30.0, 32.0]");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "zone_diameter_mm = [30.0, 32.0]")),
                      "key 'cap.zone_diameter_mm'", "exactly 3", "got 2 values"});
}

TEST_F(IoTest, CapZoneArrayNotAnArray) {
  const std::string text = replace(slurp(kCapFixtureToml), "zone_thickness_mm = [0.6, 0.8, 1.0]",
                                   "zone_thickness_mm = 0.8");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "zone_thickness_mm = 0.8")),
                      "key 'cap.zone_thickness_mm'", "exactly 3", "a floating-point number"});
}

TEST_F(IoTest, CapZoneEntryNotANumber) {
  const std::string text = replace(slurp(kCapFixtureToml), "zone_diameter_mm = [30.0, 32.0, 34.0]",
                                   "zone_diameter_mm = [30.0, \"32\", 34.0]");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "zone_diameter_mm = [30.0, \"32\"")),
                      "key 'cap.zone_diameter_mm[1]'", "a string"});
}

TEST_F(IoTest, CapZoneWiderThanBody) {
  const std::string text = replace(slurp(kCapFixtureToml), "zone_diameter_mm = [30.0, 32.0, 34.0]",
                                   "zone_diameter_mm = [30.0, 32.0, 90.0]");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "zone_diameter_mm = [30.0, 32.0, 90.0]")),
                      "key 'cap.zone_diameter_mm[2]'", "body diameter 82", "got 90"});
}

TEST_F(IoTest, CapCutDeeperThanAZone) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "cut_depth_mm = 0.1", "cut_depth_mm = 0.7");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "cut_depth_mm = 0.7")), "key 'cap.cut_depth_mm'",
                      "less than every zone thickness", "0.6", "got 0.7"});
}

TEST_F(IoTest, CapUnknownKey) {
  const std::string text = replace(slurp(kCapFixtureToml), "cut_depth_mm = 0.1",
                                   "cut_depth_mm = 0.1\ncut_dept_mm = 0.1");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "cut_dept_mm")), "key 'cap.cut_dept_mm'",
                      "in [cap]", "did you mean 'cut_depth_mm'"});
}

TEST_F(IoTest, CapNanThreshold) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "energy_threshold_J = 5.0", "energy_threshold_J = nan");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "energy_threshold_J = nan")),
                      "key 'cap.energy_threshold_J'", ">= 0", "nan"});
}

TEST_F(IoTest, CapFaceWiderThanBody) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "face_diameter_mm = 30.0", "face_diameter_mm = 90.0");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "face_diameter_mm = 90.0")),
                      "key 'cap.face_diameter_mm'", "diameter_mm = 82", "got 90"});
}

TEST_F(IoTest, CapYoungsModulusBelowTangent) {
  const std::string text = replace(slurp(kCapFixtureToml), "youngs_modulus_MPa = 70000.0",
                                   "youngs_modulus_MPa = 1000.0");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "youngs_modulus_MPa = 1000.0")),
                      "key 'cap.youngs_modulus_MPa'", "tangent modulus", "1050"});
}

TEST_F(IoTest, CapStudThresholdBeyondStroke) {
  const std::string text = replace(slurp(kCapFixtureToml), "stud_travel_threshold_mm = 0.0",
                                   "stud_travel_threshold_mm = 2.0");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "stud_travel_threshold_mm = 2.0")),
                      "key 'cap.stud_travel_threshold_mm'", "total stroke 1.8"});
}

// The stud-capsule criterion (include/soilpen/body/cap.hpp): criterion = "stud_contact" with
// its three keys (mass in g, gap in mm, threshold in J); "cap_energy" and an absent criterion
// are the default; the stud keys are checked wherever they appear.
std::string stud_contact_cap(const std::string& mass = "2.0", const std::string& gap = "1.2",
                             const std::string& threshold = "0.01") {
  return replace(slurp(kCapFixtureToml), "stud_travel_threshold_mm = 0.0",
                 "criterion = \"stud_contact\"\nstud_mass_g = " + mass + "\nstud_gap_mm = " + gap +
                     "\ncapsule_threshold_J = " + threshold);
}

TEST_F(IoTest, CapStudContactCriterionReadInSI) {
  const soilpen::Imitator im = soilpen::read_imitator(write("im.toml", stud_contact_cap()));
  ASSERT_TRUE(im.cap.has_value());
  EXPECT_EQ(im.cap->criterion, soilpen::InitiationCriterion::stud_contact);
  EXPECT_DOUBLE_EQ(im.cap->stud.stud_mass_kg, 2e-3);
  EXPECT_DOUBLE_EQ(im.cap->stud.gap_m, 1.2e-3);
  EXPECT_DOUBLE_EQ(im.cap->stud.capsule_threshold_J, 0.01);
  EXPECT_DOUBLE_EQ(im.cap->stud_travel_m(), 1.2e-3);
  EXPECT_DOUBLE_EQ(im.cap->initiation_threshold_J(), 0.01);
  EXPECT_TRUE(im.cap->valid());
  // A gap equal to the total stroke (1.8 mm) is allowed and stays within it in SI.
  const soilpen::Imitator full =
      soilpen::read_imitator(write("f.toml", stud_contact_cap("2", "1.8")));
  EXPECT_LE(full.cap->stud.gap_m, full.cap->total_stroke_m());
  EXPECT_TRUE(full.cap->valid());

  const soilpen::Imitator plain = soilpen::read_imitator(write("p.toml", slurp(kCapFixtureToml)));
  EXPECT_EQ(plain.cap->criterion, soilpen::InitiationCriterion::cap_energy);
  EXPECT_DOUBLE_EQ(plain.cap->initiation_threshold_J(), plain.cap->energy_threshold_J);
  const std::string named = replace(slurp(kCapFixtureToml), "stud_travel_threshold_mm = 0.0",
                                    "criterion = \"cap_energy\"");
  EXPECT_EQ(soilpen::read_imitator(write("n.toml", named)).cap->criterion,
            soilpen::InitiationCriterion::cap_energy);
}

TEST_F(IoTest, CapStudGapLargerThanTheStroke) {
  const std::string text = stud_contact_cap("2.0", "2.5");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "stud_gap_mm = 2.5")), "key 'cap.stud_gap_mm'",
                      "total stroke 1.8 mm", "got 2.5"});
}

TEST_F(IoTest, CapNegativeStudMass) {
  const std::string text = stud_contact_cap("-1.0");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "stud_mass_g = -1.0")), "key 'cap.stud_mass_g'",
                      "> 0 in g", "got -1"});
  // Checked also when the criterion is the default one.
  const std::string unused =
      replace(slurp(kCapFixtureToml), "stud_travel_threshold_mm = 0.0", "stud_mass_g = -1.0");
  const fs::path file2 = write("unused.toml", unused);
  expect_input_error([&] { soilpen::read_imitator(file2); },
                     {at_line(file2, line_of(unused, "stud_mass_g = -1.0")),
                      "key 'cap.stud_mass_g'", "> 0 in g", "stud_contact"});
}

// The inertial face's mass (include/soilpen/body/cap.hpp): face_mass_g in g, optional (absent:
// 0, the massless face), >= 0 and below the imitator's mass; a bad value names file, line, key.
TEST_F(IoTest, CapFaceMassReadInSIAndChecked) {
  const soilpen::Imitator plain = soilpen::read_imitator(write("p.toml", slurp(kCapFixtureToml)));
  EXPECT_EQ(plain.cap->face_mass_kg, 0.0);
  const std::string with =
      replace(slurp(kCapFixtureToml), "stud_travel_threshold_mm = 0.0", "face_mass_g = 4.5");
  EXPECT_DOUBLE_EQ(soilpen::read_imitator(write("w.toml", with)).cap->face_mass_kg, 4.5e-3);
  for (const std::string value : {"-1.0", "nan", "inf", "3200.0"}) {
    const std::string text =
        replace(slurp(kCapFixtureToml), "stud_travel_threshold_mm = 0.0", "face_mass_g = " + value);
    const fs::path file = write("im.toml", text);
    expect_input_error([&] { soilpen::read_imitator(file); },
                       {at_line(file, line_of(text, "face_mass_g = " + value)),
                        "key 'cap.face_mass_g'", "face mass >= 0 in g", "mass_kg = 3.2"});
  }
}

TEST_F(IoTest, CapNonPositiveCapsuleThreshold) {
  for (const std::string value : {"0.0", "-0.5"}) {
    const std::string text = stud_contact_cap("2.0", "1.2", value);
    const fs::path file = write("im.toml", text);
    expect_input_error([&] { soilpen::read_imitator(file); },
                       {at_line(file, line_of(text, "capsule_threshold_J = " + value)),
                        "key 'cap.capsule_threshold_J'", "> 0 in J"});
  }
}

TEST_F(IoTest, CapUnknownCriterion) {
  const std::string text =
      replace(stud_contact_cap(), "criterion = \"stud_contact\"", "criterion = \"stud_energy\"");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "criterion = ")), "key 'cap.criterion'",
                      "\"cap_energy\", \"stud_contact\"", "got 'stud_energy'"});
  const std::string number =
      replace(stud_contact_cap(), "criterion = \"stud_contact\"", "criterion = 2");
  const fs::path file2 = write("n.toml", number);
  expect_input_error(
      [&] { soilpen::read_imitator(file2); },
      {at_line(file2, line_of(number, "criterion = 2")), "key 'cap.criterion'", "an integer"});
}

TEST_F(IoTest, CapStudContactNeedsItsKeys) {
  const std::string text = replace(stud_contact_cap(), "stud_gap_mm = 1.2\n", "");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {"key 'cap.stud_gap_mm'", "stud_contact", "missing"});
  const std::string both = replace(stud_contact_cap(), "criterion = \"stud_contact\"",
                                   "criterion = \"stud_contact\"\nstud_travel_threshold_mm = 0.5");
  const fs::path file2 = write("both.toml", both);
  expect_input_error([&] { soilpen::read_imitator(file2); },
                     {at_line(file2, line_of(both, "stud_travel_threshold_mm = 0.5")),
                      "key 'cap.stud_travel_threshold_mm'", "stud_gap_mm"});
}

TEST_F(IoTest, CapFrictionOutOfRange) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "friction_body_cap = 0.15", "friction_body_cap = 1.0");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "friction_body_cap = 1.0")),
                      "key 'cap.friction_body_cap'", "< 1"});
}

TEST_F(IoTest, CapMissingKeyNamesTheTable) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "collapse_coefficient = 6.0", "# no collapse coefficient");
  const fs::path file = write("im.toml", text);
  expect_input_error(
      [&] { soilpen::read_imitator(file); },
      {at_line(file, line_of(text, "\n[cap]\n") + 1), "key 'cap.collapse_coefficient'", "missing"});
}

TEST_F(IoTest, CapNotATable) {
  // Top-level, so before the first table header.
  const std::string text = replace(without_cap(), "[nose]", "cap = 1\n\n[nose]");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "cap = 1")), "key 'cap'", "a table"});
}

TEST_F(IoTest, ImitatorTabulatedProfileDecreasing) {
  const std::string text = with_nose(
      "shape = \"tabulated\"\nprofile_mm = [\n  [0.0, 0.0],\n  [10.0, 30.0],\n  [20.0, 25.0],\n"
      "  [40.0, 41.0],\n]\n");
  const fs::path file = write("im.toml", text);
  expect_input_error(
      [&] { soilpen::read_imitator(file); },
      {at_line(file, line_of(text, "[20.0, 25.0]")), "key 'nose.profile_mm[2]'", "non-decreasing"});
}

TEST_F(IoTest, ImitatorTabulatedProfileSNotIncreasing) {
  const std::string text =
      with_nose("shape = \"tabulated\"\nprofile_mm = [[0.0, 0.0], [10.0, 20.0], [10.0, 41.0]]\n");
  const fs::path file = write("im.toml", text);
  expect_input_error(
      [&] { soilpen::read_imitator(file); },
      {at_line(file, line_of(text, "profile_mm")), "key 'nose.profile_mm[2]'", "increasing"});
}

TEST_F(IoTest, ImitatorTabulatedProfileWrongEndRadius) {
  const std::string text =
      with_nose("shape = \"tabulated\"\nprofile_mm = [[0.0, 0.0], [10.0, 20.0], [40.0, 40.0]]\n");
  const fs::path file = write("im.toml", text);
  expect_input_error(
      [&] { soilpen::read_imitator(file); },
      {at_line(file, line_of(text, "profile_mm")), "key 'nose.profile_mm[2]'", "41"});
}

TEST_F(IoTest, ImitatorTabulatedProfileBadPair) {
  const std::string text =
      with_nose("shape = \"tabulated\"\nprofile_mm = [[0.0, 0.0], [10.0], [40.0, 41.0]]\n");
  const fs::path file = write("im.toml", text);
  expect_input_error(
      [&] { soilpen::read_imitator(file); },
      {at_line(file, line_of(text, "profile_mm")), "key 'nose.profile_mm[1]'", "pair"});
}

TEST_F(IoTest, ImitatorNegativeMass) {
  const std::string text = replace(slurp(kCapFixtureToml), "mass_kg = 3.2", "mass_kg = -3.2");
  const fs::path file = write("im.toml", text);
  expect_input_error(
      [&] { soilpen::read_imitator(file); },
      {at_line(file, line_of(text, "mass_kg = -3.2")), "key 'mass_kg'", "> 0", "-3.2"});
}

TEST_F(IoTest, ImitatorFrictionOutOfRange) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "friction_soil = 0.4", "friction_soil = 1.0");
  const fs::path file = write("im.toml", text);
  expect_input_error(
      [&] { soilpen::read_imitator(file); },
      {at_line(file, line_of(text, "friction_soil = 1.0")), "key 'friction_soil'", "< 1"});
}

TEST_F(IoTest, ImitatorUnknownNoseShape) {
  const std::string text = with_nose("shape = \"spike\"\n");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "spike")), "key 'nose.shape'", "ogive", "spike"});
}

TEST_F(IoTest, ImitatorOgiveNeedsCrh) {
  const std::string text = with_nose("shape = \"ogive\"\n");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "[nose]")), "key 'nose.crh'", ">= 0.5"});
}

TEST_F(IoTest, ImitatorCrhTooSmall) {
  const std::string text = with_nose("shape = \"ogive\"\ncrh = 0.4\n");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "crh = 0.4")), "key 'nose.crh'", ">= 0.5"});
}

TEST_F(IoTest, ImitatorKeyIrrelevantToShape) {
  const std::string text = with_nose("shape = \"cone\"\ncone_length_mm = 60\ncrh = 1.5\n");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "crh = 1.5")), "key 'nose.crh'"});
}

TEST_F(IoTest, ImitatorUnknownTopLevelKey) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "length_mm = 330.0", "length_mm = 330.0\nmass_g = 3200");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "mass_g")), "key 'mass_g'"});
}

TEST_F(IoTest, ImitatorMalformedToml) {
  const std::string text = replace(slurp(kCapFixtureToml), "[nose]", "[nose");
  const fs::path file = write("im.toml", text);
  expect_input_error([&] { soilpen::read_imitator(file); },
                     {at_line(file, line_of(text, "[nose")), "TOML"});
}

// ---------------------------------------------------------------------------------------
// write_file_atomically
// ---------------------------------------------------------------------------------------

TEST_F(IoTest, WriteFileAtomically) {
  const fs::path file = dir_ / "out.csv";
  std::string big(1 << 20, 'x');
  big += "\nend\n";
  soilpen::write_file_atomically(file, big);
  EXPECT_EQ(slurp(file), big);
  soilpen::write_file_atomically(file, "short\n");
  EXPECT_EQ(slurp(file), "short\n");
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    ++entries;
    EXPECT_EQ(entry.path().filename(), "out.csv");
  }
  EXPECT_EQ(entries, 1);
}

TEST_F(IoTest, WriteFileAtomicallyUnwritableFolder) {
  const fs::path file = dir_ / "no_such_folder" / "out.csv";
  expect_input_error([&] { soilpen::write_file_atomically(file, "x"); },
                     {"out.csv", "a writable file"});
  EXPECT_FALSE(fs::exists(dir_ / "no_such_folder"));
}

TEST_F(IoTest, WriteFileAtomicallyOntoFolderFailsAndCleansUp) {
  const fs::path target = dir_ / "a_folder";
  fs::create_directories(target / "child");
  expect_input_error([&] { soilpen::write_file_atomically(target, "x"); },
                     {"a_folder", "a writable file"});
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    ++entries;
    EXPECT_EQ(entry.path().filename(), "a_folder");
  }
  EXPECT_EQ(entries, 1);
}

// ---------------------------------------------------------------------------------------
// soil.cpp and resistance_law.cpp
// ---------------------------------------------------------------------------------------

TEST(IoSoilYield, CohesionlessDruckerPrager) {
  soilpen::Mat14Constants m;  // a0 = a1 = 0, a2 = 0.3
  const double k = std::sqrt(3 * 0.3);
  EXPECT_DOUBLE_EQ(m.yield_stress_difference(1e6), k * 1e6);
  EXPECT_EQ(m.yield_stress_difference(0), 0.0);
  EXPECT_DOUBLE_EQ(m.yield_slope(1e6), k);
  EXPECT_DOUBLE_EQ(m.yield_slope(0), k);
}

TEST(IoSoilYield, GeneralSurfaceAndNegativeRadicand) {
  soilpen::Mat14Constants m;
  m.a0_Pa2 = 1e10;
  m.a1_Pa = 2e3;
  m.a2 = 0.3;
  const double p = 2e5;
  const double h = 1.0;
  const double numeric =
      (m.yield_stress_difference(p + h) - m.yield_stress_difference(p - h)) / (2 * h);
  EXPECT_NEAR(m.yield_slope(p), numeric, 1e-6 * std::abs(numeric));
  soilpen::Mat14Constants t;
  t.a0_Pa2 = -1e10;
  t.a1_Pa = 0;
  t.a2 = 0.3;
  EXPECT_EQ(t.yield_stress_difference(1e3), 0.0);
  EXPECT_EQ(t.yield_slope(1e3), 0.0);
}

TEST(IoResistanceLaw, Valid) {
  soilpen::ResistanceLaw law;
  EXPECT_TRUE(law.valid());
  law.static_Pa = -1;
  EXPECT_FALSE(law.valid());
  law.static_Pa = 0;
  law.density_kg_m3 = 0;
  EXPECT_FALSE(law.valid());
  law.density_kg_m3 = 1700;
  law.inertial_B = std::nan("");
  EXPECT_FALSE(law.valid());
  law.inertial_B = 1;
  law.linear_Pa_s_per_m = -1;
  EXPECT_FALSE(law.valid());
}

// ---------------------------------------------------------------------------------------
// SHA-256 (FIPS 180-4 test vectors, FIPS 180-2 appendix B)
// ---------------------------------------------------------------------------------------

TEST(IoSha256, EmptyString) {
  EXPECT_EQ(soilpen::sha256_hex(""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(IoSha256, Abc) {
  EXPECT_EQ(soilpen::sha256_hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(IoSha256, TwoBlockMessage448Bits) {
  EXPECT_EQ(soilpen::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(IoSha256, MillionAs) {
  EXPECT_EQ(soilpen::sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(IoSha256, PaddingBoundaries) {
  // 55, 56 and 64 bytes straddle the one-block / two-block padding boundary; the digests are
  // those of coreutils sha256sum.
  EXPECT_EQ(soilpen::sha256_hex(std::string(55, 'a')),
            "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(soilpen::sha256_hex(std::string(56, 'a')),
            "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  EXPECT_EQ(soilpen::sha256_hex(std::string(64, 'a')),
            "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

TEST_F(IoTest, Sha256FileEqualsStringHash) {
  std::string text = "# a file with binary bytes\n";
  for (int i = 0; i < 70000; ++i) text += static_cast<char>(i % 256);
  const fs::path file = write("bytes.bin", text);
  EXPECT_EQ(soilpen::sha256_file(file), soilpen::sha256_hex(text));
  EXPECT_EQ(soilpen::sha256_file(write("empty.txt", "")),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(soilpen::sha256_file(kCapFixtureToml), soilpen::sha256_hex(slurp(kCapFixtureToml)));
}

TEST_F(IoTest, Sha256FileUnreadable) {
  expect_input_error([&] { (void)soilpen::sha256_file(dir_ / "missing.toml"); },
                     {"missing.toml", "a readable file"});
  expect_input_error([&] { (void)soilpen::sha256_file(dir_); }, {"a file, not a folder"});
}

}  // namespace

namespace {

// An imitator file holds the cap of a fit record (pasted at full precision: the same doubles,
// up to the mm -> m -> mm round trip here, 1e-15), with the same body and nose as the fixture.
void expect_cap_of_record(const fs::path& imitator, const std::string& record_name) {
  SCOPED_TRACE(imitator.filename().string() + " against " + record_name);
  const soilpen::Imitator im = soilpen::read_imitator(imitator);
  const soilpen::Imitator fixture = soilpen::read_imitator(kCapFixtureToml);
  EXPECT_EQ(im.mass_kg, fixture.mass_kg);
  EXPECT_EQ(im.diameter_m, fixture.diameter_m);
  EXPECT_EQ(im.nose.crh, fixture.nose.crh);
  ASSERT_TRUE(im.cap.has_value());
  std::ifstream in(fs::path(SOILPEN_SOURCE_DIR) / "fits" / record_name);
  const nlohmann::json record = nlohmann::json::parse(in);
  const nlohmann::json& cap = record.at("cap");
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-15 * std::abs(b); };
  EXPECT_TRUE(near(im.cap->face_diameter_m * 1e3, cap.at("face_diameter_mm").get<double>()));
  EXPECT_TRUE(near(im.cap->collapse_coefficient, cap.at("collapse_coefficient").get<double>()));
  EXPECT_TRUE(near(im.cap->energy_threshold_J, cap.at("energy_threshold_J").get<double>()));
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(
        near(im.cap->zones[i].thickness_m * 1e3, cap.at("zone_thickness_mm")[i].get<double>()))
        << i;
    EXPECT_TRUE(near(im.cap->zones[i].stroke_m * 1e3, cap.at("zone_stroke_mm")[i].get<double>()))
        << i;
    EXPECT_TRUE(
        near(im.cap->zones[i].diameter_m * 1e3, cap.at("zone_diameter_mm")[i].get<double>()))
        << i;
  }
  EXPECT_EQ(im.cap->cut_depth_m * 1e3, cap.at("cut_depth_mm").get<double>());
}

// The default trainer.toml holds the S2-S6 cap of fits/cap_trainer_s2s6_monotone.json (S6 at
// every deeper cut of its set); the previous default, the cap of
// fits/cap_trainer_s2s6_safe.json, is kept in trainer_cap_s2s6_safe.toml, and the one before,
// the cap of fits/cap_trainer.json, in trainer_cap_s3s5.toml.
TEST(IoRealData, TrainerCapIsTheRecordedCalibration) {
  expect_cap_of_record(kImitatorToml, "cap_trainer_s2s6_monotone.json");
  expect_cap_of_record(kData / "imitators" / "trainer_cap_s2s6_safe.toml",
                       "cap_trainer_s2s6_safe.json");
  expect_cap_of_record(kData / "imitators" / "trainer_cap_s3s5.toml", "cap_trainer.json");
}

}  // namespace

namespace {

const fs::path kChargesToml = kData / "charges.toml";
const fs::path kGrassSoilToml = kData / "soils" / "grass_covered_soil.toml";
const fs::path kWetSandToml = kData / "soils" / "wet_sand.toml";

/// 1-based line of the n-th (0-based) occurrence of `needle` in `text`.
int line_of_nth(const std::string& text, const std::string& needle, int n) {
  std::size_t pos = text.find(needle);
  for (int i = 0; i < n && pos != std::string::npos; ++i) pos = text.find(needle, pos + 1);
  EXPECT_NE(pos, std::string::npos) << "text lacks occurrence " << n << " of '" << needle << "'";
  if (pos == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

/// Expects InputError from `f` naming `file` (its message and file()), `line` and `key`
/// exactly, and containing every further fragment.
void expect_error_at(const std::function<void()>& f, const fs::path& file, int line,
                     const std::string& key, std::initializer_list<std::string> fragments = {}) {
  std::vector<std::string> all = {file.filename().string(), "key '" + key + "'"};
  all.insert(all.end(), fragments.begin(), fragments.end());
  try {
    f();
    ADD_FAILURE() << "did not throw (expected an error at " << key << ")";
  } catch (const InputError& e) {
    const std::string message = e.what();
    for (const auto& fragment : all) {
      EXPECT_NE(message.find(fragment), std::string::npos)
          << "message '" << message << "' lacks '" << fragment << "'";
    }
    EXPECT_EQ(e.file(), file.string()) << message;
    EXPECT_EQ(e.line(), line) << message;
    EXPECT_EQ(e.key(), key) << message;
    if (line > 0) {
      EXPECT_NE(message.find(at_line(file, line)), std::string::npos) << message;
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a non-InputError: " << e.what();
  }
}

// ---------------------------------------------------------------------------------------
// Charges (data/charges.toml)
// ---------------------------------------------------------------------------------------

TEST(IoRealData, ChargesAreTheStudysFourImpactVelocities) {
  const std::vector<soilpen::Charge> charges = soilpen::read_charges(kChargesToml);
  ASSERT_EQ(charges.size(), 4u);
  const char* names[] = {"charge 1", "charge 2", "charge 3", "charge 4"};
  const double velocities[] = {35, 45, 52, 57};
  for (std::size_t i = 0; i < charges.size(); ++i) {
    EXPECT_EQ(charges[i].name, names[i]) << i;
    EXPECT_EQ(charges[i].muzzle_velocity_mps, velocities[i]) << i;
  }
}

TEST_F(IoTest, ChargesIntegersAndOrderKept) {
  const fs::path file = write("c.toml",
                              "[[charge]]\nname = \"fast\"\nmuzzle_velocity_mps = 60\n"
                              "[[charge]]\nname = \"slow\"\nmuzzle_velocity_mps = 30.5\n");
  const std::vector<soilpen::Charge> charges = soilpen::read_charges(file);
  ASSERT_EQ(charges.size(), 2u);
  EXPECT_EQ(charges[0].name, "fast");
  EXPECT_EQ(charges[0].muzzle_velocity_mps, 60.0);
  EXPECT_EQ(charges[1].name, "slow");
  EXPECT_EQ(charges[1].muzzle_velocity_mps, 30.5);
}

TEST_F(IoTest, ChargesNegativeVelocityNamesTheEntry) {
  const std::string text =
      replace(slurp(kChargesToml), "muzzle_velocity_mps = 52.0", "muzzle_velocity_mps = -52.0");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file,
                  line_of(text, "muzzle_velocity_mps = -52.0"), "charge[2].muzzle_velocity_mps",
                  {"> 0", "-52"});
}

TEST_F(IoTest, ChargesZeroVelocity) {
  const std::string text =
      replace(slurp(kChargesToml), "muzzle_velocity_mps = 35.0", "muzzle_velocity_mps = 0.0");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file,
                  line_of(text, "muzzle_velocity_mps = 0.0"), "charge[0].muzzle_velocity_mps");
}

TEST_F(IoTest, ChargesNaNVelocity) {
  const std::string text =
      replace(slurp(kChargesToml), "muzzle_velocity_mps = 57.0", "muzzle_velocity_mps = nan");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file,
                  line_of(text, "muzzle_velocity_mps = nan"), "charge[3].muzzle_velocity_mps",
                  {"finite"});
}

TEST_F(IoTest, ChargesInfiniteVelocity) {
  const std::string text =
      replace(slurp(kChargesToml), "muzzle_velocity_mps = 45.0", "muzzle_velocity_mps = inf");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file,
                  line_of(text, "muzzle_velocity_mps = inf"), "charge[1].muzzle_velocity_mps");
}

TEST_F(IoTest, ChargesVelocityWrongType) {
  const std::string text =
      replace(slurp(kChargesToml), "muzzle_velocity_mps = 45.0", "muzzle_velocity_mps = \"45\"");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file,
                  line_of(text, "muzzle_velocity_mps = \"45\""), "charge[1].muzzle_velocity_mps",
                  {"a string"});
}

TEST_F(IoTest, ChargesMissingVelocityNamesTheTable) {
  const std::string text = replace(slurp(kChargesToml), "muzzle_velocity_mps = 45.0", "");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file,
                  line_of_nth(text, "\n[[charge]]", 1) + 1, "charge[1].muzzle_velocity_mps",
                  {"missing"});
}

TEST_F(IoTest, ChargesMissingName) {
  const std::string text = replace(slurp(kChargesToml), "name = \"charge 2\"\n", "");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file,
                  line_of_nth(text, "\n[[charge]]", 1) + 1, "charge[1].name", {"missing"});
}

TEST_F(IoTest, ChargesEmptyName) {
  const std::string text = replace(slurp(kChargesToml), "name = \"charge 3\"", "name = \"\"");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file, line_of(text, "name = \"\""),
                  "charge[2].name", {"empty"});
}

TEST_F(IoTest, ChargesBlankName) {
  const std::string text = replace(slurp(kChargesToml), "name = \"charge 3\"", "name = \"  \"");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file, line_of(text, "name = \"  \""),
                  "charge[2].name", {"white space"});
}

TEST_F(IoTest, ChargesNameNotAString) {
  const std::string text = replace(slurp(kChargesToml), "name = \"charge 1\"", "name = 1");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file, line_of(text, "name = 1"),
                  "charge[0].name", {"an integer"});
}

TEST_F(IoTest, ChargesDuplicateName) {
  const std::string text =
      replace(slurp(kChargesToml), "name = \"charge 3\"", "name = \"charge 1\"");
  const fs::path file = write("charges.toml", text);
  const int line = line_of_nth(text, "name = \"charge 1\"", 1);
  expect_error_at([&] { soilpen::read_charges(file); }, file, line, "charge[2].name",
                  {"unique", "'charge 1'", "charge[0]",
                   "line " + std::to_string(line_of(text, "name = \"charge 1\""))});
}

TEST_F(IoTest, ChargesEmptyFile) {
  const fs::path file = write("charges.toml", "");
  expect_error_at([&] { soilpen::read_charges(file); }, file, 0, "charge",
                  {"at least one charge", "missing"});
}

TEST_F(IoTest, ChargesOnlyComments) {
  const fs::path file = write("charges.toml", "# no charges here\n\n");
  expect_error_at([&] { soilpen::read_charges(file); }, file, 0, "charge", {"at least one"});
}

TEST_F(IoTest, ChargesEmptyArray) {
  const std::string text = "# none\ncharge = []\n";
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file, line_of(text, "charge = []"),
                  "charge", {"at least one charge", "got none"});
}

TEST_F(IoTest, ChargesNotAnArray) {
  const std::string text = "charge = 45.0\n";
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file, 1, "charge",
                  {"[[charge]]", "a floating-point number"});
}

TEST_F(IoTest, ChargesElementNotATable) {
  const std::string text = "charge = [35.0, 45.0]\n";
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file, 1, "charge[0]",
                  {"a [[charge]] table"});
}

TEST_F(IoTest, ChargesUnknownKeyInAnEntry) {
  const std::string text =
      replace(slurp(kChargesToml), "name = \"charge 2\"\n", "name = \"charge 2\"\nmass_kg = 0.1\n");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file, line_of(text, "mass_kg = 0.1"),
                  "charge[1].mass_kg", {"muzzle_velocity_mps"});
}

TEST_F(IoTest, ChargesUnknownKeySuggestsTheSpelling) {
  const std::string text =
      replace(slurp(kChargesToml), "muzzle_velocity_mps = 52.0", "muzzle_velocity_ms = 52.0");
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file,
                  line_of(text, "muzzle_velocity_ms = 52.0"), "charge[2].muzzle_velocity_ms",
                  {"did you mean 'muzzle_velocity_mps'?"});
}

TEST_F(IoTest, ChargesUnknownTopLevelKey) {
  const std::string text = "units = \"SI\"\n" + slurp(kChargesToml);
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file, 1, "units", {"charge"});
}

TEST_F(IoTest, ChargesMisspelledArrayName) {
  const std::string text = "[[charges]]\nname = \"a\"\nmuzzle_velocity_mps = 35.0\n";
  const fs::path file = write("charges.toml", text);
  expect_error_at([&] { soilpen::read_charges(file); }, file, 1, "charges",
                  {"did you mean 'charge'?"});
}

TEST_F(IoTest, ChargesMalformedToml) {
  const std::string text = replace(slurp(kChargesToml), "[[charge]]\nname = \"charge 2\"",
                                   "[[charge]\nname = \"charge 2\"");
  const fs::path file = write("charges.toml", text);
  expect_input_error([&] { soilpen::read_charges(file); },
                     {at_line(file, line_of(text, "[[charge]\n")), "TOML"});
}

TEST_F(IoTest, ChargesUnreadableFile) {
  const fs::path file = dir_ / "absent.toml";
  expect_input_error([&] { soilpen::read_charges(file); }, {"absent.toml", "readable"});
}

// ---------------------------------------------------------------------------------------
// Imitator [drag] table
// ---------------------------------------------------------------------------------------

TEST(IoRealData, TrainerDrag) {
  for (const fs::path& file : {kImitatorToml, kCapFixtureToml}) {
    const soilpen::Imitator im = soilpen::read_imitator(file);
    ASSERT_TRUE(im.drag.has_value()) << file;
    EXPECT_EQ(im.drag->drag_coefficient, 0.15) << file;
    EXPECT_EQ(im.drag->air_density_kg_m3, 1.225) << file;
    EXPECT_EQ(im.drag->reference_area_m2, 0.0) << file << ": 0 means the calibre's section";
  }
}

TEST_F(IoTest, DragReferenceAreaInMm2) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "# reference_area_mm2 = 5281.0", "reference_area_mm2 = 5000");
  const soilpen::Imitator im = soilpen::read_imitator(write("im.toml", text));
  ASSERT_TRUE(im.drag.has_value());
  EXPECT_DOUBLE_EQ(im.drag->reference_area_m2, 5e-3);
  EXPECT_EQ(im.drag->drag_coefficient, 0.15);
}

TEST_F(IoTest, DragZeroCoefficientAndAirDensityAllowed) {
  std::string text =
      replace(slurp(kCapFixtureToml), "drag_coefficient = 0.15", "drag_coefficient = 0");
  text = replace(text, "air_density_kg_m3 = 1.225", "air_density_kg_m3 = 0.0");
  const soilpen::Imitator im = soilpen::read_imitator(write("im.toml", text));
  ASSERT_TRUE(im.drag.has_value());
  EXPECT_EQ(im.drag->drag_coefficient, 0.0);
  EXPECT_EQ(im.drag->air_density_kg_m3, 0.0);
}

TEST_F(IoTest, DragAbsentGivesNone) {
  const std::string text = slurp(kCapFixtureToml);
  const auto begin = text.find("[drag]");
  const auto end = text.find("\n\n", begin);
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  const std::string without = text.substr(0, begin) + text.substr(end + 2);
  const soilpen::Imitator im = soilpen::read_imitator(write("im.toml", without));
  EXPECT_FALSE(im.drag.has_value());
  EXPECT_TRUE(im.cap.has_value());
}

TEST_F(IoTest, DragNegativeCoefficient) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "drag_coefficient = 0.15", "drag_coefficient = -0.15");
  const fs::path file = write("im.toml", text);
  expect_error_at([&] { soilpen::read_imitator(file); }, file,
                  line_of(text, "drag_coefficient = -0.15"), "drag.drag_coefficient",
                  {">= 0", "-0.15"});
}

TEST_F(IoTest, DragUnknownKey) {
  const std::string text = replace(slurp(kCapFixtureToml), "[drag]\n", "[drag]\ncd = 0.3\n");
  const fs::path file = write("im.toml", text);
  expect_error_at([&] { soilpen::read_imitator(file); }, file, line_of(text, "cd = 0.3"), "drag.cd",
                  {"in [drag]", "drag_coefficient"});
}

TEST_F(IoTest, DragZeroReferenceArea) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "# reference_area_mm2 = 5281.0", "reference_area_mm2 = 0.0");
  const fs::path file = write("im.toml", text);
  expect_error_at([&] { soilpen::read_imitator(file); }, file,
                  line_of(text, "reference_area_mm2 = 0.0"), "drag.reference_area_mm2",
                  {"> 0 in mm^2"});
}

TEST_F(IoTest, DragNaNAirDensity) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "air_density_kg_m3 = 1.225", "air_density_kg_m3 = nan");
  const fs::path file = write("im.toml", text);
  expect_error_at([&] { soilpen::read_imitator(file); }, file,
                  line_of(text, "air_density_kg_m3 = nan"), "drag.air_density_kg_m3", {"finite"});
}

TEST_F(IoTest, DragNegativeAirDensity) {
  const std::string text =
      replace(slurp(kCapFixtureToml), "air_density_kg_m3 = 1.225", "air_density_kg_m3 = -1.2");
  const fs::path file = write("im.toml", text);
  expect_error_at([&] { soilpen::read_imitator(file); }, file,
                  line_of(text, "air_density_kg_m3 = -1.2"), "drag.air_density_kg_m3");
}

TEST_F(IoTest, DragMissingCoefficientNamesTheTable) {
  const std::string text = replace(slurp(kCapFixtureToml), "drag_coefficient = 0.15", "");
  const fs::path file = write("im.toml", text);
  expect_error_at([&] { soilpen::read_imitator(file); }, file, line_of(text, "[drag]"),
                  "drag.drag_coefficient", {"missing"});
}

TEST_F(IoTest, DragNotATable) {
  const std::string text = slurp(kCapFixtureToml);
  const auto begin = text.find("[drag]");
  const auto end = text.find("\n\n", begin);
  ASSERT_NE(end, std::string::npos);
  const std::string without = text.substr(0, begin) + text.substr(end + 2);
  const std::string scalar =
      replace(without, "name = \"trainer\"\n", "name = \"trainer\"\ndrag = 0.15\n");
  const fs::path file = write("im.toml", scalar);
  expect_error_at([&] { soilpen::read_imitator(file); }, file, line_of(scalar, "drag = 0.15"),
                  "drag", {"a table [drag]", "a floating-point number"});
}

// ---------------------------------------------------------------------------------------
// The two further soils
// ---------------------------------------------------------------------------------------

TEST(IoRealData, GrassCoveredSoil) {
  const soilpen::Soil soil = soilpen::read_soil(kGrassSoilToml);
  EXPECT_EQ(soil.name, "grass-covered soil");
  EXPECT_EQ(soil.mat14.density_kg_m3, 1600.0);
  EXPECT_DOUBLE_EQ(soil.mat14.shear_modulus_Pa, 10e6);
  EXPECT_DOUBLE_EQ(soil.mat14.bulk_unloading_Pa, 1100e6);
  EXPECT_GT(soil.mat14.a0_Pa2, 0.0) << "cohesive: static strength at zero pressure";
  EXPECT_GT(soil.mat14.a1_Pa, 0.0);
  EXPECT_DOUBLE_EQ(soil.mat14.a2, 0.413);
  // sqrt(3 a0) = q0 = 41.87 kPa (c = 20 kPa, phi = 28 deg on the compression meridian).
  EXPECT_NEAR(soil.mat14.yield_stress_difference(0), 41.87e3, 10.0);
  EXPECT_LE(soil.mat14.pressure_cutoff_Pa, 0.0);
  EXPECT_FALSE(soil.resistance_override.has_value());
  ASSERT_TRUE(soil.hydrostat.has_value());
  EXPECT_EQ(soil.hydrostat->pressure_Pa.size(), 10u);
  EXPECT_DOUBLE_EQ(soil.hydrostat->ln_volume_ratio.back(), -0.2);
  EXPECT_DOUBLE_EQ(soil.hydrostat->pressure_Pa.back(), 32.031e6);
  EXPECT_EQ(fs::path(soil.hydrostat->source).filename(), "grass_covered_soil_hydrostat.csv");
}

TEST(IoRealData, WetSandIsTheMat5Deck) {
  const soilpen::Soil soil = soilpen::read_soil(kWetSandToml);
  EXPECT_EQ(soil.name, "wet sand");
  EXPECT_EQ(soil.mat14.density_kg_m3, 1800.0);
  EXPECT_DOUBLE_EQ(soil.mat14.shear_modulus_Pa, 63.85e6);
  EXPECT_DOUBLE_EQ(soil.mat14.bulk_unloading_Pa, 30000e6);
  EXPECT_DOUBLE_EQ(soil.mat14.a0_Pa2, 3.4e-3 * 1e12);
  EXPECT_DOUBLE_EQ(soil.mat14.a1_Pa, 0.07033e6);
  EXPECT_EQ(soil.mat14.a2, 0.3);
  ASSERT_TRUE(soil.hydrostat.has_value());
  const std::vector<double> eps = {0, -0.104, -0.161, -0.192, -0.224};
  const std::vector<double> p_MPa = {0, 20, 40, 60, 120};
  ASSERT_EQ(soil.hydrostat->ln_volume_ratio.size(), eps.size());
  for (std::size_t i = 0; i < eps.size(); ++i) {
    EXPECT_DOUBLE_EQ(soil.hydrostat->ln_volume_ratio[i], eps[i]) << i;
    EXPECT_DOUBLE_EQ(soil.hydrostat->pressure_Pa[i], p_MPa[i] * 1e6) << i;
  }
  EXPECT_EQ(fs::path(soil.hydrostat->source).filename(), "wet_sand_hydrostat.csv");
}

// The cohesive soils' laws derive (`soilpen law`, `soilpen table --soil data/soils/*.toml`)
// and carry a static term, unlike the cohesionless dry loose sand.
TEST(IoRealData, CohesiveSoilsDeriveALawWithStaticStrength) {
  for (const fs::path& file : {kGrassSoilToml, kWetSandToml}) {
    const soilpen::SoilLaw law = soilpen::derive_soil_law(soilpen::read_soil(file));
    EXPECT_FALSE(law.from_override) << file;
    EXPECT_GT(law.law.static_Pa, 0.0) << file;
    EXPECT_GT(law.law.inertial_B, 0.0) << file;
    ASSERT_TRUE(law.fit.has_value()) << file;
    EXPECT_LT(law.fit->rms_relative_error, 0.05) << file;
  }
}

}  // namespace
