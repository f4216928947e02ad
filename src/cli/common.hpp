// Helpers shared by the soilpen subcommands: the message for a bad option value, the check
// that a result holds only finite numbers, the default input files and small JSON writers.
#pragma once

#include <iosfwd>
#include <nlohmann/json.hpp>
#include <stdexcept>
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

/// Which command-line option sets which field of an options struct: {field, option}.
using OptionFields = std::vector<std::pair<std::string, std::string>>;

/// Throws a validate() message "`type`.field: expected ..., got ..." as "--option: expected
/// ..., got ..." for the first `fields` entry whose field it names (also "field[i]"); any
/// other message (another struct's field) is thrown as it is.
[[noreturn]] void throw_as_option(const std::string& why, const std::string& type,
                                  const OptionFields& fields);

/// options.validate(), its message under the name of the option that set the field.
template <class Options>
void validate_as_options(const Options& options, const std::string& type,
                         const OptionFields& fields) {
  try {
    options.validate();
  } catch (const std::invalid_argument& e) {
    throw_as_option(e.what(), type, fields);
  }
}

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

/// A file a run reads or writes, with the option that named it (for messages); an empty
/// path is none.
struct NamedFile {
  std::string option;
  std::string path;
};

/// Refuses an output that is the same file as an input of the run (same_file: through links,
/// hard links and any spelling of the path), which writing would overwrite: throws
/// std::invalid_argument (exit 2) naming both. Call it before any long computation.
void refuse_overwriting_inputs(const std::vector<NamedFile>& outputs,
                               const std::vector<NamedFile>& inputs);

/// The folder of the fit records written by default: fits/ in the working folder, or, when
/// SOILPEN_DATA_DIR is set, the fits/ folder beside that data folder (<data>/../fits, as in
/// the project's tree).
std::string default_fits_dir();
/// How --help names default_fits_dir().
extern const char* const kDefaultFitsDirHelp;

/// The default soil, default_data_dir()/soils/dry_loose_sand.toml.
std::string default_soil_file();
/// The default imitator, default_data_dir()/imitators/trainer.toml.
std::string default_imitator_file();
/// `file`, or the default soil when `file` is empty (no --soil given).
std::string soil_file_or_default(const std::string& file);
/// `file`, or the default imitator when `file` is empty (no --imitator given).
std::string imitator_file_or_default(const std::string& file);
/// An input file as a generated file's header records it: as the user named it, or, for a
/// file inside the data folder, "data/<path inside it>", so that a header never carries the
/// path of the machine it was made on.
std::string recorded_input(const std::string& file);

/// A number for a record: null when not finite (an undefined standard error or CoV, an
/// infinite bound).
nlohmann::ordered_json number_or_null(double x);

/// `law` with --static-Pa, --inertial-B, --linear-Pa-s-per-m replacing its constants where
/// they are not NaN; each must be >= 0 and finite (std::invalid_argument naming the option).
/// The stop velocity of a fit, a diagnosis or generated data, and where it came from.
struct StopVelocity {
  double mps = 2.5;
  std::string source = "default";  ///< "default", "--stop-velocity" or the data file's comment
};

/// --stop-velocity when given (`option_mps` not NaN; finite, >= 0), else the value the
/// observations CSV states in a comment (`# stop_velocity_mps = V`; data_file may be empty),
/// else 2.5 m/s; given both, they must agree. At rest (0) the law needs static strength
/// R > 0: without it the body never comes to rest (the inertial term alone slows it like
/// 1/t, a velocity-linear term only exponentially, and neither ends the motion), which is
/// exit 2 with that reason.
StopVelocity resolve_stop_velocity(double option_mps, const std::string& data_file,
                                   const ResistanceLaw& law);

ResistanceLaw law_with_overrides(ResistanceLaw law, double static_Pa, double inertial_B,
                                 double linear_Pa_s_per_m);

/// {"name", "value", "standard_error" (null when undefined)} of a fitted constant; callers
/// append further keys (intervals, bounds) as their record needs.
nlohmann::ordered_json fitted_constant_json(const FittedConstant& c);

}  // namespace soilpen::cli
