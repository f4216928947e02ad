// Input layer: CSV and TOML readers with strict validation, and an atomic file writer.
#include "soilpen/io.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>
#include <system_error>

#include "soilpen/ballistics.hpp"
#include "soilpen/cap.hpp"
#include "soilpen/discrepancy.hpp"
#include "soilpen/fit.hpp"
#include "soilpen/hydrostat.hpp"
#include "soilpen/imitator.hpp"
#include "soilpen/observations.hpp"
#include "soilpen/resistance_law.hpp"
#include "soilpen/soil.hpp"
#include "soilpen/young.hpp"

#ifndef SOILPEN_SOURCE_DIR
#define SOILPEN_SOURCE_DIR "."
#endif

namespace soilpen {

namespace fs = std::filesystem;

namespace {

std::string format_input_error(const std::string& file, int line, const std::string& key,
                               const std::string& expected) {
  std::string message = file;
  if (line > 0) message += fmt::format(":{}", line);
  message += ": ";
  if (!key.empty()) message += fmt::format("key '{}': ", key);
  message += "expected " + expected;
  return message;
}

// ---------------------------------------------------------------------------------------
// Small text helpers
// ---------------------------------------------------------------------------------------

std::string_view trim(std::string_view s) {
  const auto is_space = [](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
  };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells.push_back(trim(line.substr(start)));
      return cells;
    }
    cells.push_back(trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

/// Parses the whole of `text` as a finite double; nullopt otherwise.
std::optional<double> parse_finite(std::string_view text) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && (text.front() == '+' || text.front() == '-')) return std::nullopt;
  }
  if (text.empty()) return std::nullopt;
  double value = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(first, last, value, std::chars_format::general);
  if (ec != std::errc() || ptr != last || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string join(const std::vector<std::string>& items, std::string_view separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  return out;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t substitution = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      row[j] = std::min({above + 1, row[j - 1] + 1, substitution});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string read_whole_file(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path.string(), 0, "", "a file, not a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "", "a readable file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), 0, "", "a readable file");
  return std::move(buffer).str();
}

// ---------------------------------------------------------------------------------------
// TOML access with validation
// ---------------------------------------------------------------------------------------

int line_of(const toml::node& node) {
  return static_cast<int>(node.source().begin.line);
}

std::string dotted(std::string_view prefix, std::string_view key) {
  if (prefix.empty()) return std::string(key);
  return fmt::format("{}.{}", prefix, key);
}

const char* type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

toml::table parse_toml(const fs::path& path) {
  const std::string text = read_whole_file(path);
  try {
    return toml::parse(text, path.string());
  } catch (const toml::parse_error& e) {
    throw InputError(path.string(), static_cast<int>(e.source().begin.line), "",
                     fmt::format("valid TOML ({})", e.description()));
  }
}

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
    if (!std::isfinite(value) || !ok(value) || !std::isfinite(value * scale)) {
      fail(line_of(node), name, fmt::format("{}, got {}", expected, value));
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

constexpr double kMPa = 1e6;
constexpr double kMm = 1e-3;

const auto any_value = [](double) { return true; };
const auto positive = [](double v) { return v > 0; };
const auto non_negative = [](double v) { return v >= 0; };
const auto non_positive = [](double v) { return v <= 0; };

std::optional<NoseShape> parse_shape(std::string_view s) {
  if (s == "ogive") return NoseShape::ogive;
  if (s == "cone") return NoseShape::cone;
  if (s == "hemisphere") return NoseShape::hemisphere;
  if (s == "flat") return NoseShape::flat;
  if (s == "tabulated") return NoseShape::tabulated;
  return std::nullopt;
}

std::vector<std::pair<double, double>> read_profile(const TableReader& nose, double radius_mm) {
  const std::string expected_array =
      "an array of [s, r] pairs in mm (s increasing from 0, r non-decreasing to the body "
      "radius)";
  const toml::node& node = nose.require("profile_mm", expected_array);
  const auto* array = node.as_array();
  if (array == nullptr) {
    nose.fail(line_of(node), "profile_mm",
              fmt::format("{}, got {}", expected_array, type_name(node)));
  }
  if (array->size() < 2) {
    nose.fail(line_of(node), "profile_mm",
              fmt::format("{}, with at least 2 points, got {}", expected_array, array->size()));
  }
  std::vector<std::pair<double, double>> table;
  table.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    const std::string name = fmt::format("profile_mm[{}]", i);
    const int line = line_of(element) > 0 ? line_of(element) : line_of(node);
    const auto* pair = element.as_array();
    if (pair == nullptr || pair->size() != 2) {
      const std::string got = pair == nullptr ? std::string(type_name(element))
                                              : fmt::format("{} values", pair->size());
      nose.fail(line, name, fmt::format("a pair [s, r] of two numbers in mm, got {}", got));
    }
    const auto finite_mm = [&](const toml::node& v, const char* what) {
      const std::string expected = fmt::format("{} as a finite number in mm", what);
      return nose.number_from(v, name, expected, any_value, 1.0);
    };
    const double s = finite_mm(*pair->get(0), "s (axial distance from the tip)");
    const double r = finite_mm(*pair->get(1), "r (radius)");
    if (i == 0 && s != 0) nose.fail(line, name, fmt::format("s = 0 at the tip, got {}", s));
    if (r < 0) nose.fail(line, name, fmt::format("a radius r >= 0 mm, got {}", r));
    if (i > 0) {
      const auto [s_prev, r_prev] = table.back();
      if (!(s > s_prev)) {
        nose.fail(line, name,
                  fmt::format("s strictly increasing from the tip, got {} after {}", s, s_prev));
      }
      if (r < r_prev) {
        nose.fail(line, name,
                  fmt::format("r non-decreasing along the nose, got {} after {}", r, r_prev));
      }
    }
    table.emplace_back(s, r);
  }
  const double r_last = table.back().second;
  if (std::abs(r_last - radius_mm) > 1e-6) {
    const std::string name = fmt::format("profile_mm[{}]", table.size() - 1);
    const toml::node& last = *array->get(table.size() - 1);
    nose.fail(line_of(last) > 0 ? line_of(last) : line_of(node), name,
              fmt::format("the last radius to equal the body radius diameter_mm/2 = {} mm, got {}",
                          radius_mm, r_last));
  }
  for (auto& [s, r] : table) {
    s *= kMm;
    r *= kMm;
  }
  return table;
}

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

/// A per-zone array `name` of exactly three numbers (tip first); `ok` checks each entry in the
/// file's units. Errors name the entry (cap.zone_thickness_mm[2]) and its line.
template <typename Ok>
std::array<double, 3> read_zone_array(const TableReader& cap, std::string_view name,
                                      const std::string& expected_entry, Ok ok) {
  const std::vector<double> v = read_number_array(
      cap, name,
      fmt::format("an array of exactly 3 numbers, one per zone, tip first, each {}",
                  expected_entry),
      expected_entry, ok, 3);
  return {v[0], v[1], v[2]};
}

/// The [cap] table: the detonator cap's geometry, material and initiation criterion (see
/// include/soilpen/cap.hpp and data/imitators/README.md). Lengths in mm, stresses in MPa.
CapSpec read_cap(const TableReader& cap, double body_diameter_mm) {
  cap.reject_unknown_keys(
      {"face_diameter_mm", "zone_thickness_mm", "zone_diameter_mm", "zone_stroke_mm",
       "cut_depth_mm", "collapse_coefficient", "yield_stress_MPa", "tangent_modulus_MPa",
       "youngs_modulus_MPa", "representative_plastic_strain", "cowper_symonds_D_per_s",
       "cowper_symonds_q", "friction_body_cap", "energy_threshold_J", "stud_travel_threshold_mm"});
  const auto within_body = [body_diameter_mm](double v) { return v > 0 && v <= body_diameter_mm; };
  const std::string within_body_text = fmt::format(
      "a finite number > 0 in mm, <= the body diameter diameter_mm = {}", body_diameter_mm);

  CapSpec spec;
  spec.face_diameter_m = cap.number("face_diameter_mm", within_body_text, within_body, kMm);

  const std::array<double, 3> thickness_mm =
      read_zone_array(cap, "zone_thickness_mm", "a finite wall thickness > 0 in mm", positive);
  const std::array<double, 3> diameter_mm = read_zone_array(
      cap, "zone_diameter_mm",
      fmt::format("a finite mean diameter > 0 in mm, <= the body diameter {}", body_diameter_mm),
      within_body);
  const std::array<double, 3> stroke_mm =
      read_zone_array(cap, "zone_stroke_mm", "a finite crush stroke > 0 in mm", positive);
  for (std::size_t i = 0; i < 3; ++i) {
    spec.zones[i].thickness_m = thickness_mm[i] * kMm;
    spec.zones[i].diameter_m = diameter_mm[i] * kMm;
    spec.zones[i].stroke_m = stroke_mm[i] * kMm;
  }

  const double thinnest_mm = *std::min_element(thickness_mm.begin(), thickness_mm.end());
  spec.cut_depth_m = cap.number(
      "cut_depth_mm",
      fmt::format("a finite number >= 0 in mm, less than every zone thickness (thinnest {} mm)",
                  thinnest_mm),
      [thinnest_mm](double v) { return v >= 0 && v < thinnest_mm; }, kMm);
  spec.collapse_coefficient =
      cap.number("collapse_coefficient", "a finite number > 0 (dimensionless)", positive);
  spec.yield_stress_Pa =
      cap.number("yield_stress_MPa", "a finite number > 0 in MPa", positive, kMPa);
  const double tangent_MPa =
      cap.number("tangent_modulus_MPa", "a finite number > 0 in MPa", positive);
  spec.tangent_modulus_Pa = tangent_MPa * kMPa;
  spec.youngs_modulus_Pa = cap.number(
      "youngs_modulus_MPa",
      fmt::format("a finite number in MPa above the tangent modulus ({} MPa)", tangent_MPa),
      [tangent_MPa](double v) { return v > tangent_MPa; }, kMPa);
  spec.representative_plastic_strain = cap.number(
      "representative_plastic_strain", "a finite number >= 0 (dimensionless)", non_negative);
  spec.cowper_symonds_D_per_s =
      cap.number("cowper_symonds_D_per_s", "a finite number > 0 in 1/s", positive);
  spec.cowper_symonds_q =
      cap.number("cowper_symonds_q", "a finite number > 0 (dimensionless)", positive);
  spec.friction_body_cap = cap.number("friction_body_cap", "a finite number 0 <= mu < 1",
                                      [](double v) { return v >= 0 && v < 1; });
  spec.energy_threshold_J =
      cap.number("energy_threshold_J", "a finite number >= 0 in J", non_negative);
  const double total_stroke_mm = stroke_mm[0] + stroke_mm[1] + stroke_mm[2];
  const double stud_mm = cap.optional_number(
      "stud_travel_threshold_mm",
      fmt::format("a finite number >= 0 in mm, <= the total stroke {:g} mm", total_stroke_mm),
      [total_stroke_mm](double v) { return v >= 0 && v <= total_stroke_mm * (1 + 1e-12); }, 0.0);
  // Equal to the total stroke (to rounding) must stay within it after the conversion to m.
  spec.stud_travel_threshold_m = std::min(stud_mm * kMm, spec.total_stroke_m());

  if (const char* why = spec.invalid_reason()) {
    throw InputError(cap.file(), cap.line(), "cap", fmt::format("a valid [cap] table ({})", why));
  }
  return spec;
}

/// The [drag] table: aerodynamic drag for the exterior ballistics (include/soilpen/imitator.hpp,
/// data/imitators/README.md). The reference area defaults to 0, meaning the calibre's
/// cross-section pi d^2/4.
DragSpec read_drag(const TableReader& drag) {
  drag.reject_unknown_keys({"drag_coefficient", "reference_area_mm2", "air_density_kg_m3"});
  DragSpec spec;
  spec.drag_coefficient = drag.number(
      "drag_coefficient", "a finite number >= 0 (dimensionless, referred to the reference area)",
      non_negative);
  spec.reference_area_m2 = drag.optional_number(
      "reference_area_mm2", "a finite number > 0 in mm^2 (omit it for the calibre's cross-section)",
      positive, 0.0, kMm * kMm);
  spec.air_density_kg_m3 =
      drag.number("air_density_kg_m3", "a finite number >= 0 in kg/m^3", non_negative);
  return spec;
}

}  // namespace

