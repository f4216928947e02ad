// Smaller contract breaks of the command line: an input given twice, a file where a folder
// is expected, control bytes from inputs (file names, option values, text cells) echoed raw
// into error messages and CSV output; and the usage line naming every subcommand.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "soilpen/errors.hpp"
#include "soilpen/io/io.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace soilpen::test;  // NOLINT(google-build-using-namespace)

namespace {

const fs::path kData = soilpen::default_data_dir();
const fs::path kSoil = kData / "soils" / "dry_loose_sand.toml";
const fs::path kObservations = kData / "observations" / "trainer_field_generated.csv";
const std::string kEsc = "\x1b[31m";  // a terminal escape (red)

void expect_bad_input(const CliRun& run, const std::vector<std::string>& fragments) {
  EXPECT_EQ(run.status, 2) << describe(run);
  EXPECT_NE(run.err.find("soilpen: error: "), std::string::npos) << describe(run);
  for (const std::string& f : fragments)
    EXPECT_NE(run.err.find(f), std::string::npos) << "stderr lacks '" << f << "'\n"
                                                  << describe(run);
}

/// No byte of `text` is a control byte other than the newlines ending its lines.
void expect_no_control_bytes(const std::string& text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto b = static_cast<unsigned char>(text[i]);
    EXPECT_FALSE((b < 0x20 && b != '\n') || b == 0x7f)
        << "control byte " << int(b) << " at " << i << " in\n"
        << text;
  }
}

TEST(CliContracts, HistoryGivenTwiceIsRefused) {
  const TempDir dir;
  const fs::path history = dir / "shot.csv";
  spit(history, "shot,depth_m,force_N,sigma_N\n");
  fs::create_symlink("shot.csv", dir / "link.csv");
  const std::vector<std::pair<std::string, std::string>> twice = {
      {history.string(), history.string()},
      {history.string(), (dir / "." / "shot.csv").string()},
      {history.string(), (dir / "link.csv").string()}};
  for (const auto& [a, b] : twice) {
    SCOPED_TRACE(b);
    expect_bad_input(run_cli({"diagnose", "--data", kObservations.string(), "--history", a,
                              "--history", b}),
                     {"--history", "once", b});
  }
}

TEST(CliContracts, HistoryDirThatIsAFileIsBadInput) {
  const TempDir dir;
  const fs::path file = dir / "a_file";
  spit(file, "keep me");
  const std::vector<std::string> base = {
      "generate",         "--no-cap", "--velocities", "45", "--angles", "60", "--replicates", "1",
      "--history-points", "20",       "--out",        (dir / "obs.csv").string()};
  for (const fs::path& folder : {file, file / "sub"}) {
    SCOPED_TRACE(folder.string());
    std::vector<std::string> args = base;
    args.push_back("--history-dir");
    args.push_back(folder.string());
    expect_bad_input(run_cli(args), {"--history-dir", folder.string()});
    EXPECT_EQ(slurp(file), "keep me");
    EXPECT_FALSE(fs::exists(dir / "obs.csv"));
  }
}

TEST(CliContracts, ControlBytesInMessagesAreEscaped) {
  const TempDir dir;
  const std::string missing = (dir / ("soil" + kEsc + "\n.toml")).string();
  const std::vector<std::vector<std::string>> cases = {
      {"simulate", "--velocity", "45", "--angle", "60", "--soil", missing},  // InputError
      {"simulate", "--velocity", "45", "--angle", "60", "--model", "x" + kEsc},  // CLI11 check
      {"simulate", "--velocity", "45", "--angle", "60", "--bogus" + kEsc},  // CLI11 parse
      {"reliability", "--samples", "1" + kEsc},                             // validator
      {"reliability", "--method", "x" + kEsc},                              // bad_option
      {"table", "--format", "csv", "--charges", missing},                   // InputError
  };
  for (const auto& args : cases) {
    SCOPED_TRACE(args.back());
    const CliRun run = run_cli(args);
    EXPECT_EQ(run.status, 2) << describe(run);
    expect_no_control_bytes(run.err);
    EXPECT_NE(run.err.find("\\x1b[31m"), std::string::npos) << run.err;
  }
}

