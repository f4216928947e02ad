// Helpers shared by the soilpen subcommands.
#include "common.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <ctime>
#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>

#include "soilpen/fitting/fit.hpp"
#include "soilpen/io/io.hpp"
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
  const ResistanceLaw& law = soil_law.law;
  return nlohmann::ordered_json{{"static_Pa", law.static_Pa},
                                {"inertial_B", law.inertial_B},
                                {"linear_Pa_s_per_m", law.linear_Pa_s_per_m},
                                {"density_kg_m3", law.density_kg_m3},
                                {"source", soil_law.from_override ? "override" : "derived"}};
}

void bad_option(const std::string& option, const std::string& expected, const std::string& got) {
  throw std::invalid_argument(fmt::format("{}: expected {}, got {}", option, expected, got));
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

std::string default_soil_file() {
  return (default_data_dir() / "soils" / "dry_loose_sand.toml").string();
}

std::string default_imitator_file() {
  return (default_data_dir() / "imitators" / "trainer.toml").string();
}

std::string soil_file_or_default(const std::string& file) {
  return file.empty() ? default_soil_file() : file;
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

}  // namespace soilpen::cli