// -----------------------------------------------------------------------------------------
// InputError
// -----------------------------------------------------------------------------------------

InputError::InputError(std::string file, int line, std::string key, std::string expected)
    : std::runtime_error(format_input_error(file, line, key, expected)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      expected_(std::move(expected)) {}

// -----------------------------------------------------------------------------------------
// CSV
// -----------------------------------------------------------------------------------------

bool CsvTable::has_column(const std::string& name) const {
  return std::find(columns.begin(), columns.end(), name) != columns.end();
}

std::size_t CsvTable::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) {
    throw InputError(file, 0, name,
                     fmt::format("a column '{}' (columns: {})", name, join(columns, ", ")));
  }
  return static_cast<std::size_t>(it - columns.begin());
}

std::vector<double> CsvTable::values(const std::string& name) const {
  const std::size_t j = column(name);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& row : rows) out.push_back(row[j]);
  return out;
}

std::vector<std::string> CsvTable::text(const std::string& name) const {
  const auto it = std::find(text_columns.begin(), text_columns.end(), name);
  if (it == text_columns.end()) return std::vector<std::string>(rows.size());
  const auto k = static_cast<std::size_t>(it - text_columns.begin());
  std::vector<std::string> out;
  out.reserve(rows.size());
  for (const auto& row : text_rows) out.push_back(row[k]);
  return out;
}

