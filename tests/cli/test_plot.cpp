// Tests of `soilpen simulate --plot`: run the real binary and check that the SVG or PNG is
// produced with the expected panels and curves, that it is written whole or not at all, and
// the exit codes and messages when gnuplot is missing or fails, or the file name is bad.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace soilpen::test;  // NOLINT(google-build-using-namespace)

namespace {

bool have_gnuplot() {
  return std::system("command -v gnuplot >/dev/null 2>&1") == 0;
}

#define REQUIRE_GNUPLOT() \
  ASSERT_TRUE(have_gnuplot()) << "gnuplot is not on PATH: install it with tools/setup"

/// The names in `dir`.
std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    names.push_back(entry.path().filename().string());
  }
  return names;
}

const std::vector<std::string> kPanelTitles = {"Contact force on the cap vs depth",
                                               "Cap absorbed energy vs depth", "Velocity vs time",
                                               "Depth vs time"};

}  // namespace

TEST(PlotCli, SvgHasTheFourPanelsAndOneCurvePerVelocity) {
  REQUIRE_GNUPLOT();
  const TempDir dir;
  const fs::path svg = dir / "x.svg";
  const CliRun run =
      run_cli({"simulate", "--velocity", "35,45", "--angle", "80", "--plot", svg.string()});
  ASSERT_EQ(run.status, 0) << describe(run);
  ASSERT_TRUE(fs::is_regular_file(svg)) << describe(run);
  EXPECT_NE(run.out.find("plot: " + svg.string() + " (2 curves)"), std::string::npos)
      << describe(run);
  const std::string text = slurp(svg);
  EXPECT_EQ(text.rfind("<?xml", 0), 0u) << text.substr(0, 200);
  EXPECT_NE(text.find("</svg>"), std::string::npos) << "the SVG is not complete";
  for (const auto& title : kPanelTitles) {
    EXPECT_NE(text.find(title), std::string::npos) << "no panel '" << title << "'";
  }
  EXPECT_NE(text.find("35 m/s"), std::string::npos);
  EXPECT_NE(text.find("45 m/s"), std::string::npos);
  EXPECT_NE(text.find("CFC 300 filtered"), std::string::npos);
  EXPECT_NE(text.find("initiation threshold"), std::string::npos);
  EXPECT_TRUE(text.find("<path") != std::string::npos ||
              text.find("<polyline") != std::string::npos)
      << "no curves drawn";
  // Only the plot is left in the folder: no temporary file.
  EXPECT_EQ(listing(dir.path()), std::vector<std::string>{"x.svg"});
}

TEST(PlotCli, PngRunWritesAPng) {
  REQUIRE_GNUPLOT();
  const TempDir dir;
  const fs::path png = dir / "x.PNG";  // the extension is matched in any case
  const CliRun run = run_cli({"simulate", "--velocity", "35,45", "--angle", "80", "--plot",
                              png.string(), "--format", "json"});
  ASSERT_EQ(run.status, 0) << describe(run);
  const std::string bytes = slurp(png);
  ASSERT_GE(bytes.size(), 8u) << describe(run);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(listing(dir.path()), std::vector<std::string>{"x.PNG"});
}

TEST(PlotCli, NoCapPlotsTheTotalForceAndNotesTheMissingCapEnergy) {
  REQUIRE_GNUPLOT();
  const TempDir dir;
  const fs::path svg = dir / "nocap.svg";
  const CliRun run = run_cli(
      {"simulate", "--velocity", "45", "--angle", "80", "--no-cap", "--plot", svg.string()});
  ASSERT_EQ(run.status, 0) << describe(run);
  const std::string text = slurp(svg);
  EXPECT_NE(text.find("Total contact force vs depth"), std::string::npos);
  EXPECT_EQ(text.find("Contact force on the cap"), std::string::npos);
  EXPECT_NE(text.find("Cap absorbed energy vs depth"), std::string::npos);
  EXPECT_NE(text.find("no cap energy to plot"), std::string::npos);
  EXPECT_NE(text.find("45 m/s"), std::string::npos);
}

TEST(PlotCli, MissingGnuplotExitsTwoAndSaysSo) {
  const TempDir dir;
  const TempDir empty_bin;
  const fs::path svg = dir / "x.svg";
  const CliRun run =
      run_cli({"simulate", "--velocity", "35,45", "--angle", "80", "--plot", svg.string()},
              empty_bin.path().string());
  EXPECT_EQ(run.status, 2) << describe(run);
  EXPECT_NE(run.err.find("soilpen: error: gnuplot not found: install it (tools/setup does)"),
            std::string::npos)
      << describe(run);
  EXPECT_TRUE(listing(dir.path()).empty());
}

TEST(PlotCli, BadExtensionExitsTwo) {
  const TempDir dir;
  for (const char* name : {"x.pdf", "x", "x.svg.txt"}) {
    const CliRun run =
        run_cli({"simulate", "--velocity", "35", "--angle", "80", "--plot", (dir / name).string()});
    EXPECT_EQ(run.status, 2) << name << "\n" << describe(run);
    EXPECT_NE(run.err.find("--plot: expected a file name ending in .svg or .png"),
              std::string::npos)
        << describe(run);
  }
  EXPECT_TRUE(listing(dir.path()).empty());
}

TEST(PlotCli, MissingFolderExitsTwo) {
  const TempDir dir;
  const CliRun run = run_cli({"simulate", "--velocity", "35", "--angle", "80", "--plot",
                              (dir / "no" / "such" / "x.svg").string()});
  EXPECT_EQ(run.status, 2) << describe(run);
  EXPECT_NE(run.err.find("existing folder"), std::string::npos) << describe(run);
}

TEST(PlotCli, GnuplotFailureExitsOneWithItsMessageAndLeavesTheOldFile) {
  const TempDir dir;
  const TempDir bin;
  spit(bin / "gnuplot",
       "#!/bin/sh\ncat >/dev/null\necho 'line 7: simulated gnuplot failure' >&2\nexit 1\n");
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  const fs::path svg = dir / "x.svg";
  spit(svg, "previous plot");
  const CliRun run =
      run_cli({"simulate", "--velocity", "35", "--angle", "80", "--plot", svg.string()},
              bin.path().string() + ":/usr/bin:/bin");
  EXPECT_EQ(run.status, 1) << describe(run);
  EXPECT_NE(run.err.find("failed with exit status 1"), std::string::npos) << describe(run);
  EXPECT_NE(run.err.find("line 7: simulated gnuplot failure"), std::string::npos) << describe(run);
  // Written whole or not at all: the old file is untouched, no temporary file is left.
  EXPECT_EQ(slurp(svg), "previous plot");
  EXPECT_EQ(listing(dir.path()), std::vector<std::string>{"x.svg"});
}
