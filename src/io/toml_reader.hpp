// TOML access with validation, shared by the TOML readers of every subsystem (private to
// the library): a table reader that knows its file and dotted prefix, so that every error
// names the file, the line, the key and what was expected.
#pragma once

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "io/text.hpp"
#include "soilpen/errors.hpp"

namespace soilpen::io_detail {

/// The 1-based line of a node in its file (0 when toml++ does not know it).
int line_of(const toml::node& node);
/// "prefix.key", or "key" at the top level.
std::string dotted(std::string_view prefix, std::string_view key);
/// "a table", "an integer", ...: what a node is, for the error messages.
const char* type_name(const toml::node& node);
/// Parses a TOML file; InputError naming the file and line on a syntax error.
toml::table parse_toml(const std::filesystem::path& path);

/// A TOML table being read: knows its file and dotted prefix, so errors can name both.
class TableReader {
 public:
  TableReader(std::string file, const toml::table& table, std::string prefix)
      : file_(std::move(file)), table_(table), prefix_(std::move(prefix)) {}

  const std::string& file() const { return file_; }
  const toml::table& table() const { return table_; }
  std::string key(std::string_view name) const { return dotted(prefix_, name); }
  int line() const { return line_of(table_); }

  [[noreturn]] void fail(int line, std::string_view name, const std::string& expected) const {
    throw InputError(file_, line, key(name), expected);
  }

  /// Every key must be one of `allowed`; anything else is most likely a typo.
  void reject_unknown_keys(const std::vector<std::string>& allowed) const {
    for (const auto& [k, node] : table_) {
      const std::string_view name = k.str();
      if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
      std::string suggestion;
      std::size_t best = std::string::npos;
      for (const auto& candidate : allowed) {
        const std::size_t d = edit_distance(lower(name), lower(candidate));
        if (d < best) {
          best = d;
          suggestion = candidate;
        }
      }
      const std::string where = prefix_.empty() ? "at the top level" : "in [" + prefix_ + "]";
      std::string expected = fmt::format("a known key {} (one of: {})", where, join(allowed, ", "));
      if (best != std::string::npos && best <= std::max<std::size_t>(2, name.size() / 4)) {
        expected += fmt::format("; did you mean '{}'?", suggestion);
      }
      fail(line_of(node), name, expected);
    }
  }

  const toml::node* find(std::string_view name) const { return table_.get(name); }

  const toml::node& require(std::string_view name, const std::string& expected) const {
    const toml::node* node = find(name);
    if (node == nullptr) fail(line(), name, expected + " (missing)");
    return *node;
  }

  template <typename Ok>
  double number_from(const toml::node& node, std::string_view name, const std::string& expected,
                     Ok ok, double scale) const {
    double value = 0;
    if (const auto* i = node.as_integer()) {
      value = static_cast<double>(i->get());
    } else if (const auto* f = node.as_floating_point()) {
      value = f->get();
    } else {
      fail(line_of(node), name, fmt::format("{}, got {}", expected, type_name(node)));
    }
    if (!std::isfinite(value) || !ok(value)) {
      fail(line_of(node), name, fmt::format("{}, got {}", expected, value));
    }
    // A value the unit conversion overflows: the bound is in the file's units.
    if (!std::isfinite(value * scale)) {
      fail(line_of(node), name,
           fmt::format("{}, of magnitude at most {:.6g} in the file's units (x {:g} to SI must "
                       "stay finite), got {}",
                       expected, std::numeric_limits<double>::max() / std::abs(scale), scale,
                       value));
    }
    return value * scale;
  }

  /// A required number; `ok` checks the range in the file's units, `scale` converts to SI.
  template <typename Ok>
  double number(std::string_view name, const std::string& expected, Ok ok,
                double scale = 1.0) const {
    return number_from(require(name, expected), name, expected, ok, scale);
  }

  template <typename Ok>
  double optional_number(std::string_view name, const std::string& expected, Ok ok,
                         double default_value, double scale = 1.0) const {
    const toml::node* node = find(name);
    if (node == nullptr) return default_value;
    return number_from(*node, name, expected, ok, scale);
  }

  std::string string(std::string_view name, const std::string& expected) const {
    const toml::node& node = require(name, expected);
    const auto* s = node.as_string();
    if (s == nullptr)
      fail(line_of(node), name, fmt::format("{}, got {}", expected, type_name(node)));
    if (s->get().empty()) fail(line_of(node), name, expected + ", got an empty string");
    return s->get();
  }

  const toml::table* optional_table(std::string_view name) const {
    const toml::node* node = find(name);
    if (node == nullptr) return nullptr;
    const auto* t = node->as_table();
    if (t == nullptr) {
      fail(line_of(*node), name, fmt::format("a table [{}], got {}", key(name), type_name(*node)));
    }
    return t;
  }

  TableReader sub(std::string_view name) const {
    const toml::table* t = optional_table(name);
    if (t == nullptr) fail(line(), name, fmt::format("a table [{}] (missing)", key(name)));
    return TableReader(file_, *t, key(name));
  }

  TableReader sub(const toml::table& t, std::string_view name) const {
    return TableReader(file_, t, key(name));
  }

 private:
  std::string file_;
  const toml::table& table_;
  std::string prefix_;
};

inline constexpr double kMPa = 1e6;
inline constexpr double kMm = 1e-3;

inline const auto any_value = [](double) { return true; };
inline const auto positive = [](double v) { return v > 0; };
inline const auto non_negative = [](double v) { return v >= 0; };
inline const auto non_positive = [](double v) { return v <= 0; };

/// An array of numbers `name` of `table`: exactly `count` of them (or at least one when
/// count is 0), each finite and accepted by `ok`; `expected_array` describes the array and
/// `expected_entry` one element.
template <typename Ok>
std::vector<double> read_number_array(const TableReader& table, std::string_view name,
                                      const std::string& expected_array,
                                      const std::string& expected_entry, Ok ok,
                                      std::size_t count = 0) {
  const toml::node& node = table.require(name, expected_array);
  const auto* array = node.as_array();
  if (array == nullptr) {
    table.fail(line_of(node), name, fmt::format("{}, got {}", expected_array, type_name(node)));
  }
  if (count > 0 ? array->size() != count : array->empty()) {
    table.fail(line_of(node), name,
               fmt::format("{}, got {} value{}", expected_array, array->size(),
                           array->size() == 1 ? "" : "s"));
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    const std::string entry = fmt::format("{}[{}]", name, i);
    const int line = line_of(element) > 0 ? line_of(element) : line_of(node);
    double value = 0;
    if (const auto* integer = element.as_integer()) {
      value = static_cast<double>(integer->get());
    } else if (const auto* floating = element.as_floating_point()) {
      value = floating->get();
    } else {
      table.fail(line, entry, fmt::format("{}, got {}", expected_entry, type_name(element)));
    }
    if (!std::isfinite(value) || !ok(value)) {
      table.fail(line, entry, fmt::format("{}, got {}", expected_entry, value));
    }
    values.push_back(value);
  }
  return values;
}

}  // namespace soilpen::io_detail