CsvTable read_csv(const fs::path& path, const std::vector<std::string>& required,
                  const std::vector<std::string>& text_columns) {
  CsvTable table;
  std::vector<bool> is_text;  // per column
  table.file = path.string();
  const std::string text = read_whole_file(path);

  int header_line = 0;
  int line_number = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view raw(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_number;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;

    const std::vector<std::string_view> cells = split_commas(line);
    if (header_line == 0) {
      header_line = line_number;
      for (std::size_t j = 0; j < cells.size(); ++j) {
        const std::string name(cells[j]);
        if (name.empty()) {
          throw InputError(table.file, line_number, "",
                           fmt::format("a non-empty column name in header column {}", j + 1));
        }
        if (table.has_column(name)) {
          throw InputError(table.file, line_number, name, "a unique column name in the header");
        }
        table.columns.push_back(name);
        const bool text_column =
            std::find(text_columns.begin(), text_columns.end(), name) != text_columns.end();
        is_text.push_back(text_column);
        if (text_column) table.text_columns.push_back(name);
      }
      continue;
    }

    if (cells.size() != table.columns.size()) {
      throw InputError(table.file, line_number, "",
                       fmt::format("{} cells as in the header ({}), got {}", table.columns.size(),
                                   join(table.columns, ","), cells.size()));
    }
    std::vector<double> row;
    row.reserve(cells.size());
    std::vector<std::string> text_row;
    for (std::size_t j = 0; j < cells.size(); ++j) {
      if (is_text[j]) {
        text_row.emplace_back(cells[j]);
        row.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      const auto value = parse_finite(cells[j]);
      if (!value) {
        throw InputError(table.file, line_number, table.columns[j],
                         fmt::format("a finite number, got '{}'", cells[j]));
      }
      row.push_back(*value);
    }
    table.rows.push_back(std::move(row));
    table.text_rows.push_back(std::move(text_row));
    table.line_numbers.push_back(line_number);
  }

  if (header_line == 0) {
    throw InputError(table.file, 0, "", "a header row and at least one data row (file is empty)");
  }
  for (const auto& name : required) {
    if (!table.has_column(name)) {
      throw InputError(
          table.file, header_line, name,
          fmt::format("a column '{}' in the header (found: {})", name, join(table.columns, ", ")));
    }
  }
  if (table.rows.empty()) {
    throw InputError(table.file, header_line, "", "at least one data row after the header");
  }
  return table;
}

// -----------------------------------------------------------------------------------------
// Hydrostat
// -----------------------------------------------------------------------------------------

HydrostatCurve read_hydrostat_csv(const fs::path& path, std::size_t max_points) {
  const CsvTable csv = read_csv(path, {"ln_volume_ratio", "pressure_MPa"});
  const std::size_t n = csv.rows.size();
  if (n > max_points) {
    throw InputError(csv.file, csv.line_numbers[max_points], "",
                     fmt::format("at most {} hydrostat points{}, got {}", max_points,
                                 max_points == 10 ? " (Mat 14 takes at most 10)" : "", n));
  }
  if (n < 2) {
    throw InputError(csv.file, csv.line_numbers.front(), "",
                     fmt::format("at least 2 hydrostat points, got {}", n));
  }
  const std::size_t jv = csv.column("ln_volume_ratio");
  const std::size_t jp = csv.column("pressure_MPa");

  HydrostatCurve curve;
  curve.source = path.string();
  for (std::size_t i = 0; i < n; ++i) {
    const int line = csv.line_numbers[i];
    const double lnv = csv.rows[i][jv];
    const double p = csv.rows[i][jp];
    if (lnv > 0) {
      throw InputError(
          csv.file, line, "ln_volume_ratio",
          fmt::format("ln(V/V0) <= 0 (Mat 14 sign, compression negative), got {}", lnv));
    }
    if (p < 0) {
      throw InputError(csv.file, line, "pressure_MPa",
                       fmt::format("a pressure >= 0 (compression positive), got {}", p));
    }
    if (i > 0) {
      const double lnv_prev = csv.rows[i - 1][jv];
      const double p_prev = csv.rows[i - 1][jp];
      if (!(lnv < lnv_prev)) {
        throw InputError(
            csv.file, line, "ln_volume_ratio",
            fmt::format("ln_volume_ratio strictly decreasing (compression increasing), got {} "
                        "after {}",
                        lnv, lnv_prev));
      }
      if (!(p > p_prev)) {
        throw InputError(
            csv.file, line, "pressure_MPa",
            fmt::format("pressure increasing with compression, got {} MPa after {} MPa", p,
                        p_prev));
      }
    }
    if (!std::isfinite(p * kMPa)) {  // e.g. 1e303 MPa: finite as read, infinite in Pa
      throw InputError(csv.file, line, "pressure_MPa",
                       fmt::format("a pressure finite in Pa (< 1.8e302 MPa), got {} MPa", p));
    }
    curve.ln_volume_ratio.push_back(lnv);
    curve.pressure_Pa.push_back(p * kMPa);
  }
  return curve;
}

// -----------------------------------------------------------------------------------------
// Observations and force histories
// -----------------------------------------------------------------------------------------

ObservationSet read_observations(const fs::path& path) {
  const CsvTable csv = read_csv(path, {"velocity_mps", "angle_deg", "depth_m"}, {"soil", "shot"});
  ObservationSet set;
  set.file = csv.file;
  set.has_sigma = csv.has_column("sigma_m");
  const std::vector<std::string> known{"velocity_mps", "angle_deg", "depth_m", "sigma_m",
                                       "mass_kg"};
  std::vector<std::size_t> covariate_columns;
  for (std::size_t j = 0; j < csv.columns.size(); ++j) {
    const std::string& name = csv.columns[j];
    const bool text =
        std::find(csv.text_columns.begin(), csv.text_columns.end(), name) != csv.text_columns.end();
    if (text || std::find(known.begin(), known.end(), name) != known.end()) continue;
    covariate_columns.push_back(j);
    set.covariate_names.push_back(name);
  }
  const std::vector<std::string> soil = csv.text("soil");
  const std::vector<std::string> shot = csv.text("shot");
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const int line = csv.line_numbers[i];
    const auto cell = [&](const char* name) { return csv.rows[i][csv.column(name)]; };
    Observation o;
    o.line = line;
    o.velocity_mps = cell("velocity_mps");
    o.angle_deg = cell("angle_deg");
    o.depth_m = cell("depth_m");
    if (!(o.velocity_mps > 0)) {
      throw InputError(csv.file, line, "velocity_mps",
                       fmt::format("an impact velocity > 0 m/s, got {}", o.velocity_mps));
    }
    if (!(o.angle_deg > 0 && o.angle_deg <= 90)) {
      throw InputError(csv.file, line, "angle_deg",
                       fmt::format("an impact angle in (0, 90] degrees, got {}", o.angle_deg));
    }
    if (!(o.depth_m > 0)) {
      throw InputError(csv.file, line, "depth_m",
                       fmt::format("a penetration depth > 0 m, got {}", o.depth_m));
    }
    if (set.has_sigma) {
      o.sigma_m = cell("sigma_m");
      if (!(o.sigma_m > 0)) {
        throw InputError(csv.file, line, "sigma_m",
                         fmt::format("a standard deviation > 0 m, got {}", o.sigma_m));
      }
    }
    if (csv.has_column("mass_kg")) {
      o.mass_kg = cell("mass_kg");
      if (!(o.mass_kg > 0)) {
        throw InputError(csv.file, line, "mass_kg",
                         fmt::format("a mass > 0 kg, got {}", o.mass_kg));
      }
    }
    o.soil = soil[i];
    o.shot = shot[i];
    for (std::size_t k = 0; k < covariate_columns.size(); ++k) {
      o.covariates[set.covariate_names[k]] = csv.rows[i][covariate_columns[k]];
    }
    set.rows.push_back(std::move(o));
  }
  return set;
}

