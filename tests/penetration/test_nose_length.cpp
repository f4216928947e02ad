// A nose longer than the body, refused by the imitator reader (for both models).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/invariants.hpp"
#include "soilpen/penetration/planar.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"
#include "test_support.hpp"

namespace {

// A nose longer than the body: refused by read_imitator (exit code 2 for both models) naming
// the file, the line and the key that sets the nose's length, with both lengths.
TEST(NoseLongerThanBody, TheReaderRefusesItNamingFileLineAndKey) {
  const soilpen::test::TempDir dir;
  const std::string base =
      soilpen::test::slurp(soilpen::default_data_dir() / "imitators" / "trainer.toml");
  struct Case {
    std::string from, to, key;
  };
  // The trainer's calibre is 82 mm, its length 330 mm: a tangent ogive is a sqrt(4 crh - 1)
  // long (a = 41 mm): 92 mm at crh 1.5, 364 mm at crh 20.
  const std::vector<Case> cases = {
      {"crh = 1.5", "crh = 20.0", "nose.crh"},
      {"shape = \"ogive\"          # ogive | cone | hemisphere | flat | tabulated\ncrh = 1.5",
       "shape = \"cone\"\ncone_length_mm = 400.0", "nose.cone_length_mm"},
      {"shape = \"ogive\"          # ogive | cone | hemisphere | flat | tabulated\ncrh = 1.5",
       "shape = \"tabulated\"\nprofile_mm = [[0.0, 0.0],\n  [200.0, 30.0],\n  [400.0, 41.0]]",
       "nose.profile_mm"}};
  for (const Case& c : cases) {
    const std::string text = soilpen::test::replace(base, c.from, c.to);
    const auto path = dir / "long_nose.toml";
    soilpen::test::spit(path, text);
    try {
      soilpen::read_imitator(path);
      ADD_FAILURE() << c.key << ": accepted";
    } catch (const soilpen::InputError& e) {
      EXPECT_EQ(e.file(), path.string());
      EXPECT_EQ(e.key(), c.key);
      EXPECT_EQ(e.line(), soilpen::test::line_of(text, c.key == "nose.profile_mm"
                                                           ? "[400.0, 41.0]"
                                                           : c.to.substr(c.to.rfind('\n') + 1)))
          << e.what();
      EXPECT_NE(std::string(e.what()).find("length_mm = 330"), std::string::npos) << e.what();
    }
    for (const std::string model : {"1d", "planar"}) {
      const auto run =
          soilpen::test::run_cli({"simulate", "--velocity", "45", "--angle", "80", "--imitator",
                                  path.string(), "--model", model, "--format", "json"});
      EXPECT_EQ(run.status, 2) << c.key << " " << model << soilpen::test::describe(run);
      EXPECT_NE(run.err.find(c.key), std::string::npos) << soilpen::test::describe(run);
    }
  }
  // A nose within the body is read (crh 15: 41 sqrt(59) = 315 mm of 330 mm).
  const auto path = dir / "ok_nose.toml";
  soilpen::test::spit(path, soilpen::test::replace(base, "crh = 1.5", "crh = 15.0"));
  EXPECT_NO_THROW(soilpen::read_imitator(path));
}

}  // namespace
