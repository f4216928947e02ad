// Input and output: readers for the TOML and CSV inputs, the errors they raise, and an
// atomic file writer. Every reader validates what it returns: a value that comes back from
// here is finite, in range and in SI units.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace soilpen {

struct Soil;
struct Imitator;
struct Charge;
struct HydrostatCurve;
struct ObservationSet;
struct ForceHistory;
struct ShotHistory;
struct FitRecord;
struct YoungSoil;
struct CampaignDesign;

/// Bad input: a file that cannot be read, a malformed TOML/CSV, a missing key, a value of the
/// wrong type, unit or range. The CLI maps it to exit code 2. The message names the file,
/// the line (0 when there is none), the key and what was expected.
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

/// A CSV file with a header row: named numeric columns. Blank lines and lines whose first
/// non-blank character is '#' are comments. Every cell must parse as a finite number, except
/// in the text columns the reader was told of (their numeric cells are NaN).
struct CsvTable {
  std::string file;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;            ///< rows[i][j] is row i, column j
  std::vector<int> line_numbers;                    ///< 1-based file line of each row
  std::vector<std::string> text_columns;            ///< the text columns present in the file
  std::vector<std::vector<std::string>> text_rows;  ///< text_rows[i][k]: row i, text column k

  /// Index of a column; throws InputError naming the file if it is absent.
  std::size_t column(const std::string& name) const;
  bool has_column(const std::string& name) const;
  std::vector<double> values(const std::string& name) const;
  /// The cells of a text column ("" for every row when the column is absent).
  std::vector<std::string> text(const std::string& name) const;
};

/// Reads a CSV; `required` columns must be present. Throws InputError on an unreadable file,
/// an empty file, a ragged row, or a non-numeric/non-finite cell (naming line and column).
/// Columns named in `text_columns` may hold any text (they are not parsed as numbers).
CsvTable read_csv(const std::filesystem::path& path, const std::vector<std::string>& required,
                  const std::vector<std::string>& text_columns = {});

/// Reads penetration observations (see data/observations/README.md): columns
/// velocity_mps (> 0), angle_deg (0 < angle <= 90), depth_m (> 0); optional sigma_m (> 0),
/// mass_kg (> 0), and the text columns soil and shot; every other column is a numeric
/// covariate (e.g. moisture).
ObservationSet read_observations(const std::filesystem::path& path);

/// Reads a contact-force history as an FE code or an instrumented shot gives it: force_N
/// with t_s (strictly increasing, >= 0) and/or depth_m (non-decreasing), optional sigma_N
/// (> 0); at least 3 rows.
ForceHistory read_force_history(const std::filesystem::path& path);

/// Reads one shot's history for the diagnosis (observations.hpp's ShotHistory): a text
/// column `shot` with one id throughout, and one of (depth_m, force_N, sigma_N),
/// (t_s, velocity_mps, sigma_mps), (t_s, deceleration_mps2, sigma_mps2); x strictly
/// increasing; at least 3 rows.
ShotHistory read_shot_history(const std::filesystem::path& path);

/// Reads a planned campaign for the power analysis (data/designs/README.md): velocities_mps,
/// angles_deg, replicates, depth_noise_rel and/or depth_noise_abs_mm (> 0 together),
/// optional moisture_max and seed, and an optional [history] table (quantity, points,
/// noise_rel) for one history of the first shot of every condition.
CampaignDesign read_campaign_design(const std::filesystem::path& path);

/// Reads a soil TOML (see data/soils/README.md): Mat 14 constants, the hydrostat CSV it
/// names (relative to the TOML's folder), and an optional [resistance] override.
Soil read_soil(const std::filesystem::path& path);

/// Reads a hydrostat CSV with columns `ln_volume_ratio` (ln(V/V0), <= 0, Mat 14 sign) and
/// `pressure_MPa`; at most `max_points` points (10: Mat 14's limit, for a soil file's curve;
/// a compression test for `fit hydrostat` may have more); strictly monotone (compression
/// increasing).
HydrostatCurve read_hydrostat_csv(const std::filesystem::path& path, std::size_t max_points = 10);

/// Reads an imitator TOML (see data/imitators/README.md), with its optional [cap] and [drag]
/// tables. A [drag] table without reference_area_mm2 gives DragSpec::reference_area_m2 = 0,
/// meaning the calibre's cross-section pi d^2/4.
Imitator read_imitator(const std::filesystem::path& path);

/// Reads the propelling charges (data/charges.toml, see data/README.md): an array of tables
/// [[charge]], each with a non-empty `name` unique in the file and a finite
/// `muzzle_velocity_mps` > 0; at least one charge; no other keys. Errors name the entry by
/// its 0-based index (charge[2].muzzle_velocity_mps) and its line. Charges come back in the
/// order of the file.
std::vector<Charge> read_charges(const std::filesystem::path& path);

/// Reads a record written by `soilpen fit penetration` or `soilpen fit force` (fit.hpp's
/// FitRecord): its kind and its "law" object, and friction_soil when fitted. Throws
/// InputError naming the file and key for anything else (another kind, a missing key, a
/// value out of range).
FitRecord read_fit_record(const std::filesystem::path& path);

/// Reads Young's S-numbers (data/young.toml): an array of tables [[soil]], each with a
/// non-empty `name` unique in the file (a soil file's name) and a finite `s_number` > 0; no
/// other keys. Errors name the entry by its 0-based index (soil[1].s_number) and its line.
std::vector<YoungSoil> read_young_s_numbers(const std::filesystem::path& path);

/// Writes `contents` to `path` whole or not at all (temporary file in the same folder, then
/// rename). Throws InputError if the folder is not writable.
void write_file_atomically(const std::filesystem::path& path, const std::string& contents);

/// SHA-256 (FIPS 180-4) of `bytes`, as 64 lower-case hex digits.
std::string sha256_hex(std::string_view bytes);

/// SHA-256 of the bytes of the file at `path`, as 64 lower-case hex digits. Throws
/// InputError if the file cannot be read (or is a folder).
std::string sha256_file(const std::filesystem::path& path);

/// The project's data folder (the source tree's data/ unless SOILPEN_DATA_DIR is set).
std::filesystem::path default_data_dir();

}  // namespace soilpen