ForceHistory read_force_history(const fs::path& path) {
  const CsvTable csv = read_csv(path, {"force_N"});
  ForceHistory history;
  history.file = csv.file;
  const bool by_time = csv.has_column("t_s");
  const bool by_depth = csv.has_column("depth_m");
  if (!by_time && !by_depth) {
    throw InputError(csv.file, 0, "t_s",
                     fmt::format("a column 't_s' or 'depth_m' beside 'force_N' (found: {})",
                                 join(csv.columns, ", ")));
  }
  if (csv.rows.size() < 3) {
    throw InputError(csv.file, csv.line_numbers.back(), "",
                     fmt::format("at least 3 rows of a force history, got {}", csv.rows.size()));
  }
  const bool weighted = csv.has_column("sigma_N");
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const int line = csv.line_numbers[i];
    const auto cell = [&](const char* name) { return csv.rows[i][csv.column(name)]; };
    if (by_time) {
      const double t = cell("t_s");
      if (!(t >= 0))
        throw InputError(csv.file, line, "t_s", fmt::format("a time >= 0 s, got {}", t));
      if (i > 0 && !(t > history.t_s.back())) {
        throw InputError(
            csv.file, line, "t_s",
            fmt::format("strictly increasing times, got {} after {}", t, history.t_s.back()));
      }
      history.t_s.push_back(t);
    }
    if (by_depth) {
      const double z = cell("depth_m");
      if (i > 0 && !(z >= history.depth_m.back())) {
        throw InputError(
            csv.file, line, "depth_m",
            fmt::format("non-decreasing depths, got {} after {}", z, history.depth_m.back()));
      }
      history.depth_m.push_back(z);
    }
    history.force_N.push_back(cell("force_N"));
    if (weighted) {
      const double s = cell("sigma_N");
      if (!(s > 0)) {
        throw InputError(csv.file, line, "sigma_N",
                         fmt::format("a standard deviation > 0 N, got {}", s));
      }
      history.sigma_N.push_back(s);
    }
    history.lines.push_back(line);
  }
  return history;
}

const char* to_string(HistoryKind kind) {
  switch (kind) {
    case HistoryKind::force_vs_depth:
      return "force_vs_depth";
    case HistoryKind::velocity_vs_time:
      return "velocity_vs_time";
    case HistoryKind::deceleration_vs_time:
      return "deceleration_vs_time";
  }
  return "?";
}

