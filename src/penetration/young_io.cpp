// Reader of Young's S-numbers (data/young.toml).
#include <fmt/format.h>
#include <toml++/toml.h>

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

#include "io/toml_reader.hpp"
#include "soilpen/penetration/young.hpp"

namespace soilpen {

namespace fs = std::filesystem;
using namespace io_detail;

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

}  // namespace soilpen
