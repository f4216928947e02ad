// Helpers shared by the soilpen subcommands.
#include "common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>

#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/fitting/fit.hpp"
#include "soilpen/io/io.hpp"
#include "soilpen/penetration/result_json.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace soilpen::cli {

Format parse_format(const std::string& value, const std::string& option) {
  if (value == "text") return Format::text;
  if (value == "json") return Format::json;
  bad_option(option, "text or json", "'" + value + "'");
}

void TextBlock::print(std::ostream& out, const std::string& indent) const {
  std::size_t width = 0;
  for (const auto& [label, value] : rows_) width = std::max(width, label.size());
  for (const auto& [label, value] : rows_) {
    out << indent << fmt::format("{:<{}}  {}\n", label, width, value);
  }
}

std::string num(double x, const char* unit) {
  std::string s = fmt::format("{:.6g}", x);
  if (*unit != '\0') s += fmt::format(" {}", unit);
  return s;
}

nlohmann::ordered_json law_json(const SoilLaw& soil_law) {
  return law_record(soil_law);
}

void bad_option(const std::string& option, const std::string& expected, const std::string& got) {
  throw std::invalid_argument(
      printable(fmt::format("{}: expected {}, got {}", option, expected, got)));
}

void throw_as_option(const std::string& why, const std::string& type, const OptionFields& fields) {
  const std::string prefix = type + ".";
  if (why.rfind(prefix, 0) == 0) {
    const std::string rest = why.substr(prefix.size());  // "field: ..." or "field[i]: ..."
    for (const auto& [field, option] : fields) {
      if (rest.rfind(field, 0) != 0 || rest.size() <= field.size()) continue;
      const char next = rest[field.size()];
      if (next != ':' && next != '[') continue;
      const auto colon = rest.find(": ", field.size());
      if (colon == std::string::npos) continue;
      throw std::invalid_argument(printable(option + ": " + rest.substr(colon + 2)));
    }
  }
  throw std::invalid_argument(printable(why));
}

void require_finite(const nlohmann::ordered_json& value, const std::string& where) {
  if (value.is_number_float()) {
    const double x = value.get<double>();
    if (!std::isfinite(x)) {
      throw NumericalError(fmt::format("result '{}' is not finite ({})", where, x));
    }
  } else if (value.is_object()) {
    for (const auto& [key, item] : value.items()) {
      require_finite(item, where.empty() ? key : where + "." + key);
    }
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      require_finite(value[i], fmt::format("{}[{}]", where, i));
    }
  }
}

std::string utc_timestamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

nlohmann::ordered_json input_json(const std::string& path) {
  return nlohmann::ordered_json{{"path", path}, {"sha256", sha256_file(path)}};
}

void check_output_file(const std::string& option, const std::string& out_file) {
  namespace fs = std::filesystem;
  if (out_file.empty()) bad_option(option, "a file name", "an empty string");
  const fs::path path(out_file);
  std::error_code ec;
  if (fs::is_directory(path, ec)) bad_option(option, "a file, not a folder", "'" + out_file + "'");
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(folder, ec)) {
    bad_option(option, "a file in an existing folder",
               fmt::format("'{}' (no folder '{}')", out_file, folder.string()));
  }
}

void refuse_overwriting_inputs(const std::vector<NamedFile>& outputs,
                               const std::vector<NamedFile>& inputs) {
  for (const NamedFile& output : outputs) {
    if (output.path.empty()) continue;
    for (const NamedFile& input : inputs) {
      if (input.path.empty() || !same_file(output.path, input.path)) continue;
      bad_option(output.option, "a file that is not an input of the run",
                 fmt::format("'{}', the same file as {} '{}' (it would be overwritten)",
                             output.path, input.option, input.path));
    }
  }
}

const char* const kDefaultFitsDirHelp =
    "fits/ in the working folder, or beside the data folder when SOILPEN_DATA_DIR is set";

std::string default_fits_dir() {
  const char* env = std::getenv("SOILPEN_DATA_DIR");
  if (env != nullptr && *env != '\0') return (std::filesystem::path(env) / ".." / "fits").string();
  return "fits";
}

std::string default_soil_file() {
  return (default_data_dir() / "soils" / "dry_loose_sand.toml").string();
}

std::string default_imitator_file() {
  return (default_data_dir() / "imitators" / "trainer.toml").string();
}

std::string soil_file_or_default(const std::string& file) {
  return file.empty() ? default_soil_file() : file;
}

std::string recorded_input(const std::string& file) {
  std::error_code error;
  const std::filesystem::path data = std::filesystem::weakly_canonical(default_data_dir(), error);
  const std::filesystem::path path = std::filesystem::weakly_canonical(file, error);
  if (!error && !data.empty()) {
    const std::filesystem::path inside = path.lexically_relative(data);
    if (!inside.empty() && *inside.begin() != "..")
      return (std::filesystem::path("data") / inside).string();
  }
  return file;
}

std::string imitator_file_or_default(const std::string& file) {
  return file.empty() ? default_imitator_file() : file;
}

nlohmann::ordered_json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json fitted_constant_json(const FittedConstant& c) {
  return nlohmann::ordered_json{
      {"name", c.name}, {"value", c.value}, {"standard_error", number_or_null(c.standard_error)}};
}

ResistanceLaw law_with_overrides(ResistanceLaw law, double static_Pa, double inertial_B,
                                 double linear_Pa_s_per_m) {
  const auto replace = [](const char* option, double value, double& constant) {
    if (std::isnan(value)) return;
    if (!(std::isfinite(value) && value >= 0))
      bad_option(option, "a value >= 0", fmt::format("{}", value));
    constant = value;
  };
  replace("--static-Pa", static_Pa, law.static_Pa);
  replace("--inertial-B", inertial_B, law.inertial_B);
  replace("--linear-Pa-s-per-m", linear_Pa_s_per_m, law.linear_Pa_s_per_m);
  return law;
}

StopVelocity resolve_stop_velocity(double option_mps, const std::string& data_file,
                                   const ResistanceLaw& law) {
  StopVelocity stop;
  const bool given = !std::isnan(option_mps);
  if (given && !(std::isfinite(option_mps) && option_mps >= 0))
    bad_option("--stop-velocity", "a speed >= 0 in m/s (0: at rest)",
               fmt::format("{}", option_mps));
  const std::optional<double> stated =
      data_file.empty() ? std::nullopt : stated_stop_velocity(data_file);
  if (given && stated && *stated != option_mps) {
    bad_option("--stop-velocity",
               fmt::format("the stop velocity {} m/s that {} states (stop_velocity_mps), or no "
                           "option",
                           *stated, data_file),
               fmt::format("{}", option_mps));
  }
  if (given) {
    stop = {option_mps, "--stop-velocity"};
  } else if (stated) {
    stop = {*stated, data_file + " (# stop_velocity_mps)"};
  }
  if (stop.mps == 0 && !(law.static_Pa > 0)) {
    bad_option(stop.source == "--stop-velocity" ? "--stop-velocity" : "stop_velocity_mps",
               fmt::format("a stop velocity > 0 for a law without static strength (R = {} Pa, C = "
                           "{} Pa s/m): at rest (0) needs R > 0, since the inertial term alone "
                           "slows the body like 1/t and a velocity-linear term only "
                           "exponentially, so it never comes to rest; give --static-Pa or a "
                           "stop velocity > 0",
                           law.static_Pa, law.linear_Pa_s_per_m),
               "0");
  }
  return stop;
}

}  // namespace soilpen::cli
