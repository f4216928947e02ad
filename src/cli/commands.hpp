// The soilpen subcommands behind the command line: each takes its parsed arguments, validates
// them, calls the library and prints. Bad input throws soilpen::InputError or
// std::invalid_argument (exit 2), numerical failure soilpen::NumericalError (exit 1); main.cpp
// maps them.
#pragma once

#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "young.hpp"

namespace soilpen::cli {

enum class Format { text, json };

/// Parses "text" or "json"; throws std::invalid_argument naming `option` otherwise.
Format parse_format(const std::string& value, const std::string& option);

struct SimulateArgs {
  std::vector<double> velocities_mps;
  double angle_deg = std::numeric_limits<double>::quiet_NaN();
  std::string soil_file;      ///< empty: default_data_dir()/soils/dry_loose_sand.toml
  std::string imitator_file;  ///< empty: default_data_dir()/imitators/trainer.toml
  double stop_velocity_mps = 2.5;
  double t_max_s = 0.020;
  std::string history_file;  ///< empty: no history
  std::string fit_file;      ///< empty: the soil's law; else a fit record's law (--fit)
  bool use_cap = true;       ///< false (--no-cap): ignore the imitator's [cap] table
  std::string model = "1d";  ///< "1d" or "planar" (cli/planar.hpp; no cap, no --plot)
  Format format = Format::text;
  std::string command_line;  ///< for the provenance line of the history CSV
  YoungArgs young;           ///< --compare young
  /// --export-ode: write the rigid 1-D problem (mass, law, nose load moments, stop rule) and
  /// soilpen's answer as JSON, for an independent solver (tools/peer_scipy.py).
  std::string export_ode_file;
};

struct LawArgs {
  std::string soil_file;  ///< empty: default soil
  Format format = Format::text;
};

/// `soilpen simulate`: derives the law once, solves per velocity, prints to `out`.
void run_simulate(const SimulateArgs& args, std::ostream& out);

/// `soilpen law`: the resistance law of a soil and how it was derived, printed to `out`.
void run_law(const LawArgs& args, std::ostream& out);

}  // namespace soilpen::cli