ShotHistory read_shot_history(const fs::path& path) {
  const CsvTable csv = read_csv(path, {"shot"}, {"shot"});
  struct Layout {
    HistoryKind kind;
    const char *x, *y, *sigma;
  };
  const Layout layouts[] = {
      {HistoryKind::force_vs_depth, "depth_m", "force_N", "sigma_N"},
      {HistoryKind::velocity_vs_time, "t_s", "velocity_mps", "sigma_mps"},
      {HistoryKind::deceleration_vs_time, "t_s", "deceleration_mps2", "sigma_mps2"}};
  const Layout* layout = nullptr;
  for (const Layout& l : layouts) {
    if (csv.has_column(l.y)) layout = &l;
  }
  if (!layout) {
    throw InputError(csv.file, 0, "",
                     fmt::format("columns depth_m, force_N, sigma_N or t_s, velocity_mps, "
                                 "sigma_mps or t_s, deceleration_mps2, sigma_mps2 (found: {})",
                                 join(csv.columns, ", ")));
  }
  for (const char* column : {layout->x, layout->sigma}) {
    if (!csv.has_column(column)) {
      throw InputError(csv.file, 0, column,
                       fmt::format("a column '{}' beside '{}' (found: {})", column, layout->y,
                                   join(csv.columns, ", ")));
    }
  }
  if (csv.rows.size() < 3) {
    throw InputError(csv.file, csv.line_numbers.back(), "",
                     fmt::format("at least 3 rows of a history, got {}", csv.rows.size()));
  }
  ShotHistory history;
  history.file = csv.file;
  history.kind = layout->kind;
  const std::vector<std::string> shots = csv.text("shot");
  history.shot = shots.front();
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const int line = csv.line_numbers[i];
    if (shots[i] != history.shot || shots[i].empty()) {
      throw InputError(
          csv.file, line, "shot",
          fmt::format("one non-empty shot id throughout ('{}'), got '{}'", history.shot, shots[i]));
    }
    const double x = csv.rows[i][csv.column(layout->x)];
    const double s = csv.rows[i][csv.column(layout->sigma)];
    if (i > 0 && !(x > history.x.back())) {
      throw InputError(
          csv.file, line, layout->x,
          fmt::format("strictly increasing values, got {} after {}", x, history.x.back()));
    }
    if (!(s > 0)) {
      throw InputError(csv.file, line, layout->sigma,
                       fmt::format("a standard deviation > 0, got {}", s));
    }
    history.x.push_back(x);
    history.y.push_back(csv.rows[i][csv.column(layout->y)]);
    history.sigma.push_back(s);
  }
  return history;
}

FitRecord read_fit_record(const fs::path& path) {
  const std::string file = path.string();
  const std::string text = read_whole_file(path);
  nlohmann::json record;
  try {
    record = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(file, 0, "", fmt::format("a JSON fit record ({})", e.what()));
  }
  if (!record.is_object()) throw InputError(file, 0, "", "a JSON object (a fit record)");
  const auto kind = record.find("kind");
  if (kind == record.end() || !kind->is_string()) {
    throw InputError(file, 0, "kind", "a string naming the kind of fit");
  }
  FitRecord out;
  out.file = file;
  out.kind = kind->get<std::string>();
  if (out.kind != "penetration" && out.kind != "force") {
    throw InputError(file, 0, "kind",
                     fmt::format("a record of `soilpen fit penetration` or `fit force` (kind "
                                 "penetration or force), got '{}'",
                                 out.kind));
  }
  const auto law = record.find("law");
  if (law == record.end() || !law->is_object()) {
    throw InputError(file, 0, "law", "an object with the fitted resistance law");
  }
  const auto number = [&](const nlohmann::json& table, const std::string& key,
                          const std::string& where) {
    const auto it = table.find(key);
    if (it == table.end() || !it->is_number()) {
      throw InputError(file, 0, where + key, "a number");
    }
    return it->get<double>();
  };
  out.law.static_Pa = number(*law, "static_Pa", "law.");
  out.law.inertial_B = number(*law, "inertial_B", "law.");
  out.law.linear_Pa_s_per_m = number(*law, "linear_Pa_s_per_m", "law.");
  out.law.density_kg_m3 = number(*law, "density_kg_m3", "law.");
  if (!out.law.valid()) {
    throw InputError(file, 0, "law", "a valid law (R, B, C >= 0, density > 0, all finite)");
  }
  if (record.contains("friction_soil")) {
    const double mu = number(record, "friction_soil", "");
    if (!(mu >= 0 && mu <= 1)) throw InputError(file, 0, "friction_soil", "a value in [0, 1]");
    out.friction_soil = mu;
  }
  return out;
}

// -----------------------------------------------------------------------------------------
// Soil
// -----------------------------------------------------------------------------------------

