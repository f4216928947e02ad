// Helpers shared by the soilpen subcommands (commands.cpp, fit.cpp): the message for a bad
// option value and the check that a result holds only finite numbers.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace soilpen::cli {

/// Throws std::invalid_argument "`option`: expected `expected`, got `got`".
[[noreturn]] void bad_option(const std::string& option, const std::string& expected,
                             const std::string& got);

/// Every number in `value` must be finite; a NaN or infinity in a result is a numerical
/// failure, never something to print or record. `where` is the dotted key path for the
/// message. Throws NumericalError otherwise.
void require_finite(const nlohmann::ordered_json& value, const std::string& where);

/// The current time as ISO 8601 UTC, e.g. 2026-12-16T13:05:59Z (for records).
std::string utc_timestamp();

/// {"path": path, "sha256": ...} of an input file, for a record's provenance.
nlohmann::ordered_json input_json(const std::string& path);

/// `out_file` must be a file in an existing folder (checked before a long computation);
/// throws std::invalid_argument naming `option` otherwise.
void check_output_file(const std::string& option, const std::string& out_file);

}  // namespace soilpen::cli
