// Helpers shared by the tests that run the real soilpen binary (test_cli, test_plot,
// test_fit_cap_cli): file reading and writing, text edits, a temporary folder, and a run of
// the binary with its stdout, stderr and exit status captured.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#ifndef SOILPEN_CLI_PATH
#error "SOILPEN_CLI_PATH must name the soilpen executable"
#endif

namespace soilpen::test {

/// The whole content of the file at `path` (empty if it cannot be read).
inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Writes `text` to the file at `path`, replacing what it held.
inline void spit(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// `text` with the first occurrence of `from` replaced by `to` (which must exist).
inline std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "template lacks '" << from << "'";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

/// 1-based line of the first occurrence of `needle` in `text`.
inline int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << "text lacks '" << needle << "'";
  if (pos == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

/// `s` in single quotes for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

/// A fresh temporary folder, removed with its contents at the end of the scope. Its name is
/// `prefix`, the process id and a counter.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "soilpen_test_") {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            (prefix + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct CliRun {
  int status = -1;  ///< exit code, or -1 if the process did not exit normally
  std::string out;
  std::string err;
};

/// Runs the soilpen binary with `args` (each shell-quoted), capturing stdout and stderr, with
/// PATH set to `path_override` when it is not empty.
inline CliRun run_cli(const std::vector<std::string>& args, const std::string& path_override = "") {
  const TempDir capture;
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on `" " + std::string`.
  std::string command;
  if (!path_override.empty()) {
    command += "PATH=";
    command += shell_quote(path_override);
    command += ' ';
  }
  command += shell_quote(SOILPEN_CLI_PATH);
  for (const auto& arg : args) {
    command += ' ';
    command += shell_quote(arg);
  }
  command += " >";
  command += shell_quote((capture / "stdout").string());
  command += " 2>";
  command += shell_quote((capture / "stderr").string());
  const int raw = std::system(command.c_str());
  CliRun run;
  if (raw != -1 && WIFEXITED(raw)) run.status = WEXITSTATUS(raw);
  run.out = slurp(capture / "stdout");
  run.err = slurp(capture / "stderr");
  return run;
}

/// The exit status, stdout and stderr of a run, for a failure message.
inline std::string describe(const CliRun& run) {
  return "exit status " + std::to_string(run.status) + "\n--- stdout:\n" + run.out +
         "\n--- stderr:\n" + run.err;
}

}  // namespace soilpen::test
