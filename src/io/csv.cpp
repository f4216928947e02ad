// The CSV reader: named numeric and text columns, strict cell parsing.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "io/text.hpp"
#include "soilpen/io/io.hpp"

namespace soilpen {

namespace fs = std::filesystem;
using namespace io_detail;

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
  // A UTF-8 byte-order mark (Excel's "CSV UTF-8" writes one) is not part of the first cell.
  constexpr std::string_view kBom = "\xEF\xBB\xBF";
  std::size_t pos = std::string_view(text).starts_with(kBom) ? kBom.size() : 0;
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

}  // namespace soilpen
