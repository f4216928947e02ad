// A UTF-8 byte-order mark at the start of a CSV file (Excel's "CSV UTF-8" writes one) made
// the first column name unknown; every CSV reader (observations, hydrostat, force history,
// shot history, and read_csv itself) now reads such a file as the file without it. A BOM
// anywhere else is still not part of a valid cell.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "soilpen/errors.hpp"
#include "soilpen/fitting/observations.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/soil/hydrostat.hpp"
#include "test_support.hpp"

namespace soilpen {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(SOILPEN_SOURCE_DIR) / "tests" / "fuzz" / "corpus";

// The CSV readers: a file with a leading UTF-8 BOM reads as the same file without it.
TEST(CsvBom, EveryCsvReaderIgnoresALeadingBom) {
  const test::TempDir dir;
  const std::string bom = "\xEF\xBB\xBF";
  auto with_bom = [&](const fs::path& source) {
    const fs::path copy = dir / ("bom_" + source.filename().string());
    test::spit(copy, bom + test::slurp(source));
    return copy;
  };
  int files = 0;
  for (const auto& e : fs::directory_iterator(kCorpus / "fuzz_read_observations")) {
    const ObservationSet a = read_observations(e.path()), b = read_observations(with_bom(e.path()));
    ASSERT_EQ(a.rows.size(), b.rows.size()) << e.path();
    EXPECT_EQ(a.covariate_names, b.covariate_names);
    EXPECT_EQ(a.has_sigma, b.has_sigma);
    for (std::size_t i = 0; i < a.rows.size(); ++i) {
      EXPECT_EQ(a.rows[i].velocity_mps, b.rows[i].velocity_mps);
      EXPECT_EQ(a.rows[i].depth_m, b.rows[i].depth_m);
      EXPECT_EQ(a.rows[i].shot, b.rows[i].shot);
      EXPECT_EQ(a.rows[i].line, b.rows[i].line);
    }
    ++files;
  }
  for (const auto& e : fs::directory_iterator(kCorpus / "fuzz_read_hydrostat_csv")) {
    const HydrostatCurve a = read_hydrostat_csv(e.path()),
                         b = read_hydrostat_csv(with_bom(e.path()));
    EXPECT_EQ(a.ln_volume_ratio, b.ln_volume_ratio) << e.path();
    EXPECT_EQ(a.pressure_Pa, b.pressure_Pa);
    ++files;
  }
  for (const auto& e : fs::directory_iterator(kCorpus / "fuzz_read_force_history")) {
    const ForceHistory a = read_force_history(e.path()), b = read_force_history(with_bom(e.path()));
    EXPECT_EQ(a.t_s, b.t_s) << e.path();
    EXPECT_EQ(a.depth_m, b.depth_m);
    EXPECT_EQ(a.force_N, b.force_N);
    EXPECT_EQ(a.lines, b.lines);
    ++files;
  }
  for (const auto& e : fs::directory_iterator(kCorpus / "fuzz_read_shot_history")) {
    const ShotHistory a = read_shot_history(e.path()), b = read_shot_history(with_bom(e.path()));
    EXPECT_EQ(a.shot, b.shot) << e.path();
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    ++files;
  }
  EXPECT_GE(files, 12);
  // The plain reader, and a BOM anywhere else is still an error (it is not a number).
  const fs::path plain = dir / "plain.csv";
  test::spit(plain, bom + "t_s,force_N\n0,1\n");
  const CsvTable t = read_csv(plain, {"t_s", "force_N"});
  EXPECT_EQ(t.columns, (std::vector<std::string>{"t_s", "force_N"}));
  test::spit(plain, "t_s,force_N\n" + bom + "0,1\n");
  EXPECT_THROW(read_csv(plain, {"t_s", "force_N"}), InputError);
  test::spit(plain, bom + bom + "t_s,force_N\n0,1\n");
  EXPECT_THROW(read_csv(plain, {"t_s", "force_N"}), InputError);
}

}  // namespace
}  // namespace soilpen
