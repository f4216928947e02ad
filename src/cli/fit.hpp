// `soilpen fit`: fits of model constants, each written as a JSON provenance record (by default
// to a fits/ folder, default_fits_dir()): `fit cap` (the detonator cap's free constants calibrated
// to the source study's results S1-S6, include/soilpen/fitting/cap_calibration.hpp), and the data
// fits `fit hydrostat`, `fit penetration` and `fit force` (include/soilpen/fitting/fit.hpp).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

#include "common.hpp"
#include "options.hpp"
#include "soilpen/fitting/cap_calibration.hpp"

namespace CLI {
class App;
}

namespace soilpen::cli {

struct FitCapArgs {
  std::string soil_file;      ///< empty: default_data_dir()/soils/dry_loose_sand.toml
  std::string imitator_file;  ///< empty: default_data_dir()/imitators/trainer.toml
  std::string out_file;       ///< empty: default_cap_fit_file()
  /// Seed and evaluation budgets (--seed, --global-evals, --local-evals); the study's check
  /// conditions stay at their defaults.
  CapCalibrationOptions options;
  Format format = Format::text;
  std::string command_line;  ///< recorded in the record's "command"
  /// --check: no fit and no record; evaluate S1-S6 for the imitator's [cap] as given and
  /// print them with the massless-face energy ceiling (cap_calibration.hpp) per velocity.
  bool check_only = false;
  /// --pareto: no fit and no record; the Pareto front of the S1-S6 misses over the cap's
  /// free constants under the handling constraint (cap_pareto.hpp), seeded by --seed,
  /// written as JSON to --out only when --out is given.
  bool pareto = false;
  int pareto_samples = 512;            ///< --pareto-samples
  int pareto_refinements = 14;         ///< --pareto-refinements
  int pareto_local_evaluations = 120;  ///< --pareto-local-evals
};

/// The cap record written by default: default_fits_dir()/cap_trainer.json.
std::string default_cap_fit_file();

/// `soilpen fit cap`: calibrates the cap, writes the record atomically to the output file,
/// and prints a summary (text: tables and a ready-to-paste [cap] TOML block; json: the
/// record) to `out`. Bad input throws InputError / std::invalid_argument, a solver failure
/// NumericalError. With check_only nothing is fitted or written.
void run_fit_cap(const FitCapArgs& args, std::ostream& out);

/// `soilpen fit cap --pareto` (fit_pareto.cpp): prints the front (text or JSON) and writes
/// it to args.out_file when that is not empty.
void run_fit_cap_pareto(const FitCapArgs& args, const std::string& soil_file,
                        const std::string& imitator_file, std::ostream& out);

enum class FitTarget { hydrostat, penetration, force };

/// The arguments of `fit hydrostat`, `fit penetration` and `fit force`. An evaluation
/// budget of -1 takes the target's default.
struct FitDataArgs {
  FitTarget target = FitTarget::penetration;
  std::string data_file;      ///< --data (required)
  std::string soil_file;      ///< empty: default soil
  std::string imitator_file;  ///< empty: default imitator
  std::string out_file;       ///< empty: default_data_fit_file(target, data_file)
  std::vector<std::string> free{"static_Pa", "inertial_B"};  ///< --free (penetration, force)
  std::vector<std::string> bounds;  ///< --bound name=lo:hi, overriding the defaults
  std::string global = "direct_l";
  std::string local = "bobyqa";
  int global_evaluations = -1;
  int local_evaluations = -1;
  std::uint32_t seed = 20261216;
  int bootstrap = 0;
  int threads = 2;
  bool use_cap = true;  ///< false (--no-cap): the rigid nose
  double velocity_mps = std::numeric_limits<double>::quiet_NaN();  ///< force: the shot
  double angle_deg = std::numeric_limits<double>::quiet_NaN();
  bool filter_data = true;  ///< force: CFC-filter the history before comparing
  /// --stop-velocity (NaN: the data file's stated one, else 2.5 m/s; 0 = at rest).
  double stop_velocity_mps = std::numeric_limits<double>::quiet_NaN();
  Format format = Format::text;
  std::string command_line;
};

/// The data fit's record written by default: default_fits_dir()/<target>_<data file stem>.json.
std::string default_data_fit_file(FitTarget target, const std::string& data_file);

/// `soilpen fit hydrostat|penetration|force`: reads the data, fits through the fitting core,
/// writes the record atomically and prints a summary (text) or the record (json).
void run_fit_data(const FitDataArgs& args, std::ostream& out);

/// Registers the `fit` group and its targets on `app`; a target's callback runs it on
/// `invocation.out`, `fit` without a target is bad input naming the registered targets.
void add_fit(CLI::App& app, const Invocation& invocation);

/// Registers the data fits `hydrostat`, `penetration` and `force` on the `fit` group
/// (fit_data.cpp).
void add_fit_data_targets(CLI::App& fit, const Invocation& invocation);

}  // namespace soilpen::cli
