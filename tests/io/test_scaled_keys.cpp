// A value whose conversion to SI overflows (shear_modulus_MPa = 1e308: finite, but 1e314 Pa
// is not) was refused as "expected a finite number > 0"; every scaled key (the one
// TableReader) now says the bound in the file's units.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/soil/soil.hpp"
#include "test_support.hpp"

namespace soilpen {
namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(SOILPEN_SOURCE_DIR) / "data";

// A scaled key whose value overflows in SI: the message gives the bound in the file's units.
TEST(ScaledKeys, OverflowInTheUnitConversionNamesTheBound) {
  const test::TempDir dir;
  struct Case {
    fs::path source;
    std::string from, to, key;
    std::function<void(const fs::path&)> read;
  };
  const auto soil = [](const fs::path& p) { (void)read_soil(p); };
  const auto imitator = [](const fs::path& p) { (void)read_imitator(p); };
  const std::vector<Case> cases = {
      {kData / "soils/dry_loose_sand.toml", "shear_modulus_MPa = ", "shear_modulus_MPa = 1e308 #",
       "shear_modulus_MPa", soil},
      {kData / "soils/dry_loose_sand.toml", "bulk_unloading_MPa = ", "bulk_unloading_MPa = 1e303 #",
       "bulk_unloading_MPa", soil},
      {kData / "imitators/trainer.toml", "yield_stress_MPa = ", "yield_stress_MPa = 1e305 #",
       "yield_stress_MPa", imitator},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.key);
    const fs::path file = dir / c.source.filename();
    const std::string text = test::replace(test::slurp(c.source), c.from, c.to);
    test::spit(file, text);
    // The relative files the source names (the hydrostat CSV) sit beside it.
    for (const auto& e : fs::directory_iterator(c.source.parent_path()))
      if (e.path().extension() == ".csv" && !fs::exists(dir / e.path().filename()))
        fs::copy_file(e.path(), dir / e.path().filename());
    try {
      c.read(file);
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file.string());
      EXPECT_NE(e.key().find(c.key), std::string::npos) << e.what();
      EXPECT_EQ(e.line(), test::line_of(text, c.to)) << e.what();
      EXPECT_NE(e.expected().find("1.79769e+302"), std::string::npos) << e.what();
      EXPECT_NE(e.expected().find("file's units"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace soilpen