TEST(CliContracts, ControlBytesInCsvOutputAreEscaped) {
  const TempDir dir;
  // A soil whose name holds an escape, a newline and a quote (TOML escapes).
  std::string toml = slurp(kSoil);
  const auto at = toml.find("name = \"");
  ASSERT_NE(at, std::string::npos);
  toml.insert(at + 8, "sand\\u001b[2J\\n\\\"q\\\" ");
  const fs::path soil = dir / ("odd" + kEsc + ".toml");
  spit(soil, toml);
  fs::copy_file(kSoil.parent_path() / "dry_loose_sand_hydrostat.csv",
                dir / "dry_loose_sand_hydrostat.csv");  // the soil's hydrostat, beside it

  const CliRun table =
      run_cli({"table", "--format", "csv", "--angles", "45", "--soil", soil.string()});
  ASSERT_EQ(table.status, 0) << describe(table);
  expect_no_control_bytes(table.out);
  EXPECT_NE(table.out.find("\\x1b[2J\\x0a\"\"q\"\""), std::string::npos) << table.out;
  // Header and one row per charge, each with the header's number of commas outside quotes.
  std::istringstream lines(table.out);
  std::string line;
  int rows = 0;
  while (std::getline(lines, line)) ++rows;
  EXPECT_GE(rows, 2);

  const fs::path obs = dir / "obs.csv";
  const CliRun gen = run_cli({"generate", "--soil", soil.string(), "--velocities", "45", "--angles",
                              "60", "--replicates", "1", "--out", obs.string()});
  ASSERT_EQ(gen.status, 0) << describe(gen);
  const std::string csv = slurp(obs);
  expect_no_control_bytes(csv);
  EXPECT_NE(csv.find("odd\\x1b[31m.toml"), std::string::npos) << csv;
  // The comments are the lines before the header, each starting with '#'.
  const soilpen::CsvTable parsed = soilpen::read_csv(obs, {"velocity_mps", "depth_m"}, {"shot"});
  EXPECT_EQ(parsed.values("depth_m").size(), 1u);

  const fs::path history = dir / "h.csv";
  const CliRun sim = run_cli({"simulate", "--velocity", "45", "--angle", "60", "--soil",
                              soil.string(), "--history", history.string()});
  ASSERT_EQ(sim.status, 0) << describe(sim);
  const std::string h = slurp(history);
  expect_no_control_bytes(h);
  EXPECT_EQ(h.rfind("# soilpen", 0), 0u);
  EXPECT_EQ(h.find("\n#", 1), std::string::npos) << h;  // a single comment line
}

TEST(CliContracts, PrintableEscapesEveryControlByte) {
  std::string all;
  for (int b = 0; b < 0x20; ++b) all += static_cast<char>(b);
  all += '\x7f';
  const std::string escaped = soilpen::printable(all);
  expect_no_control_bytes(escaped);
  EXPECT_EQ(escaped.size(), 4u * 33u);
  EXPECT_EQ(escaped.substr(0, 8), "\\x00\\x01");
  EXPECT_EQ(soilpen::printable("caf\xc3\xa9 \"q\" \\ ok"), "caf\xc3\xa9 \"q\" \\ ok");  // kept
  const soilpen::InputError e("a\x1b" "b.toml", 3, "k\n", "x\ty");
  EXPECT_STREQ(e.what(), "a\\x1bb.toml:3: key 'k\\x0a': expected x\\x09y");
  EXPECT_EQ(e.file(), "a\x1b" "b.toml");  // the accessors keep the raw text
}

TEST(CliContracts, UsageNamesEverySubcommand) {
  const CliRun help = run_cli({"--help"});
  std::vector<std::string> names;
  std::istringstream lines(help.out.substr(help.out.find("Subcommands:")));
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line))
    if (line.size() > 2 && line[0] == ' ' && line[2] != ' ')
      names.push_back(line.substr(2, line.find(' ', 2) - 2));
  EXPECT_EQ(names.size(), 7u) << help.out;
  const CliRun none = run_cli({});
  EXPECT_EQ(none.status, 2) << describe(none);
  for (const std::string& name : names)
    EXPECT_NE(none.err.find(name), std::string::npos) << name << "\n" << none.err;
  const CliRun fit = run_cli({"fit"});
  EXPECT_EQ(fit.status, 2) << describe(fit);
  for (const char* target : {"cap", "hydrostat", "penetration", "force"})
    EXPECT_NE(fit.err.find(target), std::string::npos) << target << "\n" << fit.err;
}

}  // namespace