Soil read_soil(const fs::path& path) {
  const toml::table root_table = parse_toml(path);
  const TableReader root(path.string(), root_table, "");
  root.reject_unknown_keys({"name", "mat14", "hydrostat", "resistance"});

  Soil soil;
  soil.source = path.string();
  soil.name = root.string("name", "a non-empty string");

  {
    const TableReader t = root.sub("mat14");
    t.reject_unknown_keys({"density_kg_m3", "shear_modulus_MPa", "bulk_unloading_MPa", "a0_MPa2",
                           "a1_MPa", "a2", "pressure_cutoff_MPa", "vcr", "ref"});
    Mat14Constants& m = soil.mat14;
    m.density_kg_m3 = t.number("density_kg_m3", "a finite number > 0 in kg/m^3", positive);
    m.shear_modulus_Pa =
        t.number("shear_modulus_MPa", "a finite number > 0 in MPa", positive, kMPa);
    m.bulk_unloading_Pa =
        t.number("bulk_unloading_MPa", "a finite number > 0 in MPa", positive, kMPa);
    m.a0_Pa2 = t.number("a0_MPa2", "a finite number >= 0 in MPa^2", non_negative, kMPa * kMPa);
    m.a1_Pa = t.number("a1_MPa", "a finite number in MPa", any_value, kMPa);
    m.a2 = t.number("a2", "a finite number >= 0 (dimensionless)", non_negative);
    m.pressure_cutoff_Pa =
        t.number("pressure_cutoff_MPa", "a finite number <= 0 in MPa (tension negative)",
                 non_positive, kMPa);
    m.vcr = t.number("vcr", "a finite number", any_value);
    m.ref = t.number("ref", "a finite number", any_value);
  }

  const toml::table* hydrostat = root.optional_table("hydrostat");
  if (hydrostat != nullptr) {
    const TableReader t = root.sub(*hydrostat, "hydrostat");
    t.reject_unknown_keys({"file"});
    const std::string file =
        t.string("file", "a CSV file name (relative to the soil file's folder)");
    soil.hydrostat = read_hydrostat_csv(path.parent_path() / fs::path(file));
  }

  const toml::table* resistance = root.optional_table("resistance");
  if (resistance != nullptr) {
    const TableReader t = root.sub(*resistance, "resistance");
    t.reject_unknown_keys({"static_Pa", "inertial_B", "linear_Pa_s_per_m"});
    ResistanceLaw law;
    law.static_Pa = t.number("static_Pa", "a finite number >= 0 in Pa", non_negative);
    law.inertial_B = t.number("inertial_B", "a finite number >= 0 (dimensionless)", non_negative);
    law.linear_Pa_s_per_m =
        t.optional_number("linear_Pa_s_per_m", "a finite number >= 0 in Pa s/m", non_negative, 0.0);
    law.density_kg_m3 = soil.mat14.density_kg_m3;
    if (!law.valid()) {
      throw InputError(path.string(), line_of(*resistance), "resistance",
                       "a valid resistance law (finite R, B, C >= 0)");
    }
    soil.resistance_override = law;
  }

  if (!soil.hydrostat && !soil.resistance_override) {
    throw InputError(path.string(), 0, "hydrostat",
                     "a [hydrostat] or a [resistance] table (the soil file has neither)");
  }
  return soil;
}

// -----------------------------------------------------------------------------------------
// Imitator
// -----------------------------------------------------------------------------------------

Imitator read_imitator(const fs::path& path) {
  const toml::table root_table = parse_toml(path);
  const TableReader root(path.string(), root_table, "");
  root.reject_unknown_keys({"name", "mass_kg", "diameter_mm", "length_mm", "friction_soil",
                            "centre_of_mass_from_tip_mm", "pitch_inertia_kg_m2", "nose", "cap",
                            "drag"});

  Imitator imitator;
  imitator.source = path.string();
  imitator.name = root.string("name", "a non-empty string");
  imitator.mass_kg = root.number("mass_kg", "a finite number > 0 in kg", positive);
  const double diameter_mm = root.number("diameter_mm", "a finite number > 0 in mm", positive);
  imitator.diameter_m = diameter_mm * kMm;
  imitator.length_m = root.number("length_mm", "a finite number > 0 in mm", positive, kMm);
  imitator.friction_soil = root.number("friction_soil", "a finite number 0 <= mu < 1",
                                       [](double v) { return v >= 0 && v < 1; });
  // Optional mass properties for the planar model (omitted: a uniform solid, planar.hpp).
  const double length_mm = imitator.length_m / kMm;
  if (root.find("centre_of_mass_from_tip_mm") != nullptr) {
    imitator.centre_of_mass_from_tip_m = root.number(
        "centre_of_mass_from_tip_mm",
        fmt::format("a finite number in mm, 0 < value < length_mm = {:g}", length_mm),
        [length_mm](double v) { return v > 0 && v < length_mm; }, kMm);
  }
  if (root.find("pitch_inertia_kg_m2") != nullptr) {
    imitator.pitch_inertia_kg_m2 =
        root.number("pitch_inertia_kg_m2", "a finite number > 0 in kg m^2", positive);
  }

  const TableReader nose = root.sub("nose");
  const std::string shapes = "one of ogive, cone, hemisphere, flat, tabulated";
  const toml::node& shape_node = nose.require("shape", "a nose shape, " + shapes);
  const auto* shape_string = shape_node.as_string();
  if (shape_string == nullptr) {
    nose.fail(line_of(shape_node), "shape",
              fmt::format("{}, got {}", shapes, type_name(shape_node)));
  }
  const auto shape = parse_shape(shape_string->get());
  if (!shape) {
    nose.fail(line_of(shape_node), "shape",
              fmt::format("{}, got '{}'", shapes, shape_string->get()));
  }

  NoseProfile& profile = imitator.nose;
  profile.shape = *shape;
  profile.table.clear();
  switch (*shape) {
    case NoseShape::ogive:
      nose.reject_unknown_keys({"shape", "crh"});
      profile.crh = nose.number("crh", "a finite number >= 0.5 (ogive radius / calibre)",
                                [](double v) { return v >= 0.5; });
      break;
    case NoseShape::cone:
      nose.reject_unknown_keys({"shape", "cone_length_mm"});
      profile.cone_length_m =
          nose.number("cone_length_mm", "a finite number > 0 in mm", positive, kMm);
      break;
    case NoseShape::hemisphere:
    case NoseShape::flat:
      nose.reject_unknown_keys({"shape"});
      break;
    case NoseShape::tabulated:
      nose.reject_unknown_keys({"shape", "profile_mm"});
      profile.table = read_profile(nose, diameter_mm / 2);
      break;
  }

  if (const toml::table* cap = root.optional_table("cap")) {
    imitator.cap = read_cap(root.sub(*cap, "cap"), diameter_mm);
  }
  if (const toml::table* drag = root.optional_table("drag")) {
    imitator.drag = read_drag(root.sub(*drag, "drag"));
  }
  return imitator;
}

// -----------------------------------------------------------------------------------------
// Charges
// -----------------------------------------------------------------------------------------

