// The check behind the options' validate(): one message format for every option struct,
// "<Struct>.<field> = <value>: expected <range>", thrown as std::invalid_argument (which the
// command line reports with exit code 2).
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string_view>

namespace soilpen::detail {

/// Throws std::invalid_argument naming the struct, the field, its value and the expected
/// range unless `ok`.
template <class Value>
void require_option(bool ok, std::string_view type, std::string_view field, const Value& value,
                    std::string_view expected) {
  if (!ok)
    throw std::invalid_argument(
        fmt::format("{}.{} = {}: expected {}", type, field, value, expected));
}

}  // namespace soilpen::detail
