// The two error types every layer throws, and what the command line makes of them:
// InputError (bad input, exit code 2) and NumericalError (a failure of the numerics or a
// violated invariant, exit code 1).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace soilpen {

/// `text` with its control bytes (0x00-0x1f and 0x7f: newlines, tabs, terminal escapes)
/// written as \xNN, for echoing text from an input (a file name, a key, a CSV cell, an option
/// value) into a message or an output file: a raw ESC could drive the terminal, a raw newline
/// forge a line of a CSV file or of a log. Other bytes, UTF-8 included, are kept.
std::string printable(std::string_view text);

/// Bad input: a file that cannot be read, a malformed TOML/CSV, a missing key, a value of the
/// wrong type, unit or range. The CLI maps it to exit code 2. The message names the file,
/// the line (0 when there is none), the key and what was expected, each through printable().
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, std::string key, std::string expected);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string expected_;
};

/// A numerical failure the solver could not recover from (CVODE error, no convergence).
/// The CLI maps it to exit code 1.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace soilpen
