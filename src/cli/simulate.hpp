// `soilpen simulate`: the penetration at given impact velocities and angle (the 1-D baseline,
// or the planar model of planar.hpp). Bad input throws soilpen::InputError or
// std::invalid_argument (exit 2), numerical failure soilpen::NumericalError (exit 1); main.cpp
// maps them.
#pragma once

#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "common.hpp"
#include "options.hpp"
#include "young.hpp"

namespace CLI {
class App;
}

namespace soilpen::cli {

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

/// `soilpen simulate`: derives the law once, solves per velocity, prints to `out`.
void run_simulate(const SimulateArgs& args, std::ostream& out);

/// Registers `simulate` on `app`; its callback runs it on `invocation.out`.
void add_simulate(CLI::App& app, const Invocation& invocation);

}  // namespace soilpen::cli
