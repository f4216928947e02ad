// The error types of the input layer and the numerics (errors.hpp).
#include "soilpen/errors.hpp"

#include <fmt/format.h>

#include <string>

namespace soilpen {

namespace {

std::string format_input_error(const std::string& file, int line, const std::string& key,
                               const std::string& expected) {
  std::string message = file;
  if (line > 0) message += fmt::format(":{}", line);
  message += ": ";
  if (!key.empty()) message += fmt::format("key '{}': ", key);
  message += "expected " + expected;
  return message;
}

}  // namespace

InputError::InputError(std::string file, int line, std::string key, std::string expected)
    : std::runtime_error(format_input_error(file, line, key, expected)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      expected_(std::move(expected)) {}

}  // namespace soilpen
