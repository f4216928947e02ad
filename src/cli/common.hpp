// Helpers shared by the soilpen subcommands: the message for a bad option value, the check
// that a result holds only finite numbers, the default input files and small JSON writers.
#pragma once

#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "soilpen/soil/resistance_law.hpp"

namespace soilpen {
struct FittedConstant;
struct SoilLaw;
}  // namespace soilpen

namespace soilpen::cli {

enum class Format { text, json };

/// Parses "text" or "json"; throws std::invalid_argument naming `option` otherwise.
Format parse_format(const std::string& value, const std::string& option);

/// Rows of "label  value unit", labels padded to a common width.
class TextBlock {
 public:
  void row(std::string label, std::string value) {
    rows_.emplace_back(std::move(label), std::move(value));
  }
  void print(std::ostream& out, const std::string& indent = "") const;

 private:
  std::vector<std::pair<std::string, std::string>> rows_;
};

/// `x` with 6 significant digits, then " `unit`" when `unit` is not empty.
std::string num(double x, const char* unit = "");

/// The law's constants and its source ("override" from the soil file, or "derived").
nlohmann::ordered_json law_json(const SoilLaw& soil_law);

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

/// The default soil, default_data_dir()/soils/dry_loose_sand.toml.
std::string default_soil_file();
/// The default imitator, default_data_dir()/imitators/trainer.toml.
std::string default_imitator_file();
/// `file`, or the default soil when `file` is empty (no --soil given).
std::string soil_file_or_default(const std::string& file);
/// `file`, or the default imitator when `file` is empty (no --imitator given).
std::string imitator_file_or_default(const std::string& file);

/// A number for a record: null when not finite (an undefined standard error or CoV, an
/// infinite bound).
nlohmann::ordered_json number_or_null(double x);

/// `law` with --static-Pa, --inertial-B, --linear-Pa-s-per-m replacing its constants where
/// they are not NaN; each must be >= 0 and finite (std::invalid_argument naming the option).
ResistanceLaw law_with_overrides(ResistanceLaw law, double static_Pa, double inertial_B,
                                 double linear_Pa_s_per_m);

/// {"name", "value", "standard_error" (null when undefined)} of a fitted constant; callers
/// append further keys (intervals, bounds) as their record needs.
nlohmann::ordered_json fitted_constant_json(const FittedConstant& c);

}  // namespace soilpen::cli
