// The command line's outputs (--out, --history, --export-ode, --plot, --checkpoint, fit
// records): a device or a link to one is written through and stays what it is; an output
// that is also an input of the run is refused (exit 2, naming both) and the input is left
// as it was; a killed run's temporary is removed by the next write; the default record
// path is in the working folder (or beside SOILPEN_DATA_DIR), not in the build's sources.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "soilpen/io/io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace soilpen::test;  // NOLINT(google-build-using-namespace)

namespace {

const fs::path kData = soilpen::default_data_dir();
const fs::path kSoil = kData / "soils" / "dry_loose_sand.toml";
const fs::path kImitator = kData / "imitators" / "trainer.toml";
const fs::path kHydrostat = kData / "soils" / "dry_loose_sand_hydrostat.csv";
const fs::path kObservations = kData / "observations" / "trainer_field_generated.csv";
const fs::path kSpec = kData / "uncertainty" / "trainer_default.toml";

/// Runs soilpen in `folder` with `env` ("NAME=value" items) prefixed.
CliRun run_in(const fs::path& folder, const std::vector<std::string>& env,
              const std::vector<std::string>& args) {
  const TempDir capture;
  std::string command = "cd " + shell_quote(folder.string()) + " && env";
  for (const std::string& e : env) command += " " + shell_quote(e);
  command += " " + shell_quote(SOILPEN_CLI_PATH);
  for (const std::string& a : args) command += " " + shell_quote(a);
  command += " >" + shell_quote((capture / "out").string());
  command += " 2>" + shell_quote((capture / "err").string());
  const int raw = std::system(command.c_str());
  CliRun run;
  if (raw != -1 && WIFEXITED(raw)) run.status = WEXITSTATUS(raw);
  run.out = slurp(capture / "out");
  run.err = slurp(capture / "err");
  return run;
}

struct OutputCase {
  std::string name;
  std::vector<std::string> args;  ///< OUT stands for the output path
};

std::vector<std::string> with_output(std::vector<std::string> args, const std::string& out) {
  for (std::string& a : args)
    if (a == "OUT") a = out;
  return args;
}

// Every command with a file output, each at its quickest.
const std::vector<OutputCase> kOutputs = {
    {"simulate --history", {"simulate", "--velocity", "45", "--angle", "60", "--history", "OUT"}},
    {"simulate --export-ode",
     {"simulate", "--velocity", "45", "--angle", "60", "--no-cap", "--export-ode", "OUT"}},
    {"generate --out",
     {"generate", "--velocities", "45", "--angles", "60", "--replicates", "1", "--out", "OUT"}},
    {"fit hydrostat --out", {"fit", "hydrostat", "--data", kHydrostat.string(), "--out", "OUT"}},
};

TEST(CliOutputs, DeviceAndLinkToDeviceAreWrittenThroughNotReplaced) {
  const TempDir dir;
  const fs::path link = dir / "null_link";
  fs::create_symlink("/dev/null", link);
  for (const OutputCase& c : kOutputs) {
    for (const std::string& out : {std::string("/dev/null"), link.string()}) {
      SCOPED_TRACE(c.name + " " + out);
      const CliRun run = run_cli(with_output(c.args, out));
      EXPECT_EQ(run.status, 0) << describe(run);
      EXPECT_TRUE(fs::is_character_file("/dev/null"));
      EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
      EXPECT_EQ(fs::read_symlink(link), fs::path("/dev/null"));
    }
  }
}

TEST(CliOutputs, LinkToRegularFileKeepsTheLink) {
  for (const OutputCase& c : kOutputs) {
    SCOPED_TRACE(c.name);
    const TempDir dir;
    spit(dir / "real.out", "old");
    fs::create_symlink("real.out", dir / "link.out");
    const CliRun run = run_cli(with_output(c.args, (dir / "link.out").string()));
    EXPECT_EQ(run.status, 0) << describe(run);
    EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir / "link.out")));
    EXPECT_NE(slurp(dir / "real.out"), "old");
    EXPECT_FALSE(slurp(dir / "real.out").empty());
  }
}

struct InputCase {
  std::string name;
  std::vector<std::string> args;  ///< IN: the input's copy, OUT: the output (a spelling of IN)
  std::string output_option, input_option;
  std::string file;  ///< the input copied to IN
};

