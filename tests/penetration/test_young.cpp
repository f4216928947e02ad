// Young's empirical soil equation (include/soilpen/penetration/young.hpp): its values at two points worked
// out by hand, the nose coefficients, branches and validity flag, the S-number reader, and
// `--compare young` on simulate and table.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <string>

#include "soilpen/body/imitator.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/penetration/young.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using soilpen::NoseProfile;
using soilpen::NoseShape;
using soilpen::YoungInputs;
using soilpen::test::run_cli;
using soilpen::test::TempDir;

namespace {

const fs::path kData = fs::path(SOILPEN_SOURCE_DIR) / "data";

// Point 1, low-velocity branch: the trainer (m = 3.2 kg, d = 82 mm, tangent ogive CRH 1.5)
// into S = 7.5 at V = 45 m/s, 80 deg. By hand:
//   N = 0.18 sqrt(1.5 - 0.25) + 0.56 = 0.18 * 1.1180340 + 0.56            = 0.7612461
//   K = 0.46 * 3.2^0.15 = 0.46 * exp(0.15 * 1.1631508) = 0.46 * 1.1906181 = 0.5476843
//   A = pi 0.082^2 / 4 = 5.2810173e-3 m^2;  m/A = 605.94386 kg/m^2
//   (m/A)^0.7 = exp(0.7 * ln 605.94386) = exp(0.7 * 6.4067064) = 88.654886
//   ln(1 + 2.15e-4 * 45^2) = ln(1.435375) = 0.36142614
//   D = 0.0008 * 7.5 * 0.7612461 * 0.5476843 * 88.654886 * 0.36142614 = 0.0801547 m
//   vertical D sin 80 deg = 0.0801547 * 0.98480775 = 0.0789370 m;  D/d = 0.97750 calibres
//   (< 3: outside Young's range, flagged invalid)
TEST(Young, HandComputedLowVelocityPoint) {
  NoseProfile ogive;
  ogive.shape = NoseShape::ogive;
  ogive.crh = 1.5;
  const double n = soilpen::young_nose_coefficient(ogive, 0.082);
  EXPECT_NEAR(n, 0.7612461, 1e-7);
  EXPECT_NEAR(soilpen::young_mass_factor(3.2), 0.5476843, 1e-7);
  const YoungInputs in{7.5, n, 3.2, 0.082};
  const auto e = soilpen::young_estimate(in, 45, 80);
  EXPECT_NEAR(e.path_m, 0.0801547, 1e-7);
  EXPECT_NEAR(e.depth_m, 0.0789370, 1e-7);
  EXPECT_NEAR(e.calibres, 0.97750, 1e-5);
  EXPECT_FALSE(e.high_velocity_branch);
  EXPECT_FALSE(e.valid);
  EXPECT_DOUBLE_EQ(e.s_number, 7.5);
  EXPECT_DOUBLE_EQ(e.nose_coefficient, n);
}

// Point 2, high-velocity branch: m = 20 kg, d = 0.1 m, cone of length 0.2 m (L/d = 2), S = 25,
// V = 100 m/s, 90 deg. By hand:
//   N = 0.25 * 2 + 0.56                                               = 1.06
//   K = 0.46 * 20^0.15 = 0.46 * exp(0.15 * 2.9957323) = 0.46 * 1.5673085 = 0.7209619
//   A = pi 0.1^2 / 4 = 7.8539816e-3 m^2;  m/A = 2546.4791 kg/m^2
//   (m/A)^0.7 = exp(0.7 * 7.8423781) = 242.19104
//   D = 0.000018 * 25 * 1.06 * 0.7209619 * 242.19104 * (100 - 30.5)   = 5.788601 m
//   D/d = 57.886 calibres (>= 3: valid); vertical = D at 90 deg.
TEST(Young, HandComputedHighVelocityPoint) {
  NoseProfile cone;
  cone.shape = NoseShape::cone;
  cone.cone_length_m = 0.2;
  const double n = soilpen::young_nose_coefficient(cone, 0.1);
  EXPECT_NEAR(n, 1.06, 1e-12);
  EXPECT_NEAR(soilpen::young_mass_factor(20), 0.7209619, 1e-7);
  const auto e = soilpen::young_estimate({25, n, 20, 0.1}, 100, 90);
  EXPECT_NEAR(e.path_m, 5.788601, 1e-6);
  EXPECT_NEAR(e.depth_m, e.path_m, 1e-12);
  EXPECT_NEAR(e.calibres, 57.88601, 1e-5);
  EXPECT_TRUE(e.high_velocity_branch);
  EXPECT_TRUE(e.valid);
}

TEST(Young, NoseCoefficientsAndMassFactor) {
  NoseProfile p;
  p.shape = NoseShape::flat;
  EXPECT_DOUBLE_EQ(soilpen::young_nose_coefficient(p, 0.082), 0.56);
  p.shape = NoseShape::hemisphere;  // the ogive of CRH 1/2: 0.18 * 0.5 + 0.56
  EXPECT_NEAR(soilpen::young_nose_coefficient(p, 0.082), 0.65, 1e-15);
  p.shape = NoseShape::tabulated;
  EXPECT_THROW(soilpen::young_nose_coefficient(p, 0.082), std::invalid_argument);
  // K = 1 from 182 kg on; just below, 0.46 * 181.9^0.15 = 0.46 * exp(0.15 * 5.203457)
  // = 0.46 * 2.182604 = 1.003998: Young's rule is nearly continuous there.
  EXPECT_DOUBLE_EQ(soilpen::young_mass_factor(200), 1.0);
  EXPECT_NEAR(soilpen::young_mass_factor(181.9), 1.003998, 1e-6);
}

TEST(Young, BranchesAsYoungGivesThem) {
  const YoungInputs in{10, 0.8, 5, 0.1};
  const auto below = soilpen::young_estimate(in, std::nextafter(61.0, 0.0), 90);
  const auto at = soilpen::young_estimate(in, 61.0, 90);
  EXPECT_FALSE(below.high_velocity_branch);
  EXPECT_TRUE(at.high_velocity_branch);
  // Young's two branches do not join: 0.000018 * 30.5 / (0.0008 ln(1 + 2.15e-4 * 61^2))
  // = 5.49e-4 / 4.7023e-4 = 1.1675.
  EXPECT_NEAR(at.path_m / below.path_m, 1.16752, 1e-4);
  // Low branch: D grows with V; D(V) / D(V') is the ratio of the logarithms.
  const auto v20 = soilpen::young_estimate(in, 20, 90);
  const auto v40 = soilpen::young_estimate(in, 40, 90);
  EXPECT_NEAR(v40.path_m / v20.path_m, std::log1p(2.15e-4 * 1600) / std::log1p(2.15e-4 * 400),
              1e-14);
  // Vertical depth scales with sin(angle); the validity is judged on the path.
  const auto oblique = soilpen::young_estimate(in, 40, 30);
  EXPECT_NEAR(oblique.depth_m, 0.5 * v40.path_m, 1e-14);
  EXPECT_DOUBLE_EQ(oblique.path_m, v40.path_m);
}

TEST(Young, ValidityFlagAtThreeCalibres) {
  // Choose S so that D = 3 d exactly at 45 m/s, then nudge below and above.
  const YoungInputs unit{1, 0.7612461179749811, 3.2, 0.082};
  const double d1 = soilpen::young_estimate(unit, 45, 90).path_m;
  const double s3 = 3 * 0.082 / d1;
  EXPECT_TRUE(
      soilpen::young_estimate({s3 * (1 + 1e-9), unit.nose_coefficient, 3.2, 0.082}, 45, 90).valid);
  EXPECT_FALSE(
      soilpen::young_estimate({s3 * (1 - 1e-9), unit.nose_coefficient, 3.2, 0.082}, 45, 90).valid);
}

TEST(Young, RejectsInvalidInputs) {
  const YoungInputs ok{7.5, 0.76, 3.2, 0.082};
  EXPECT_THROW(soilpen::young_estimate(ok, 0, 80), std::invalid_argument);
  EXPECT_THROW(soilpen::young_estimate(ok, std::nan(""), 80), std::invalid_argument);
  EXPECT_THROW(soilpen::young_estimate(ok, 45, 0), std::invalid_argument);
  EXPECT_THROW(soilpen::young_estimate(ok, 45, 91), std::invalid_argument);
  EXPECT_THROW(soilpen::young_estimate({0, 0.76, 3.2, 0.082}, 45, 80), std::invalid_argument);
  EXPECT_THROW(soilpen::young_estimate({7.5, 0.76, -1, 0.082}, 45, 80), std::invalid_argument);
}

TEST(YoungReader, DataFileAndErrors) {
  const auto table = soilpen::read_young_s_numbers(kData / "young.toml");
  EXPECT_DOUBLE_EQ(soilpen::young_s_number_for(table, "dry loose sand"), 7.5);
  EXPECT_DOUBLE_EQ(soilpen::young_s_number_for(table, "grass-covered soil"), 25.0);
  EXPECT_LT(soilpen::young_s_number_for(table, "wet sand"), 0);

  const TempDir dir;
  auto expect_error = [&](const std::string& text, const std::string& key, int line) {
    const fs::path f = dir / "young.toml";
    soilpen::test::spit(f, text);
    try {
      soilpen::read_young_s_numbers(f);
      ADD_FAILURE() << "no error for:\n" << text;
    } catch (const soilpen::InputError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_EQ(e.file(), f.string());
    }
  };
  expect_error("[[soil]]\nname = \"a\"\ns_number = -1\n", "soil[0].s_number", 3);
  expect_error("[[soil]]\nname = \"a\"\ns_number = 1\n[[soil]]\nname = \"a\"\ns_number = 2\n",
               "soil[1].name", 5);
  expect_error("[[soil]]\nname = \"a\"\ns_numbr = 1\n", "soil[0].s_numbr", 3);
  expect_error("soil = 3\n", "soil", 1);
  expect_error("x = 1\n", "x", 1);
}

TEST(YoungCli, SimulateCompareYoungJsonAndText) {
  const auto run = run_cli(
      {"simulate", "--velocity", "45", "--angle", "80", "--compare", "young", "--format", "json"});
  ASSERT_EQ(run.status, 0) << soilpen::test::describe(run);
  const auto j = nlohmann::json::parse(run.out);
  // The default trainer in the default soil: S = 7.5 from data/young.toml, point 1 above.
  EXPECT_NEAR(j.at("young_path_m").get<double>(), 0.0801547, 1e-7);
  EXPECT_NEAR(j.at("young_depth_m").get<double>(), 0.0789370, 1e-7);
  EXPECT_DOUBLE_EQ(j.at("young_s_number").get<double>(), 7.5);
  EXPECT_NEAR(j.at("young_nose_coefficient").get<double>(), 0.7612461, 1e-7);
  EXPECT_EQ(j.at("young_branch"), "low");
  EXPECT_EQ(j.at("young_valid"), false);

  const auto text = run_cli(
      {"simulate", "--velocity", "45", "--angle", "80", "--compare", "young", "--young-s", "20"});
  ASSERT_EQ(text.status, 0) << soilpen::test::describe(text);
  EXPECT_NE(text.out.find("Young (SAND97-2426"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("S-number"), std::string::npos) << text.out;
}

TEST(YoungCli, BadOptionsExitTwo) {
  // An S-number without --compare, a bad S, a soil without an S-number.
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"simulate", "--velocity", "45", "--angle", "80", "--young-s", "7"},
           {"simulate", "--velocity", "45", "--angle", "80", "--compare", "young", "--young-s",
            "-1"},
           {"simulate", "--velocity", "45", "--angle", "80", "--compare", "young", "--soil",
            (kData / "soils" / "wet_sand.toml").string()},
           {"simulate", "--velocity", "45", "--angle", "80", "--compare", "peers"}}) {
    const auto run = run_cli(args);
    EXPECT_EQ(run.status, 2) << soilpen::test::describe(run);
  }
}