std::vector<Charge> read_charges(const fs::path& path) {
  const toml::table root_table = parse_toml(path);
  const TableReader root(path.string(), root_table, "");
  root.reject_unknown_keys({"charge"});
  const std::string expected_array =
      "an array of tables [[charge]], each with a name and muzzle_velocity_mps";
  const toml::node* node = root.find("charge");
  if (node == nullptr) {
    root.fail(0, "charge", fmt::format("at least one charge: {} (missing)", expected_array));
  }
  const auto* array = node->as_array();
  if (array == nullptr) {
    root.fail(line_of(*node), "charge",
              fmt::format("{}, got {}", expected_array, type_name(*node)));
  }
  if (array->empty()) {
    root.fail(line_of(*node), "charge",
              fmt::format("at least one charge: {}, got none", expected_array));
  }

  std::vector<Charge> charges;
  std::vector<int> name_lines;
  charges.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    const std::string entry = fmt::format("charge[{}]", i);
    const auto* table = element.as_table();
    if (table == nullptr) {
      const int line = line_of(element) > 0 ? line_of(element) : line_of(*node);
      root.fail(line, entry, fmt::format("a [[charge]] table, got {}", type_name(element)));
    }
    const TableReader t(path.string(), *table, entry);
    t.reject_unknown_keys({"name", "muzzle_velocity_mps"});
    Charge charge;
    charge.name = t.string("name", "a non-empty string naming the charge");
    const int name_line = line_of(*t.find("name"));
    if (trim(charge.name).empty()) {
      t.fail(name_line, "name", "a non-blank string naming the charge, got only white space");
    }
    for (std::size_t j = 0; j < charges.size(); ++j) {
      if (charges[j].name == charge.name) {
        t.fail(name_line, "name",
               fmt::format("a name unique among the charges, got '{}' again (charge[{}], line {})",
                           charge.name, j, name_lines[j]));
      }
    }
    charge.muzzle_velocity_mps =
        t.number("muzzle_velocity_mps", "a finite number > 0 in m/s", positive);
    charges.push_back(std::move(charge));
    name_lines.push_back(name_line);
  }
  return charges;
}

// -----------------------------------------------------------------------------------------
// Campaign design (for the power analysis of `soilpen diagnose --power`)
// -----------------------------------------------------------------------------------------

CampaignDesign read_campaign_design(const fs::path& path) {
  const toml::table root_table = parse_toml(path);
  const TableReader root(path.string(), root_table, "");
  root.reject_unknown_keys({"velocities_mps", "angles_deg", "replicates", "depth_noise_rel",
                            "depth_noise_abs_mm", "moisture_max", "seed", "history"});
  CampaignDesign design;
  design.shots.velocities_mps =
      read_number_array(root, "velocities_mps", "an array of impact velocities in m/s",
                        "a finite number > 0 in m/s", positive);
  design.shots.angles_deg =
      read_number_array(root, "angles_deg", "an array of impact angles in degrees",
                        "an angle in (0, 90] degrees", [](double a) { return a > 0 && a <= 90; });
  const double replicates = root.number("replicates", "a whole number >= 1 of shots per condition",
                                        [](double r) { return r >= 1 && r == std::floor(r); });
  if (replicates > 1e6) {
    root.fail(line_of(*root.find("replicates")), "replicates",
              fmt::format("a whole number of shots per condition <= 1e6, got {}", replicates));
  }
  design.shots.replicates = static_cast<int>(replicates);
  design.noise.relative = root.optional_number(
      "depth_noise_rel", "a relative depth noise >= 0 (a fraction)", non_negative, 0.0);
  design.noise.absolute_m = root.optional_number(
      "depth_noise_abs_mm", "an absolute depth noise >= 0 in mm", non_negative, 0.0, kMm);
  if (!(design.noise.relative > 0 || design.noise.absolute_m > 0)) {
    root.fail(root.line(), "depth_noise_rel",
              "a depth noise > 0: depth_noise_rel or depth_noise_abs_mm (a campaign measures with "
              "some noise)");
  }
  design.moisture_max = root.optional_number(
      "moisture_max", "the largest moisture >= 0 (a covariate uniform in [0, max])", non_negative,
      0.0);
  const double seed = root.optional_number(
      "seed", "a whole number >= 0 below 2^53 seeding the noise",
      [](double v) { return v >= 0 && v < 9007199254740992.0 && v == std::floor(v); },
      static_cast<double>(design.noise.seed));
  design.noise.seed = static_cast<std::uint64_t>(seed);
  if (const toml::table* h = root.optional_table("history")) {
    const TableReader history = root.sub(*h, "history");
    history.reject_unknown_keys({"quantity", "points", "noise_rel"});
    design.histories.enabled = true;
    const std::string quantity =
        history.string("quantity", "one of force_vs_depth, velocity_vs_time, deceleration_vs_time");
    bool known = false;
    for (const HistoryKind kind : {HistoryKind::force_vs_depth, HistoryKind::velocity_vs_time,
                                   HistoryKind::deceleration_vs_time}) {
      if (quantity == to_string(kind)) {
        design.histories.kind = kind;
        known = true;
      }
    }
    if (!known) {
      history.fail(line_of(*history.find("quantity")), "quantity",
                   fmt::format("one of force_vs_depth, velocity_vs_time, deceleration_vs_time, "
                               "got '{}'",
                               quantity));
    }
    const double points = history.optional_number(
        "points", "a whole number of points per history, 3 to 10000",
        [](double p) { return p >= 3 && p <= 10000 && p == std::floor(p); },
        static_cast<double>(design.histories.points));
    design.histories.points = static_cast<int>(points);
    design.histories.noise_relative = history.optional_number(
        "noise_rel", "a noise > 0 per point, as a fraction of the history's peak", positive,
        design.histories.noise_relative);
  }
  return design;
}

// -----------------------------------------------------------------------------------------
// Young's S-numbers
// -----------------------------------------------------------------------------------------

