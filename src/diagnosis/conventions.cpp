// The conventions an observations CSV states in its comment lines (discrepancy.hpp).
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <string>
#include <string_view>

#include "soilpen/diagnosis/discrepancy.hpp"
#include "soilpen/errors.hpp"

namespace soilpen {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

}  // namespace

std::optional<double> stated_stop_velocity(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), 0, "", "a readable observations CSV");
  std::optional<double> stated;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::string_view s = trim(line);
    if (s.empty()) continue;
    if (s.front() != '#') continue;  // a data row
    s = trim(s.substr(1));
    constexpr std::string_view key = "stop_velocity_mps";
    if (s.substr(0, key.size()) != key) continue;
    std::string_view rest = trim(s.substr(key.size()));
    if (rest.empty() || (rest.front() != '=' && rest.front() != ':')) continue;  // prose
    rest = trim(rest.substr(1));
    double v = 0;
    const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), v);
    if (ec != std::errc{} ||
        !trim(std::string_view(end, rest.data() + rest.size() - end)).empty() ||
        !std::isfinite(v) || v < 0) {
      throw InputError(path.string(), number, "stop_velocity_mps",
                       fmt::format("a stop velocity >= 0 in m/s (0: depths at rest), got '{}'",
                                   std::string(rest)));
    }
    if (stated && *stated != v) {
      throw InputError(path.string(), number, "stop_velocity_mps",
                       fmt::format("one stop velocity per file, got {} and {}", *stated, v));
    }
    stated = v;
  }
  return stated;
}

}  // namespace soilpen
