// The check behind every options struct's validate(): one message format,
// "<Struct>.<field>: expected <range>, got <value>", thrown as std::invalid_argument (which
// the command line reports with exit code 2, under the name of the option that set the
// field where it knows one), and the valid() that goes with it.
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string_view>

namespace soilpen::detail {

/// Throws std::invalid_argument "<where>: expected <expected>, got <value>" unless `ok`;
/// `where` is "Struct.field" (or "Struct.field[i]").
template <class Value>
void check_option(bool ok, std::string_view where, std::string_view expected, const Value& value) {
  if (!ok)
    throw std::invalid_argument(fmt::format("{}: expected {}, got {}", where, expected, value));
}

/// check_option with the struct and the field named apart.
template <class Value>
void require_option(bool ok, std::string_view type, std::string_view field, const Value& value,
                    std::string_view expected) {
  if (!ok) check_option(false, fmt::format("{}.{}", type, field), expected, value);
}

/// valid() of an options struct: validate() without the reason.
template <class Options>
bool valid_options(const Options& options) {
  try {
    options.validate();
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

}  // namespace soilpen::detail