TEST(CliOutputs, OutputThatIsAnInputIsRefused) {
  const std::vector<InputCase> cases = {
      {"history over soil",
       {"simulate", "--velocity", "45", "--angle", "60", "--soil", "IN", "--history", "OUT"},
       "--history",
       "--soil",
       kSoil.string()},
      {"export-ode over imitator",
       {"simulate", "--velocity", "45", "--angle", "60", "--no-cap", "--imitator", "IN",
        "--export-ode", "OUT"},
       "--export-ode",
       "--imitator",
       kImitator.string()},
      {"plot over soil",
       {"simulate", "--velocity", "45", "--angle", "60", "--soil", "IN", "--plot", "OUT"},
       "--plot",
       "--soil",
       kSoil.string()},
      {"fit record over its data",
       {"fit", "hydrostat", "--data", "IN", "--out", "OUT"},
       "--out",
       "--data",
       kHydrostat.string()},
      {"fit cap record over the soil",
       {"fit", "cap", "--soil", "IN", "--out", "OUT"},
       "--out",
       "--soil",
       kSoil.string()},
      {"fit penetration record over the data",
       {"fit", "penetration", "--data", "IN", "--out", "OUT"},
       "--out",
       "--data",
       kObservations.string()},
      {"generate over the imitator",
       {"generate", "--imitator", "IN", "--out", "OUT"},
       "--out",
       "--imitator",
       kImitator.string()},
      {"checkpoint over the spec",
       {"reliability", "--spec", "IN", "--samples", "100", "--checkpoint", "OUT"},
       "--checkpoint",
       "--spec",
       kSpec.string()},
      {"diagnose plot over the data",
       {"diagnose", "--data", "IN", "--plot", "OUT"},
       "--plot",
       "--data",
       kObservations.string()},
  };
  for (const InputCase& c : cases) {
    const TempDir dir;
    // The input under a name the output option accepts (.svg for a plot).
    const fs::path input = dir / (c.output_option == "--plot" ? "in.svg" : "in.file");
    fs::copy_file(c.file, input);
    const std::string original = slurp(input);
    const std::string ext = input.extension().string();  // --plot takes .svg only
    fs::create_symlink(input.filename(), dir / ("link" + ext));
    fs::create_hard_link(input, dir / ("hard" + ext));
    for (const fs::path& out :
         {input, dir / ("link" + ext), dir / ("hard" + ext), dir / "." / input.filename()}) {
      SCOPED_TRACE(c.name + " as " + out.string());
      std::vector<std::string> args = with_output(c.args, out.string());
      for (std::string& a : args)
        if (a == "IN") a = input.string();
      const CliRun run = run_cli(args);
      EXPECT_EQ(run.status, 2) << describe(run);
      EXPECT_NE(run.err.find(c.output_option), std::string::npos) << describe(run);
      EXPECT_NE(run.err.find(c.input_option), std::string::npos) << describe(run);
      EXPECT_NE(run.err.find("not an input"), std::string::npos) << describe(run);
      EXPECT_EQ(slurp(input), original);
    }
  }
}

/// The id of a process that has exited and been reaped.
pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST(CliOutputs, KilledRunsTemporaryIsRemoved) {
  for (const OutputCase& c : kOutputs) {
    SCOPED_TRACE(c.name);
    const TempDir dir;
    const fs::path out = dir / "result";
    const fs::path stale = dir / ("result.tmp." + std::to_string(dead_pid()));
    spit(stale, "half a file");
    const CliRun run = run_cli(with_output(c.args, out.string()));
    EXPECT_EQ(run.status, 0) << describe(run);
    EXPECT_TRUE(fs::exists(out));
    EXPECT_FALSE(fs::exists(stale));
  }
}

TEST(CliOutputs, DefaultRecordPathIsTheWorkingFolderOrBesideTheDataFolder) {
  const CliRun help = run_cli({"fit", "hydrostat", "--help"});
  EXPECT_EQ(help.out.find(SOILPEN_SOURCE_DIR), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("working folder"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("SOILPEN_DATA_DIR"), std::string::npos) << help.out;
  const CliRun cap_help = run_cli({"fit", "cap", "--help"});
  EXPECT_EQ(cap_help.out.find(SOILPEN_SOURCE_DIR), std::string::npos) << cap_help.out;

  const std::string record = "hydrostat_" + kHydrostat.stem().string() + ".json";
  {
    const TempDir dir;
    fs::create_directories(dir / "fits");
    const CliRun run = run_in(dir.path(), {"SOILPEN_DATA_DIR="},
                              {"fit", "hydrostat", "--data", kHydrostat.string()});
    EXPECT_EQ(run.status, 0) << describe(run);
    EXPECT_TRUE(fs::is_regular_file(dir / "fits" / record)) << describe(run);
  }
  {
    const TempDir project, elsewhere;
    fs::create_directories(project / "data");
    fs::create_directories(project / "fits");
    const CliRun run = run_in(elsewhere.path(), {"SOILPEN_DATA_DIR=" + (project / "data").string()},
                              {"fit", "hydrostat", "--data", kHydrostat.string()});
    EXPECT_EQ(run.status, 0) << describe(run);
    EXPECT_TRUE(fs::is_regular_file(project / "fits" / record)) << describe(run);
    EXPECT_FALSE(fs::exists(elsewhere / "fits"));
  }
  {
    const TempDir dir;  // no fits/ there: bad input naming the folder, nothing written
    const CliRun run = run_in(dir.path(), {"SOILPEN_DATA_DIR="},
                              {"fit", "hydrostat", "--data", kHydrostat.string()});
    EXPECT_EQ(run.status, 2) << describe(run);
    EXPECT_NE(run.err.find("fits"), std::string::npos) << describe(run);
  }
}

}  // namespace
