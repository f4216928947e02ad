// soilpen: the command line. Each subcommand registers its options and its run on the app
// (src/cli/<subcommand>.cpp); main parses (CLI11; the parsed subcommand's callback runs it)
// and maps errors to exit codes: 0 success, 2 bad input (parse errors, soilpen::InputError,
// std::invalid_argument), 1 numerical failure (soilpen::NumericalError) or any other error.
// Errors go to stderr, prefixed "soilpen: error: ".
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>

#include "diagnose.hpp"
#include "fit.hpp"
#include "generate.hpp"
#include "law.hpp"
#include "options.hpp"
#include "reliability.hpp"
#include "simulate.hpp"
#include "soilpen/errors.hpp"
#include "table.hpp"

#ifndef SOILPEN_VERSION
#define SOILPEN_VERSION "unknown"
#endif

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitFailure = 1;

int report(const std::string& message, int code) {
  std::cerr << "soilpen: error: " << message << "\n";
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = soilpen::cli;
  CLI::App app{
      "soilpen: fast reduced-order model of a mortar-shaped training round (mine imitator) "
      "penetrating soil.",
      "soilpen"};
  app.set_version_flag("--version", std::string("soilpen ") + SOILPEN_VERSION);
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("soilpen: error: ") + e.what() + "\nRun with --help for more information.\n";
  });
  // At most one subcommand; "none" is reported after parsing, so that an unknown subcommand
  // is named ("arguments were not expected: ...") rather than hidden behind "required".
  app.require_subcommand(0, 1);

  const cli::Invocation invocation{cli::command_line(argc, argv), std::cout};
  cli::add_simulate(app, invocation);
  cli::add_law(app, invocation);
  cli::add_table(app, invocation);
  cli::add_reliability(app, invocation);
  cli::add_fit(app, invocation);
  cli::add_generate(app, invocation);
  cli::add_diagnose(app, invocation);

  try {
    try {
      app.parse(argc, argv);  // runs the parsed subcommand
    } catch (const CLI::ParseError& e) {
      const int code = app.exit(e);
      return code == 0 ? 0 : kExitBadInput;
    }
    if (app.get_subcommands().empty()) {
      std::cerr << "soilpen: error: a subcommand is required ("
                << cli::join_names(cli::subcommand_names(app), "or") << ")\n"
                << "Run with --help for more information.\n";
      return kExitBadInput;
    }
    std::cout.flush();
    if (!std::cout) return report("could not write the output", kExitFailure);
    return 0;
  } catch (const soilpen::InputError& e) {
    return report(e.what(), kExitBadInput);
  } catch (const std::invalid_argument& e) {
    return report(e.what(), kExitBadInput);
  } catch (const soilpen::NumericalError& e) {
    return report(std::string("numerical failure: ") + e.what(), kExitFailure);
  } catch (const std::exception& e) {
    return report(e.what(), kExitFailure);
  }
}
