// The command line's shared pieces (options.hpp).
#include "options.hpp"

#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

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
