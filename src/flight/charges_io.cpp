// Reader of the propelling charges (data/charges.toml).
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
#include "soilpen/flight/ballistics.hpp"

namespace soilpen {

namespace fs = std::filesystem;
using namespace io_detail;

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

}  // namespace soilpen