TEST(YoungCli, TableCompareYoungAllFormats) {
  const auto json_run =
      run_cli({"table", "--compare", "young", "--angles", "45,80", "--format", "json", "--soil",
               (kData / "soils" / "dry_loose_sand.toml").string(),
               (kData / "soils" / "wet_sand.toml").string()});
  ASSERT_EQ(json_run.status, 0) << soilpen::test::describe(json_run);
  const auto rows = nlohmann::json::parse(json_run.out);
  ASSERT_EQ(rows.size(), 16u);  // 2 soils x 4 charges x 2 angles
  for (const auto& r : rows) {
    if (r.at("soil") == "wet sand") {
      EXPECT_TRUE(r.at("young_path_m").is_null());  // no S-number for it in data/young.toml
      continue;
    }
    // Each row's Young path recomputed from its impact speed and angle.
    const double v = r.at("impact_velocity_mps").get<double>();
    const auto e = soilpen::young_estimate({7.5, 0.7612461179749811, 3.2, 0.082}, v,
                                           r.at("impact_angle_deg").get<double>());
    EXPECT_NEAR(r.at("young_path_m").get<double>(), e.path_m, 1e-12 * e.path_m);
    EXPECT_EQ(r.at("young_valid").get<bool>(), e.valid);
  }
  const auto csv = run_cli({"table", "--compare", "young", "--angles", "80", "--format", "csv"});
  ASSERT_EQ(csv.status, 0) << soilpen::test::describe(csv);
  EXPECT_NE(csv.out.find(",young_path_m,young_s_number,young_nose_coefficient,young_valid\n"),
            std::string::npos)
      << csv.out;
  const auto md = run_cli({"table", "--compare", "young", "--angles", "80", "--format", "md"});
  ASSERT_EQ(md.status, 0) << soilpen::test::describe(md);
  EXPECT_NE(md.out.find("| Young path m |"), std::string::npos) << md.out;
  const auto text = run_cli({"table", "--compare", "young", "--angles", "80"});
  ASSERT_EQ(text.status, 0) << soilpen::test::describe(text);
  EXPECT_NE(text.out.find("Young valid"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("N = 0.761"), std::string::npos) << text.out;
  // Without --compare the table is unchanged (no Young columns).
  const auto plain = run_cli({"table", "--angles", "80", "--format", "csv"});
  EXPECT_EQ(plain.out.find("young"), std::string::npos);
}

}  // namespace
