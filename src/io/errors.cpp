// The error types of the input layer and the numerics (errors.hpp).
#include "soilpen/errors.hpp"

#include <fmt/format.h>

#include <string>
#include <string_view>

namespace soilpen {

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      out += fmt::format("\\x{:02x}", byte);
    } else {
      out += c;
    }
  }
  return out;
}

namespace {

std::string format_input_error(const std::string& file, int line, const std::string& key,
                               const std::string& expected) {
  std::string message = printable(file);
  if (line > 0) message += fmt::format(":{}", line);
  message += ": ";
  if (!key.empty()) message += fmt::format("key '{}': ", printable(key));
  message += "expected " + printable(expected);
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
