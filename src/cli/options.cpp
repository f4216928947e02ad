// The command line's shared pieces (options.hpp).
#include "options.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "soilpen/errors.hpp"

namespace soilpen::cli {

std::string command_line(int argc, const char* const* argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    std::string arg = i == 0 ? std::string("soilpen") : std::string(argv[i]);
    const bool plain =
        !arg.empty() && arg.find_first_of(" \t\n'\"\\$`*?[]{}()<>|&;#~") == std::string::npos;
    if (!plain) {
      std::string quoted = "'";
      for (const char c : arg) {
        if (c == '\'') {
          quoted += "'\\''";
        } else if (c == '\n') {
          quoted += ' ';
        } else {
          quoted += c;
        }
      }
      arg = quoted + "'";
    }
    if (i > 0) line += ' ';
    line += arg;
  }
  return line;
}

CLI::Validator whole_number(std::uint64_t max) {
  return CLI::Validator(
      [max](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        const bool digits = !text.empty() && text.front() >= '0' && text.front() <= '9';
        if (!digits || ec == std::errc::invalid_argument || ptr != end)
          return fmt::format("expected a whole number in [0, {}] (digits only, no sign), got '{}'",
                             max, printable(text));
        if (ec == std::errc::result_out_of_range || value > max)
          return fmt::format("expected a whole number in [0, {}], got {} (out of range)", max,
                             printable(text));
        return "";
      },
      "");
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double value = 0;
        const char* begin = text.data();
        const char* end = begin + text.size();
        if (begin != end && *begin == '+') ++begin;  // from_chars takes no '+'
        const auto [ptr, ec] = std::from_chars(begin, end, value);
        if (begin == end || ec == std::errc::invalid_argument || ptr != end)
          return fmt::format("expected a number, got '{}'", printable(text));
        if (ec == std::errc::result_out_of_range || !std::isfinite(value))
          return fmt::format("expected a finite number, got '{}'", printable(text));
        return "";
      },
      "");
}

CLI::Validator count_in(std::uint64_t min, std::uint64_t max) {
  return CLI::Validator(
      [min, max](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (ec == std::errc{} && (value < min || value > max))
          return fmt::format("expected a count in [{}, {}], got {}", min, max, text);
        return "";
      },
      "");
}

void add_soil_option(CLI::App& app, std::string& file) {
  app.add_option("--soil", file, "Soil TOML (default: <data>/soils/dry_loose_sand.toml)")
      ->type_name("FILE");
}

void add_imitator_option(CLI::App& app, std::string& file, const std::string& what) {
  app.add_option("--imitator", file,
                 "Imitator TOML" + what + " (default: <data>/imitators/trainer.toml)")
      ->type_name("FILE");
}

void add_format_option(CLI::App& app, std::string& format, std::vector<std::string> formats) {
  app.add_option("--format", format, "Output format")
      ->check(CLI::IsMember(std::move(formats)))
      ->capture_default_str();
}

std::vector<std::string> subcommand_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    names.push_back(sub->get_name());
  return names;
}

std::string join_names(const std::vector<std::string>& names, const std::string& last) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) text += !last.empty() && i + 1 == names.size() ? " " + last + " " : ", ";
    text += names[i];
  }
  return text;
}

}  // namespace soilpen::cli