std::vector<YoungSoil> read_young_s_numbers(const fs::path& path) {
  const toml::table root_table = parse_toml(path);
  const TableReader root(path.string(), root_table, "");
  root.reject_unknown_keys({"soil"});
  const std::string expected_array = "an array of tables [[soil]], each with a name and s_number";
  const toml::node* node = root.find("soil");
  if (node == nullptr) root.fail(0, "soil", fmt::format("{} (missing)", expected_array));
  const auto* array = node->as_array();
  if (array == nullptr) {
    root.fail(line_of(*node), "soil", fmt::format("{}, got {}", expected_array, type_name(*node)));
  }
  std::vector<YoungSoil> soils;
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::node& element = *array->get(i);
    const std::string entry = fmt::format("soil[{}]", i);
    const auto* table = element.as_table();
    if (table == nullptr) {
      const int line = line_of(element) > 0 ? line_of(element) : line_of(*node);
      root.fail(line, entry, fmt::format("a [[soil]] table, got {}", type_name(element)));
    }
    const TableReader t(path.string(), *table, entry);
    t.reject_unknown_keys({"name", "s_number"});
    YoungSoil soil;
    soil.soil_name = t.string("name", "a non-empty string: the soil file's name");
    for (const YoungSoil& other : soils) {
      if (other.soil_name == soil.soil_name) {
        t.fail(line_of(*t.find("name")), "name",
               fmt::format("a soil name unique in the file, got '{}' again", soil.soil_name));
      }
    }
    soil.s_number = t.number("s_number", "a finite number > 0 (Young's S-number)", positive);
    soils.push_back(std::move(soil));
  }
  return soils;
}

// -----------------------------------------------------------------------------------------
// Output and paths
// -----------------------------------------------------------------------------------------

void write_file_atomically(const fs::path& path, const std::string& contents) {
  const fs::path temporary =
      fs::path(path.string() + ".tmp." + std::to_string(static_cast<long>(::getpid())));
  const auto fail = [&]() {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw InputError(path.string(), 0, "", "a writable file");
  };
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) fail();
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    out.close();
    if (out.fail()) fail();
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) fail();
}

// -----------------------------------------------------------------------------------------
// SHA-256 (FIPS 180-4)
// -----------------------------------------------------------------------------------------

namespace {

class Sha256 {
 public:
  void update(std::string_view bytes) {
    for (const char c : bytes) {
      block_[fill_++] = static_cast<std::uint8_t>(c);
      if (fill_ == 64) {
        compress();
        fill_ = 0;
      }
    }
    length_ += bytes.size();
  }

  std::string hex_digest() {
    const std::uint64_t bits = length_ * 8;
    block_[fill_++] = 0x80;
    if (fill_ > 56) {
      while (fill_ < 64) block_[fill_++] = 0;
      compress();
      fill_ = 0;
    }
    while (fill_ < 56) block_[fill_++] = 0;
    for (int i = 7; i >= 0; --i) block_[fill_++] = static_cast<std::uint8_t>(bits >> (8 * i));
    compress();
    fill_ = 0;
    std::string hex;
    hex.reserve(64);
    for (const std::uint32_t word : state_) hex += fmt::format("{:08x}", word);
    return hex;
  }

 private:
  static std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

  void compress() {
    static constexpr std::array<std::uint32_t, 64> k = {
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
        0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
        0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
        0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
        0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
        0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
        0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
        0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
        0xc67178f2};
    std::array<std::uint32_t, 64> w{};
    for (std::size_t t = 0; t < 16; ++t) {
      w[t] = (std::uint32_t{block_[4 * t]} << 24) | (std::uint32_t{block_[4 * t + 1]} << 16) |
             (std::uint32_t{block_[4 * t + 2]} << 8) | std::uint32_t{block_[4 * t + 3]};
    }
    for (std::size_t t = 16; t < 64; ++t) {
      const std::uint32_t s0 = rotr(w[t - 15], 7) ^ rotr(w[t - 15], 18) ^ (w[t - 15] >> 3);
      const std::uint32_t s1 = rotr(w[t - 2], 17) ^ rotr(w[t - 2], 19) ^ (w[t - 2] >> 10);
      w[t] = w[t - 16] + s0 + w[t - 7] + s1;
    }
    std::uint32_t a = state_[0], b = state_[1], c = state_[2], d = state_[3];
    std::uint32_t e = state_[4], f = state_[5], g = state_[6], h = state_[7];
    for (std::size_t t = 0; t < 64; ++t) {
      const std::uint32_t sum1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
      const std::uint32_t choose = (e & f) ^ (~e & g);
      const std::uint32_t t1 = h + sum1 + choose + k[t] + w[t];
      const std::uint32_t sum0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
      const std::uint32_t majority = (a & b) ^ (a & c) ^ (b & c);
      const std::uint32_t t2 = sum0 + majority;
      h = g;
      g = f;
      f = e;
      e = d + t1;
      d = c;
      c = b;
      b = a;
      a = t1 + t2;
    }
    state_[0] += a;
    state_[1] += b;
    state_[2] += c;
    state_[3] += d;
    state_[4] += e;
    state_[5] += f;
    state_[6] += g;
    state_[7] += h;
  }

  std::array<std::uint32_t, 8> state_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                         0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  std::array<std::uint8_t, 64> block_{};
  std::size_t fill_ = 0;
  std::uint64_t length_ = 0;  ///< bytes hashed so far
};

}  // namespace

std::string sha256_hex(std::string_view bytes) {
  Sha256 hash;
  hash.update(bytes);
  return hash.hex_digest();
}

std::string sha256_file(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path.string(), 0, "", "a file, not a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "", "a readable file");
  Sha256 hash;
  std::array<char, 1 << 16> buffer{};
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hash.update(std::string_view(buffer.data(), static_cast<std::size_t>(in.gcount())));
  }
  if (in.bad()) throw InputError(path.string(), 0, "", "a readable file");
  return hash.hex_digest();
}

fs::path default_data_dir() {
  const char* env = std::getenv("SOILPEN_DATA_DIR");
  if (env != nullptr && *env != '\0') return fs::path(env);
  return fs::path(SOILPEN_SOURCE_DIR "/data");
}

}  // namespace soilpen
